#pragma once
// The loop's only windows on the world (DESIGN.md): a depth camera and an arm. The simulator
// implements both for the CLI and tests; the ROS node implements them over topics and tf. Neither
// exposes the ground-truth scene.

#include <functional>
#include <optional>
#include <vector>

#include "nbv/core/point_cloud.hpp"
#include "nbv/core/types.hpp"

namespace nbv::exploration {

/// A depth camera whose frames come with their world-frame sensor origin.
class CameraInterface {
 public:
  virtual ~CameraInterface() = default;
  /// One frame taken at the arm's current configuration, points in the world frame. nullopt when
  /// the sensor produced nothing usable (a real camera timing out); an empty cloud is a valid
  /// frame in which nothing was in range.
  virtual std::optional<PointCloud> capture() = 0;
};

/// Result of following a path.
struct ExecutionResult {
  bool completed = true;        ///< false: the arm stopped early (fault, abort)
  std::size_t reached = 0;      ///< index of the last waypoint reached
  std::string message;
};

/// A position-controlled arm.
class ArmInterface {
 public:
  virtual ~ArmInterface() = default;
  /// Current joint configuration (radians).
  virtual VectorX joints() const = 0;
  /// Moves through the densely interpolated joint path (first element = current configuration).
  /// After each waypoint is reached, calls at_waypoint(i) so the loop can sense on the way
  /// (paper 4.1); the arm is at path[i] during the call.
  virtual ExecutionResult followPath(const std::vector<VectorX>& path,
                                     const std::function<void(std::size_t)>& at_waypoint) = 0;
};

}  // namespace nbv::exploration
