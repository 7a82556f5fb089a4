#include "ros_interfaces.hpp"

#include <tf2_eigen/tf2_eigen.h>
#include <actionlib/client/simple_action_client.h>
#include <control_msgs/FollowJointTrajectoryAction.h>
#include <trajectory_msgs/JointTrajectory.h>

#include <cmath>
#include <thread>

#include "conversions.hpp"
#include "nbv/core/error.hpp"
#include "nbv/trajectory/path_following.hpp"

namespace nbv::ros_node {

namespace {
std::string stampText(const ros::Time& t) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f", t.toSec());
  return buf;
}
}  // namespace

RosCamera::RosCamera(ros::NodeHandle& nh, tf2_ros::Buffer& tf, CameraParams params)
    : p_(std::move(params)), tf_(tf), filter_(tf, p_.world_frame, 10, nh), image_filter_(tf, p_.world_frame, 10, nh) {
  auto failure = [this](const std_msgs::Header& h, tf2_ros::filter_failure_reasons::FilterFailureReason r) {
    onFilterFailure(h, r);
  };
  // The raw callbacks first, so a frame is registered as pending before the filter can pass it.
  if (p_.depth_image) {
    image_sub_.registerCallback([this](const sensor_msgs::ImageConstPtr& m) { onRaw(m->header); });
    image_filter_.connectInput(image_sub_);
    image_filter_.registerCallback([this](const sensor_msgs::ImageConstPtr& m) {
      sensor_msgs::CameraInfoConstPtr info;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        info = latest_info_;
      }
      onTransformable({m->header, nullptr, m, info});
    });
    image_filter_.registerFailureCallback(
        [failure](const sensor_msgs::ImageConstPtr& m, tf2_ros::filter_failure_reasons::FilterFailureReason r) {
          failure(m->header, r);
        });
    info_sub_ = nh.subscribe<sensor_msgs::CameraInfo>("depth/camera_info", 2,
                                                      [this](const sensor_msgs::CameraInfoConstPtr& m) {
                                                        std::lock_guard<std::mutex> lock(mutex_);
                                                        latest_info_ = m;
                                                      });
    image_sub_.subscribe(nh, "depth/image", 2);
  } else {
    sub_.registerCallback([this](const sensor_msgs::PointCloud2ConstPtr& m) { onRaw(m->header); });
    filter_.connectInput(sub_);
    filter_.registerCallback(
        [this](const sensor_msgs::PointCloud2ConstPtr& m) { onTransformable({m->header, m, nullptr, nullptr}); });
    filter_.registerFailureCallback(
        [failure](const sensor_msgs::PointCloud2ConstPtr& m, tf2_ros::filter_failure_reasons::FilterFailureReason r) {
          failure(m->header, r);
        });
    sub_.subscribe(nh, "cloud", 2);
  }
  expiry_ = nh.createSteadyTimer(ros::WallDuration(0.05), &RosCamera::expirePending, this);
}

void RosCamera::drop(std::size_t CameraCounts::*counter, const std::string& why) {
  // Called with mutex_ held.
  ++(counts_.*counter);
  counts_.last_problem = why;
  ROS_WARN_THROTTLE(1.0, "nbv_explorer: cloud dropped: %s (dropped so far: %zu without transform, %zu with no "
                         "finite point, %zu malformed)",
                    why.c_str(), counts_.dropped_no_tf, counts_.dropped_no_finite_point, counts_.dropped_bad);
}

void RosCamera::onRaw(const std_msgs::Header& header) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++counts_.received;
  pending_.push_back({header.stamp, header.frame_id, ros::SteadyTime::now()});
  while (pending_.size() > 50) pending_.pop_front();
}

void RosCamera::onTransformable(Frame frame) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = std::find_if(pending_.begin(), pending_.end(), [&](const Pending& p) {
    return p.stamp == frame.header.stamp && p.frame == frame.header.frame_id;
  });
  if (it == pending_.end()) return;  // already dropped after tf_timeout_s: stays dropped
  pending_.erase(it);
  latest_ = std::move(frame);
  ++latest_seq_;
  cv_.notify_all();
}

