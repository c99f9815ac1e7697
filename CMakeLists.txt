cmake_minimum_required(VERSION 3.25)
project(rtmanip VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Real-time control library for robot manipulators")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# The compiled libraries: rtmanip::io (YAML scenarios, URDF, CSV/JSON output) and
# rtmanip::solvers (CVODE, NLopt). RTMANIP_BUILD_REFERENCE, their option's former name,
# is still read.
if(DEFINED RTMANIP_BUILD_REFERENCE AND NOT DEFINED RTMANIP_BUILD_IO_SOLVERS)
  message(DEPRECATION "RTMANIP_BUILD_REFERENCE is now RTMANIP_BUILD_IO_SOLVERS")
  set(RTMANIP_BUILD_IO_SOLVERS ${RTMANIP_BUILD_REFERENCE} CACHE BOOL "")
endif()
option(RTMANIP_BUILD_IO_SOLVERS "Build the compiled libraries rtmanip::io (YAML, URDF, CSV/JSON) and rtmanip::solvers (CVODE, NLopt)" ON)
option(RTMANIP_BUILD_APPS "Build the rtmanip command-line tool" ON)
option(RTMANIP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RTMANIP_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(RTMANIP_WARNINGS_AS_ERRORS "Treat warnings in project code as errors" OFF)
option(RTMANIP_BUILD_PYTHON "Build the Python module rtmanip._core (nanobind; python/)" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(RtmanipDependencies)
include(RtmanipWarnings)

# ---------------------------------------------------------------------------
# rtmanip::core: header-only, Eigen only. This is what an embedded loop links.
add_library(rtmanip_core INTERFACE)
add_library(rtmanip::core ALIAS rtmanip_core)
set_target_properties(rtmanip_core PROPERTIES EXPORT_NAME core)
target_include_directories(rtmanip_core INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(rtmanip_core INTERFACE Eigen3::Eigen)
target_compile_features(rtmanip_core INTERFACE cxx_std_20)

# ---------------------------------------------------------------------------
# rtmanip::io and rtmanip::solvers: the compiled parts. Nothing an embedded user needs.
#   rtmanip::io       include/rtmanip/io/, src/io/: YAML scenarios, URDF files, CSV/JSON
#                     output, the number formatter;
#   rtmanip::solvers  include/rtmanip/solvers/, src/solvers/: CVODE, NLopt (optimisation,
#                     root finding), the flexible link's assumed modes.
# rtmanip::reference, their former single name, is kept as a target that links both.
if(RTMANIP_BUILD_IO_SOLVERS)
  file(GLOB RTMANIP_IO_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/io/*.cpp")
  add_library(rtmanip_io ${RTMANIP_IO_SOURCES})
  add_library(rtmanip::io ALIAS rtmanip_io)
  set_target_properties(rtmanip_io PROPERTIES
    EXPORT_NAME io
    OUTPUT_NAME rtmanip_io
    POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(rtmanip_io
    PUBLIC rtmanip_core
    PRIVATE yaml-cpp nlohmann_json::nlohmann_json urdfdom::urdfdom_model)
  rtmanip_set_warnings(rtmanip_io)

  file(GLOB RTMANIP_SOLVERS_SOURCES CONFIGURE_DEPENDS
       "${CMAKE_CURRENT_SOURCE_DIR}/src/solvers/*.cpp")
  add_library(rtmanip_solvers ${RTMANIP_SOLVERS_SOURCES})
  add_library(rtmanip::solvers ALIAS rtmanip_solvers)
  set_target_properties(rtmanip_solvers PROPERTIES
    EXPORT_NAME solvers
    OUTPUT_NAME rtmanip_solvers
    POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(rtmanip_solvers
    PUBLIC rtmanip_core
    PRIVATE rtmanip_io SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared NLopt::nlopt)
  rtmanip_set_warnings(rtmanip_solvers)

  add_library(rtmanip_reference INTERFACE)
  add_library(rtmanip::reference ALIAS rtmanip_reference)
  set_target_properties(rtmanip_reference PROPERTIES EXPORT_NAME reference)
  target_link_libraries(rtmanip_reference INTERFACE rtmanip_io rtmanip_solvers)
endif()

# ---------------------------------------------------------------------------
# rtmanip::rt: the periodic real-time loop on Linux (SCHED_FIFO, mlockall, UDP plant).
# Linux only; rtmanip::core never depends on it.
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  find_package(Threads REQUIRED)
  file(GLOB RTMANIP_RT_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/rt/*.cpp")
  add_library(rtmanip_rt ${RTMANIP_RT_SOURCES})
  add_library(rtmanip::rt ALIAS rtmanip_rt)
  set_target_properties(rtmanip_rt PROPERTIES
    EXPORT_NAME rt
    OUTPUT_NAME rtmanip_rt
    POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(rtmanip_rt PUBLIC rtmanip_core Threads::Threads)
  rtmanip_set_warnings(rtmanip_rt)
endif()

include(RtmanipCApi)

# The runner library and its entries (src/runner/, src/entries/): for the CLI and Python.
if(RTMANIP_BUILD_IO_SOLVERS AND (RTMANIP_BUILD_APPS OR RTMANIP_BUILD_PYTHON))
  include(RtmanipRunner)
endif()

if(RTMANIP_BUILD_APPS AND RTMANIP_BUILD_IO_SOLVERS)
  add_subdirectory(apps)
endif()

if(RTMANIP_BUILD_PYTHON)
  if(NOT TARGET rtmanip_entries)
    message(FATAL_ERROR "RTMANIP_BUILD_PYTHON needs RTMANIP_BUILD_IO_SOLVERS")
  endif()
  if(RTMANIP_BUILD_TESTS)
    enable_testing()
  endif()
  add_subdirectory(python)
endif()

if(RTMANIP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(RTMANIP_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

include(RtmanipInstall)
