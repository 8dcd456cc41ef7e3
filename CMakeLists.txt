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
option(EMALIVE_BENCH "Build the benchmarks" ON)

add_compile_options(-Wall -Wextra)
if(EMALIVE_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(EMALIVE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(EMALIVE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "EMALIVE_FUZZ needs clang (CC=clang CXX=clang++)")
  endif()
  # Coverage instrumentation for all code, so libFuzzer sees inside the libraries it drives.
  add_compile_options(-fsanitize=fuzzer-no-link)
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

enable_testing()
add_subdirectory(tests)
if(EMALIVE_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
