# A project of its own that tests its own shaders with Penumbra: built against an installed
# Penumbra (find_package) by .ci/run, or against a checkout with -DPENUMBRA_SOURCE_DIR=... .
#   cmake --install build --prefix /tmp/penumbra
#   cmake -S examples/consumer -B /tmp/consumer -DCMAKE_PREFIX_PATH=/tmp/penumbra
#   cmake --build /tmp/consumer && ctest --test-dir /tmp/consumer
cmake_minimum_required(VERSION 3.20)
project(penumbra_consumer LANGUAGES CXX)

# With a checkout added as a subdirectory, find_package below finds its targets (Penumbra's
# CMakeLists writes a package redirect), so the rest of this file is the same in both modes.
set(PENUMBRA_SOURCE_DIR "" CACHE PATH "A Penumbra checkout to add_subdirectory instead of an installed package")
if(PENUMBRA_SOURCE_DIR)
  add_subdirectory(${PENUMBRA_SOURCE_DIR} penumbra EXCLUDE_FROM_ALL)
endif()

# [readme:cmake]
find_package(Penumbra 0.1 REQUIRED COMPONENTS testing)   # penumbra::pipeline, ::shadows, ::testing, ...
find_package(GTest REQUIRED)
enable_testing()
include(GoogleTest)

add_executable(consumer_tests test_toon_shader.cpp test_outline_gs.cpp test_shadow_scene.cpp)
target_link_libraries(consumer_tests PRIVATE penumbra::testing penumbra::shadows GTest::gtest_main)
# Goldens live beside the tests; failure folders go to the build tree.
target_compile_definitions(consumer_tests PRIVATE
  PENUMBRA_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden"
  PENUMBRA_TEST_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/test-output")
gtest_discover_tests(consumer_tests DISCOVERY_TIMEOUT 60)
# [/readme:cmake]

# Design contract 1 travels with the targets: our shaders are compiled into Penumbra's draw
# templates here, so they must be built without FMA contraction like the library.
get_target_property(_penumbra_flags penumbra::flags INTERFACE_COMPILE_OPTIONS)
if(NOT "-ffp-contract=off" IN_LIST _penumbra_flags)
  message(FATAL_ERROR "penumbra::flags does not carry -ffp-contract=off (got: ${_penumbra_flags})")
endif()

