# SPDX-License-Identifier: MPL-2.0
cmake_minimum_required(VERSION 3.22)
project(quadcrust VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(QUADCRUST_BUILD_TESTS "Build the GoogleTest suite" ON)
option(QUADCRUST_BUILD_BENCHMARKS "Build the benchmarks (make bench)" ON)
option(QUADCRUST_BUILD_FUZZERS "Build the libFuzzer harnesses (clang; make fuzz)" OFF)
set(QUADCRUST_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined (make sanitize)")

if(QUADCRUST_SANITIZE)
  add_compile_options(-fsanitize=${QUADCRUST_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${QUADCRUST_SANITIZE})
endif()
if(QUADCRUST_BUILD_FUZZERS)
  add_compile_options(-fsanitize=fuzzer-no-link) # coverage feedback from the libraries too
endif()

# Shared data (third-party models) lives beside the checkout, never inside it.
set(QUADCRUST_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder with the third-party test models")

# Warnings apply to project targets only, never to third-party headers.
add_library(quadcrust_warnings INTERFACE)
target_compile_options(quadcrust_warnings INTERFACE -Wall -Wextra)

find_package(Threads REQUIRED)
find_package(TBB REQUIRED)

add_subdirectory(io)
add_subdirectory(voxel)
add_subdirectory(geodesy)
add_subdirectory(layout)
add_subdirectory(tools)

if(QUADCRUST_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(QUADCRUST_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
