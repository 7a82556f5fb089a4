# End-to-end tests of the nbv binary on a small scene (label "integration").
if(TARGET nbv)
  add_executable(test_integration test_explore_cli.cpp test_interrupt_resume.cpp test_compare_cli.cpp)
  target_link_libraries(test_integration PRIVATE nbv::io nbv::map nbv::compare GTest::gtest GTest::gtest_main
                        nlohmann_json::nlohmann_json)
  target_compile_definitions(test_integration PRIVATE NBV_SOURCE_DIR="${NBV_SOURCE_DATA_DIR}"
                             NBV_BINARY="$<TARGET_FILE:nbv>")
  add_dependencies(test_integration nbv)
  nbv_set_warnings(test_integration)
  gtest_discover_tests(test_integration PROPERTIES LABELS integration TIMEOUT 900
                       ENVIRONMENT "NBV_DATA_DIR=${NBV_SOURCE_DATA_DIR}"
                       # Oracles cached by the runs stay in the build tree, not the user's cache.
                       ENVIRONMENT_MODIFICATION "NBV_CACHE_DIR=set:${CMAKE_CURRENT_BINARY_DIR}/oracle_cache")

  # Crash at any point: the shim kills nbv at its k-th file write or rename (tests only; never
  # installed or linked into the product).
  add_library(nbv_fault_shim MODULE fault_shim.cpp)
  target_link_libraries(nbv_fault_shim PRIVATE ${CMAKE_DL_LIBS})
  add_executable(test_crash_sweep test_crash_sweep.cpp)
  target_link_libraries(test_crash_sweep PRIVATE nbv::map yaml-cpp GTest::gtest GTest::gtest_main
                        nlohmann_json::nlohmann_json)
  target_compile_definitions(test_crash_sweep PRIVATE NBV_SOURCE_DIR="${NBV_SOURCE_DATA_DIR}"
                             NBV_BINARY="$<TARGET_FILE:nbv>" NBV_FAULT_SHIM="$<TARGET_FILE:nbv_fault_shim>")
  add_dependencies(test_crash_sweep nbv nbv_fault_shim)
  nbv_set_warnings(test_crash_sweep)
  gtest_discover_tests(test_crash_sweep PROPERTIES LABELS integration TIMEOUT 900
                       ENVIRONMENT "NBV_DATA_DIR=${NBV_SOURCE_DATA_DIR}")

  # The grid as a Slurm job array on a one-node cluster the script starts and stops (label slurm,
  # in CI: about a minute). Not root: skipped (77) with the reason in its output.
  add_test(NAME slurm_grid COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_slurm_grid.sh $<TARGET_FILE:nbv>
                                   ${NBV_SOURCE_DATA_DIR})
  set_tests_properties(slurm_grid PROPERTIES LABELS slurm TIMEOUT 400 SKIP_RETURN_CODE 77)
else()
  nbv_test_unavailable("integration tests" "the nbv CLI is not built (NBV_BUILD_APPS=OFF)")
endif()
