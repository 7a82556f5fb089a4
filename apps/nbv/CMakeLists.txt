find_package(CLI11 REQUIRED)
# One source file per subcommand; main.cpp only registers them.
add_executable(nbv main.cpp cmd_scenes.cpp cmd_render.cpp cmd_bench_map.cpp cmd_evaluate.cpp cmd_bench_eval.cpp
                   cmd_explore.cpp cmd_report.cpp cmd_generate.cpp cmd_compare.cpp cmd_bench_scale.cpp
                   cmd_integrate.cpp)
target_link_libraries(nbv PRIVATE nbv::core nbv::scene nbv::sensor nbv::sensor_sim nbv::robot nbv::robot_meshes nbv::map nbv::views
                      nbv::evaluation nbv::scoring nbv::planning nbv::judge nbv::exploration nbv::simulation
                      nbv::io nbv::report nbv::compare CLI11::CLI11 spdlog::spdlog)
nbv_set_warnings(nbv)
install(TARGETS nbv RUNTIME DESTINATION bin COMPONENT nbv)
