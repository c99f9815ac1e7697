include(GoogleTest)

# Support code shared by all tests: the allocation counters (operator new replaced, and
# the C allocation calls wrapped by the linker, so that the count holds in Release too).
add_library(rtmanip_test_support OBJECT support/alloc_counter.cpp support/malloc_counter.cpp)
target_link_options(rtmanip_test_support PUBLIC
  "LINKER:--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=aligned_alloc"
  "LINKER:--wrap=posix_memalign,--wrap=memalign")
target_link_libraries(rtmanip_test_support PUBLIC rtmanip_core GTest::gtest)
target_include_directories(rtmanip_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
# Eigen asserts if it allocates while allocations are forbidden (see alloc_counter.hpp).
target_compile_definitions(rtmanip_test_support PUBLIC EIGEN_RUNTIME_NO_MALLOC)

# Extra compile options for the test programs, e.g. -O0 in the asan preset: most programs
# compile for far longer than they run, and the suite's build is the bulk of CI. The
# programs in RTMANIP_TESTS_KEEP_OPTIMIZED run long simulations and keep the build's level.
set(RTMANIP_TEST_COMPILE_OPTIONS "" CACHE STRING "Extra compile options for the test programs")
# (measured: each ran for 20 s or more of the suite's time at -O0 under the sanitizers;
# serial_arm_test_algorithms, serial_arm_test_drive and armature_arm_test_integral ran
# 12-15 s, less than the -O1 compile they save; serial_arm_test_contact ran 197 s and
# serial_arm_test_operational_space 28 s at -O0, the closed loops with the law evaluated at
# every RK4 stage; serial_arm_test_force_control 187 s and serial_arm_test_ur5_analytic_ik
# 30 s at -O0).
set(RTMANIP_TESTS_KEEP_OPTIMIZED
  armature_arm_test_controller armature_arm_test_lyapunov embedded_float_vs_double
  faults_test_fault_injection flexible_link_test_model flexible_link_test_position_control
  master_slave_test_simulation serial_arm_test_computed_torque serial_arm_test_dh
  serial_arm_test_contact serial_arm_test_operational_space serial_arm_test_force_control
  serial_arm_test_ur5_analytic_ik)

# rtmanip_add_gtest(<name> <sources...> [LIBS <libs...>] [LABELS <labels...>])
function(rtmanip_add_gtest name)
  cmake_parse_arguments(ARG "" "" "LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE rtmanip_test_support GTest::gtest_main rtmanip_core ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE
    RTMANIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RTMANIP_BINARY_DIR="${PROJECT_BINARY_DIR}")
  rtmanip_set_warnings(${name})
  if(RTMANIP_TEST_COMPILE_OPTIONS AND NOT name IN_LIST RTMANIP_TESTS_KEEP_OPTIMIZED)
    target_compile_options(${name} PRIVATE ${RTMANIP_TEST_COMPILE_OPTIONS})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}")
endfunction()

# Test programs this configuration cannot build, as "<program>: needs <what>". None is
# dropped silently: test_programs_left_out (below) fails and names them with the reason.
set_property(GLOBAL PROPERTY RTMANIP_TESTS_LEFT_OUT "")
function(rtmanip_leave_out_test name why)
  set_property(GLOBAL APPEND PROPERTY RTMANIP_TESTS_LEFT_OUT "${name}: needs ${why}")
endfunction()
set(RTMANIP_NEEDS_REFERENCE "rtmanip_io and rtmanip_solvers (RTMANIP_BUILD_IO_SOLVERS=ON)")
set(RTMANIP_NEEDS_RUNNER "the runner library and its entries (RTMANIP_BUILD_IO_SOLVERS=ON with RTMANIP_BUILD_APPS=ON or RTMANIP_BUILD_PYTHON=ON)")

