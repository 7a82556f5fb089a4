#pragma once
// The simulator nodes' camera-thread arm (ros/nbv_sim, ros2/sim).

#include <functional>
#include <utility>
#include <vector>

#include "nbv/exploration/interfaces.hpp"

namespace nbv::simulation {

/// An arm frozen at one configuration, for a camera that renders in a thread of its own: both
/// simulator nodes (ros/nbv_sim, ros2/sim) render from a snapshot `set` from the moving arm, never
/// from the arm their control loop is changing. followPath is a std::logic_error (it never moves).
class SnapshotArm : public exploration::ArmInterface {
 public:
  explicit SnapshotArm(VectorX q) : q_(std::move(q)) {}
  VectorX joints() const override { return q_; }
  exploration::ExecutionResult followPath(const std::vector<VectorX>& path,
                                          const std::function<void(std::size_t)>& at_waypoint) override;
  void set(const VectorX& q) { q_ = q; }

 private:
  VectorX q_;
};

}  // namespace nbv::simulation
