# Robot kinematics: URDF (urdfdom) -> orocos-KDL chain; FCL for the zero-configuration overlap
# test behind selfCollisionPairs() and for selfCollides(). All three stay private.
find_package(urdfdom REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(fcl REQUIRED)

nbv_add_module(robot
  SOURCES src/robot_config.cpp src/urdf_chain.cpp src/robot_model.cpp
  PUBLIC_DEPS nbv::core
  PRIVATE_DEPS urdfdom::urdfdom_model ${orocos_kdl_LIBRARIES} fcl)
target_include_directories(nbv_robot SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})

# Under ASan, Eigen stops trusting glibc's 16-byte malloc alignment and aligns by hand
# (__SANITIZE_ADDRESS__ in Eigen/src/Core/util/Memory.h), while the uninstrumented liborocos-kdl
# frees with plain free(): KDL's IK then frees a pointer that our aligned_malloc returned.
# Restore the assumption (true on x86-64 glibc and for ASan's allocator) so both sides agree.
# PUBLIC so every executable linking nbv_robot gets one consistent definition.
if(NBV_SANITIZE)
  target_compile_definitions(nbv_robot PUBLIC EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
