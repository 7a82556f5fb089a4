#include "ros2_interfaces.hpp"

#include <geometry_msgs/TransformStamped.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <thread>

#include "nbv/core/error.hpp"
#include "nbv/trajectory/path_following.hpp"

namespace nbv::ros2 {

namespace {

ros::Time rosTime(double s) {
  if (s <= 0) return ros::Time(0);
  const double whole = std::floor(s);
  return ros::Time(static_cast<std::uint32_t>(whole), static_cast<std::uint32_t>(std::round((s - whole) * 1e9)) % 1000000000u);
}

std::string stampText(double t) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f", t);
  return buf;
}

void sleepMs(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

}  // namespace

TfBuffer::TfBuffer(Subscriptions& subs, const std::vector<TopicSpec>& topics) {
  subs.add<tf2_msgs_msg_dds__TFMessage_>(topicSpec(topics, "/tf"),
                                         [this](const tf2_msgs_msg_dds__TFMessage_& m) { add(m, false); });
  subs.add<tf2_msgs_msg_dds__TFMessage_>(topicSpec(topics, "/tf_static"),
                                         [this](const tf2_msgs_msg_dds__TFMessage_& m) { add(m, true); });
}

void TfBuffer::add(const tf2_msgs_msg_dds__TFMessage_& msg, bool is_static) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const StampedTransform& t : fromTfMessage(msg)) {
    geometry_msgs::TransformStamped ts;
    ts.header.frame_id = t.parent;
    ts.header.stamp = rosTime(t.stamp);
    ts.child_frame_id = t.child;
    const Eigen::Quaterniond r(t.T_parent_child.rotation());
    ts.transform.translation.x = t.T_parent_child.translation().x();
    ts.transform.translation.y = t.T_parent_child.translation().y();
    ts.transform.translation.z = t.T_parent_child.translation().z();
    ts.transform.rotation.x = r.x();
    ts.transform.rotation.y = r.y();
    ts.transform.rotation.z = r.z();
    ts.transform.rotation.w = r.w();
    core_.setTransform(ts, is_static ? "/tf_static" : "/tf", is_static);
  }
}

std::optional<Isometry3> TfBuffer::lookup(const std::string& target, const std::string& source, double stamp,
                                          std::string* error) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!core_.canTransform(target, source, rosTime(stamp), error)) return std::nullopt;
  const geometry_msgs::TransformStamped ts = core_.lookupTransform(target, source, rosTime(stamp));
  Isometry3 T = Isometry3::Identity();
  T.translation() = Vec3(ts.transform.translation.x, ts.transform.translation.y, ts.transform.translation.z);
  T.linear() = Eigen::Quaterniond(ts.transform.rotation.w, ts.transform.rotation.x, ts.transform.rotation.y,
                                  ts.transform.rotation.z).normalized().toRotationMatrix();
  return T;
}

std::optional<Isometry3> TfBuffer::waitFor(const std::string& target, const std::string& source, double stamp,
                                           double timeout_s, std::string* error) const {
  const double end = now() + timeout_s;
  for (;;) {
    if (auto T = lookup(target, source, stamp, error)) return T;
    if (now() > end) return std::nullopt;
    sleepMs(5);
  }
}

Ros2Camera::Ros2Camera(Subscriptions& subs, const std::vector<TopicSpec>& topics, const TfBuffer& tf,
                       CameraParams params)
    : p_(std::move(params)), tf_(tf) {
  if (p_.depth_image) {
    subs.add<sensor_msgs_msg_dds__CameraInfo_>(topicSpec(topics, "/depth/camera_info"),
                                               [this](const sensor_msgs_msg_dds__CameraInfo_& m) {
                                                 std::lock_guard<std::mutex> lock(mutex_);
                                                 latest_info_ = toCameraInfo(m);
                                               });
    subs.add<sensor_msgs_msg_dds__Image_>(topicSpec(topics, "/depth/image"), [this](const sensor_msgs_msg_dds__Image_& m) {
      std::shared_ptr<const DepthFrame> image = toDepthFrame(m);
      push({image->stamp, image->view.frame_id, nullptr, image, std::nullopt, now()});
    });
  } else {
    subs.add<sensor_msgs_msg_dds__PointCloud2_>(topicSpec(topics, "/cloud"), [this](const sensor_msgs_msg_dds__PointCloud2_& m) {
      auto cloud = std::make_shared<const CloudFrame>(toCloudFrame(m));
      push({cloud->stamp, cloud->frame_id, cloud, nullptr, std::nullopt, now()});
    });
  }
}

void Ros2Camera::push(Pending frame) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++counts_.received;
  if (frame.image) frame.info = latest_info_;
  pending_.push_back(std::move(frame));
  while (pending_.size() > 20) pending_.pop_front();
  cv_.notify_all();
}

