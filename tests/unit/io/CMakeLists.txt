nbv_add_test(test_io SOURCES test_io.cpp test_checkpoint.cpp test_run_directory.cpp DEPS nbv::io nbv::simulation)

# Link-line proof of the io split and of the one collision path (issue 13): a program using the run
# writer, the engine's config and the planner's collision checker links nbv::io + nbv::exploration
# + nbv::planning + nbv::robot only, and with them no simulator part, no ray caster (Embree), no
# scene, no ground-truth judge, and no FCL or its libccd (FCL is nbv::collision_reference, for
# tests and benchmarks only), and no assimp: a URDF's collision meshes are read by nbv::robot_meshes,
# which a front end on such an arm links and registers (robot/mesh_loader.hpp). libccd is checked on
# the link line only: OMPL's ODE loads it on its own (libompl.so -> libode.so.8 -> libccd.so.2), FCL or not.
add_executable(engine_link_probe engine_link_probe.cpp)
target_link_libraries(engine_link_probe PRIVATE nbv::io nbv::exploration nbv::planning nbv::robot)
nbv_set_warnings(engine_link_probe)
set(_forbidden embree nbv_judge nbv_simulation nbv_sensor_sim nbv_scene nbv_collision_reference libpng
    fcl link:ccd assimp nbv_robot_meshes)
add_test(NAME io_links_engine_only
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_engine_links.sh $<TARGET_FILE:engine_link_probe>
          ${CMAKE_MAKE_PROGRAM} ${CMAKE_BINARY_DIR} engine_link_probe ${_forbidden})
set_tests_properties(io_links_engine_only PROPERTIES LABELS unit)

# IterationRecord's declaration with one extra line (records.hpp, NBV_TEST_EXTRA_RECORD_FIELD): the
# io sources and compare's reader are compiled into this test with it (not linked from nbv::io and
# nbv::compare), and the test finds the field in every file a run writes, in what a resume reads
# back and in what nbv compare reads.
nbv_add_test(test_record_field
  SOURCES test_record_field.cpp ${CMAKE_CURRENT_SOURCE_DIR}/../../../libs/io/src/run_writer.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/../../../libs/io/src/checkpoint.cpp ${CMAKE_CURRENT_SOURCE_DIR}/../../../libs/io/src/record_json.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/../../../libs/compare/src/results.cpp
  DEPS nbv::exploration nbv::sensor_sim nbv::scene nlohmann_json::nlohmann_json)
target_include_directories(test_record_field PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../../libs/io/include
                                                     ${CMAKE_CURRENT_SOURCE_DIR}/../../../libs/compare/include)
target_compile_definitions(test_record_field PRIVATE NBV_TEST_EXTRA_RECORD_FIELD)