void RosCamera::onFilterFailure(const std_msgs::Header& header,
                                tf2_ros::filter_failure_reasons::FilterFailureReason reason) {
  // The filter gives up on a frame (queue overflow, a transform older than the buffer): counted
  // once, when its pending entry expires or here, whichever comes first.
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = std::find_if(pending_.begin(), pending_.end(), [&](const Pending& p) {
    return p.stamp == header.stamp && p.frame == header.frame_id;
  });
  if (it == pending_.end()) return;
  pending_.erase(it);
  const char* why = reason == tf2_ros::filter_failure_reasons::OutTheBack     ? "older than the tf buffer"
                    : reason == tf2_ros::filter_failure_reasons::EmptyFrameID ? "empty frame_id"
                                                                              : "the tf2 message filter's queue overflowed";
  drop(&CameraCounts::dropped_no_tf, "no transform from '" + header.frame_id + "' to '" + p_.world_frame + "' at " +
                                         stampText(header.stamp) + " (" + why + ")");
}

void RosCamera::expirePending(const ros::SteadyTimerEvent&) {
  std::lock_guard<std::mutex> lock(mutex_);
  const ros::SteadyTime now = ros::SteadyTime::now();
  while (!pending_.empty() && (now - pending_.front().arrived).toSec() > p_.tf_timeout_s) {
    const Pending p = pending_.front();
    pending_.pop_front();
    std::string err;
    tf_.canTransform(p_.world_frame, p.frame, p.stamp, &err);
    drop(&CameraCounts::dropped_no_tf, "no transform from '" + p.frame + "' to '" + p_.world_frame + "' at " +
                                           stampText(p.stamp) + " within tf_timeout " +
                                           std::to_string(p_.tf_timeout_s) + " s" + (err.empty() ? "" : ": " + err));
  }
}

std::optional<PointCloud> RosCamera::toWorld(const Frame& f, std::string& problem,
                                             std::size_t CameraCounts::*& counter) {
  counter = &CameraCounts::dropped_bad;
  try {
    const Isometry3 T_W_P = tf2::transformToEigen(tf_.lookupTransform(p_.world_frame, f.header.frame_id, f.header.stamp));
    std::size_t non_finite = 0;
    std::optional<PointCloud> cloud;
    if (f.image) {
      if (!f.info) {
        problem = "no CameraInfo on '" + info_sub_.getTopic() + "' before the depth image at " +
                  stampText(f.header.stamp);
        return std::nullopt;
      }
      // A depth image is in its optical frame: the rays start at its origin.
      cloud = depthImageToWorldCloud(*f.image, *f.info, T_W_P, p_.no_return_depth_m, &non_finite);
    } else {
      const Vec3 origin = p_.sensor_frame.empty()
                              ? Vec3(T_W_P.translation())
                              : Vec3(tf2::transformToEigen(
                                         tf_.lookupTransform(p_.world_frame, p_.sensor_frame, f.header.stamp))
                                         .translation());
      cloud = toWorldCloud(*f.cloud, T_W_P, origin, &non_finite);
    }
    if (!cloud->hasRays() && non_finite > 0) {
      problem = std::string(f.image ? "depth image" : "cloud") + " from '" + f.header.frame_id + "' at " +
                stampText(f.header.stamp) + " has no finite point (all " + std::to_string(non_finite) +
                (f.image ? " pixels with no return)" : " NaN or infinite)");
      counter = &CameraCounts::dropped_no_finite_point;
      return std::nullopt;
    }
    return cloud;
  } catch (const tf2::TransformException& e) {
    problem = std::string("sensor_frame '") + p_.sensor_frame + "': " + e.what();
    counter = &CameraCounts::dropped_no_tf;
  } catch (const InputError& e) {
    problem = e.what();
  }
  return std::nullopt;
}

std::optional<PointCloud> RosCamera::capture() {
  const ros::Time requested = ros::Time::now();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(p_.cloud_timeout_s);
  std::unique_lock<std::mutex> lock(mutex_);
  std::uint64_t seen = latest_seq_;
  std::size_t before_request = 0;
  for (;;) {
    // The newest transformable frame, if it is new and was taken at or after the request.
    if (latest_seq_ != seen && (latest_.cloud || latest_.image)) {
      seen = latest_seq_;
      const Frame f = latest_;
      if (f.header.stamp < requested) {
        ++before_request;
      } else {
        lock.unlock();
        std::string problem;
        std::size_t CameraCounts::*counter = nullptr;
        std::optional<PointCloud> cloud = toWorld(f, problem, counter);
        lock.lock();
        if (cloud) {
          ++counts_.integrated;
          counts_.last_problem.clear();
          return cloud;
        }
        drop(counter, problem);
        continue;
      }
    }
    if (cv_.wait_until(lock, deadline) == std::cv_status::timeout && latest_seq_ == seen) {
      const std::string topic = p_.depth_image ? image_sub_.getTopic() : sub_.getTopic();
      std::string why = "no usable cloud on '" + topic + "' within cloud_timeout " +
                        std::to_string(p_.cloud_timeout_s) + " s (" + std::to_string(counts_.received) +
                        " received so far";
      if (before_request) why += ", " + std::to_string(before_request) + " stamped before the request";
      if (!counts_.last_problem.empty()) why += "; last problem: " + counts_.last_problem;
      why += ")";
      counts_.last_problem = why;
      ROS_WARN("nbv_explorer: %s", why.c_str());
      return std::nullopt;
    }
  }
}

