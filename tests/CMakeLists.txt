# One GoogleTest executable per test source (test_clip.cpp -> test_clip), so a broken
# file stops only itself; ctest sees every test case through gtest_discover_tests.
include(GoogleTest)

# Golden images live in the source tree; actual and diff images go to the build tree.
set(PENUMBRA_GOLDEN_DIR ${CMAKE_CURRENT_SOURCE_DIR}/golden)
set(PENUMBRA_TEST_OUT_DIR ${CMAKE_BINARY_DIR}/test-output)

# Golden images and probes come from penumbra::testing (testing/), as for any consumer; the
# folders are compiled into the tests (testing/golden.h reads these two macros). tests/support/
# keeps headers shared by several tests.
add_library(penumbra_test_support INTERFACE)
target_include_directories(penumbra_test_support INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(penumbra_test_support INTERFACE penumbra::testing penumbra::pipeline GTest::gtest)
target_compile_definitions(penumbra_test_support INTERFACE
  PENUMBRA_GOLDEN_DIR="${PENUMBRA_GOLDEN_DIR}" PENUMBRA_TEST_OUT_DIR="${PENUMBRA_TEST_OUT_DIR}")

# One precompiled header for every test executable: GoogleTest and pipeline/draw.h (the draw
# template, glm and the pipeline headers) are parsed once instead of in each of the ~50 test
# sources (measured in bench/RESULTS.md, "CI build time"). The header is built by a small object
# library with the same compile flags as the tests (REUSE_FROM needs identical flags; GCC warns
# with -Winvalid-pch and parses the headers normally if they ever differ). A test whose first
# #include is not <gtest/gtest.h> includes its own header first on purpose (it compiles alone);
# it keeps that check and is built without the precompiled header.
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/test_pch_owner.cpp
  CONTENT "// Owner of the tests' precompiled header (tests/CMakeLists.txt).\n")
add_library(penumbra_test_pch OBJECT ${CMAKE_CURRENT_BINARY_DIR}/test_pch_owner.cpp)
target_link_libraries(penumbra_test_pch PRIVATE penumbra_test_support GTest::gtest_main)
target_precompile_headers(penumbra_test_pch PRIVATE <gtest/gtest.h> "${PROJECT_SOURCE_DIR}/pipeline/draw.h")

# Each folder's tests link the library they test.
set(TEST_LIBS_pipeline penumbra::pipeline)
set(TEST_LIBS_scene penumbra::scene)
set(TEST_LIBS_shadows penumbra::shadows penumbra::ground_truth)
set(TEST_LIBS_testing penumbra::testing penumbra::shaders)
set(TEST_LIBS_app penumbra::app)
# PENUMBRA_TEST_ONLY (a list of test executables, e.g. "test_golden;test_lanes") builds and
# registers only those: .ci/run's Clang Release stage runs the tests that compare bytes across
# compilers, the sanitizer stage builds every test with Clang anyway.
set(PENUMBRA_TEST_ONLY "" CACHE STRING "Build only these test executables (empty: all)")
foreach(dir pipeline scene shadows app testing)
  file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/test_*.cpp)
  foreach(src ${TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    if(PENUMBRA_TEST_ONLY AND NOT name IN_LIST PENUMBRA_TEST_ONLY)
      continue()
    endif()
    add_executable(${name} ${src})
    file(STRINGS ${src} first_include REGEX "^#include" LIMIT_COUNT 1)
    if(first_include MATCHES "gtest/gtest.h")
      target_precompile_headers(${name} REUSE_FROM penumbra_test_pch)
    else()
      set_source_files_properties(${src} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
    endif()
    target_link_libraries(${name} PRIVATE penumbra_test_support ${TEST_LIBS_${dir}} GTest::gtest_main)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${dir})
  endforeach()
endforeach()
foreach(name ${PENUMBRA_TEST_ONLY})
  if(NOT TARGET ${name})
    message(FATAL_ERROR "PENUMBRA_TEST_ONLY names ${name}, which is no test under tests/")
  endif()
endforeach()
