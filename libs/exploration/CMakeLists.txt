# Built only once every module it depends on exists (modules land one by one).
foreach(_dep map robot sensor views evaluation scoring planning)
  if(NOT TARGET nbv_${_dep})
    message(STATUS "exploration: skipped, nbv::${_dep} not available yet")
    return()
  endif()
endforeach()
nbv_add_module(exploration
  SOURCES src/explorer.cpp src/config.cpp
  PUBLIC_DEPS nbv::core nbv::map nbv::robot nbv::sensor nbv::views nbv::evaluation nbv::scoring
              nbv::planning
  PRIVATE_DEPS spdlog::spdlog)
