# Robot kinematics: FK, IK on reachable and unreachable targets, FCL self-collision reference.
if(TARGET nbv::robot)
  add_executable(bench_robot ${CMAKE_CURRENT_LIST_DIR}/bench_robot.cpp)
  target_link_libraries(bench_robot PRIVATE nbv::robot nbv::robot_meshes nbv::collision_reference benchmark::benchmark)
  target_compile_definitions(bench_robot PRIVATE NBV_SOURCE_DIR="${NBV_SOURCE_DATA_DIR}")
  nbv_set_warnings(bench_robot)
endif()