# Every tests/<area>/test_*.cpp is one test program. Areas that need the compiled
# libraries rtmanip::io and rtmanip::solvers (CVODE, NLopt, YAML) or the CLI link them.
file(GLOB RTMANIP_TEST_AREAS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(area_dir ${RTMANIP_TEST_AREAS})
  if(NOT IS_DIRECTORY ${area_dir})
    continue()
  endif()
  get_filename_component(area ${area_dir} NAME)
  if(area STREQUAL "support" OR area STREQUAL "consumer")
    continue()
  endif()
  # An area with its own CMakeLists.txt (e.g. one that cross-compiles) adds its own tests.
  if(EXISTS ${area_dir}/CMakeLists.txt)
    add_subdirectory(${area})
    continue()
  endif()
  file(GLOB area_tests CONFIGURE_DEPENDS ${area_dir}/test_*.cpp)
  foreach(src ${area_tests})
    get_filename_component(stem ${src} NAME_WE)
    set(libs "")
    set(missing "")
    if(TARGET rtmanip_solvers)
      list(APPEND libs rtmanip_io rtmanip_solvers)
    elseif(NOT area STREQUAL "core")
      list(APPEND missing "${RTMANIP_NEEDS_REFERENCE}")
    endif()
    # A test that runs the CLI as a user would (it mentions RTMANIP_CLI) is built only with
    # the CLI, which is then built first; its path is RTMANIP_CLI.
    file(STRINGS ${src} uses_cli REGEX "RTMANIP_CLI|cli_run.hpp")
    if(uses_cli AND NOT TARGET rtmanip)
      list(APPEND missing "the rtmanip command line (RTMANIP_BUILD_APPS=ON and RTMANIP_BUILD_IO_SOLVERS=ON)")
    endif()
    # A test that includes the command line's runner ("runner/...", e.g. to run a scenario
    # in memory beside the CLI's run) links it.
    file(STRINGS ${src} uses_runner REGEX "#include \"runner/")
    if(uses_runner)
      if(TARGET rtmanip_entries)
        list(APPEND libs rtmanip_entries)
      else()
        list(APPEND missing "${RTMANIP_NEEDS_RUNNER}")
      endif()
    endif()
    # The real-time loop (Linux only) also links rtmanip::rt.
    if(area STREQUAL "rt")
      if(TARGET rtmanip_rt)
        list(APPEND libs rtmanip_rt)
      else()
        list(APPEND missing "rtmanip_rt (Linux only)")
      endif()
    endif()
    if(missing)
      string(JOIN ", " why ${missing})
      rtmanip_leave_out_test(${area}_${stem} "${why}")
      continue()
    endif()
    rtmanip_add_gtest(${area}_${stem} ${src} LIBS ${libs} LABELS ${area})
    if(uses_cli)
      add_dependencies(${area}_${stem} rtmanip)
      target_compile_definitions(${area}_${stem} PRIVATE RTMANIP_CLI="$<TARGET_FILE:rtmanip>")
    endif()
  endforeach()
endforeach()

# The programs left out, if any: a test that fails and lists them (and a configure warning).
get_property(left_out GLOBAL PROPERTY RTMANIP_TESTS_LEFT_OUT)
if(left_out)
  list(LENGTH left_out n_left_out)
  string(JOIN "\n  " left_out_text ${left_out})
  set(left_out_text "${n_left_out} test program(s) cannot be built in this configuration and do not run:\n  ${left_out_text}")
  message(WARNING "${left_out_text}\n(the ctest test test_programs_left_out fails with this list)")
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/test_programs_left_out.cmake "message(FATAL_ERROR [==[${left_out_text}]==])\n")
  add_test(NAME test_programs_left_out
           COMMAND ${CMAKE_COMMAND} -P ${CMAKE_CURRENT_BINARY_DIR}/test_programs_left_out.cmake)
endif()

