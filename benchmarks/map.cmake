# Google Benchmark for the occupancy map: fast backend vs octomap::OcTree on a synthetic frame.
if(TARGET nbv_map)
  find_package(octomap REQUIRED)
  add_executable(bench_map ${CMAKE_CURRENT_LIST_DIR}/bench_map.cpp)
  target_include_directories(bench_map PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../tests/common)
  target_link_libraries(bench_map PRIVATE nbv::map octomap octomath benchmark::benchmark)
  nbv_set_warnings(bench_map)
endif()
