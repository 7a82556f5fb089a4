# Planning: CollisionChecker::isValid fast vs FCL, map snapshot cost, plan time on shelf_cabinet.
if(TARGET nbv_planning AND TARGET nbv_sensor_sim)
  add_executable(bench_planning ${CMAKE_CURRENT_LIST_DIR}/bench_planning.cpp)
  target_link_libraries(bench_planning PRIVATE nbv::planning nbv::collision_reference nbv::robot_meshes nbv::sensor_sim benchmark::benchmark)
  target_compile_definitions(bench_planning PRIVATE NBV_SOURCE_DIR="${NBV_SOURCE_DATA_DIR}")
  nbv_set_warnings(bench_planning)
endif()
