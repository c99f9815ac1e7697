# Fuzzing of the scenario loader and the --set parser (libFuzzer, built with clang in a
# separate tree). FUZZ_SECONDS bounds the run; CI uses the default.
set(RTMANIP_FUZZ_SECONDS 60 CACHE STRING "Seconds the fuzz_scenario test fuzzes for")
if(TARGET rtmanip_solvers)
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

# Fuzzing of the command line's prepare step (tests/fuzz/fuzz_prepare.cpp): built in the
# asan tree, whose objects are already compiled with AddressSanitizer and UBSan, so that it
# links the registries and the runner as they are; only its own unit is instrumented for
# coverage (-fsanitize=fuzzer), the corpus (every shipped scenario) and the dictionary
# steer it. RTMANIP_FUZZ_PREPARE_SECONDS bounds the run.
set(RTMANIP_FUZZ_PREPARE_SECONDS 60 CACHE STRING "Seconds the fuzz_prepare test fuzzes for")
if(TARGET rtmanip_entries AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang" AND CMAKE_CXX_FLAGS MATCHES "address")
  add_executable(fuzz_prepare fuzz_prepare.cpp)
  target_link_libraries(fuzz_prepare PRIVATE rtmanip_entries yaml-cpp)
  target_compile_options(fuzz_prepare PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_prepare PRIVATE -fsanitize=fuzzer)
  rtmanip_set_warnings(fuzz_prepare)
  add_test(NAME fuzz_prepare
    COMMAND ${CMAKE_COMMAND}
      -DFUZZER=$<TARGET_FILE:fuzz_prepare>
      -DRTMANIP_SOURCE_DIR=${PROJECT_SOURCE_DIR}
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/fuzz_prepare_work
      -DFUZZ_SECONDS=${RTMANIP_FUZZ_PREPARE_SECONDS}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz_prepare.cmake)
  set_tests_properties(fuzz_prepare PROPERTIES LABELS fuzz TIMEOUT 900 COST 9000)
endif()
