#pragma once
// The simulator's side of the loop's interfaces: an arm that moves exactly where it is told and a
// depth camera rendering the ground-truth scene from the arm's current camera pose. The
// ground-truth collision judge rides along the arm and checks every state it passes through.

#include <optional>
#include <string>
#include <vector>

#include "nbv/exploration/interfaces.hpp"
#include "nbv/judge/collision_judge.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/sensor_sim/depth_renderer.hpp"

namespace nbv::simulation {

/// A collision the judge found while the arm moved.
struct CollisionEvent {
  VectorX joints;
  std::string link;    ///< arm link that touched the scene
  std::string object;  ///< scene mesh it touched
  std::size_t path_index = 0;  ///< waypoint of the path being followed
};

/// An ideal position-controlled arm. Every state it passes through is checked against the true
/// scene by the judge (when given); collisions are counted, not prevented, so a run that collides
/// still finishes and reports them.
class SimulatedArm : public exploration::ArmInterface {
 public:
  SimulatedArm(const robot::RobotModel& robot, VectorX start_joints, const judge::CollisionJudge* judge);
  VectorX joints() const override { return q_; }
  exploration::ExecutionResult followPath(const std::vector<VectorX>& path,
                                          const std::function<void(std::size_t)>& at_waypoint) override;
  const std::vector<CollisionEvent>& collisions() const { return collisions_; }
  std::size_t statesChecked() const { return states_checked_; }

 private:
  const robot::RobotModel& robot_;
  VectorX q_;
  const judge::CollisionJudge* judge_;
  std::vector<CollisionEvent> collisions_;
  std::size_t states_checked_ = 0;
};

/// Renders the scene from the arm's current camera pose; noise drawn from its own seeded stream.
/// With render_arm (the default) the robot's own links at the arm's current joints are rendered
/// too (ArmGeometry), as a real camera sees them looking down past the forearm or near the base.
class SimulatedCamera : public exploration::CameraInterface {
 public:
  SimulatedCamera(const sensor_sim::DepthRenderer& renderer, const robot::RobotModel& robot,
                  const exploration::ArmInterface& arm, std::uint64_t seed, bool render_arm = true);
  std::optional<PointCloud> capture() override;
  std::size_t framesCaptured() const { return frames_; }
  /// Pixels of the last frame whose first surface was the arm.
  std::size_t lastArmPixels() const { return last_arm_pixels_; }
  /// Continues the noise streams after `frames` frames (a resumed run: frame k's noise depends
  /// only on the seed and k, so the resumed camera draws what the uninterrupted one would have).
  void resumeAfter(std::size_t frames) { frames_ = frames; }

 private:
  const sensor_sim::DepthRenderer& renderer_;
  const robot::RobotModel& robot_;
  const exploration::ArmInterface& arm_;
  Rng rng_;
  bool render_arm_;
  std::size_t frames_ = 0;
  std::size_t last_arm_pixels_ = 0;
};

}  // namespace nbv::simulation
