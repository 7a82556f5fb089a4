#pragma once
// A depth camera's frame (sensor_msgs/Image + CameraInfo) as the map's cloud, with no middleware
// type in the interface: the ROS 1 node (ros/nbv_explorer conversions.cpp) and the ROS 2 node
// (ros2/node messages.cpp) fill these views from their own message types and share one conversion.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "nbv/core/point_cloud.hpp"
#include "nbv/core/types.hpp"

namespace nbv::sensor {

/// The fields of a sensor_msgs/Image the conversion reads; `data` is borrowed for the call.
struct DepthImageView {
  std::string frame_id, encoding;
  std::uint32_t width = 0, height = 0, step = 0;
  bool big_endian = false;
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};

/// The fields of a sensor_msgs/CameraInfo the conversion reads (K row-major, as in the message).
struct CameraInfoView {
  std::uint32_t width = 0, height = 0, binning_x = 0, binning_y = 0, roi_width = 0, roi_height = 0;
  std::array<double, 9> K{};
};

/// A depth image as the map's cloud, with depth_image_proc's point_cloud_xyz semantics: 16UC1 in
/// millimetres with 0 = no return, 32FC1 in metres with NaN (or +-inf) = no return; a finite
/// 32FC1 depth <= 0 is no return too (a ray of length 0 or behind the camera). The pixel (u, v)
/// with depth z is ((u - cx) z / fx, (v - cy) z / fy, z) in the image's optical frame, intrinsics
/// from the CameraInfo's K, mapped into the world by T_W_O, rays from T_W_O's origin.
/// @param no_return_depth_m  > 0: every no-return pixel adds its ray's end at this depth to
///        PointCloud::no_return_W (sensor.no_return: clear_to_max_range with the camera's
///        max_range_m); 0: no-return pixels add nothing
/// @param no_return  counts the no-return pixels (may be null)
/// @throws InputError naming the frame on another encoding, a CameraInfo whose size differs from
///         the image's or whose fx, fy are not > 0, binning or a region of interest (not
///         supported), or data shorter than step x height
PointCloud depthImageToWorldCloud(const DepthImageView& image, const CameraInfoView& info, const Isometry3& T_W_O,
                                  double no_return_depth_m, std::size_t* no_return = nullptr);

}  // namespace nbv::sensor
