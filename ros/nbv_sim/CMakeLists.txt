# nbv_sim: the simulator node, its launch files, RViz config and the ROS test (label "ros").
# Builds inside the project (ros/CMakeLists.txt, -DNBV_BUILD_ROS=ON), in a catkin workspace, or
# standalone:
#   cmake -S ros/nbv_sim -B build-sim -DPYTHON_EXECUTABLE=/usr/bin/python3
# Outside the project, the engine's libraries come from an installed nbv (its prefix on
# CMAKE_PREFIX_PATH, or -Dnbv_DIR=<prefix>/lib/cmake/nbv; docs/ROS.md "Install") or else from the
# source tree this package sits in.
cmake_minimum_required(VERSION 3.16...3.22)
project(nbv_sim LANGUAGES CXX)

# catkin runs Python at configure time; Debian's interpreter is the one with catkin_pkg, and the
# python3 first on PATH may not be it.
if(NOT DEFINED PYTHON_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python with catkin_pkg (Debian's)")
endif()

set(NBV_SIM_STANDALONE OFF)
if(NOT TARGET nbv::simulation)
  set(NBV_SIM_STANDALONE ON)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  find_package(nbv 0.1 QUIET CONFIG COMPONENTS simulation)
  if(NOT nbv_FOUND)
    set(NBV_BUILD_TESTS OFF)
    set(NBV_BUILD_BENCHMARKS OFF)
    set(NBV_BUILD_APPS OFF)
    set(NBV_BUILD_ROS OFF)
    add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../.. nbv EXCLUDE_FROM_ALL)
    set(nbv_DATA_DIR ${NBV_SOURCE_DATA_DIR})
    set(nbv_CATKIN_HOOKS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../../cmake/catkin)
  endif()
  enable_testing()
endif()

# The ROS test is run by ctest (label "ros"), not by catkin's run_tests: no catkin gtest setup.
if(NOT DEFINED CATKIN_ENABLE_TESTING)
  set(CATKIN_ENABLE_TESTING OFF CACHE BOOL "catkin's own test targets (nbv uses ctest)")
endif()
# catkin would otherwise put BUILD_SHARED_LIBS=ON into the cache, and the next configure would
# build the engine's libraries shared. A normal variable keeps catkin's option() from running.
if(NOT DEFINED BUILD_SHARED_LIBS)
  set(BUILD_SHARED_LIBS OFF)
endif()
set(_nbv_sim_deps roscpp actionlib sensor_msgs std_msgs std_srvs geometry_msgs trajectory_msgs control_msgs tf2_ros)
find_package(catkin REQUIRED COMPONENTS ${_nbv_sim_deps})
# A sourced workspace exports NBV_DATA_DIR, the engine's data the launch files' defaults name.
set(NBV_DATA ${nbv_DATA_DIR})
catkin_add_env_hooks(50.nbv_data SHELLS sh DIRECTORY ${nbv_CATKIN_HOOKS_DIR})
catkin_package(CATKIN_DEPENDS ${_nbv_sim_deps})

add_executable(nbv_sim src/nbv_sim_node.cpp)
target_include_directories(nbv_sim SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(nbv_sim PRIVATE nbv::simulation nbv::scene nbv::sensor_sim nbv::judge nbv::robot
                      nbv::trajectory nbv::core ${catkin_LIBRARIES})
if(TARGET control_msgs_generate_messages_cpp)
  add_dependencies(nbv_sim control_msgs_generate_messages_cpp)  # the vendored package (ros/control_msgs)
endif()
target_compile_options(nbv_sim PRIVATE -Wall -Wextra)

# The test's client: checks topics, frames, motion and the judge against a running simulator.
add_executable(nbv_sim_check test/sim_check.cpp)
target_include_directories(nbv_sim_check SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(nbv_sim_check PRIVATE nbv::core ${catkin_LIBRARIES})
target_compile_options(nbv_sim_check PRIVATE -Wall -Wextra)

install(TARGETS nbv_sim nbv_sim_check RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY launch rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# The CLI, when this build has it, gives the reference error message for the bad-parameter case.
set(_nbv_cli "")
if(TARGET nbv)
  set(_nbv_cli $<TARGET_FILE:nbv>)
endif()
get_filename_component(_nbv_root ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
if(EXISTS ${_nbv_root}/tests/data/scene_small.yaml)  # in the project's tree (not a catkin workspace)
  add_test(NAME ros_sim
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/run_sim_test.sh
            --devel ${CATKIN_DEVEL_PREFIX} --packages ${CMAKE_CURRENT_SOURCE_DIR}/..
            --check $<TARGET_FILE:nbv_sim_check> --scene ${_nbv_root}/tests/data/scene_small.yaml
            --cli "${_nbv_cli}")
  set_tests_properties(ros_sim PROPERTIES LABELS ros TIMEOUT 240 ENVIRONMENT "NBV_DATA_DIR=${_nbv_root}")
endif()
