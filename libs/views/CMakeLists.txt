nbv_add_module(views
  SOURCES src/view_sampler.cpp
  PUBLIC_DEPS nbv::map nbv::robot nbv::sensor)
