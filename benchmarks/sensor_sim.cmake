# Render throughput: rays per second of a 640x480 frame of shelf_cabinet (docs/BENCHMARKS.md).
if(TARGET nbv_sensor_sim AND TARGET nbv_robot)
  add_executable(bench_render ${CMAKE_CURRENT_LIST_DIR}/bench_render.cpp)
  target_link_libraries(bench_render PRIVATE nbv::sensor_sim nbv::robot benchmark::benchmark)
  target_compile_definitions(bench_render PRIVATE NBV_SOURCE_DIR="${NBV_SOURCE_DATA_DIR}")
  nbv_set_warnings(bench_render)
endif()
