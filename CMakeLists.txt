cmake_minimum_required(VERSION 3.22)
project(ptsurg VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(BUILD_TESTING "Build the Catch2 test suite" ON)
option(PTSURG_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(PTSURG_WITH_DDS "Build the IDL types, the four DDS services and the launcher (Fast DDS 2.9)" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)

add_library(ptsurg_warnings INTERFACE)
target_compile_options(ptsurg_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion)

if(BUILD_TESTING)
  enable_testing()  # before the libraries that register their own tests (safety_journal)
endif()

add_subdirectory(core)
add_subdirectory(config)
add_subdirectory(safety_journal)  # ptsurg::journal: the SQLite alarm journal (I/O, outside core)
add_subdirectory(security)  # ptsurg::security: the DDS-Security keystore (libcrypto)
add_subdirectory(cli)
if(PTSURG_WITH_DDS)
  add_subdirectory(idl)
  add_subdirectory(services)  # after cli: adds `ptsurg run` to the ptsurg target
endif()

if(BUILD_TESTING)
  add_subdirectory(tests)
  if(PTSURG_WITH_DDS)
    add_subdirectory(tests/dds)
    add_subdirectory(tests/console)
  endif()
endif()
if(PTSURG_BUILD_BENCH)
  add_subdirectory(bench)
endif()
