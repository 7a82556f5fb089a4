# nbv_add_module(NAME SOURCES src... PUBLIC_DEPS ... PRIVATE_DEPS ... [EXPORT_SET engine|robot_meshes|simulation])
# Creates library target nbv_<NAME> with alias nbv::<NAME>, public headers under
# libs/<NAME>/include, the project's warning set, and registers it for export: the `engine` set
# (default) is what find_package(nbv) gives a front end on a real robot; `robot_meshes` (assimp, the
# URDF mesh loader) is find_package(nbv COMPONENTS robot_meshes); the `simulation` set (the
# simulator, the judges, the report and compare, which need robot_meshes) is
# find_package(nbv COMPONENTS simulation).
function(nbv_add_module NAME)
  cmake_parse_arguments(ARG "" "EXPORT_SET" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  if(NOT ARG_EXPORT_SET)
    set(ARG_EXPORT_SET engine)
  endif()
  if(NOT ARG_EXPORT_SET MATCHES "^(engine|robot_meshes|simulation)$")
    message(FATAL_ERROR "nbv_add_module(${NAME}): EXPORT_SET must be engine, robot_meshes or simulation, not ${ARG_EXPORT_SET}")
  endif()
  add_library(nbv_${NAME} ${ARG_SOURCES})
  add_library(nbv::${NAME} ALIAS nbv_${NAME})
  set_target_properties(nbv_${NAME} PROPERTIES EXPORT_NAME ${NAME} OUTPUT_NAME nbv_${NAME})
  target_include_directories(nbv_${NAME} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
  target_link_libraries(nbv_${NAME} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  nbv_set_warnings(nbv_${NAME})
  set_property(GLOBAL APPEND PROPERTY NBV_EXPORTED_TARGETS_${ARG_EXPORT_SET} nbv_${NAME})
  install(DIRECTORY include/ DESTINATION include COMPONENT nbv)
endfunction()

# nbv_dependency(SET PACKAGE [ARGS...]): find_package(PACKAGE ARGS... REQUIRED) for this build, and
# the same find_dependency() in the installed package config for export set SET (engine,
# robot_meshes or simulation): the modules' static libraries carry their private dependencies in
# their link interface, so the config finds exactly what the set's modules find, written once, here.
macro(nbv_dependency SET)
  find_package(${ARGN} REQUIRED)
  string(REPLACE ";" " " _nbv_dependency "${ARGN}")
  set_property(GLOBAL APPEND PROPERTY NBV_DEPENDENCIES_${SET} "${_nbv_dependency}")
endmacro()

function(nbv_set_warnings TARGET)
  target_compile_options(${TARGET} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
    -Wno-deprecated-copy)
endfunction()

# nbv_add_test(NAME SOURCES ... DEPS ...): one GoogleTest executable, its cases registered in ctest
# with the label "unit" (run again under the sanitizers) unless LABELS says otherwise.
function(nbv_add_test NAME)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${NAME} ${ARG_SOURCES})
  target_link_libraries(${NAME} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${NAME} PRIVATE NBV_SOURCE_DIR="${NBV_SOURCE_DATA_DIR}")
  nbv_set_warnings(${NAME})
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  gtest_discover_tests(${NAME} PROPERTIES LABELS "${ARG_LABELS}" DISCOVERY_TIMEOUT 60
    ENVIRONMENT "NBV_DATA_DIR=${NBV_SOURCE_DATA_DIR}")
endfunction()

# A test category that cannot be built here: a status line on a developer's machine, an error in
# CI (CI=true or -DNBV_REQUIRE_ALL_TESTS=ON), so the suite can never go green without it.
if(NOT DEFINED NBV_REQUIRE_ALL_TESTS)
  if("$ENV{CI}" STREQUAL "true" OR "$ENV{CI}" STREQUAL "1")
    set(NBV_REQUIRE_ALL_TESTS ON)
  else()
    set(NBV_REQUIRE_ALL_TESTS OFF)
  endif()
endif()
function(nbv_test_unavailable WHAT WHY)
  if(NBV_REQUIRE_ALL_TESTS)
    message(FATAL_ERROR "${WHAT}: ${WHY}; CI requires every test category (scripts/setup.sh installs the dependencies)")
  endif()
  message(STATUS "${WHAT}: skipped, ${WHY}")
endfunction()
