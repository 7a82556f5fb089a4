nbv_add_test(test_judge
  SOURCES test_collision_judge.cpp
  DEPS nbv::judge nbv::planning nbv::map nbv::robot nbv::robot_meshes nbv::scene)
