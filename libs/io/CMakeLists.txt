# The run writer and the engine's config file: the engine only (exploration and below), so a
# front end on a real robot links no simulator, Embree, assimp or judge (tests/link checks it).
nbv_add_module(io
  SOURCES src/engine_config.cpp src/run_writer.cpp src/checkpoint.cpp src/run_directory.cpp
  PUBLIC_DEPS nbv::exploration nlohmann_json::nlohmann_json
  PRIVATE_DEPS yaml-cpp)
