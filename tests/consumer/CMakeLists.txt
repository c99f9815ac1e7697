# A downstream project: it only knows the installed rtmanip package.
cmake_minimum_required(VERSION 3.25)
project(rtmanip_consumer LANGUAGES CXX)
option(USE_IO_SOLVERS "Also link rtmanip::io and rtmanip::solvers" ON)
find_package(rtmanip CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE rtmanip::core rtmanip::c)
if(USE_IO_SOLVERS)
  target_link_libraries(consumer PRIVATE rtmanip::io rtmanip::solvers)
  target_compile_definitions(consumer PRIVATE CONSUMER_USES_IO_SOLVERS=1)
  # The former name of the two: the target rtmanip::reference and its headers still work.
  add_executable(consumer_former_name former_name.cpp)
  target_link_libraries(consumer_former_name PRIVATE rtmanip::reference)
endif()
