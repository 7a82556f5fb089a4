#include <rosidl_typesupport_interface/macros.h>

#include "nbv/ros2/graph.hpp"
#include "geometry_msgs/msg/dds_/PoseArray_.h"
#include "nav_msgs/msg/dds_/Path_.h"
#include "octomap_msgs/msg/dds_/Octomap_.h"
#include "sensor_msgs/msg/dds_/CameraInfo_.h"
#include "sensor_msgs/msg/dds_/Image_.h"
#include "sensor_msgs/msg/dds_/JointState_.h"
#include "sensor_msgs/msg/dds_/PointCloud2_.h"
#include "tf2_msgs/msg/dds_/TFMessage_.h"
#include "trajectory_msgs/msg/dds_/JointTrajectory_.h"
#include "visualization_msgs/msg/dds_/MarkerArray_.h"

// rosidl's introspection handle of pkg/msg/Name and Cyclone's descriptor of the same type.
#define NBV_ROS2_MSG(pkg, name)                                                                          \
  extern "C" const rosidl_message_type_support_t* ROSIDL_TYPESUPPORT_INTERFACE__MESSAGE_SYMBOL_NAME( \
      rosidl_typesupport_introspection_c, pkg, msg, name)();
NBV_ROS2_MSG(geometry_msgs, PoseArray)
NBV_ROS2_MSG(nav_msgs, Path)
NBV_ROS2_MSG(octomap_msgs, Octomap)
NBV_ROS2_MSG(sensor_msgs, CameraInfo)
NBV_ROS2_MSG(sensor_msgs, Image)
NBV_ROS2_MSG(sensor_msgs, JointState)
NBV_ROS2_MSG(sensor_msgs, PointCloud2)
NBV_ROS2_MSG(tf2_msgs, TFMessage)
NBV_ROS2_MSG(trajectory_msgs, JointTrajectory)
NBV_ROS2_MSG(visualization_msgs, MarkerArray)
#undef NBV_ROS2_MSG
#define NBV_ROS2_TYPE(pkg, name)   \
  &pkg##_msg_dds__##name##__desc, \
      &ROSIDL_TYPESUPPORT_INTERFACE__MESSAGE_SYMBOL_NAME(rosidl_typesupport_introspection_c, pkg, msg, name)

namespace nbv::ros2 {

const std::vector<TopicSpec>& explorerTopics() {
  using D = Direction;
  using Q = QosProfile;
  // The ROS 1 node's names (docs/ROS.md) in ROS 2 form: private topics under /nbv_explorer, the
  // command topic where ros2_control's joint_trajectory_controller listens.
  static const std::vector<TopicSpec> topics = {
      {"/cloud", NBV_ROS2_TYPE(sensor_msgs, PointCloud2), Q::SensorData, D::Subscribe},
      {"/depth/image", NBV_ROS2_TYPE(sensor_msgs, Image), Q::SensorData, D::Subscribe},
      {"/depth/camera_info", NBV_ROS2_TYPE(sensor_msgs, CameraInfo), Q::SensorData, D::Subscribe},
      {"/joint_states", NBV_ROS2_TYPE(sensor_msgs, JointState), Q::SensorData, D::Subscribe},
      {"/tf", NBV_ROS2_TYPE(tf2_msgs, TFMessage), Q::Tf, D::Subscribe},
      {"/tf_static", NBV_ROS2_TYPE(tf2_msgs, TFMessage), Q::TransientLocal, D::Subscribe},
      {"/arm_controller/joint_trajectory", NBV_ROS2_TYPE(trajectory_msgs, JointTrajectory), Q::Reliable,
       D::Publish},
      {"/nbv_explorer/octomap", NBV_ROS2_TYPE(octomap_msgs, Octomap), Q::TransientLocal, D::Publish},
      {"/nbv_explorer/markers", NBV_ROS2_TYPE(visualization_msgs, MarkerArray), Q::TransientLocal, D::Publish},
      {"/nbv_explorer/candidates", NBV_ROS2_TYPE(geometry_msgs, PoseArray), Q::TransientLocal, D::Publish},
      {"/nbv_explorer/path", NBV_ROS2_TYPE(nav_msgs, Path), Q::TransientLocal, D::Publish},
  };
  return topics;
}

}  // namespace nbv::ros2
