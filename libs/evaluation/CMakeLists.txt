nbv_add_module(evaluation
  SOURCES src/view_evaluator.cpp src/metrics.cpp src/config.cpp src/no_return_space.cpp src/coarse_summary.cpp
  PUBLIC_DEPS nbv::map nbv::sensor)
