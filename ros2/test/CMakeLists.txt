# Wire compatibility (docs/ROS2.md): Cyclone's generated types against rosidl's introspection data,
# member by member and byte by byte. Fast (about a second); label ros2.
get_target_property(_gen nbv_ros2_interfaces NBV_ROS2_GENERATED_DIR)
nbv_add_test(test_ros2_wire SOURCES test_wire.cpp cdr.cpp DEPS nbv_ros2_interfaces LABELS ros2)
target_include_directories(test_ros2_wire PRIVATE ${_gen})
# The node's topics seen through Cyclone's discovery over loopback (a private domain, ~1 s).
nbv_add_test(test_ros2_discovery SOURCES test_discovery.cpp DEPS nbv_ros2_graph LABELS ros2)
