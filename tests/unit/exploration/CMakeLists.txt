nbv_add_test(test_exploration SOURCES test_stages.cpp test_explorer.cpp test_self_filter.cpp
  DEPS nbv::exploration nbv::simulation nbv::sensor_sim nbv::judge nbv::scene)
