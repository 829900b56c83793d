cmake_minimum_required(VERSION 3.22)
project(astrodeck VERSION 0.1.0 DESCRIPTION "Ship attitude from star sensors" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(ASTRODECK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ASTRODECK_BUILD_TESTS "Build the test suite" ON)
option(ASTRODECK_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(ASTRODECK_WERROR "Treat warnings as errors in project code" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(AstrodeckOptions)

# --- third-party dependencies (all Debian packages; see tools/setup.sh) -----------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCVModules REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(Erfa REQUIRED)

# --- project ------------------------------------------------------------------------------
add_subdirectory(core)
add_subdirectory(idl)
add_subdirectory(services)

if(ASTRODECK_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(ASTRODECK_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
add_subdirectory(tools/catalog)  # astrodeck-make-catalog, astrodeck_bench_catalog
