# Time parameterisation of joint paths (nbv::trajectory) against the velocity-only timing it replaced.
if(TARGET nbv::trajectory)
  add_executable(bench_trajectory ${CMAKE_CURRENT_LIST_DIR}/bench_trajectory.cpp)
  target_link_libraries(bench_trajectory PRIVATE nbv::trajectory benchmark::benchmark)
  nbv_set_warnings(bench_trajectory)
endif()
