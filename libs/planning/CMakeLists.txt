# Joint-space planning: OMPL RRT-Connect, state validity against the occupancy map (our exact
# voxel test, the engine's only one). OMPL stays private. FCL is not linked: its map reference is
# nbv::collision_reference, plugged in through MapReference by the tests and benchmarks.
nbv_dependency(engine ompl)

nbv_add_module(planning
  SOURCES src/camera_line.cpp src/collision_checker.cpp src/motion_planner.cpp src/config.cpp
  PUBLIC_DEPS nbv::map nbv::robot
  PRIVATE_DEPS ${OMPL_LIBRARIES} spdlog::spdlog)
target_include_directories(nbv_planning SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
