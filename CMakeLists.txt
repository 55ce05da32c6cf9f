cmake_minimum_required(VERSION 3.25)
project(iahrl VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 11)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(IAHRL_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(IAHRL_BUILD_TESTS "Build the tests" ON)
option(IAHRL_NATIVE "Compile the networks for this machine's CPU (-march=native: AVX2/FMA/AVX-512 for Eigen); off for portable binaries" ON)

# Warnings for everything the project writes (generated third-party code is compiled with -w).
add_library(iahrl_warnings INTERFACE)
target_compile_options(iahrl_warnings INTERFACE -Wall -Wextra $<$<BOOL:${IAHRL_WERROR}>:-Werror>)

find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)

set(IAHRL_LIB_DIR ${CMAKE_BINARY_DIR}/lib)
set(IAHRL_BIN_DIR ${CMAKE_BINARY_DIR}/bin)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/tools/cmake)
include(IahrlInterfaces)
include(IahrlComponents)

add_subdirectory(idl)
add_subdirectory(graph)
add_subdirectory(components)
add_subdirectory(tools)

if(IAHRL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

iahrl_write_plugin_index()
