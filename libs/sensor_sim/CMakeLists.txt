nbv_dependency(simulation PNG)
nbv_add_module(sensor_sim
  SOURCES src/depth_renderer.cpp src/depth_png.cpp src/depth_image_frame.cpp
  PUBLIC_DEPS nbv::scene nbv::sensor
  PRIVATE_DEPS PNG::PNG
  EXPORT_SET simulation)
