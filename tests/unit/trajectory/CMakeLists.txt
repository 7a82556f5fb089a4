nbv_add_test(test_trajectory SOURCES test_trajectory.cpp test_trajectory_player.cpp DEPS nbv::trajectory)
