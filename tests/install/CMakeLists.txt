# The installed package (cmake/NbvPackage.cmake, docs/INSTALL.md): install_engine installs into a
# fresh prefix under the build tree (fixture nbv_install), install_consumer builds a project
# outside the tree against it; ros/nbv_explorer's ros_catkin_workspace builds the ROS packages on it.
set(NBV_TEST_PREFIX ${CMAKE_BINARY_DIR}/install-test/prefix CACHE INTERNAL "the install tests' prefix")
add_test(NAME install_engine COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_engine.sh ${CMAKE_BINARY_DIR} ${NBV_TEST_PREFIX})
set_tests_properties(install_engine PROPERTIES LABELS install TIMEOUT 120 FIXTURES_SETUP nbv_install)
# The robot_meshes and simulation sets' own packages (their nbv_dependency() lines whose package the
# engine set does not also find, assimp among them): the engine-only consumer must configure and
# link with each made unfindable.
get_property(_engine_deps GLOBAL PROPERTY NBV_DEPENDENCIES_engine)
get_property(_simulation_deps GLOBAL PROPERTY NBV_DEPENDENCIES_simulation)
get_property(_meshes_deps GLOBAL PROPERTY NBV_DEPENDENCIES_robot_meshes)
list(APPEND _simulation_deps ${_meshes_deps})
set(_engine_packages)
foreach(_d ${_engine_deps})
  string(REGEX MATCH "^[^ ]+" _p "${_d}")
  list(APPEND _engine_packages ${_p})
endforeach()
set(_simulation_only)
foreach(_d ${_simulation_deps})
  string(REGEX MATCH "^[^ ]+" _p "${_d}")
  if(NOT _p IN_LIST _engine_packages)
    list(APPEND _simulation_only ${_p})
  endif()
endforeach()
list(REMOVE_DUPLICATES _simulation_only)
add_test(NAME install_consumer
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_consumer.sh ${NBV_TEST_PREFIX} ${CMAKE_BINARY_DIR}/install-test/consumer
          ${_simulation_only})
set_tests_properties(install_consumer PROPERTIES LABELS install TIMEOUT 300 FIXTURES_REQUIRED nbv_install)
