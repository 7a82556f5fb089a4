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
# liborocos-kdl first among every consumer's NEEDED libraries, so that the dynamic loader searches
# it before libompl: libompl.so exports its own instantiations of Eigen::JacobiSVD<MatrixXd>, and
# loaded first they interpose KDL's, whose LMA IK solver (ik: kdl, e.g. the FR3) then aborts in an
# Eigen assertion (SVDBase::matrixU). Link order alone cannot do it: CMake places a shared library
# after every static library that needs it, and planning (OMPL) needs robot. Link options come
# before the libraries on the link line. Test: KdlBesideOmpl (test_planning).
find_library(NBV_KDL_LIBRARY ${orocos_kdl_LIBRARIES})  # a plain library name, no imported target
if(NOT NBV_KDL_LIBRARY)
  message(FATAL_ERROR "liborocos-kdl (${orocos_kdl_LIBRARIES}) not found")
endif()
# --no-as-needed: the toolchain links --as-needed, which would drop a library named before the
# objects that use it (and list it again later).
target_link_options(nbv_robot INTERFACE "LINKER:--push-state,--no-as-needed" ${NBV_KDL_LIBRARY} "LINKER:--pop-state")
