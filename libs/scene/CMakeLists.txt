nbv_dependency(simulation embree 3)
nbv_add_module(scene
  SOURCES src/scene.cpp src/primitives.cpp src/mesh_io.cpp src/ray_caster.cpp src/generate.cpp
  PUBLIC_DEPS nbv::core
  PRIVATE_DEPS embree nbv::robot_meshes
  EXPORT_SET simulation)
