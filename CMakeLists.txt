# Penumbra: a deterministic software GPU pipeline for real-time shadow algorithms.
cmake_minimum_required(VERSION 3.20)
project(penumbra VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Built by default only when Penumbra is the top-level project; a project that pulls a checkout
# in with add_subdirectory gets the libraries (the same penumbra:: targets as the installed
# package, cmake/PenumbraConfig.cmake.in) without our tests and benchmarks.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(PENUMBRA_TOP_LEVEL ON)
else()
  set(PENUMBRA_TOP_LEVEL OFF)
endif()
option(PENUMBRA_BUILD_TESTS "Build the GoogleTest suite" ${PENUMBRA_TOP_LEVEL})
option(PENUMBRA_BUILD_BENCH "Build the Google Benchmark programs" ${PENUMBRA_TOP_LEVEL})
option(PENUMBRA_INSTALL "Generate the install rules (headers, libraries, CMake package)" ${PENUMBRA_TOP_LEVEL})
option(PENUMBRA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# libFuzzer targets (tests/fuzz/, Clang only): every library is instrumented for coverage and
# built with ASan + UBSan (cmake/PenumbraFlags.cmake); meant for a build folder of its own.
option(PENUMBRA_FUZZ "Build the libFuzzer targets in tests/fuzz (Clang)" OFF)
# Release unless said otherwise; a parent project's choice is its own.
if(PENUMBRA_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(cmake/PenumbraFlags.cmake)

find_package(glm REQUIRED)
find_package(OpenImageIO REQUIRED)
include(cmake/FixOpenImageIO.cmake)
find_package(Threads REQUIRED)
# penumbra::testing (golden images and probes for GoogleTest) is built when GoogleTest is found;
# our own tests need it.
if(PENUMBRA_BUILD_TESTS)
  find_package(GTest REQUIRED)
else()
  find_package(GTest QUIET)
endif()

# Everything includes from the repository root: #include "pipeline/draw.h". Installed, the
# headers keep that layout under include/penumbra/, which the exported targets put on the
# include path, so the same #include lines work in a consumer.
add_subdirectory(pipeline)
add_subdirectory(shaders)
add_subdirectory(scene)
add_subdirectory(shadows)
if(GTest_FOUND)
  add_subdirectory(testing)
endif()
add_subdirectory(app)

if(PENUMBRA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(PENUMBRA_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(PENUMBRA_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(PENUMBRA_INSTALL)
  include(cmake/PenumbraInstall.cmake)
endif()

# Pulled in with add_subdirectory, find_package(Penumbra) in the parent project finds these
# targets (CMake 3.24's package redirects), so a consumer's CMakeLists is the same either way.
if(NOT PENUMBRA_TOP_LEVEL AND DEFINED CMAKE_FIND_PACKAGE_REDIRECTS_DIR)
  set(_penumbra_components "")
  if(TARGET penumbra_testing)
    string(APPEND _penumbra_components "set(Penumbra_testing_FOUND TRUE)\n")
  endif()
  string(APPEND _penumbra_components "set(Penumbra_ground_truth_FOUND TRUE)\n")
  file(WRITE ${CMAKE_FIND_PACKAGE_REDIRECTS_DIR}/penumbra-config.cmake
    "# Penumbra from add_subdirectory(${PROJECT_SOURCE_DIR}): its penumbra:: targets exist already.\n"
    "${_penumbra_components}")
  include(CMakePackageConfigHelpers)
  write_basic_package_version_file(${CMAKE_FIND_PACKAGE_REDIRECTS_DIR}/penumbra-config-version.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
endif()
