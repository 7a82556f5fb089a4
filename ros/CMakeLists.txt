# The ROS 1 front end (issue 10, docs/ROS.md): catkin packages built inside the project's own CMake
# tree, so `NBV_BUILD_ROS=ON` builds them next to the engine with no separate workspace. This file
# plays catkin's workspace top level: catkin's all.cmake once here, then the packages in dependency
# order. Messages, services and actions are generated into ${CMAKE_BINARY_DIR}/devel (the devel
# space; `source build/devel/setup.bash` makes roslaunch and rosmsg find the packages).

# catkin and genmsg run Python with catkin_pkg and empy: Debian's python3, not whichever python3
# comes first on PATH (a virtualenv, a toolchain's own) and may lack them.
if(NOT PYTHON_EXECUTABLE)
  set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python with catkin_pkg, for catkin's code generators")
endif()
# Our tests are ctest tests labelled `ros` (tests below); catkin's own gtest/rostest machinery
# would build a second GoogleTest and add run_tests targets the project does not use.
set(CATKIN_ENABLE_TESTING OFF CACHE BOOL "catkin's test targets (the project's ros tests are ctest tests)")

# catkin's all.cmake declares option(BUILD_SHARED_LIBS ... ON): in the cache it would make the
# engine's libraries shared on the next configure. A normal variable first keeps the option out of
# the cache (CMP0077) and the packages' own libraries static like the engine's.
set(BUILD_SHARED_LIBS OFF)
# What find_package(nbv) gives a workspace built on an install (cmake/nbvConfig.cmake.in).
set(nbv_DATA_DIR ${NBV_SOURCE_DATA_DIR})
set(nbv_CATKIN_HOOKS_DIR ${PROJECT_SOURCE_DIR}/cmake/catkin)
find_package(catkin REQUIRED)

# The message packages Debian 12 lacks are vendored as md5-identical subsets; a real package (a
# ROS distribution's, with its other types and headers) wins, so a workspace with MoveIt or
# octomap_server keeps working. Looked for as a file, not with find_package (a catkin message
# package's config declares its generator targets, which the vendored one would then redefine),
# and never in this build's own devel space, where an earlier configure put the vendored one.
set(_nbv_prefixes)
foreach(_prefix ${CMAKE_PREFIX_PATH} /usr)
  if(NOT _prefix STREQUAL "${CATKIN_DEVEL_PREFIX}")
    list(APPEND _nbv_prefixes ${_prefix})
  endif()
endforeach()
foreach(_msgs octomap_msgs control_msgs)
  find_file(NBV_INSTALLED_${_msgs} ${_msgs}Config.cmake PATHS ${_nbv_prefixes} PATH_SUFFIXES share/${_msgs}/cmake
            NO_DEFAULT_PATH)
  if(NBV_INSTALLED_${_msgs})
    message(STATUS "${_msgs}: the installed package (${NBV_INSTALLED_${_msgs}}), not the vendored subset")
  else()
    add_subdirectory(${_msgs})
  endif()
endforeach()
add_subdirectory(nbv_explorer)
# The simulator's node (its own package); the explorer never links it.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/nbv_sim/CMakeLists.txt)
  add_subdirectory(nbv_sim)
endif()
