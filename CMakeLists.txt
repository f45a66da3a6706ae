cmake_minimum_required(VERSION 3.18)
# The version has one source, pyproject.toml; the C++ library reports it (mccd::version()).
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml" MCCD_PYPROJECT)
if(NOT MCCD_PYPROJECT MATCHES "\nversion = \"([0-9]+\\.[0-9]+\\.[0-9]+)\"")
  message(FATAL_ERROR "pyproject.toml: no version = \"X.Y.Z\" line")
endif()
project(mccd VERSION ${CMAKE_MATCH_1} LANGUAGES CXX)

# Options: the optional OMPL planner and the C++ tests.
option(MCCD_WITH_OMPL "Build the OMPL-based alternative planner (ON when OMPL is found)" ON)
option(MCCD_BUILD_TESTS "Build the standalone doctest executable" ON)
option(MCCD_BUILD_PYTHON "Build the pybind11 module mccd._core" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# Header-only Boost (Multiprecision, the front end of GMP below): exact arithmetic for the certifier (libboost-dev).
find_package(Boost 1.71 REQUIRED CONFIG)
# GMP (Debian libgmp-dev): the integers and rationals behind Boost.Multiprecision's mpz_int and mpq_rational.
find_path(MCCD_GMP_INCLUDE_DIR gmp.h)
find_library(MCCD_GMP_LIBRARY gmp)
if(NOT MCCD_GMP_INCLUDE_DIR OR NOT MCCD_GMP_LIBRARY)
  message(FATAL_ERROR "mccd: GMP not found (install libgmp-dev)")
endif()

# ccache, where installed, serves the objects that compile the same in several builds: make test builds the
# library for the wheel, for the C++ tests and without OMPL (cpp/CMakeLists.txt keeps OMPL to its own sources).
option(MCCD_USE_CCACHE "Compile through ccache when it is installed" ON)
find_program(MCCD_CCACHE_PROGRAM ccache)
if(MCCD_USE_CCACHE AND MCCD_CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${MCCD_CCACHE_PROGRAM})
endif()

# Warnings live on a private interface target so they never leak to users.
add_library(mccd_warnings INTERFACE)
target_compile_options(mccd_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

set(MCCD_HAVE_OMPL OFF)
if(MCCD_WITH_OMPL)
  find_package(ompl QUIET)
  if(ompl_FOUND OR OMPL_FOUND)
    set(MCCD_HAVE_OMPL ON)
    message(STATUS "mccd: OMPL ${OMPL_VERSION} found, building the OMPL planner")
  else()
    message(STATUS "mccd: OMPL not found, building without it")
  endif()
endif()

add_subdirectory(cpp)

if(MCCD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()

if(MCCD_BUILD_PYTHON)
  add_subdirectory(bindings)
endif()

option(MCCD_BUILD_BENCHMARKS "Build the C++ benchmark executables" OFF)
if(MCCD_BUILD_BENCHMARKS)
  add_executable(bench_step_check benchmarks/bench_step_check.cpp)
  target_link_libraries(bench_step_check PRIVATE mccd::core)
  add_executable(bench_sim benchmarks/bench_sim.cpp)
  target_link_libraries(bench_sim PRIVATE mccd::core)
  target_include_directories(bench_sim PRIVATE tests/cpp)  # sim_fixtures.hpp
endif()
