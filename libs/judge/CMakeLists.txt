# Ground-truth collision judge (simulation only): FCL meshes of the true scene vs the arm's shapes.
nbv_dependency(simulation fcl)
nbv_add_module(judge
  SOURCES src/collision_judge.cpp
  PUBLIC_DEPS nbv::scene nbv::robot
  PRIVATE_DEPS fcl
  EXPORT_SET simulation)
