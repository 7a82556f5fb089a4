# OpenSSL's SHA-256 names and checks the coverage oracle's cache files (oracle_cache.cpp).
nbv_dependency(simulation OpenSSL COMPONENTS Crypto)
nbv_add_module(simulation
  SOURCES src/simulated_robot.cpp src/snapshot_arm.cpp src/arm_geometry.cpp src/coverage_oracle.cpp src/view_cover.cpp src/oracle_cache.cpp src/run_config.cpp
    src/sim_world.cpp src/simulated_run.cpp
  PUBLIC_DEPS nbv::exploration nbv::io nbv::views nbv::sensor_sim nbv::judge nbv::robot nbv::map
  PRIVATE_DEPS nbv::robot_meshes spdlog::spdlog OpenSSL::Crypto
  EXPORT_SET simulation)