CameraCounts RosCamera::counts() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counts_;
}

ArmParams readArmParams(const ros::NodeHandle& pnh, const std::string& robot_file) {
  ArmParams p;
  p.robot_file = robot_file;
  auto read = [&](const char* name, double& value, bool at_most_one) {
    pnh.param(name, value, value);
    if (!(value > 0) || !std::isfinite(value) || (at_most_one && value > 1))
      throw InputError(std::string("~") + name, "",
                       std::string("must be ") + (at_most_one ? "in (0, 1]" : "a positive number") + ", got " +
                           std::to_string(value));
  };
  read("goal_tolerance_rad", p.follow.goal_tolerance_rad, false);
  read("velocity_scale", p.velocity_scale, true);
  read("acceleration_scale", p.acceleration_scale, true);
  read("stall_timeout_s", p.follow.stall_timeout_s, false);
  read("joint_states_timeout", p.follow.joint_states_timeout_s, false);
  read("action_server_timeout_s", p.action_server_timeout_s, false);
  std::string interface = "action";
  pnh.param<std::string>("trajectory_interface", interface, interface);
  if (interface != "action" && interface != "topic")
    throw InputError("~trajectory_interface", "",
                     "must be 'action' (control_msgs/FollowJointTrajectory) or 'topic' (JointTrajectory on "
                     "arm_controller/command), got '" + interface + "'");
  p.use_action = interface == "action";
  pnh.param<std::string>("follow_joint_trajectory_action", p.action_ns, p.action_ns);
  if (p.action_ns.empty()) throw InputError("~follow_joint_trajectory_action", "", "must not be empty");
  return p;
}

struct RosArm::Action {
  actionlib::SimpleActionClient<control_msgs::FollowJointTrajectoryAction> client;
  bool goal_sent = false;
  Action(ros::NodeHandle& nh, const std::string& ns) : client(nh, ns, /*spin_thread=*/false) {}
};

RosArm::RosArm(ros::NodeHandle& nh, ArmParams params) : p_(std::move(params)), nh_(nh) {
  if (p_.use_action) {
    action_ = std::make_unique<Action>(nh_, p_.action_ns);
  } else {
    // A queue, not one slot: a stop and the next iteration's trajectory can follow each other
    // closely, and the controller must get both in order.
    command_ = nh.advertise<trajectory_msgs::JointTrajectory>("arm_controller/command", 10);
  }
  states_ = nh.subscribe("joint_states", 10, &RosArm::onJointStates, this);
}

RosArm::~RosArm() = default;

void RosArm::setRobot(const robot::RobotModel* robot) {
  robot_ = robot;
  if (robot_)
    limits_ = scaledLimits(robot_->jointNames(), robot_->velocityLimits(), robot_->accelerationLimits(),
                           p_.velocity_scale, p_.acceleration_scale, p_.robot_file);
}

void RosArm::onJointStates(const sensor_msgs::JointStateConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (msg->name.size() != msg->position.size()) return;
  if (robot_) {
    // Only messages that carry every joint of the arm (a gripper may publish its own).
    for (const std::string& j : robot_->jointNames())
      if (std::find(msg->name.begin(), msg->name.end(), j) == msg->name.end()) return;
  }
  last_ = msg;
  last_arrival_ = ros::Time::now();
}

VectorX RosArm::joints() const {
  if (!robot_) throw RunError("arm: no robot model");
  std::lock_guard<std::mutex> lock(mutex_);
  if (!last_) throw RunError("no joint_states received with the arm's joints");
  const auto& names = robot_->jointNames();
  VectorX q(static_cast<Eigen::Index>(names.size()));
  for (std::size_t j = 0; j < names.size(); ++j) {
    const auto it = std::find(last_->name.begin(), last_->name.end(), names[j]);
    q(static_cast<Eigen::Index>(j)) = last_->position[static_cast<std::size_t>(it - last_->name.begin())];
  }
  return q;
}

bool RosArm::waitForJointStates(double timeout_s) const {
  const ros::SteadyTime end = ros::SteadyTime::now() + ros::WallDuration(timeout_s);
  while (ros::ok() && ros::SteadyTime::now() < end) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (last_) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::lock_guard<std::mutex> lock(mutex_);
  return last_ != nullptr;
}

