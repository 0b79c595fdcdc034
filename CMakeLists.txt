# SPDX-License-Identifier: Apache-2.0
cmake_minimum_required(VERSION 3.20)
# C is required: idlc emits C sources for the DDS topic types.
project(shoal VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(SHOAL_BUILD_TESTS "Build the Catch2 and multi-process tests" ON)
# shoal-view (the live viewer) needs Boost.Beast (Debian's libboost-dev,
# header-only); OFF builds the other executables without Boost.
option(SHOAL_BUILD_VIEW "Build shoal-view (needs Boost)" ON)
option(SHOAL_WERROR "Treat warnings as errors" OFF)
# The libFuzzer targets (deploy/fuzz.sh): clang, and every target compiled
# with AddressSanitizer, UndefinedBehaviorSanitizer and libFuzzer's coverage.
option(SHOAL_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(SHOAL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SHOAL_FUZZ needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

set(SHOAL_WARNINGS -Wall -Wextra -Wshadow -Wold-style-cast)
if(SHOAL_WERROR)
  list(APPEND SHOAL_WARNINGS -Werror)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(CycloneDDS 0.10 REQUIRED CONFIG)

# Every shoal target gets the same warnings; generated C code does not.
function(shoal_target_defaults target)
  target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:${SHOAL_WARNINGS}>)
endfunction()

add_subdirectory(common)
add_subdirectory(idl)
# The shoal executables land together in <build>/bin, where the launcher and
# the system tests look for them.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
add_subdirectory(plant)
add_subdirectory(agents)
unset(CMAKE_RUNTIME_OUTPUT_DIRECTORY)

if(SHOAL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SHOAL_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
