# The rtmanip command line. Model entries (models/<type>.cpp), controller entries
# (controllers/<type>.cpp) and paper experiments (experiments/<name>.cpp) register
# themselves (design/: the tune command) with the registries of runner/registry.hpp; the one runner (runner/run.hpp)
# joins them. They are an object library so that the registrations survive linking into
# both the CLI and the Python module.
set(RTMANIP_DEFAULT_SCENARIO "${PROJECT_SOURCE_DIR}/config/flexible_link/position_pid.yaml"
    CACHE FILEPATH "Scenario embedded in the binary and run by `rtmanip run` with no file")
file(READ "${RTMANIP_DEFAULT_SCENARIO}" RTMANIP_DEFAULT_SCENARIO_TEXT)
file(RELATIVE_PATH RTMANIP_DEFAULT_SCENARIO_NAME "${PROJECT_SOURCE_DIR}" "${RTMANIP_DEFAULT_SCENARIO}")
configure_file(default_scenario.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/default_scenario.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${RTMANIP_DEFAULT_SCENARIO}")

file(GLOB RTMANIP_ENTRY_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/runner/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/models/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/controllers/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/experiments/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/design/*.cpp)
add_library(rtmanip_runner OBJECT ${RTMANIP_ENTRY_SOURCES})
set_target_properties(rtmanip_runner PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(rtmanip_runner PUBLIC rtmanip_reference rtmanip_core rtmanip_rt nlohmann_json::nlohmann_json)
target_include_directories(rtmanip_runner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
rtmanip_set_warnings(rtmanip_runner)

# One compilation unit per group (CMake's unity build). The entries of a group instantiate
# much the same code (the runner's closed loop, the plants' dynamics, Eigen's kernels at the
# same sizes), which one unit parses, instantiates and optimises once: measured in
# docs/building.md. The groups are sized so that two cores stay busy to the end.
option(RTMANIP_UNITY_BUILD "Build the command line's entries as one unit per group" ON)
if(RTMANIP_UNITY_BUILD)
  set_target_properties(rtmanip_runner PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
  set(RTMANIP_RUNNER_GROUPS
    "runner:runner/*.cpp design/*.cpp"
    "models_flexible:models/flexible_link*.cpp models/pendulum.cpp models/master_slave.cpp"
    "models_arms:models/serial_arm*.cpp models/dh_arm.cpp models/armature_arm.cpp"
    "controllers:controllers/pid.cpp controllers/computed_torque.cpp controllers/feedback_linearization.cpp controllers/modified_pid.cpp controllers/none.cpp controllers/bilateral_pd.cpp controllers/near_min_time.cpp"
    "near_min_time_a:controllers/near_min_time_job_paper.cpp controllers/near_min_time_job_driven.cpp"
    "near_min_time_b:controllers/near_min_time_job_arms_*.cpp"
    "experiments:experiments/*.cpp")
  set(grouped "")
  foreach(group ${RTMANIP_RUNNER_GROUPS})
    string(REPLACE ":" ";" parts "${group}")
    list(GET parts 0 group_name)
    list(GET parts 1 patterns)
    string(REPLACE " " ";" patterns "${patterns}")
    foreach(pattern ${patterns})
      file(GLOB members CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${pattern})
      set_source_files_properties(${members} TARGET_DIRECTORY rtmanip_runner PROPERTIES UNITY_GROUP ${group_name})
      list(APPEND grouped ${members})
    endforeach()
  endforeach()
  # Every entry belongs to a group: a new file outside them would build alone, unnoticed.
  foreach(src ${RTMANIP_ENTRY_SOURCES})
    if(NOT src IN_LIST grouped)
      message(FATAL_ERROR "apps/CMakeLists.txt: ${src} is in no unity group of rtmanip_runner")
    endif()
  endforeach()
endif()

add_executable(rtmanip main.cpp)
target_link_libraries(rtmanip PRIVATE rtmanip_runner CLI11::CLI11)
target_include_directories(rtmanip PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(rtmanip PRIVATE
  RTMANIP_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
  RTMANIP_INSTALLED_CONFIG_DIR="${CMAKE_INSTALL_FULL_DATADIR}/rtmanip/config")
rtmanip_set_warnings(rtmanip)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/rtmanip/config)
