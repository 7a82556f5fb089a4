# nbv_explorer: the engine over ROS 1 (docs/ROS.md). Links the engine (io + exploration) and the
# URDF mesh loader (robot_meshes: a real arm's description has collision meshes), and nothing of
# the simulator: no judge, no Embree, no FCL (ctest nbv_explorer_links_engine_only). Built inside the project's tree (ros/CMakeLists.txt,
# NBV_BUILD_ROS=ON), or in a catkin workspace against an installed engine (find_package(nbv);
# docs/ROS.md "Install", ctest ros_catkin_workspace).
cmake_minimum_required(VERSION 3.16...3.22)
project(nbv_explorer LANGUAGES CXX)

if(NOT TARGET nbv::io)
  find_package(nbv 0.1 REQUIRED COMPONENTS robot_meshes)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  if(NOT DEFINED CATKIN_ENABLE_TESTING)
    set(CATKIN_ENABLE_TESTING OFF CACHE BOOL "catkin's own test targets (nbv uses ctest)")
  endif()
endif()

set(_nbv_ros_deps roscpp actionlib actionlib_msgs std_msgs std_srvs geometry_msgs sensor_msgs trajectory_msgs
    visualization_msgs nav_msgs tf2 tf2_ros tf2_eigen message_filters octomap_msgs control_msgs)
find_package(catkin REQUIRED COMPONENTS message_generation ${_nbv_ros_deps})
find_package(octomap REQUIRED)  # the tests read the published map back with OctoMap
find_package(yaml-cpp REQUIRED)

# A sourced workspace exports NBV_DATA_DIR, the engine's data the launch files' defaults name.
set(NBV_DATA ${nbv_DATA_DIR})
catkin_add_env_hooks(50.nbv_data SHELLS sh DIRECTORY ${nbv_CATKIN_HOOKS_DIR})

add_action_files(FILES Explore.action)
add_service_files(FILES Capture.srv NextBestView.srv SaveMap.srv)
generate_messages(DEPENDENCIES actionlib_msgs std_msgs geometry_msgs trajectory_msgs)
catkin_package(CATKIN_DEPENDS message_runtime ${_nbv_ros_deps})

# The node's parts as a library, so the conversions' unit test links what the node runs.
add_library(nbv_explorer_ros STATIC src/conversions.cpp src/ros_interfaces.cpp src/explorer_node.cpp)
target_include_directories(nbv_explorer_ros PUBLIC src ${catkin_INCLUDE_DIRS})
# The map message's payload is nbv::map's octomapBinary: OctoMap stays private to the map.
target_link_libraries(nbv_explorer_ros PUBLIC nbv::io nbv::exploration nbv::trajectory ${catkin_LIBRARIES} yaml-cpp)
add_dependencies(nbv_explorer_ros ${PROJECT_NAME}_generate_messages_cpp)
# The vendored message packages' generators (ros/CMakeLists.txt), when they are the ones built.
foreach(_msgs octomap_msgs control_msgs)
  if(TARGET ${_msgs}_generate_messages_cpp)
    add_dependencies(nbv_explorer_ros ${_msgs}_generate_messages_cpp)
  endif()
endforeach()
if(COMMAND nbv_set_warnings)
  nbv_set_warnings(nbv_explorer_ros)
endif()
# ROS headers trip the project's -Wshadow/-Wpedantic; they are not ours to fix.
target_compile_options(nbv_explorer_ros PRIVATE -Wno-shadow -Wno-pedantic -Wno-unused-parameter)

add_executable(nbv_explorer_node src/node_main.cpp)
set_target_properties(nbv_explorer_node PROPERTIES OUTPUT_NAME nbv_explorer
                      RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
target_compile_definitions(nbv_explorer_node PRIVATE NBV_EXPLORER_VERSION="${nbv_explorer_VERSION}")
target_link_libraries(nbv_explorer_node PRIVATE nbv_explorer_ros nbv::robot_meshes)
install(TARGETS nbv_explorer_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(NBV_BUILD_TESTS)
  add_subdirectory(test)
endif()
