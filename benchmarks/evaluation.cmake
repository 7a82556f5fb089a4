# View evaluation (Algorithm 1) against the per-pixel reference and the frustum-touch bound.
# The side-by-side table of docs/BENCHMARKS.md comes from `nbv bench eval`.
if(TARGET nbv_evaluation AND TARGET nbv_sensor_sim AND TARGET nbv_robot)
  add_executable(bench_evaluation ${CMAKE_CURRENT_LIST_DIR}/bench_evaluation.cpp)
  target_link_libraries(bench_evaluation PRIVATE nbv::evaluation nbv::sensor_sim nbv::robot benchmark::benchmark)
  nbv_set_warnings(bench_evaluation)
endif()
