find_package(CLI11 REQUIRED)
# `nbv human`'s local page (Debian's libcpp-httplib-dev, scripts/setup.sh).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# One source file per subcommand; main.cpp only registers them.
add_executable(nbv main.cpp cmd_scenes.cpp cmd_render.cpp cmd_bench_map.cpp cmd_evaluate.cpp cmd_bench_eval.cpp
                   cmd_explore.cpp cmd_report.cpp cmd_generate.cpp cmd_compare.cpp cmd_bench_scale.cpp
                   cmd_integrate.cpp cmd_human.cpp cmd_cover.cpp)
target_link_libraries(nbv PRIVATE nbv::core nbv::scene nbv::sensor nbv::sensor_sim nbv::robot nbv::robot_meshes nbv::map nbv::views
                      nbv::evaluation nbv::scoring nbv::planning nbv::judge nbv::exploration nbv::simulation
                      nbv::io nbv::report nbv::compare CLI11::CLI11 spdlog::spdlog PkgConfig::CPP_HTTPLIB)
nbv_set_warnings(nbv)
install(TARGETS nbv RUNTIME DESTINATION bin COMPONENT nbv)
