nbv_add_module(trajectory
  SOURCES src/time_parameterisation.cpp src/trajectory_player.cpp src/path_following.cpp
  PUBLIC_DEPS nbv::core)
