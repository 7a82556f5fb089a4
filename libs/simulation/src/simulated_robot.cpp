#include "nbv/simulation/simulated_robot.hpp"

#include "nbv/simulation/arm_geometry.hpp"

namespace nbv::simulation {

SimulatedArm::SimulatedArm(const robot::RobotModel& robot, VectorX start_joints,
                           const judge::CollisionJudge* judge)
    : robot_(robot), q_(std::move(start_joints)), judge_(judge) {}

exploration::ExecutionResult SimulatedArm::followPath(const std::vector<VectorX>& path,
                                                      const std::function<void(std::size_t)>& at_waypoint) {
  exploration::ExecutionResult result;
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (!robot_.withinLimits(path[i])) {
      result.completed = false;
      result.message = "waypoint outside joint limits";
      return result;
    }
    q_ = path[i];
    ++states_checked_;
    if (judge_) {
      if (auto contact = judge_->firstContact(q_)) collisions_.push_back({q_, contact->first, contact->second, i});
    }
    result.reached = i;
    if (at_waypoint) at_waypoint(i);
  }
  return result;
}

SimulatedCamera::SimulatedCamera(const sensor_sim::DepthRenderer& renderer, const robot::RobotModel& robot,
                                 const exploration::ArmInterface& arm, std::uint64_t seed, bool render_arm)
    : renderer_(renderer), robot_(robot), arm_(arm), rng_(seed), render_arm_(render_arm) {}

std::optional<PointCloud> SimulatedCamera::capture() {
  Rng frame_rng = rng_.fork(frames_++);
  const VectorX q = arm_.joints();
  std::optional<ArmGeometry> arm;
  if (render_arm_) arm.emplace(robot_, q);
  sensor_sim::Frame f = renderer_.render(robot_.cameraPose(q), frame_rng, arm ? &*arm : nullptr);
  last_arm_pixels_ = f.geometry_pixels;
  return std::move(f.cloud);
}

}  // namespace nbv::simulation
