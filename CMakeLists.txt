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

# Sanitizer builds (a build directory of their own): IAHRL_SANITIZE=address,undefined or thread.
set(IAHRL_SANITIZE "" CACHE STRING "Sanitizers for the whole build: address,undefined | thread | empty")
if(IAHRL_SANITIZE)
  if(NOT IAHRL_SANITIZE MATCHES "^(address|undefined|address,undefined|undefined,address|thread)$")
    message(FATAL_ERROR "IAHRL_SANITIZE must be address,undefined or thread, got '${IAHRL_SANITIZE}'")
  endif()
  add_compile_options(-fsanitize=${IAHRL_SANITIZE} -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${IAHRL_SANITIZE})
  if(IAHRL_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
endif()

# A fuzzing build (tests/fuzz/README.md): clang's libFuzzer with ASan and UBSan, the interfaces
# and the graph library instrumented, only the fuzz targets built (a build directory of its own).
option(IAHRL_FUZZ "Build only the libFuzzer targets (needs clang; a separate build directory)" OFF)
if(IAHRL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "IAHRL_FUZZ needs clang (16): configure with -DCMAKE_CXX_COMPILER=clang++-16 "
                        "-DCMAKE_C_COMPILER=clang-16 in a build directory of its own")
  endif()
  # The generated interfaces are built plain (they parse nothing); the graph library, where every
  # parser lives, and the targets are instrumented.
  add_link_options(-fsanitize=address,undefined)
  add_subdirectory(idl)
  add_subdirectory(graph)
  set(fuzz_flags -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                 -fno-omit-frame-pointer -g)
  target_compile_options(iahrl_graph PRIVATE ${fuzz_flags})
  target_compile_options(iahrl_files PRIVATE ${fuzz_flags})
  enable_testing()
  add_subdirectory(tests/fuzz)
  return()
endif()

add_subdirectory(idl)
add_subdirectory(graph)
add_subdirectory(components)
add_subdirectory(tools)

if(IAHRL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

iahrl_write_plugin_index()
