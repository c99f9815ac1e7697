# tests/embedded: the Cortex-M4F cross build (embedded_cortex_m4), the float-vs-double
# closed loops on the host (embedded_float_vs_double) and the C API from C (embedded_c_api).

# Cross build, size table and heap check at test time (run_embedded.cmake). Without the
# arm-none-eabi toolchain the test fails and names the Debian packages to install.
add_test(NAME embedded_cortex_m4
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    "-DEIGEN_INCLUDE_DIR=$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>"
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/cortex_m4
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_embedded.cmake)
set_tests_properties(embedded_cortex_m4 PROPERTIES LABELS embedded TIMEOUT 900 COST 5000)

# The paper scenarios in float and in double; rtmanip::solvers recomputes the
# literals of paper_data.hpp (modal data).
if(TARGET rtmanip_solvers)
  rtmanip_add_gtest(embedded_float_vs_double test_float_vs_double.cpp
    LIBS rtmanip_io rtmanip_solvers LABELS embedded)
endif()

# The C API from a C11 program.
enable_language(C)
add_executable(embedded_test_c_api test_c_api.c)
set_target_properties(embedded_test_c_api PROPERTIES
  C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_link_libraries(embedded_test_c_api PRIVATE rtmanip::c m)
target_compile_options(embedded_test_c_api PRIVATE -Wall -Wextra -Wpedantic -Wshadow
  -Wconversion -Wdouble-promotion $<$<BOOL:${RTMANIP_WARNINGS_AS_ERRORS}>:-Werror>)
add_test(NAME embedded_c_api COMMAND embedded_test_c_api)
set_tests_properties(embedded_c_api PROPERTIES LABELS embedded TIMEOUT 60)
