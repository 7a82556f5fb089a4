find_package(fcl REQUIRED)
nbv_add_test(test_planning
  SOURCES test_geometry.cpp test_collision_checker.cpp test_motion_planner.cpp test_camera_line.cpp
  DEPS nbv::planning nbv::map nbv::robot nbv::scene nbv::sensor_sim fcl)
