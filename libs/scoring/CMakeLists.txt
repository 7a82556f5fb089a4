nbv_add_module(scoring
  SOURCES src/score.cpp src/visibility.cpp
  PUBLIC_DEPS nbv::evaluation nbv::map)
