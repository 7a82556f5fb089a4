# Built only once every module it depends on exists (modules land one by one).
foreach(_dep exploration sensor_sim judge robot map)
  if(NOT TARGET nbv_${_dep})
    message(STATUS "simulation: skipped, nbv::${_dep} not available yet")
    return()
  endif()
endforeach()
nbv_add_module(simulation
  SOURCES src/simulated_robot.cpp src/coverage_oracle.cpp
  PUBLIC_DEPS nbv::exploration nbv::views nbv::sensor_sim nbv::judge nbv::robot nbv::map
  PRIVATE_DEPS spdlog::spdlog)
