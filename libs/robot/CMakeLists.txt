# Robot kinematics: URDF (urdfdom) -> orocos-KDL chain, closed-form IK for UR-type arms, the arm's
# collision shapes and their exact geometry (shape_geometry.hpp). urdfdom and KDL stay private; FCL
# is not linked here (the FCL self-collision reference is nbv::collision_reference, for tests only).
nbv_dependency(engine urdfdom)
nbv_dependency(engine orocos_kdl)
# URDF collision meshes are read through a registered loader (mesh_loader.hpp): assimp is
# nbv::robot_meshes', not the engine's.

nbv_add_module(robot
  SOURCES src/robot_config.cpp src/urdf_chain.cpp src/robot_model.cpp src/ur_kinematics.cpp
    src/mesh_cover.cpp
  PUBLIC_DEPS nbv::core
  PRIVATE_DEPS urdfdom::urdfdom_model ${orocos_kdl_LIBRARIES})
target_include_directories(nbv_robot SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
