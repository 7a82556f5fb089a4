# The set-up guard's own test (label "setup"): scripts/check_setup.py fails, naming the package,
# when setup.sh's list lacks one that this build or its tests need. The packages taken out are
# ones only this project's list brings in: a header package (Embree), a test's executable
# (chromium, the browser tests) and, with the ROS packages built, the CMake config package whose
# absence broke a fresh machine (trajectory_msgs) and a ROS test's Python module (trajectory_msgs).
set(_without libembree-dev)
if(TARGET nbv_report AND NBV_CHROMIUM)
  list(APPEND _without chromium)
endif()
if(NBV_BUILD_ROS)
  list(APPEND _without libtrajectory-msgs-dev python3-trajectory-msgs)
endif()
add_test(NAME setup_guard_names_a_missing_package
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_check_setup.sh ${CMAKE_BINARY_DIR} ${_without})
set_tests_properties(setup_guard_names_a_missing_package PROPERTIES LABELS setup TIMEOUT 300)
add_test(NAME ci_refuses_a_missing_test_category
  COMMAND ${CMAKE_COMMAND} -DNBV_SOURCE=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/test_unavailable.cmake)
set_tests_properties(ci_refuses_a_missing_test_category PROPERTIES LABELS setup TIMEOUT 60)
