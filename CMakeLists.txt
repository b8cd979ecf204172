# Penumbra: a deterministic software GPU pipeline for real-time shadow algorithms.
cmake_minimum_required(VERSION 3.20)
project(penumbra VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PENUMBRA_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PENUMBRA_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(PENUMBRA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

include(cmake/PenumbraFlags.cmake)

find_package(glm REQUIRED)
find_package(OpenImageIO REQUIRED)
include(cmake/FixOpenImageIO.cmake)
find_package(Threads REQUIRED)

# Everything includes from the repository root: #include "pipeline/draw.h".
add_subdirectory(pipeline)
add_subdirectory(shaders)
add_subdirectory(scene)
add_subdirectory(shadows)
add_subdirectory(app)

if(PENUMBRA_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()

if(PENUMBRA_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
