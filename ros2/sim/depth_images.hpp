// nbv_ros2_sim's depth camera (--depth-images): each frame also as sensor_msgs/Image on
// /depth/image with its CameraInfo on /depth/camera_info (sensor-data QoS), rendered as the ROS 1
// simulator renders them (nbv/sensor_sim/depth_image_frame.hpp).
#pragma once

#include <string>

#include "nbv/core/point_cloud.hpp"
#include "nbv/ros2/endpoints.hpp"
#include "nbv/sensor/camera.hpp"

namespace nbv::ros2 {

class DepthImagePublisher {
 public:
  // encoding: 16UC1 or 32FC1 (InputError naming --depth-images otherwise).
  DepthImagePublisher(Participant& participant, std::string encoding, std::string camera_frame);
  // The frame whose points are cloud_W, seen from T_C_W with the intrinsics `in`, stamped `stamp`:
  // CameraInfo first, so a node that takes the latest CameraInfo has it for the image.
  void publish(const PointCloud& cloud_W, const Isometry3& T_C_W, const sensor::CameraIntrinsics& in, double stamp);

 private:
  std::string encoding_, frame_;
  Writer image_, info_;
};

}  // namespace nbv::ros2
