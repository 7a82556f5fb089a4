# `cmake --install BUILD --component nbv` installs the engine's libraries, headers, data and this
# package config, so that a front end outside the tree can
#   find_package(nbv REQUIRED)                          # nbv::core ... nbv::io, the engine's deps only
#   find_package(nbv REQUIRED COMPONENTS robot_meshes)  # + nbv::robot_meshes, URDF mesh files (assimp)
#   find_package(nbv REQUIRED COMPONENTS simulation)    # + robot_meshes, nbv::simulation, scene, judge,
#                                                       #   ... (Embree, FCL)
# (docs/INSTALL.md; ctest install_consumer builds such a project against a fresh install).
include(CMakePackageConfigHelpers)
set(NBV_INSTALL_CMAKE_DIR lib/cmake/nbv)
set(NBV_INSTALL_DATA_DIR share/nbv)

# The find_dependency() lines of one export set, from nbv_dependency(); `skip` lists those another
# set's config already runs.
function(nbv_find_dependency_lines SET OUT)
  get_property(_deps GLOBAL PROPERTY NBV_DEPENDENCIES_${SET})
  list(REMOVE_DUPLICATES _deps)
  if(ARGN)
    list(REMOVE_ITEM _deps ${ARGN})
  endif()
  set(_lines "")
  foreach(_d ${_deps})
    string(APPEND _lines "find_dependency(${_d})\n")
  endforeach()
  set(${OUT} "${_lines}" PARENT_SCOPE)
endfunction()

get_property(_nbv_engine GLOBAL PROPERTY NBV_EXPORTED_TARGETS_engine)
get_property(_nbv_meshes GLOBAL PROPERTY NBV_EXPORTED_TARGETS_robot_meshes)
get_property(_nbv_simulation GLOBAL PROPERTY NBV_EXPORTED_TARGETS_simulation)
get_property(_nbv_engine_deps GLOBAL PROPERTY NBV_DEPENDENCIES_engine)
get_property(_nbv_meshes_deps GLOBAL PROPERTY NBV_DEPENDENCIES_robot_meshes)
nbv_find_dependency_lines(engine NBV_ENGINE_DEPENDENCIES)
nbv_find_dependency_lines(robot_meshes NBV_ROBOT_MESHES_DEPENDENCIES ${_nbv_engine_deps})
nbv_find_dependency_lines(simulation NBV_SIMULATION_DEPENDENCIES ${_nbv_engine_deps} ${_nbv_meshes_deps})

install(TARGETS ${_nbv_engine} EXPORT nbvTargets COMPONENT nbv
  ARCHIVE DESTINATION lib LIBRARY DESTINATION lib RUNTIME DESTINATION bin)
install(EXPORT nbvTargets NAMESPACE nbv:: DESTINATION ${NBV_INSTALL_CMAKE_DIR} COMPONENT nbv)
install(TARGETS ${_nbv_meshes} EXPORT nbvRobotMeshesTargets COMPONENT nbv
  ARCHIVE DESTINATION lib LIBRARY DESTINATION lib RUNTIME DESTINATION bin)
install(EXPORT nbvRobotMeshesTargets NAMESPACE nbv:: DESTINATION ${NBV_INSTALL_CMAKE_DIR} COMPONENT nbv)
if(_nbv_simulation)
  install(TARGETS ${_nbv_simulation} EXPORT nbvSimulationTargets COMPONENT nbv
    ARCHIVE DESTINATION lib LIBRARY DESTINATION lib RUNTIME DESTINATION bin)
  install(EXPORT nbvSimulationTargets NAMESPACE nbv:: DESTINATION ${NBV_INSTALL_CMAKE_DIR} COMPONENT nbv)
endif()
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/nbvConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/nbvConfig.cmake INSTALL_DESTINATION ${NBV_INSTALL_CMAKE_DIR}
  PATH_VARS NBV_INSTALL_DATA_DIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/nbvConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/nbvConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/nbvConfigVersion.cmake
  DESTINATION ${NBV_INSTALL_CMAKE_DIR} COMPONENT nbv)
# The built-in robots, scenes and configs: nbv::dataDir() of an installed build, nbv_DATA_DIR in
# the config, and the ROS packages' launch defaults (their env hook sets NBV_DATA_DIR to it).
install(DIRECTORY configs robots scenes DESTINATION ${NBV_INSTALL_DATA_DIR} COMPONENT nbv)
# The catkin env hook that exports NBV_DATA_DIR, for the ROS packages built on this install.
install(FILES ${CMAKE_CURRENT_LIST_DIR}/catkin/50.nbv_data.sh.in DESTINATION ${NBV_INSTALL_CMAKE_DIR}/catkin COMPONENT nbv)
