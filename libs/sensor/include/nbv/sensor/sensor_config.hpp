#pragma once
// How a depth sensor's frames become the clouds the map integrates (the `sensor:` section): what a
// pixel with no return contributes, and the self-filter that keeps the robot's own links out of
// the map. Read by every front end: the simulated camera (nbv::sensor_sim, nbv::simulation) turns
// no-return pixels into rays; the exploration loop applies the self-filter to every captured
// cloud, so the ROS node gets the same filter through the Explorer.

#include <string>

#include "nbv/core/config.hpp"

namespace nbv::sensor {

struct SensorConfig {
  /// A pixel with no return (its surface beyond max range, or nothing there at all):
  /// "ignore" (default) adds nothing; "clear_to_max_range" adds the pixel's ray, ended at depth
  /// max_range_m, to PointCloud::no_return_W, so the map frees the voxels along it. The default is
  /// ignore because on a real sensor black, specular and too-near surfaces also return nothing,
  /// and clearing along those rays would erase real obstacles; clear_to_max_range is for simulated
  /// or otherwise trusted sensors.
  std::string no_return = "ignore";
  /// Drop every point inside the robot's padded collision shapes at the joint state of the frame
  /// before it is integrated (what robot_self_filter does for ROS users): the arm seeing itself
  /// is never mapped as an obstacle and never blocks its own plans.
  bool self_filter = true;
  /// Padding of the collision shapes for the self-filter, m (CollisionShape::padded): covers the
  /// shapes' fit to the links, depth noise and the joint state's latency on a real robot. The
  /// default, 0.04 m, is at least half a 40 mm voxel's diagonal (0.035 m): every point of a voxel
  /// whose centre lies inside a link is then filtered, so no such voxel is ever occupied.
  double self_filter_padding_m = 0.04;

  bool clearsNoReturn() const { return no_return == "clear_to_max_range"; }
  /// Throws InputError "<where>: <key>: ..." for the first value its declaration rejects.
  void validate(const std::string& where) const;
};

/// The `sensor:` section, one line per field (nbv/core/config.hpp).
template <class V>
void declare(V& v, SensorConfig& c) {
  using config::Check;
  v("no_return", c.no_return,
    "a pixel with no return: ignore, or clear_to_max_range (free the voxels along its ray to max_range_m; "
    "only for trusted sensors: black, specular and too-near surfaces return nothing too)",
    Check::oneOf({"ignore", "clear_to_max_range"}));
  v("self_filter", c.self_filter,
    "drop the points inside the robot's padded collision shapes at the frame's joint state before integration");
  v("self_filter_padding_m", c.self_filter_padding_m, "padding of the collision shapes for the self-filter, m",
    Check::range(0, 0.5));
}
/// Errors in a file name the key path ("sensor.no_return").
constexpr config::ErrorStyle errorStyle(const SensorConfig*) { return config::ErrorStyle::KeyPath; }

}  // namespace nbv::sensor
