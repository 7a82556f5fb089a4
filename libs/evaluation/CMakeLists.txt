nbv_add_module(evaluation
  SOURCES src/view_evaluator.cpp
  PUBLIC_DEPS nbv::map nbv::sensor)
