nbv_add_module(exploration
  SOURCES src/explorer.cpp src/stages.cpp src/config.cpp src/self_filter.cpp
  PUBLIC_DEPS nbv::core nbv::map nbv::robot nbv::sensor nbv::views nbv::evaluation nbv::scoring
              nbv::planning
  PRIVATE_DEPS spdlog::spdlog)
