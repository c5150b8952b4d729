# reflex — real-time vision subsystem of a RoboCup middle-size robot.
# One CMake target (library) per top-level source folder; linux_side/ splits into sub-libraries.
cmake_minimum_required(VERSION 3.25)
project(reflex VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 11)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(REFLEX_WERROR "Treat warnings as errors (on in CI)" OFF)
set(REFLEX_SANITIZE "" CACHE STRING "Sanitizers: empty, 'address,undefined' or 'thread'")
option(REFLEX_BUILD_TESTS "Build the tests" ON)
option(REFLEX_BUILD_BENCH "Build the benchmarks under tests/bench" ON)
# Compile-time capacities (iceoryx style: fixed at build time, checked by static_assert).
set(REFLEX_MAX_AGENTS 8 CACHE STRING "RTDB: maximum number of agents")
set(REFLEX_MAX_ITEMS 100 CACHE STRING "RTDB: maximum number of items (at least CAMBADA's MAX_RECS, 100)")
if(REFLEX_MAX_ITEMS LESS 100)  # build trees configured before the CAMBADA limit
  message(STATUS "REFLEX_MAX_ITEMS ${REFLEX_MAX_ITEMS} raised to 100 (CAMBADA's MAX_RECS)")
  set(REFLEX_MAX_ITEMS 100 CACHE STRING "RTDB: maximum number of items (at least CAMBADA's MAX_RECS, 100)" FORCE)
endif()
set(REFLEX_MAX_READERS 16 CACHE STRING "Frame pool: maximum number of attached readers")

find_program(CCACHE ccache)
if(CCACHE)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE})
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

include(cmake/ReflexCompile.cmake)
include(GNUInstallDirs)

find_package(Threads REQUIRED)

add_subdirectory(shared)
add_subdirectory(rt)
add_subdirectory(linux_side)
# Install rules, find_package(reflex) and pkg-config files (after every part is defined).
include(cmake/ReflexPackage.cmake)

if(REFLEX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
