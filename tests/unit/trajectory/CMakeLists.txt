nbv_add_test(test_trajectory SOURCES test_trajectory.cpp DEPS nbv::trajectory)
