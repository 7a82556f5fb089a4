# ROS tests: ctest label `ros` (scripts/test.sh runs them with NBV_BUILD_ROS=ON). Each test that
# needs a master starts its own roscore on a free loopback port and stops everything it started.
add_executable(test_nbv_explorer_conversions test_conversions.cpp)
target_link_libraries(test_nbv_explorer_conversions PRIVATE nbv_explorer_ros GTest::gtest GTest::gtest_main)
target_compile_options(test_nbv_explorer_conversions PRIVATE -Wno-shadow -Wno-pedantic)
gtest_discover_tests(test_nbv_explorer_conversions PROPERTIES LABELS ros DISCOVERY_TIMEOUT 60
  ENVIRONMENT "NBV_DATA_DIR=${NBV_SOURCE_DATA_DIR}")

# The node links the engine and nothing of the simulator (the io probe's check, on the node).
add_test(NAME nbv_explorer_links_engine_only
  COMMAND ${NBV_SOURCE_DATA_DIR}/tests/unit/io/check_engine_links.sh $<TARGET_FILE:nbv_explorer_node>
          ${CMAKE_MAKE_PROGRAM} ${CMAKE_BINARY_DIR} nbv_explorer_node
          embree nbv_judge nbv_simulation nbv_sensor_sim nbv_scene nbv_collision_reference libpng
          fcl link:ccd)
set_tests_properties(nbv_explorer_links_engine_only PROPERTIES LABELS ros ENVIRONMENT "PROBE_ARGS=--version")

# The environment of a sourced devel space, for tests that run nodes and ROS tools.
set(_ros_env
  "ROS_PACKAGE_PATH=${NBV_SOURCE_DATA_DIR}/ros:/usr/share"
  "CMAKE_PREFIX_PATH=${CATKIN_DEVEL_PREFIX}:/usr"
  "PYTHONPATH=${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_PYTHON_DESTINATION}"
  "NBV_DATA_DIR=${NBV_SOURCE_DATA_DIR}"
  "NBV_EXPLORER_BIN=$<TARGET_FILE:nbv_explorer_node>"
  "NBV_OCTOMAP_PROBE=$<TARGET_FILE:nbv_octomap_probe>"
  "NBV_BIN=$<$<TARGET_EXISTS:nbv>:$<TARGET_FILE:nbv>>"
  "ROS_HOME=${CMAKE_CURRENT_BINARY_DIR}/ros_home"
  "ROSCONSOLE_STDOUT_LINE_BUFFERED=1")
add_test(NAME ros_explorer_node COMMAND ${PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_node.py)
set_tests_properties(ros_explorer_node PROPERTIES LABELS ros TIMEOUT 180 ENVIRONMENT "${_ros_env}")
# Trajectories against nbv_sim's FollowJointTrajectory server (speed scaling, pause, abort).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/../../nbv_sim/CMakeLists.txt)
  add_test(NAME ros_motion COMMAND ${PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_motion.py)
  set_tests_properties(ros_motion PROPERTIES LABELS ros TIMEOUT 600 ENVIRONMENT "${_ros_env}")
endif()
# Depth images (16UC1, 32FC1) + CameraInfo from nbv_sim, against the CLI's coverage.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/../../nbv_sim/CMakeLists.txt AND TARGET nbv)
  add_test(NAME ros_depth_input COMMAND ${PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_depth_input.py)
  set_tests_properties(ros_depth_input PROPERTIES LABELS ros TIMEOUT 600 ENVIRONMENT "${_ros_env}")
endif()
# The end-to-end run needs the simulator node (ros/nbv_sim) and the CLI for the reference run.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/../../nbv_sim/CMakeLists.txt AND TARGET nbv)
  add_test(NAME ros_end_to_end COMMAND ${PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_end_to_end.py)
  set_tests_properties(ros_end_to_end PROPERTIES LABELS ros TIMEOUT 300 ENVIRONMENT "${_ros_env}")
  add_test(NAME ros_advisor COMMAND ${PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_advisor.py)
  set_tests_properties(ros_advisor PROPERTIES LABELS ros TIMEOUT 300 ENVIRONMENT "${_ros_env}")
endif()

add_executable(nbv_octomap_probe octomap_probe.cpp)
target_link_libraries(nbv_octomap_probe PRIVATE nbv::map octomap octomath)
