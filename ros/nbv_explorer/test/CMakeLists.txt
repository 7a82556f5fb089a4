# ROS tests: ctest label `ros` (scripts/test.sh runs them with NBV_BUILD_ROS=ON). Each test that
# needs a master starts its own roscore on a free loopback port and stops everything it started.
add_executable(test_nbv_explorer_conversions test_conversions.cpp)
target_link_libraries(test_nbv_explorer_conversions PRIVATE nbv_explorer_ros octomap octomath GTest::gtest GTest::gtest_main)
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
# nbv_ros_test(NAME SCRIPT TIMEOUT [ARGS...]): a Python ROS test with ctest's TIMEOUT and, from
# the same number, the budget every wait in it is clipped to (rosharness.BUDGET_S): 45 s less, to
# stop what the test started. A slow run fails on the wait that overran, by name.
function(nbv_ros_test NAME SCRIPT TIMEOUT)
  add_test(NAME ${NAME} COMMAND ${PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/${SCRIPT} ${ARGN})
  math(EXPR _budget "${TIMEOUT} - 45")
  set_tests_properties(${NAME} PROPERTIES LABELS ros TIMEOUT ${TIMEOUT}
                       ENVIRONMENT "${_ros_env};NBV_TEST_BUDGET_S=${_budget}")
endfunction()
nbv_ros_test(ros_explorer_node test_node.py 180)
# tf's tip_link -> ~camera_frame against the robot file's hand-eye transform: an error naming both.
nbv_ros_test(ros_hand_eye test_hand_eye.py 120)
# Trajectories against nbv_sim's FollowJointTrajectory server (speed scaling, pause, abort).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/../../nbv_sim/CMakeLists.txt)
  nbv_ros_test(ros_motion test_motion.py 600)
endif()
# The end-to-end runs need the simulator node (ros/nbv_sim) and the CLI for the reference run;
# depth images (16UC1, 32FC1) + CameraInfo from nbv_sim too.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/../../nbv_sim/CMakeLists.txt AND TARGET nbv)
  nbv_ros_test(ros_depth_input test_depth_input.py 600)
  nbv_ros_test(ros_end_to_end test_end_to_end.py 300)
  nbv_ros_test(ros_advisor test_advisor.py 300)
endif()

add_executable(nbv_octomap_probe octomap_probe.cpp)
target_link_libraries(nbv_octomap_probe PRIVATE nbv::map octomap octomath)

# The packages built as a user's catkin workspace against the installed engine (tests/install's
# fixture nbv_install), and explorer.launch run from that install space.
if(TARGET nbv_core AND NOT NBV_SANITIZE)
  set(_ws_args "")
  if(CMAKE_CXX_COMPILER_LAUNCHER)
    set(_ws_args -DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER})
  endif()
  nbv_ros_test(ros_catkin_workspace test_catkin_workspace.py 420 ${NBV_TEST_PREFIX}
               ${CMAKE_BINARY_DIR}/install-test/catkin_ws ${_ws_args})
  set_tests_properties(ros_catkin_workspace PROPERTIES FIXTURES_REQUIRED nbv_install)
endif()
