// The engine's two windows on the world (nbv/exploration/interfaces.hpp) over ROS 2 topics, as
// the ROS 1 node's RosCamera and RosArm are over ROS 1 (docs/ROS2.md):
//   Ros2Camera: sensor_msgs/PointCloud2 in any frame (or a depth Image with its CameraInfo),
//               placed in the world by tf at its stamp;
//   Ros2Arm:    trajectory_msgs/JointTrajectory on the controller's command topic, followed on
//               sensor_msgs/JointState.
// Both block only on the caller's (the loop's) thread; the callbacks run on Subscriptions' thread.
#pragma once

#include <tf2/buffer_core.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <string>

#include "nbv/exploration/interfaces.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/ros2/action.hpp"
#include "nbv/ros2/endpoints.hpp"
#include "nbv/ros2/follow_joint_trajectory.hpp"
#include "nbv/ros2/messages.hpp"
#include "nbv/trajectory/path_following.hpp"
#include "nbv/trajectory/time_parameterisation.hpp"

namespace nbv::ros2 {

// /tf and /tf_static, buffered (tf2's BufferCore: ROS's own transform cache, middleware-free).
class TfBuffer {
 public:
  explicit TfBuffer(Subscriptions& subs, const std::vector<TopicSpec>& topics);
  // T_target_source at `stamp` (0: the latest); nullopt with `error` when tf cannot give it.
  std::optional<Isometry3> lookup(const std::string& target, const std::string& source, double stamp,
                                  std::string* error = nullptr) const;
  // Waits up to timeout_s for lookup() to succeed.
  std::optional<Isometry3> waitFor(const std::string& target, const std::string& source, double stamp,
                                   double timeout_s, std::string* error = nullptr) const;

 private:
  void add(const tf2_msgs_msg_dds__TFMessage_& msg, bool is_static);
  mutable std::mutex mutex_;
  tf2::BufferCore core_;
};

struct CameraParams {
  std::string world_frame = "world";
  double tf_timeout_s = 0.5;     // a cloud whose transform has not come after this is dropped
  double cloud_timeout_s = 3.0;  // capture() gives up (no frame) after this
  // Frames from /depth/image (16UC1 or 32FC1) with /depth/camera_info instead of /cloud (the ROS 1
  // node's ~depth_image).
  bool depth_image = false;
  // > 0: a depth image's no-return pixels become rays ended at this depth (the config's
  // sensor.no_return: clear_to_max_range, with the camera's max range).
  double no_return_depth_m = 0;
};

struct CameraCounts {
  std::size_t received = 0, integrated = 0, dropped_no_tf = 0, dropped_no_finite_point = 0, dropped_bad = 0;
  std::string last_problem;  // why the last cloud was not used, empty when it was
};

class Ros2Camera : public exploration::CameraInterface {
 public:
  Ros2Camera(Subscriptions& subs, const std::vector<TopicSpec>& topics, const TfBuffer& tf, CameraParams params);
  // The first usable cloud stamped at or after the call, in the world frame with its ray origin
  // (the cloud frame's origin); nullopt after cloud_timeout_s, the reason in counts().
  std::optional<PointCloud> capture() override;
  CameraCounts counts() const;

 private:
  void drop(std::size_t CameraCounts::*counter, const std::string& why);
  CameraParams p_;
  const TfBuffer& tf_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  // One frame as it came: a cloud, or a depth image with the CameraInfo current at its arrival.
  struct Pending {
    double stamp;
    std::string frame_id;
    std::shared_ptr<const CloudFrame> cloud;
    std::shared_ptr<const DepthFrame> image;
    std::optional<sensor::CameraInfoView> info;
    double arrived;
  };
  void push(Pending frame);
  std::optional<PointCloud> toWorld(const Pending& frame, const Isometry3& T_W_P);
  std::optional<sensor::CameraInfoView> latest_info_;
  std::deque<Pending> pending_;
  CameraCounts counts_;
};

struct ArmParams {
  trajectory::FollowLimits follow;  // arrival, stall and joint_states timeouts
  double velocity_scale = 0.5, acceleration_scale = 0.5;
  // Empty: trajectories on the controller's command topic. Else the controller's
  // FollowJointTrajectory action (/<controller>/follow_joint_trajectory): each path is a goal, a
  // rejected or aborted goal is an arm fault named with the controller's error, a stop cancels it.
  std::string trajectory_action;
};

class Ros2Arm : public exploration::ArmInterface {
 public:
  Ros2Arm(Participant& participant, Subscriptions& subs, const std::vector<TopicSpec>& topics, ArmParams params);
  // The robot whose joints and limits are used; set before the first motion. InputError naming
  // the robot file when a joint has no acceleration limit.
  void setRobot(const robot::RobotModel* robot, const std::string& robot_file);
  VectorX joints() const override;
  // Sends the path time-parameterised within the scaled limits and follows it on joint_states
  // (at_waypoint(i) as the arm passes waypoint i); stale joint_states or no progress for
  // stall_timeout_s stop the arm (an empty trajectory) and return completed = false, named.
  exploration::ExecutionResult followPath(const std::vector<VectorX>& path,
                                          const std::function<void(std::size_t)>& at_waypoint) override;
  bool waitForJointStates(double timeout_s) const;
  // Stops a motion in progress (an empty trajectory) and every later one until clearAbort(): a
  // canceled goal's arm stops at once. Any thread.
  void abort() { aborted_ = true; }
  void clearAbort() { aborted_ = false; }
  // The trajectory followPath() sends for `path`, within the scaled limits (next_best_view's
  // planned path). RunError before setRobot().
  trajectory::Trajectory timed(const std::vector<VectorX>& path) const;

 private:
  void onJointStates(const sensor_msgs_msg_dds__JointState_& msg);
  void stop();
  // The FollowJointTrajectory goal of `traj`, accepted; else why not.
  std::string sendGoal(const trajectory::Trajectory& traj);
  ArmParams p_;
  const robot::RobotModel* robot_ = nullptr;
  trajectory::JointLimits limits_;
  Writer command_;
  std::unique_ptr<ActionClient<FollowJointTrajectoryAction>> fjt_;
  std::optional<GoalId> fjt_goal_;  // the goal in progress (the loop's thread only)
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  std::vector<std::string> last_names_;
  std::vector<double> last_positions_;
  double last_arrival_ = 0;
  std::atomic<bool> aborted_{false};
};

}  // namespace nbv::ros2
