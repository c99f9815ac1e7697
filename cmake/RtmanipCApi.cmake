# rtmanip::c: the C API (include/rtmanip/c/rtmanip.h) over the header-only controllers, a
# static library that needs only rtmanip::core. Built without exceptions or RTTI, so it also
# compiles for bare-metal targets (tests/embedded builds the same source for a Cortex-M4).
add_library(rtmanip_c STATIC ${PROJECT_SOURCE_DIR}/src/c/rtmanip_c.cpp)
add_library(rtmanip::c ALIAS rtmanip_c)
set_target_properties(rtmanip_c PROPERTIES
  EXPORT_NAME c
  OUTPUT_NAME rtmanip_c
  POSITION_INDEPENDENT_CODE ON)
target_link_libraries(rtmanip_c PUBLIC rtmanip_core)
target_compile_options(rtmanip_c PRIVATE -fno-exceptions -fno-rtti)
rtmanip_set_warnings(rtmanip_c)
