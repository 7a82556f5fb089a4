nbv_dependency(simulation embree 3)
nbv_dependency(simulation assimp)
nbv_add_module(scene
  SOURCES src/scene.cpp src/primitives.cpp src/mesh_io.cpp src/ray_caster.cpp src/generate.cpp
  PUBLIC_DEPS nbv::core
  PRIVATE_DEPS embree assimp::assimp
  EXPORT_SET simulation)
