cmake_minimum_required(VERSION 3.25)
project(FaceLab VERSION 0.1.0 LANGUAGES C CXX)

# Release unless told otherwise: farm builds and benchmarks must not be Debug by accident.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(FACELAB_BUILD_TESTS "Build the ctest suite" ON)
option(FACELAB_BUILD_BENCH "Build the benchmarks in bench/" ON)

# Kernels are built without contraction (DESIGN.md §5); the twins must round identically.
add_compile_options(-ffp-contract=off -Wall -Wextra -Wno-unused-parameter)

# Developers who build several trees (or rebuild often) gain from ccache; it is optional.
find_program(FACELAB_CCACHE ccache)
if(FACELAB_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${FACELAB_CCACHE})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(FaceLabDependencies)
include(FaceLabEmbedKernels)
include(FaceLabLossSource)

add_subdirectory(kernels)
add_subdirectory(engine)
add_subdirectory(plugins)
add_subdirectory(tools/facelab_batch)

if(FACELAB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FACELAB_BUILD_BENCH)
  add_subdirectory(bench)
endif()
