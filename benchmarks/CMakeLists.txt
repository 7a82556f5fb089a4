find_package(benchmark REQUIRED)
# Each module that has benchmarks adds them in benchmarks/<module>.cmake, e.g.
#   add_executable(bench_map bench_map.cpp)
#   target_link_libraries(bench_map PRIVATE nbv::map nbv::sensor_sim benchmark::benchmark)
file(GLOB _bench_parts ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part ${_bench_parts})
  include(${part})
endforeach()
