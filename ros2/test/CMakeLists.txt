# Wire compatibility (docs/ROS2.md): Cyclone's generated types against rosidl's introspection data,
# member by member and byte by byte. Fast (about a second); label ros2.
get_target_property(_gen nbv_ros2_interfaces NBV_ROS2_GENERATED_DIR)
nbv_add_test(test_ros2_wire SOURCES test_wire.cpp cdr.cpp DEPS nbv_ros2_interfaces LABELS ros2)
target_include_directories(test_ros2_wire PRIVATE ${_gen})
# The node's topics seen through Cyclone's discovery over loopback (a private domain, ~1 s).
nbv_add_test(test_ros2_discovery SOURCES test_discovery.cpp DEPS nbv_ros2_graph LABELS ros2)
# Both processes over DDS end to end, against the CLI's run (~90 s; loopback, private domains).
nbv_add_test(test_ros2_end_to_end SOURCES test_end_to_end.cpp DEPS nbv_ros2_node_io octomap octomath LABELS ros2)
target_compile_definitions(test_ros2_end_to_end PRIVATE NBV_ROS2_BIN="$<TARGET_FILE:nbv_ros2>"
  NBV_ROS2_SIM_BIN="$<TARGET_FILE:nbv_ros2_sim>" NBV_CLI_BIN="$<TARGET_FILE:nbv>")
add_dependencies(test_ros2_end_to_end nbv_ros2 nbv_ros2_sim nbv)
# rcl_action's goal rules and names, without DDS (fast).
nbv_add_test(test_ros2_action SOURCES test_action.cpp DEPS nbv_ros2_node_io LABELS ros2)
# ROS 2's arguments, parameter files and name resolution, without DDS (milliseconds).
nbv_add_test(test_ros2_arguments SOURCES test_ros_arguments.cpp DEPS nbv_ros2_node_io LABELS ros2)
