foreach(_dep exploration simulation sensor_sim)
  if(NOT TARGET nbv_${_dep})
    message(STATUS "io: skipped, nbv::${_dep} not available yet")
    return()
  endif()
endforeach()
nbv_add_module(io
  SOURCES src/run_config.cpp src/run_writer.cpp
  PUBLIC_DEPS nbv::exploration nbv::simulation nbv::sensor_sim nlohmann_json::nlohmann_json)
