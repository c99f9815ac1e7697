# Fuzzing of the scenario loader and the --set parser (libFuzzer, built with clang in a
# separate tree). FUZZ_SECONDS bounds the run; CI uses the default.
set(RTMANIP_FUZZ_SECONDS 60 CACHE STRING "Seconds the fuzz_scenario test fuzzes for")
if(TARGET rtmanip_reference)
  add_test(NAME fuzz_scenario
    COMMAND ${CMAKE_COMMAND}
      -DRTMANIP_SOURCE_DIR=${PROJECT_SOURCE_DIR}
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/fuzz_work
      -DGENERATOR=${CMAKE_GENERATOR}
      -DFUZZ_SECONDS=${RTMANIP_FUZZ_SECONDS}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.cmake)
  # Started first (COST), so that its fixed run overlaps the rest of the suite.
  set_tests_properties(fuzz_scenario PROPERTIES LABELS fuzz TIMEOUT 900 COST 10000)
endif()
