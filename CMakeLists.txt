cmake_minimum_required(VERSION 3.25)
project(hikz_rig VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Hardware-in-the-loop test rig controller for motion tables and inertial navigation scoring")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BUILD_TESTING "Build the GoogleTest suites" ON)
option(BUILD_BENCHMARKS "Build the Google Benchmark suites" OFF)
option(BUILD_FIRMWARE "Build the Arduino firmware with avr-gcc" OFF)
option(RIG_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(RIG_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(RigWarnings)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)

# Where the shared data sets live (tests read WMM test values and public logs from there).
set(RIG_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH "Folder of the public data sets")

add_subdirectory(hikz)
add_subdirectory(protocols)
add_subdirectory(rig)

if(BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(rig_bench tests/bench/pipelines_bench.cpp)
  target_link_libraries(rig_bench PRIVATE riglib benchmark::benchmark rig_compile_options)
  target_compile_definitions(rig_bench PRIVATE RIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

if(BUILD_TESTING)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
