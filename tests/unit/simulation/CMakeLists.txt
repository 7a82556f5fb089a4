nbv_add_test(test_simulation SOURCES test_oracle_cache.cpp test_arm_geometry.cpp test_coverage_oracle.cpp test_view_cover.cpp
  test_snapshot_arm.cpp test_placement.cpp
  DEPS nbv::simulation nbv::judge nbv::scene nbv::robot nbv::robot_meshes)
