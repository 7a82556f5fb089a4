nbv_add_module(trajectory
  SOURCES src/time_parameterisation.cpp
  PUBLIC_DEPS nbv::core)
