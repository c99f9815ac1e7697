# Every dependency comes from a Debian 12 package and its own CMake config.
# A missing one stops configuration with the name of the package to install and the README
# command that installs it: scripts/setup.sh (command 1) installs what the command line
# needs, scripts/test.sh (command 2) that and the test toolchain (scripts/deps.sh).
set(_rtmanip_installer "scripts/setup.sh (README command 1)")
macro(rtmanip_require pkg debian)
  find_package(${pkg} ${ARGN} QUIET)
  if(NOT ${pkg}_FOUND)
    message(FATAL_ERROR
      "rtmanip: ${pkg} was not found (${${pkg}_NOT_FOUND_MESSAGE}). Install it with:\n"
      "    apt-get install ${debian}\n"
      "or run ${_rtmanip_installer}, which installs it with every other missing package.")
  endif()
endmacro()

rtmanip_require(Eigen3 libeigen3-dev 3.4 NO_MODULE)
if(RTMANIP_BUILD_IO_SOLVERS)
  # SUNDIALS 6.4 exports SUNDIALS::cvode_shared / SUNDIALS::nvecserial_shared
  # (there is no plain SUNDIALS::cvode target in this version).
  rtmanip_require(SUNDIALS libsundials-dev 6)
  rtmanip_require(NLopt "libnlopt-dev libnlopt-cxx-dev")
  rtmanip_require(yaml-cpp libyaml-cpp-dev)
  rtmanip_require(nlohmann_json nlohmann-json3-dev 3)
  # urdfdom 3 exports urdfdom::urdfdom_model (console_bridge comes with it, and TinyXML 1:
  # its urdf_parser.h includes <tinyxml.h> and its interface links libtinyxml.so, which
  # src/io/urdf.cpp uses directly for the line numbers of its errors).
  rtmanip_require(urdfdom liburdfdom-dev)
endif()
if(RTMANIP_BUILD_APPS)
  rtmanip_require(CLI11 libcli11-dev)
endif()
# The test toolchain: README command 2 installs it, command 1 does not.
set(_rtmanip_installer "scripts/test.sh (README command 2)")
if(RTMANIP_BUILD_TESTS)
  rtmanip_require(GTest libgtest-dev)
endif()
if(RTMANIP_BUILD_BENCHMARKS)
  rtmanip_require(benchmark libbenchmark-dev)
endif()
