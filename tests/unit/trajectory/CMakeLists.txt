nbv_add_test(test_trajectory SOURCES test_trajectory.cpp test_trajectory_player.cpp test_path_following.cpp DEPS nbv::trajectory)
