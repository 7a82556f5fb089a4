# Robot kinematics: URDF (urdfdom) -> orocos-KDL chain, closed-form IK for UR-type arms; FCL for the zero-configuration overlap
# test behind selfCollisionPairs() and for selfCollides(). All three stay private.
find_package(urdfdom REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(fcl REQUIRED)

nbv_add_module(robot
  SOURCES src/robot_config.cpp src/urdf_chain.cpp src/robot_model.cpp src/ur_kinematics.cpp
  PUBLIC_DEPS nbv::core
  PRIVATE_DEPS urdfdom::urdfdom_model ${orocos_kdl_LIBRARIES} fcl)
target_include_directories(nbv_robot SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})


