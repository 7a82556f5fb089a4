#pragma once
// The simulated camera's frame as a depth camera driver publishes it (sensor_msgs/Image +
// CameraInfo), with no middleware type: the ROS 1 simulator (ros/nbv_sim) and the ROS 2 one
// (ros2/sim) copy it into their own messages.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "nbv/core/point_cloud.hpp"
#include "nbv/core/types.hpp"
#include "nbv/sensor/camera.hpp"

namespace nbv::sensor_sim {

struct DepthImageFrame {
  std::string encoding;  // 16UC1 (mm, 0 = no return) or 32FC1 (m, NaN = no return)
  std::uint32_t width = 0, height = 0, step = 0;
  bool big_endian = false;  // this machine's byte order
  std::vector<std::uint8_t> data;
  // CameraInfo: plumb_bob with zero distortion, R = identity, K and P row-major.
  std::array<double, 9> K{};
  std::array<double, 12> P{};
};

/// Each point of `cloud_W` back in the pixel it was rendered for (its ray through the pixel's
/// centre), depth = its z in the camera frame (T_C_W); a pixel with no point is no return (also
/// one whose surface was nearer than min range: a real sensor's 0 too). K puts pixel centres at
/// integers (ROS's convention), the engine's intrinsics at integer + 0.5.
/// @throws std::invalid_argument for an encoding other than 16UC1 or 32FC1
DepthImageFrame renderDepthImage(const PointCloud& cloud_W, const Isometry3& T_C_W,
                                 const sensor::CameraIntrinsics& in, const std::string& encoding);

}  // namespace nbv::sensor_sim