std::optional<PointCloud> Ros2Camera::toWorld(const Pending& f, const Isometry3& T_W_P) {
  // Called with mutex_ held.
  std::size_t non_finite = 0;
  PointCloud cloud;
  if (f.image) {
    if (!f.info) {
      drop(&CameraCounts::dropped_bad, "no CameraInfo on /depth/camera_info before the depth image at " +
                                           stampText(f.stamp));
      return std::nullopt;
    }
    // A depth image is in its optical frame: the rays start at its origin.
    cloud = sensor::depthImageToWorldCloud(f.image->view, *f.info, T_W_P, p_.no_return_depth_m, &non_finite);
  } else {
    cloud = toWorldCloud(*f.cloud, T_W_P, T_W_P.translation(), &non_finite);
  }
  if (!cloud.hasRays() && non_finite > 0) {
    drop(&CameraCounts::dropped_no_finite_point,
         std::string(f.image ? "the depth image" : "the cloud") + " at " + stampText(f.stamp) +
             " has no finite point (" + std::to_string(non_finite) +
             (f.image ? " pixels with no return)" : " NaN or infinite)"));
    return std::nullopt;
  }
  return cloud;
}

CameraCounts Ros2Camera::counts() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counts_;
}

void Ros2Camera::drop(std::size_t CameraCounts::*counter, const std::string& why) {
  // Called with mutex_ held.
  ++(counts_.*counter);
  counts_.last_problem = why;
  std::cerr << "nbv_ros2: cloud dropped: " << why << "\n";
}

std::optional<PointCloud> Ros2Camera::capture() {
  const double asked = now();
  const double end = asked + p_.cloud_timeout_s;
  std::unique_lock<std::mutex> lock(mutex_);
  while (now() < end) {
    // Oldest first: a cloud from before the call was taken elsewhere and is passed over; one
    // whose transform has not come within tf_timeout_s of its arrival is dropped, named.
    while (!pending_.empty()) {
      Pending& f = pending_.front();
      if (f.stamp < asked) {
        pending_.pop_front();
        continue;
      }
      std::string err;
      const std::optional<Isometry3> T_W_P = tf_.lookup(p_.world_frame, f.frame_id, f.stamp, &err);
      if (!T_W_P) {
        if (now() - f.arrived <= p_.tf_timeout_s) break;  // its transform may still come
        drop(&CameraCounts::dropped_no_tf, "no transform from '" + f.frame_id + "' to '" + p_.world_frame +
                                               "' at " + stampText(f.stamp) + " within tf_timeout " +
                                               std::to_string(p_.tf_timeout_s) + " s" + (err.empty() ? "" : ": " + err));
        pending_.pop_front();
        continue;
      }
      const Pending frame = std::move(f);
      pending_.pop_front();
      try {
        std::optional<PointCloud> cloud = toWorld(frame, *T_W_P);
        if (!cloud) continue;
        ++counts_.integrated;
        counts_.last_problem.clear();
        return cloud;
      } catch (const InputError& e) {
        drop(&CameraCounts::dropped_bad, e.what());
      }
    }
    cv_.wait_for(lock, std::chrono::milliseconds(10));
  }
  if (counts_.last_problem.empty())
    counts_.last_problem = counts_.received == 0 ? "no frame on " + std::string(p_.depth_image ? "/depth/image" : "/cloud") +
                                                       " within cloud_timeout " +
                                                       std::to_string(p_.cloud_timeout_s) + " s"
                                                 : "no cloud stamped after the request within cloud_timeout " +
                                                       std::to_string(p_.cloud_timeout_s) + " s";
  return std::nullopt;
}

Ros2Arm::Ros2Arm(Participant& participant, Subscriptions& subs, const std::vector<TopicSpec>& topics, ArmParams params)
    : p_(params), command_(participant, topicSpec(topics, "/arm_controller/joint_trajectory")) {
  if (!p_.trajectory_action.empty())
    fjt_ = std::make_unique<ActionClient<FollowJointTrajectoryAction>>(participant, p_.trajectory_action);
  subs.add<sensor_msgs_msg_dds__JointState_>(topicSpec(topics, "/joint_states"),
                                             [this](const sensor_msgs_msg_dds__JointState_& m) { onJointStates(m); });
}

void Ros2Arm::setRobot(const robot::RobotModel* robot, const std::string& robot_file) {
  robot_ = robot;
  const auto& names = robot->jointNames();
  const VectorX& acc = robot->accelerationLimits();
  for (Eigen::Index j = 0; j < acc.size(); ++j)
    if (!std::isfinite(acc(j)))
      throw InputError(robot_file, "joint_limits." + names[static_cast<std::size_t>(j)] + ".acceleration",
                       "missing: a URDF has no acceleration limits, and trajectories need one per joint");
  limits_ = {p_.velocity_scale * robot->velocityLimits(), p_.acceleration_scale * acc};
}

void Ros2Arm::onJointStates(const sensor_msgs_msg_dds__JointState_& msg) {
  if (msg.name_._length != msg.position_._length) return;
  std::lock_guard<std::mutex> lock(mutex_);
  last_names_.clear();
  for (std::uint32_t i = 0; i < msg.name_._length; ++i) last_names_.emplace_back(msg.name_._buffer[i]);
  last_positions_.assign(msg.position_._buffer, msg.position_._buffer + msg.position_._length);
  last_arrival_ = now();
  cv_.notify_all();
}

