nbv_add_test(test_simulation SOURCES test_oracle_cache.cpp test_arm_geometry.cpp test_placement.cpp
  DEPS nbv::simulation nbv::judge nbv::scene nbv::robot nbv::robot_meshes)
