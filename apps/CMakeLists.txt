# The rtmanip command line over the runner library and its entries (cmake/RtmanipRunner.cmake,
# src/runner/, src/entries/): main.cpp wires the options (CLI11), commands.cpp runs the
# commands, format.cpp prints their text and JSON (it includes no runner header).
set(RTMANIP_DEFAULT_SCENARIO "${PROJECT_SOURCE_DIR}/config/flexible_link/position_pid.yaml"
    CACHE FILEPATH "Scenario embedded in the binary and run by `rtmanip run` with no file")
file(READ "${RTMANIP_DEFAULT_SCENARIO}" RTMANIP_DEFAULT_SCENARIO_TEXT)
file(RELATIVE_PATH RTMANIP_DEFAULT_SCENARIO_NAME "${PROJECT_SOURCE_DIR}" "${RTMANIP_DEFAULT_SCENARIO}")
configure_file(default_scenario.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/default_scenario.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${RTMANIP_DEFAULT_SCENARIO}")

add_executable(rtmanip main.cpp commands.cpp format.cpp)
target_link_libraries(rtmanip PRIVATE rtmanip_entries CLI11::CLI11)
target_include_directories(rtmanip PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(rtmanip PRIVATE
  RTMANIP_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
  RTMANIP_INSTALLED_CONFIG_DIR="${CMAKE_INSTALL_FULL_DATADIR}/rtmanip/config")
rtmanip_set_warnings(rtmanip)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/rtmanip/config)