# Packaging: install into a scratch prefix, then configure, build and run a consumer
# project that uses find_package(rtmanip CONFIG REQUIRED).
add_test(NAME packaging_find_package
  COMMAND ${CMAKE_COMMAND}
    -DRTMANIP_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
    -DGENERATOR=${CMAKE_GENERATOR}
    -DBUILD_IO_SOLVERS=$<IF:$<TARGET_EXISTS:rtmanip_solvers>,ON,OFF>
    -DCONSUMER_CXX_COMPILER=${CMAKE_CXX_COMPILER}
    "-DCONSUMER_CXX_FLAGS=${CMAKE_CXX_FLAGS}"
    "-DCONSUMER_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
set_tests_properties(packaging_find_package PROPERTIES LABELS packaging TIMEOUT 600)

# The layout: every C++ file of the tree as .clang-format says, checked with clang-format 14
# (scripts/deps.sh installs it; scripts/format.sh applies it). Without the program the test
# fails and names the package: it never skips.
find_program(RTMANIP_CLANG_FORMAT NAMES clang-format-14)
add_test(NAME format
  COMMAND ${CMAKE_COMMAND} -DCLANG_FORMAT=${RTMANIP_CLANG_FORMAT} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -P ${PROJECT_SOURCE_DIR}/cmake/check_format.cmake)
set_tests_properties(format PROPERTIES LABELS format TIMEOUT 120)

# The layers: the header-only library includes nothing compiled, and the runner library
# names no entry (cmake/check_layering.cmake).
add_test(NAME layering
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -P ${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake)
set_tests_properties(layering PROPERTIES LABELS format TIMEOUT 60)

# The plotting helper turns a CSV written by the CLI into a non-empty PNG.
if(TARGET rtmanip AND EXISTS /usr/bin/python3)
  add_test(NAME plot_helper
    COMMAND sh -c "set -e; d=$(mktemp -d); '$<TARGET_FILE:rtmanip>' run --out \"$d\" > /dev/null; \
/usr/bin/python3 '${PROJECT_SOURCE_DIR}/scripts/plot.py' \"$d\"/*_timeseries.csv -o \"$d/plot.png\" > /dev/null; \
test -s \"$d/plot.png\"; head -c 8 \"$d/plot.png\" | od -An -c | grep -q 'P   N   G'; rm -rf \"$d\"")
  set_tests_properties(plot_helper PROPERTIES LABELS cli TIMEOUT 120)
endif()

# The C++ tour of README.md, extracted at configure time and compiled as written
# (tests/readme/test_readme_example.cpp runs it).
set(readme_file ${PROJECT_SOURCE_DIR}/README.md)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${readme_file})
file(READ ${readme_file} readme_text)
string(FIND "${readme_text}" "## A five-minute tour of the C++ library" readme_at)
if(readme_at GREATER_EQUAL 0 AND TARGET readme_test_readme_example)
  string(SUBSTRING "${readme_text}" ${readme_at} -1 readme_tail)
  string(FIND "${readme_tail}" "```cpp\n" readme_b)
  math(EXPR readme_b "${readme_b} + 7")
  string(SUBSTRING "${readme_tail}" ${readme_b} -1 readme_tail)
  string(FIND "${readme_tail}" "```" readme_e)
  string(SUBSTRING "${readme_tail}" 0 ${readme_e} readme_code)
  string(REGEX MATCHALL "#include <[^>]+>" readme_includes "${readme_code}")
  string(REGEX REPLACE "#include <[^>]+>[^\n]*\n" "" readme_body "${readme_code}")
  string(REGEX MATCHALL "using namespace [a-z_:]+" readme_using_list "${readme_body}")
  string(REGEX REPLACE "using namespace [a-z_:]+;[^\n]*\n" "" readme_body "${readme_body}")
  string(REPLACE ";" "\n" readme_includes "${readme_includes}")
  set(readme_usings "")
  foreach(u ${readme_using_list})
    string(APPEND readme_usings "${u};\n")
  endforeach()
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/readme/readme_example.inc
"// Generated from README.md by tests/CMakeLists.txt; do not edit.
${readme_includes}
#include <cstddef>
#include <tuple>
namespace readme_example {
${readme_usings}
inline std::tuple<double, double, double, std::size_t> run() {
${readme_body}
  return {sink.t().back(), sink.x().back()(0), sink.x().back()(1), sink.size()};
}
}  // namespace readme_example
")
  target_include_directories(readme_test_readme_example PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/readme)
elseif(TARGET readme_test_readme_example)
  message(FATAL_ERROR "README.md has no '## A five-minute tour of the C++ library' section")
endif()