VectorX Ros2Arm::joints() const {
  if (!robot_) throw RunError("arm: no robot model");
  std::lock_guard<std::mutex> lock(mutex_);
  if (last_names_.empty()) throw RunError("no joint_states on /joint_states yet");
  const auto& names = robot_->jointNames();
  VectorX q(static_cast<Eigen::Index>(names.size()));
  for (std::size_t j = 0; j < names.size(); ++j) {
    auto it = std::find(last_names_.begin(), last_names_.end(), names[j]);
    if (it == last_names_.end()) throw RunError("joint_states lack the arm's joint '" + names[j] + "'");
    q(static_cast<Eigen::Index>(j)) = last_positions_[static_cast<std::size_t>(it - last_names_.begin())];
  }
  return q;
}

bool Ros2Arm::waitForJointStates(double timeout_s) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return !last_names_.empty(); });
}

trajectory::Trajectory Ros2Arm::timed(const std::vector<VectorX>& path) const {
  if (!robot_) throw RunError("arm: no robot model");
  return trajectory::parameterise(path, limits_);
}

void Ros2Arm::stop() {
  // A canceled goal: joint_trajectory_controller holds position.
  if (fjt_ && fjt_goal_) {
    fjt_->cancel(*fjt_goal_);
    fjt_goal_.reset();
    return;
  }
  // An empty trajectory: the controller holds position (joint_trajectory_controller's rule).
  trajectory::Trajectory none;
  command_.write(&jointTrajectoryMessage(none, robot_->jointNames())->msg);
}

exploration::ExecutionResult Ros2Arm::followPath(const std::vector<VectorX>& path,
                                                 const std::function<void(std::size_t)>& at_waypoint) {
  exploration::ExecutionResult result;
  if (!robot_) throw RunError("arm: no robot model");
  if (path.empty()) return result;
  const trajectory::Trajectory traj = timed(path);
  const std::size_t last = path.size() - 1;
  std::size_t reached = 0;
  auto fail = [&](const std::string& why) {
    stop();
    result.completed = false;
    result.reached = reached;
    result.message = why;
    std::cerr << "nbv_ros2: motion stopped: " << why << "\n";
    return result;
  };
  if (traj.points.size() > 1 && fjt_) {
    if (std::string why = sendGoal(traj); !why.empty()) return fail(why);
  } else if (traj.points.size() > 1) {
    command_.write(&jointTrajectoryMessage(traj, robot_->jointNames())->msg);
  }
  trajectory::MeasuredArm measured;
  measured.fault = [&]() -> std::string {
    if (aborted_) return "stopped: the goal was canceled";
    if (fjt_goal_) {
      std::string why;
      fjt_->takeResult([&](const FollowJointTrajectoryAction::GetResultResponse& r) {
        const auto status = static_cast<GoalStatus>(r.response.status_);
        if (status != GoalStatus::Succeeded || r.response.result_.error_code_ != 0)
          why = "the controller ended the trajectory goal on " + p_.trajectory_action + " " + toString(status) +
                " (FollowJointTrajectory error_code " + std::to_string(r.response.result_.error_code_) + ": " +
                (r.response.result_.error_string_ ? r.response.result_.error_string_ : "") + ")";
      });
      if (!why.empty()) fjt_goal_.reset();  // ended: nothing to cancel
      return why;
    }
    return std::string();
  };
  measured.last_joints_s = [this] {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_arrival_;
  };
  measured.joints = [this] { return joints(); };
  measured.now_s = [] { return now(); };
  measured.arrived = [this] { fjt_goal_.reset(); };
  const trajectory::Following f = trajectory::followMeasured(path, p_.follow, measured, at_waypoint);
  reached = f.reached;
  if (!f.arrived) return fail(f.stopped);
  result.reached = last;
  return result;
}

}  // namespace nbv::ros2

namespace nbv::ros2 {

std::string Ros2Arm::sendGoal(const trajectory::Trajectory& traj) {
  if (!fjt_->serverReady()) return "no FollowJointTrajectory server on " + p_.trajectory_action;
  Outgoing<FollowJointTrajectoryAction::Goal> goal;
  fillJointTrajectory(goal.msg.trajectory_, goal.storage, traj, robot_->jointNames());
  goal.msg.multi_dof_trajectory_.header_.frame_id_ = goal.storage.text("");
  const GoalId id = fjt_->sendGoal(goal.msg);
  std::optional<bool> accepted;
  const double end = now() + p_.follow.stall_timeout_s;
  while (!(accepted = fjt_->accepted()) && now() < end) sleepMs(2);
  if (!accepted) return "no answer to the trajectory goal on " + p_.trajectory_action + " within stall_timeout_s";
  if (!*accepted) return "the controller rejected the trajectory goal on " + p_.trajectory_action;
  fjt_goal_ = id;
  fjt_->requestResult(id);
  return {};
}

}  // namespace nbv::ros2
