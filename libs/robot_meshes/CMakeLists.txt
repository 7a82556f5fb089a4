# Mesh files read with assimp: the robot model's URDF <collision><mesh> loader (robot_meshes::install(),
# robot/mesh_loader.hpp) and the scene's mesh objects. Its own export set and component
# (find_package(nbv COMPONENTS robot_meshes)), so that an engine-only front end pulls in no assimp.
nbv_dependency(robot_meshes assimp)
nbv_add_module(robot_meshes
  SOURCES src/robot_meshes.cpp
  PUBLIC_DEPS nbv::robot
  PRIVATE_DEPS assimp::assimp
  EXPORT_SET robot_meshes)
