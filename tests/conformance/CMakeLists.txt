# The conformance suites of every controller and every model (header-level, typed tests).
foreach(stem test_controllers test_models)
  if(TARGET rtmanip_solvers)
    rtmanip_add_gtest(conformance_${stem} ${CMAKE_CURRENT_SOURCE_DIR}/${stem}.cpp
                      LIBS rtmanip_io rtmanip_solvers LABELS conformance)
  else()
    rtmanip_leave_out_test(conformance_${stem} "${RTMANIP_NEEDS_REFERENCE}")
  endif()
endforeach()
