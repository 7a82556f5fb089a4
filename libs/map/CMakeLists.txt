nbv_dependency(engine octomap)
nbv_add_module(map
  SOURCES src/occupancy_map.cpp src/octomap_backend.cpp src/fast_backend.cpp src/octree_file.cpp
          src/clusters.cpp src/benchmark.cpp src/octree_export.cpp
  PUBLIC_DEPS nbv::core
  PRIVATE_DEPS octomap octomath spdlog::spdlog)
