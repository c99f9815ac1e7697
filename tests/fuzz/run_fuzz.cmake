# Builds the fuzz target with clang, seeds a corpus from config/**/*.yaml and the kept
# findings in tests/fuzz/corpus/, and fuzzes for FUZZ_SECONDS. A crash, a sanitizer report,
# a hang (> 10 s on one input) or an escaped exception fails the test; libFuzzer writes the
# input to WORK_DIR/artifacts/ and the log names it.
find_program(CLANGXX NAMES clang++-14 clang++)
if(NOT CLANGXX)
  message(FATAL_ERROR "fuzz_scenario needs clang++: apt-get install clang-14 libclang-rt-14-dev")
endif()
file(REMOVE_RECURSE ${WORK_DIR}/build ${WORK_DIR}/corpus)
file(MAKE_DIRECTORY ${WORK_DIR}/corpus ${WORK_DIR}/artifacts)
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
endfunction()
run(${CMAKE_COMMAND} -S ${RTMANIP_SOURCE_DIR}/tests/fuzz/standalone -B ${WORK_DIR}/build
    -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CLANGXX} -DCMAKE_BUILD_TYPE=None
    -DRTMANIP_SOURCE_DIR=${RTMANIP_SOURCE_DIR})
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
file(GLOB_RECURSE seeds ${RTMANIP_SOURCE_DIR}/config/*.yaml)
file(GLOB kept ${RTMANIP_SOURCE_DIR}/tests/fuzz/corpus/*)
file(COPY ${seeds} ${kept} DESTINATION ${WORK_DIR}/corpus)
execute_process(
  COMMAND ${WORK_DIR}/build/fuzz_scenario -max_total_time=${FUZZ_SECONDS} -timeout=10
          -rss_limit_mb=2048 -max_len=8192 -print_final_stats=1
          -dict=${RTMANIP_SOURCE_DIR}/tests/fuzz/scenario.dict
          -artifact_prefix=${WORK_DIR}/artifacts/ ${WORK_DIR}/corpus
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(REGEX MATCH "stat::number_of_executed_units: *[0-9]+" runs "${err}")
message("${runs}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fuzz_scenario failed (${rc}); the input is in ${WORK_DIR}/artifacts/\n${err}")
endif()
