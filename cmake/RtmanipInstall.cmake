include(CMakePackageConfigHelpers)
set(RTMANIP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/rtmanip)

install(DIRECTORY include/rtmanip DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(_rtmanip_targets rtmanip_core rtmanip_c)
if(TARGET rtmanip_io)
  list(APPEND _rtmanip_targets rtmanip_io rtmanip_solvers rtmanip_reference)
endif()
if(TARGET rtmanip_rt)
  list(APPEND _rtmanip_targets rtmanip_rt)
endif()
install(TARGETS ${_rtmanip_targets} EXPORT rtmanipTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT rtmanipTargets NAMESPACE rtmanip:: DESTINATION ${RTMANIP_CMAKE_DIR})

set(RTMANIP_HAS_IO_SOLVERS OFF)
if(TARGET rtmanip_io)
  set(RTMANIP_HAS_IO_SOLVERS ON)
endif()
set(RTMANIP_HAS_RT OFF)
if(TARGET rtmanip_rt)
  set(RTMANIP_HAS_RT ON)
endif()
configure_package_config_file(cmake/rtmanipConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/rtmanipConfig.cmake
  INSTALL_DESTINATION ${RTMANIP_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/rtmanipConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/rtmanipConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/rtmanipConfigVersion.cmake
        DESTINATION ${RTMANIP_CMAKE_DIR})
if(TARGET rtmanip)
  install(TARGETS rtmanip RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
