# libFuzzer targets (issue 12), one executable per parser we own. Built only with
# -DNBV_BUILD_FUZZ=ON -DNBV_SANITIZE=ON and clang; scripts/fuzz.sh configures, builds and runs them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "NBV_BUILD_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
if(NOT NBV_SANITIZE)
  message(FATAL_ERROR "NBV_BUILD_FUZZ needs -DNBV_SANITIZE=ON: every module must be built under ASan+UBSan")
endif()

# Coverage feedback from the modules themselves, not only from the harnesses.
get_property(_nbv_modules GLOBAL PROPERTY NBV_EXPORTED_TARGETS)
foreach(t IN LISTS _nbv_modules)
  target_compile_options(${t} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()

# nbv_add_fuzzer(NAME DEPS ...): fuzz_<NAME> from fuzz_<NAME>.cpp.
function(nbv_add_fuzzer NAME)
  add_executable(fuzz_${NAME} fuzz_${NAME}.cpp)
  target_link_libraries(fuzz_${NAME} PRIVATE ${ARGN})
  target_include_directories(fuzz_${NAME} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(fuzz_${NAME} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${NAME} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_${NAME} PRIVATE NBV_SOURCE_DIR="${NBV_SOURCE_DATA_DIR}")
  nbv_set_warnings(fuzz_${NAME})
  add_dependencies(nbv_fuzzers fuzz_${NAME})
endfunction()

add_custom_target(nbv_fuzzers)
nbv_add_fuzzer(scene_yaml nbv::scene)
nbv_add_fuzzer(run_config nbv::simulation)
nbv_add_fuzzer(octree_file nbv::map)
nbv_add_fuzzer(ply nbv::core)
nbv_add_fuzzer(map_points nbv::map)
nbv_add_fuzzer(report nbv::report)
nbv_add_fuzzer(checkpoint nbv::io)
nbv_add_fuzzer(robot_config nbv::robot)
find_package(OpenSSL REQUIRED)
nbv_add_fuzzer(oracle_cache nbv::simulation OpenSSL::Crypto)
