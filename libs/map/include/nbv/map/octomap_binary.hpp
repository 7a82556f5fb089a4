#pragma once
// The map as an octomap_msgs/Octomap message carries it, with no OctoMap or ROS type: the ROS 1
// node (ros/nbv_explorer) and the ROS 2 node (ros2/node) publish and save the map with it.

#include <cstdint>
#include <string>
#include <vector>

#include "nbv/map/occupancy_map.hpp"

namespace nbv::map {

/// The payload of an octomap_msgs/Octomap message, as octomap_msgs' binaryMapToMsg fills it: the
/// tree's max-likelihood binary stream (OcTree::writeBinaryData), its type id ("OcTree") and
/// resolution.
struct OctomapBinary {
  std::string id;
  double resolution = 0;
  std::vector<std::uint8_t> data;
};

/// `map` as that payload. @throws RunError when OctoMap cannot read the map's .bt back or
/// serialise it, IoError when the temporary .bt cannot be written
OctomapBinary octomapBinary(const OccupancyMap& map);

}  // namespace nbv::map
