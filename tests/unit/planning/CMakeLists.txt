# The engine's collision tests against FCL: through nbv::collision_reference (the map and
# self-collision references) and FCL directly (test_geometry's primitive verdicts).
find_package(fcl REQUIRED)
find_package(octomap REQUIRED)
nbv_add_test(test_planning
  SOURCES test_geometry.cpp test_collision_checker.cpp test_motion_planner.cpp test_camera_line.cpp test_plan_lifecycle.cpp
    test_kdl_beside_ompl.cpp
  DEPS nbv::planning nbv::collision_reference nbv::map nbv::robot nbv::robot_meshes nbv::scene nbv::sensor_sim fcl ${OCTOMAP_LIBRARIES})
target_include_directories(test_planning SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