void RosArm::stop() {
  if (action_) {
    // A cancelled FollowJointTrajectory goal: the controller stops and holds position.
    if (action_->goal_sent && !action_->client.getState().isDone()) action_->client.cancelGoal();
    return;
  }
  // ros_control's joint trajectory controller: an empty trajectory on the command topic stops the
  // queued motion and holds the current position.
  trajectory_msgs::JointTrajectory halt;
  halt.joint_names = robot_->jointNames();
  command_.publish(halt);
}

std::string RosArm::send(const trajectory_msgs::JointTrajectory& traj) {
  if (!action_) {
    command_.publish(traj);
    return {};
  }
  if (!action_->client.isServerConnected() &&
      !action_->client.waitForServer(ros::Duration(p_.action_server_timeout_s)))
    return "no FollowJointTrajectory action server on '" + nh_.resolveName(p_.action_ns) + "' within " +
           "action_server_timeout_s " + std::to_string(p_.action_server_timeout_s) + " s";
  control_msgs::FollowJointTrajectoryGoal goal;
  goal.trajectory = traj;
  action_->client.sendGoal(goal);
  action_->goal_sent = true;
  return {};
}

namespace {
const char* errorCodeName(int code) {
  using R = control_msgs::FollowJointTrajectoryResult;
  switch (code) {
    case R::SUCCESSFUL: return "SUCCESSFUL";
    case R::INVALID_GOAL: return "INVALID_GOAL";
    case R::INVALID_JOINTS: return "INVALID_JOINTS";
    case R::OLD_HEADER_TIMESTAMP: return "OLD_HEADER_TIMESTAMP";
    case R::PATH_TOLERANCE_VIOLATED: return "PATH_TOLERANCE_VIOLATED";
    case R::GOAL_TOLERANCE_VIOLATED: return "GOAL_TOLERANCE_VIOLATED";
    default: return "unknown error code";
  }
}
}  // namespace

std::string RosArm::controllerFault() {
  if (!action_ || !action_->goal_sent) return {};
  const actionlib::SimpleClientGoalState state = action_->client.getState();
  if (!state.isDone() || state == actionlib::SimpleClientGoalState::SUCCEEDED) return {};
  std::string why = "the FollowJointTrajectory goal on '" + nh_.resolveName(p_.action_ns) + "' ended " +
                    state.toString();
  const auto result = action_->client.getResult();
  if (result) {
    why += ": " + std::string(errorCodeName(result->error_code)) + " (" + std::to_string(result->error_code) + ")";
    if (!result->error_string.empty()) why += ": " + result->error_string;
  } else if (!state.getText().empty()) {
    why += ": " + state.getText();
  }
  return why;
}

trajectory_msgs::JointTrajectory RosArm::trajectoryFor(const std::vector<VectorX>& path, bool with_start) const {
  if (!robot_) throw RunError("arm: no robot model");
  return toJointTrajectory(trajectory::parameterise(path, limits_), robot_->jointNames(), with_start);
}

exploration::ExecutionResult RosArm::followPath(const std::vector<VectorX>& path,
                                                const std::function<void(std::size_t)>& at_waypoint) {
  exploration::ExecutionResult result;
  if (!robot_) throw RunError("arm: no robot model");
  if (path.empty()) return result;
  const trajectory_msgs::JointTrajectory traj = trajectoryFor(path);
  const std::size_t last = path.size() - 1;
  std::size_t reached = 0;  // the furthest waypoint the arm has passed on joint_states
  auto fail = [&](const std::string& why) {
    stop();
    result.completed = false;
    result.reached = reached;
    result.message = why;
    ROS_WARN("nbv_explorer: motion stopped: %s", why.c_str());
    return result;
  };
  if (!traj.points.empty()) {
    const std::string why = send(traj);
    if (!why.empty()) return fail(why);
  }
  trajectory::MeasuredArm measured;
  measured.fault = [&]() -> std::string {
    if (abort_) return "motion aborted (goal preempted)";
    if (!ros::ok()) return "ROS is shutting down";
    return controllerFault();
  };
  measured.last_joints_s = [this] {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_arrival_.toSec();
  };
  measured.joints = [this] { return joints(); };
  measured.now_s = [] { return ros::Time::now().toSec(); };
  const trajectory::Following f = trajectory::followMeasured(path, p_.follow, measured, at_waypoint);
  reached = f.reached;
  if (!f.arrived) return fail(f.stopped);
  result.reached = last;
  return result;
}

}  // namespace nbv::ros_node
