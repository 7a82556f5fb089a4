nbv_add_test(test_io SOURCES test_io.cpp test_checkpoint.cpp DEPS nbv::io nbv::simulation)

# Link-line proof of the io split (issue 13): a program using the run writer and the engine's
# config links nbv::io + nbv::exploration only, and with them no simulator part, no ray caster
# (Embree), no mesh loader (assimp), no ground-truth judge.
add_executable(engine_link_probe engine_link_probe.cpp)
target_link_libraries(engine_link_probe PRIVATE nbv::io nbv::exploration)
nbv_set_warnings(engine_link_probe)
set(_forbidden embree assimp nbv_judge nbv_simulation nbv_sensor_sim nbv_scene libpng)
# FCL too, once the engine's collision path no longer needs it (issue 13: FCL stays the judge's
# and the tests' reference). Until then robot and planning link it privately, and the check
# tightens by itself when they stop.
set(_engine_fcl FALSE)
foreach(_t nbv_robot nbv_planning)
  get_target_property(_libs ${_t} LINK_LIBRARIES)
  if(_libs MATCHES "fcl")
    set(_engine_fcl TRUE)
  endif()
endforeach()
if(NOT _engine_fcl)
  list(APPEND _forbidden fcl)
endif()
add_test(NAME io_links_engine_only
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_engine_links.sh $<TARGET_FILE:engine_link_probe>
          ${CMAKE_MAKE_PROGRAM} ${CMAKE_BINARY_DIR} engine_link_probe ${_forbidden})
set_tests_properties(io_links_engine_only PROPERTIES LABELS unit)
