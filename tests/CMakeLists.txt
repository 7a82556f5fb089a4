# One test executable per module under unit/<module>/, plus integration tests.
file(GLOB _unit_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/unit/*)
foreach(d ${_unit_dirs})
  if(EXISTS ${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/integration/CMakeLists.txt AND NOT NBV_SANITIZE)
  add_subdirectory(integration)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/browser/CMakeLists.txt AND NOT NBV_SANITIZE)
  add_subdirectory(browser)
endif()
# cmake --install and a project outside the tree on it (not under the sanitizers: the consumer
# would need their flags).
if(NOT NBV_SANITIZE)
  add_subdirectory(install)
endif()
# The set-up guard's own test reads the Release build's records (not run under the sanitizers).
if(NOT NBV_SANITIZE)
  add_subdirectory(setup)
endif()
# docs/RELIABILITY.md: every row of the fault table cites a test that ctest lists.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME reliability_doc_cites_existing_tests
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check_reliability.py ${CMAKE_BINARY_DIR})
  set_tests_properties(reliability_doc_cites_existing_tests PROPERTIES LABELS docs TIMEOUT 120)
endif()
