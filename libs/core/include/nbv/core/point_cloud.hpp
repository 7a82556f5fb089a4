#pragma once
// A depth measurement as the map consumes it: points in the world frame plus the sensor origin
// from which every ray was cast (OctoMap's insertPointCloud contract).

#include <string>
#include <vector>

#include "nbv/core/types.hpp"

namespace nbv {

/// Points measured in one scan, in the world frame, with the optical centre they were seen from.
struct PointCloud {
  Vec3 origin_W = Vec3::Zero();
  std::vector<Vec3f> points_W;
  /// End points of rays that returned nothing (no surface within the sensor's range), placed at
  /// the sensor's maximum range along the pixel's ray, in the world frame. The map frees the
  /// voxels along each ray (clipped to the filter volume) and updates no end point.
  std::vector<Vec3f> no_return_W;

  std::size_t size() const { return points_W.size(); }
  bool empty() const { return points_W.empty(); }
};

/// Writes points as a binary little-endian PLY (x y z float). Throws InputError naming the path
/// when the file cannot be written.
void writePlyPoints(const std::string& path, const std::vector<Vec3f>& points);

/// Reads the vertices of a PLY written by writePlyPoints (or any float x/y/z vertex PLY, ASCII or
/// binary little endian). Throws InputError naming the path and the problem.
std::vector<Vec3f> readPlyPoints(const std::string& path);

}  // namespace nbv
