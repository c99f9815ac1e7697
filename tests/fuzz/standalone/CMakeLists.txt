# Builds the libFuzzer target for the scenario loader with clang (-fsanitize=fuzzer).
# Configured and built by ../run_fuzz.cmake, which the ctest test fuzz_scenario runs.
cmake_minimum_required(VERSION 3.25)
project(rtmanip_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz target needs clang (Debian: clang-14 libclang-rt-14-dev)")
endif()
find_package(yaml-cpp CONFIG REQUIRED)
add_executable(fuzz_scenario
  ${RTMANIP_SOURCE_DIR}/tests/fuzz/fuzz_scenario.cpp
  ${RTMANIP_SOURCE_DIR}/src/io/scenario.cpp
  ${RTMANIP_SOURCE_DIR}/src/io/format.cpp)
target_include_directories(fuzz_scenario PRIVATE ${RTMANIP_SOURCE_DIR}/include)
target_compile_options(fuzz_scenario PRIVATE -g -O1 -fno-omit-frame-pointer
  -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
target_link_options(fuzz_scenario PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_scenario PRIVATE yaml-cpp)
