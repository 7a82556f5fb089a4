nbv_add_module(sensor
  SOURCES src/camera.cpp
  PUBLIC_DEPS nbv::core)
