# Exports nbv::<module> targets so a consumer can find_package(nbv).
include(CMakePackageConfigHelpers)
get_property(_nbv_targets GLOBAL PROPERTY NBV_EXPORTED_TARGETS)
if(_nbv_targets)
  install(TARGETS ${_nbv_targets} EXPORT nbvTargets
    ARCHIVE DESTINATION lib LIBRARY DESTINATION lib RUNTIME DESTINATION bin)
  install(EXPORT nbvTargets NAMESPACE nbv:: DESTINATION lib/cmake/nbv)
  configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/nbvConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/nbvConfig.cmake INSTALL_DESTINATION lib/cmake/nbv)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/nbvConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/nbvConfig.cmake
    ${CMAKE_CURRENT_BINARY_DIR}/nbvConfigVersion.cmake DESTINATION lib/cmake/nbv)
endif()
