cmake_minimum_required(VERSION 3.25)
project(sightline VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(SIGHTLINE_WERROR "Treat warnings as errors" OFF)
option(SIGHTLINE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SIGHTLINE_BUILD_TESTS "Build the tests" ON)
option(SIGHTLINE_BUILD_BENCH "Build the benchmarks" ON)
option(SIGHTLINE_FUZZ "Also build the libFuzzer targets of tests/fuzz (clang only; target fuzz_all)" OFF)

# Project warnings apply to our own targets only, never to generated code.
add_library(sightline_warnings INTERFACE)
target_compile_options(sightline_warnings INTERFACE -Wall -Wextra -Wpedantic)
# gcc 12 (Debian 12's) warns falsely (-Wrestrict) on "literal" +
# std::string&& when it inlines at -O3, as in every Release build of ours:
# a known false positive of that version, not a finding.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(sightline_warnings INTERFACE -Wno-restrict)
endif()
if(SIGHTLINE_WERROR)
  target_compile_options(sightline_warnings INTERFACE -Werror)
endif()
if(SIGHTLINE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SIGHTLINE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SIGHTLINE_FUZZ=ON needs clang for libFuzzer, but the C++ compiler is "
                        "${CMAKE_CXX_COMPILER_ID}: configure a fresh build directory with CXX=clang++")
  endif()
  if(NOT SIGHTLINE_BUILD_TESTS)
    message(FATAL_ERROR "SIGHTLINE_FUZZ=ON needs SIGHTLINE_BUILD_TESTS=ON (the targets live in tests/fuzz)")
  endif()
  # Coverage instrumentation goes only into the fuzz targets and their own
  # copies of the libraries they fuzz (tests/fuzz/CMakeLists.txt), so one
  # build serves the tests and the fuzzers.
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(PostgreSQL REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_subdirectory(proto)
add_subdirectory(core)
add_subdirectory(convert)
add_subdirectory(formats)
add_subdirectory(storage)
add_subdirectory(auth)
add_subdirectory(requests)
add_subdirectory(console)
add_subdirectory(server)
add_subdirectory(clients)
add_subdirectory(examples)

if(SIGHTLINE_BUILD_TESTS OR SIGHTLINE_BUILD_BENCH)
  include(tests/support/build_paths.cmake)
endif()
if(SIGHTLINE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
  # The Python client's stubs in the build tree and its tests (docs/python.md);
  # after enable_testing(), which its test needs. Users install it with pip,
  # which generates the stubs itself, so a build without tests leaves it out.
  add_subdirectory(clients/python)
endif()
if(SIGHTLINE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
