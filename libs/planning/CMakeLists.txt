# Joint-space planning: OMPL RRT-Connect, state validity against the occupancy map (our exact
# voxel test; FCL over an OctoMap OcTree only as the reference behind `backend: fcl`). OMPL, FCL and
# OctoMap stay private.
find_package(ompl REQUIRED)
find_package(octomap REQUIRED)
find_package(fcl REQUIRED)

nbv_add_module(planning
  SOURCES src/camera_line.cpp src/collision_checker.cpp src/fcl_map_reference.cpp src/motion_planner.cpp src/config.cpp
  PUBLIC_DEPS nbv::map nbv::robot
  PRIVATE_DEPS fcl ${OMPL_LIBRARIES} ${OCTOMAP_LIBRARIES} spdlog::spdlog)
target_include_directories(nbv_planning SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
