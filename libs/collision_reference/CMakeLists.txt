# FCL reference for the engine's collision tests (issue 13): FCL's shape-vs-OcTree map test behind
# planning::MapReference and its self-collision verdicts. Linked only by tests and benchmarks; no
# engine module, io or the CLI links it (ctest io_links_engine_only). FCL and OctoMap stay private.
nbv_dependency(simulation fcl)
nbv_dependency(simulation octomap)
nbv_add_module(collision_reference
  SOURCES src/fcl_reference.cpp
  PUBLIC_DEPS nbv::planning nbv::robot nbv::map
  PRIVATE_DEPS fcl ${OCTOMAP_LIBRARIES}
  EXPORT_SET simulation)
target_include_directories(nbv_collision_reference SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
