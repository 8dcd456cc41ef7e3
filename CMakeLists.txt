cmake_minimum_required(VERSION 3.25)
project(emalive VERSION 0.1.0 LANGUAGES C CXX)

# C++17 throughout: WebSocket++ 0.8.2 does not compile as C++20.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# EMALIVE_SANITIZE: OFF; ON (= address): AddressSanitizer + UndefinedBehaviorSanitizer; thread:
# ThreadSanitizer (clang; the test command builds only the threaded tests with it, ctest -L threaded).
set(EMALIVE_SANITIZE OFF CACHE STRING "OFF, ON/address (ASan + UBSan) or thread (TSan)")
set_property(CACHE EMALIVE_SANITIZE PROPERTY STRINGS OFF ON address thread)
option(EMALIVE_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(EMALIVE_TESTS "Build the tests (needs GoogleTest: scripts/setup.sh --test)" ON)
option(EMALIVE_BENCH "Build the benchmarks (needs Google Benchmark: scripts/setup.sh --test)" ON)

add_compile_options(-Wall -Wextra)
# Release at -O2, not CMake's -O3: -O3 about doubles the compile time of our Eigen- and
# template-heavy files. The numerical core (server/core) keeps -O3, set on its targets: its
# vectorised grid search and LM run twice as fast (bench_solver: cold start 92 vs 178 us, a
# warm 12-sensor frame 11 vs 19 us).
string(REPLACE "-O3" "-O2" CMAKE_CXX_FLAGS_RELEASE "${CMAKE_CXX_FLAGS_RELEASE}")
string(REPLACE "-O3" "-O2" CMAKE_C_FLAGS_RELEASE "${CMAKE_C_FLAGS_RELEASE}")
if(EMALIVE_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(EMALIVE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(EMALIVE_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "EMALIVE_FUZZ needs clang (CC=clang CXX=clang++)")
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
pkg_check_modules(UMOCKDEV IMPORTED_TARGET umockdev-1.0)

# Standalone Asio (Debian libasio-dev), no Boost.
add_library(emalive_asio INTERFACE)
target_compile_definitions(emalive_asio INTERFACE ASIO_STANDALONE)
target_link_libraries(emalive_asio INTERFACE Threads::Threads)

# Where tests find the reference data beside the project root (skipped when absent).
set(EMALIVE_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Reference data folder")

add_subdirectory(protocol)
add_subdirectory(server/core)
add_subdirectory(drivers)
add_subdirectory(server)

if(EMALIVE_FUZZ)
  # Coverage instrumentation for the libraries the fuzz targets drive (tests/fuzz), so libFuzzer
  # sees inside them; not for the tests and the command line, which no fuzzer reaches (a good
  # part of the ASan build's compile time saved).
  foreach(lib emalive_protocol emalive_drivers emalive_hub emalive_core emalive_rig_io emalive_daemon)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
endif()

if(EMALIVE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(EMALIVE_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
