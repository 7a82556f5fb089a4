# The Python module `nbv` (docs/PYTHON.md): pybind11 bindings over the engine's public API and the
# simulator's SimulatedRun, for Debian's /usr/bin/python3 (not the first python3 on PATH).
if(NBV_SANITIZE)
  # An ASan-instrumented extension cannot load into an uninstrumented interpreter.
  message(STATUS "nbv Python module: skipped under NBV_SANITIZE")
  return()
endif()
# pybind11 2.10 finds Python through FindPythonLibsNew, which honours PYTHON_EXECUTABLE.
if(NOT DEFINED PYTHON_EXECUTABLE)
  set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python the nbv module is built for")
endif()
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(nbv_python MODULE src/module.cpp src/map.cpp src/evaluate.cpp src/explorer.cpp)
set_target_properties(nbv_python PROPERTIES OUTPUT_NAME _nbv LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/nbv)
target_link_libraries(nbv_python PRIVATE nbv::core nbv::scene nbv::robot nbv::robot_meshes nbv::map nbv::views nbv::evaluation
                      nbv::scoring nbv::planning nbv::exploration nbv::simulation nbv::io)
nbv_set_warnings(nbv_python)

# The pure-Python part sits beside the extension, so PYTHONPATH=build/python imports the package.
file(GLOB NBV_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/nbv/*.py)
foreach(f ${NBV_PY_SOURCES})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${CMAKE_CURRENT_BINARY_DIR}/nbv/${name} COPYONLY)
endforeach()

# Where Debian's python3 looks for packages under the install prefix (dist-packages).
# Debian's schemes: /usr/local -> posix_local (/usr/local/lib/python3.X/dist-packages), /usr ->
# deb_system (/usr/lib/python3/dist-packages); any other prefix gets the upstream layout.
execute_process(
  COMMAND ${PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/site_dir.py ${CMAKE_INSTALL_PREFIX}
  OUTPUT_VARIABLE NBV_PYTHON_SITE OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
set(NBV_PYTHON_INSTALL_DIR ${NBV_PYTHON_SITE} CACHE PATH "where cmake --install puts the nbv package")
install(TARGETS nbv_python LIBRARY DESTINATION ${NBV_PYTHON_INSTALL_DIR}/nbv COMPONENT python)
install(FILES ${NBV_PY_SOURCES} DESTINATION ${NBV_PYTHON_INSTALL_DIR}/nbv COMPONENT python)

if(NBV_BUILD_TESTS AND TARGET nbv)
  add_test(NAME python_tests
           COMMAND ${PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_tests PROPERTIES LABELS integration TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};NBV_DATA_DIR=${NBV_SOURCE_DATA_DIR};NBV_CLI=$<TARGET_FILE:nbv>;NBV_SOURCE_DIR=${NBV_SOURCE_DATA_DIR}")
endif()
