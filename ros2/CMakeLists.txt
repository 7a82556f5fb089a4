# The ROS 2 front end (issue 28, docs/ROS2.md): the engine on a Humble or Jazzy graph over Cyclone
# DDS directly, with no rclcpp, rcl or rmw (Debian 12 has none). What makes a DDS participant a
# ROS 2 node is the wire: ROS 2's type names and layouts, topic names and QoS. The types are
# generated here, at build time, from the upstream interface definitions (interfaces/), by the
# same tools a ROS 2 build uses: rosidl, ROS 2's DDS IDL naming, and Cyclone's idlc.
enable_language(C)
find_package(CycloneDDS REQUIRED)
# rosidl's C runtime and introspection headers by path: their ament CMake configs run ament's
# Python on whichever python3 is first on PATH, and all that is needed is a library and headers.
find_library(NBV_ROSIDL_RUNTIME_C rosidl_runtime_c REQUIRED)
find_library(NBV_RCUTILS rcutils REQUIRED)
find_library(NBV_ROSIDL_INTROSPECTION_C rosidl_typesupport_introspection_c REQUIRED)
set(_rosidl_includes)
foreach(_header rosidl_runtime_c/message_type_support_struct.h rosidl_typesupport_interface/macros.h
                rosidl_typesupport_introspection_c/message_introspection.h rcutils/allocator.h)
  get_filename_component(_part ${_header} DIRECTORY)
  find_path(NBV_${_part}_INCLUDE_DIR ${_header} PATH_SUFFIXES ${_part} REQUIRED)
  list(APPEND _rosidl_includes ${NBV_${_part}_INCLUDE_DIR})
endforeach()
find_program(NBV_IDLC idlc REQUIRED)
find_program(NBV_ROSIDL rosidl REQUIRED)

# Every package: the vendored upstream ones and the project's own (the ROS 1 node's .action and
# .srv files, which are valid ROS 2 definitions as they stand: one declaration for both nodes).
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(_packages)
set(_definitions)
file(GLOB _pkg_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/interfaces/*)
list(APPEND _pkg_dirs ${PROJECT_SOURCE_DIR}/ros/nbv_explorer)
foreach(_dir ${_pkg_dirs})
  if(IS_DIRECTORY ${_dir})
    get_filename_component(_pkg ${_dir} NAME)
    list(APPEND _packages ${_pkg}=${_dir})
    file(GLOB _files ${_dir}/msg/*.msg ${_dir}/srv/*.srv ${_dir}/action/*.action)
    list(APPEND _definitions ${_files})
  endif()
endforeach()
set(_generate ${CMAKE_COMMAND} -E env NBV_ROSIDL=${NBV_ROSIDL} NBV_IDLC=${NBV_IDLC}
    /usr/bin/python3 -W ignore::UserWarning ${CMAKE_CURRENT_SOURCE_DIR}/interfaces/generate.py)
execute_process(COMMAND ${_generate} --list ${_gen} ${_packages}
                OUTPUT_VARIABLE _sources RESULT_VARIABLE _rc ERROR_VARIABLE _err)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "ros2/interfaces/generate.py --list failed: ${_err}")
endif()
string(REPLACE "\n" ";" _sources "${_sources}")
list(FILTER _sources EXCLUDE REGEX "^$")
file(GLOB_RECURSE _generator_files ${CMAKE_CURRENT_SOURCE_DIR}/third_party/rosidl_generator_dds_idl/*)
add_custom_command(OUTPUT ${_sources}
  COMMAND ${_generate} ${_gen} ${_packages}
  DEPENDS ${_definitions} ${CMAKE_CURRENT_SOURCE_DIR}/interfaces/generate.py ${_generator_files}
  COMMENT "ROS 2 interfaces: rosidl translate, DDS IDL, idlc, rosidl C + introspection"
  VERBATIM)

# Both descriptions of every type in one library: Cyclone's (dds/) and rosidl's (c/,
# introspection_c/). Generated C is not ours to warn about.
add_library(nbv_ros2_interfaces STATIC ${_sources})
target_include_directories(nbv_ros2_interfaces PUBLIC ${_gen}/dds ${_gen}/c ${_gen}/introspection_c ${_gen}/rpc)
target_include_directories(nbv_ros2_interfaces SYSTEM PUBLIC ${_rosidl_includes})
target_link_libraries(nbv_ros2_interfaces PUBLIC CycloneDDS::ddsc ${NBV_ROSIDL_INTROSPECTION_C}
  ${NBV_ROSIDL_RUNTIME_C} ${NBV_RCUTILS})
# The generated introspection code marks its symbols for export from a shared library; linked
# statically they need no dllexport/visibility attribute.
target_compile_options(nbv_ros2_interfaces PRIVATE -w)
set_property(TARGET nbv_ros2_interfaces PROPERTY NBV_ROS2_GENERATED_DIR ${_gen})

# ROS 2's graph conventions on Cyclone: domain, names, QoS, and the node's topics.
add_library(nbv_ros2_graph STATIC dds/src/graph.cpp dds/src/explorer_topics.cpp)
target_include_directories(nbv_ros2_graph PUBLIC dds/include)
target_link_libraries(nbv_ros2_graph PUBLIC nbv_ros2_interfaces)
nbv_set_warnings(nbv_ros2_graph)

# The node and the simulator over that layer (docs/ROS2.md). tf2's BufferCore is ROS's transform
# cache and needs no middleware (its API takes ROS 1's geometry_msgs structs, header-only).
find_package(CLI11 REQUIRED)
find_package(octomap REQUIRED)  # the end-to-end test reads the published map back with OctoMap
find_library(NBV_TF2 tf2 REQUIRED)
find_library(NBV_ROSTIME rostime REQUIRED)
find_path(NBV_TF2_INCLUDE_DIR tf2/buffer_core.h REQUIRED)
# The depth image conversion is nbv::sensor's, shared with the ROS 1 node.
add_library(nbv_ros2_node_io STATIC node/src/messages.cpp node/src/endpoints.cpp node/src/action.cpp node/src/ros_arguments.cpp)
target_include_directories(nbv_ros2_node_io PUBLIC node/include)
find_package(yaml-cpp REQUIRED)
target_link_libraries(nbv_ros2_node_io PUBLIC nbv_ros2_graph nbv::map nbv::sensor nbv::trajectory PRIVATE yaml-cpp)
nbv_set_warnings(nbv_ros2_node_io)

# nbv_ros2 links the engine and nothing of the simulator, as the ROS 1 node does.
add_executable(nbv_ros2 node/src/node_main.cpp node/src/ros2_interfaces.cpp node/src/explore_action.cpp node/src/cli_parameters.cpp)
target_include_directories(nbv_ros2 SYSTEM PRIVATE ${NBV_TF2_INCLUDE_DIR})
target_link_libraries(nbv_ros2 PRIVATE nbv_ros2_node_io nbv::exploration nbv::io CLI11::CLI11 yaml-cpp ${NBV_TF2}
                      ${NBV_ROSTIME})
nbv_set_warnings(nbv_ros2)

# The controller's interpolation is nbv::trajectory's TrajectoryPlayer and the depth images are
# nbv::sensor_sim's renderDepthImage, both shared with the ROS 1 simulator.
add_executable(nbv_ros2_sim sim/sim_main.cpp sim/depth_images.cpp)
target_link_libraries(nbv_ros2_sim PRIVATE nbv_ros2_node_io nbv::simulation CLI11::CLI11)
nbv_set_warnings(nbv_ros2_sim)

if(NBV_BUILD_TESTS)
  add_subdirectory(test)
endif()
