nbv_add_module(sensor
  SOURCES src/camera.cpp src/depth_image.cpp
  PUBLIC_DEPS nbv::core)
