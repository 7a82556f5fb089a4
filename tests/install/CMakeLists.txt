# The installed package (cmake/NbvPackage.cmake, docs/INSTALL.md): install_engine installs into a
# fresh prefix under the build tree (fixture nbv_install), install_consumer builds a project
# outside the tree against it; ros/nbv_explorer's ros_catkin_workspace builds the ROS packages on it.
set(NBV_TEST_PREFIX ${CMAKE_BINARY_DIR}/install-test/prefix CACHE INTERNAL "the install tests' prefix")
add_test(NAME install_engine COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_engine.sh ${CMAKE_BINARY_DIR} ${NBV_TEST_PREFIX})
set_tests_properties(install_engine PROPERTIES LABELS install TIMEOUT 120 FIXTURES_SETUP nbv_install)
add_test(NAME install_consumer
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_consumer.sh ${NBV_TEST_PREFIX} ${CMAKE_BINARY_DIR}/install-test/consumer)
set_tests_properties(install_consumer PROPERTIES LABELS install TIMEOUT 300 FIXTURES_REQUIRED nbv_install)
