nbv_add_module(io
  SOURCES src/run_config.cpp src/run_writer.cpp src/checkpoint.cpp
  PUBLIC_DEPS nbv::exploration nbv::simulation nbv::sensor_sim nlohmann_json::nlohmann_json)
