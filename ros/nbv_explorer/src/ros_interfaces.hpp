#pragma once
// The engine's two windows on the world (nbv/exploration/interfaces.hpp) over ROS 1:
//   RosCamera: sensor_msgs/PointCloud2 (or a depth Image with its CameraInfo) in any frame,
//              through a tf2 message filter into the world frame at the frame's stamp;
//   RosArm:    control_msgs/FollowJointTrajectory goals (or trajectory_msgs/JointTrajectory on
//              the controller's command topic), followed on sensor_msgs/JointState.
// Both block only on the caller's (the exploration loop's) thread; the callbacks run on the node's
// spinner threads.

#include <message_filters/subscriber.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/message_filter.h>
#include <trajectory_msgs/JointTrajectory.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <string>

#include "nbv/exploration/interfaces.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/trajectory/path_following.hpp"
#include "nbv/trajectory/time_parameterisation.hpp"

namespace nbv::ros_node {

struct CameraParams {
  std::string world_frame = "world";
  /// Frame whose origin is the rays' origin (the optical centre); empty = the cloud's own frame.
  std::string sensor_frame;
  double tf_timeout_s = 0.5;     ///< a cloud whose transform has not come after this is dropped
  double cloud_timeout_s = 3.0;  ///< capture() gives up (no frame) after this
  /// Frames from depth/image (sensor_msgs/Image, 16UC1 or 32FC1) with depth/camera_info instead
  /// of the cloud topic (depthImageToWorldCloud).
  bool depth_image = false;
  /// > 0: a depth image's no-return pixels become rays ended at this depth (the config's
  /// sensor.no_return: clear_to_max_range, at camera.max_range_m).
  double no_return_depth_m = 0;
};

/// Counts the camera reports in the node's diagnostics and the action's summary.
struct CameraCounts {
  std::size_t received = 0, integrated = 0, dropped_no_tf = 0, dropped_no_finite_point = 0, dropped_bad = 0;
  std::string last_problem;  ///< why the last cloud was not used, empty when it was
};

class RosCamera : public exploration::CameraInterface {
 public:
  RosCamera(ros::NodeHandle& nh, tf2_ros::Buffer& tf, CameraParams params);
  /// The first usable cloud stamped at or after the call (so taken where the arm is now), in the
  /// world frame with its ray origin; nullopt after cloud_timeout_s (the reason in counts()).
  std::optional<PointCloud> capture() override;
  CameraCounts counts() const;
  const CameraParams& params() const { return p_; }

 private:
  /// One frame as it came: a cloud, or a depth image with the camera info current at its arrival.
  struct Frame {
    std_msgs::Header header;
    sensor_msgs::PointCloud2ConstPtr cloud;
    sensor_msgs::ImageConstPtr image;
    sensor_msgs::CameraInfoConstPtr info;
  };
  void onRaw(const std_msgs::Header& header);
  void onTransformable(Frame frame);
  void onFilterFailure(const std_msgs::Header& header, tf2_ros::filter_failure_reasons::FilterFailureReason r);
  /// The frame in the world; nullopt with `problem` and the counter to blame when it is unusable.
  std::optional<PointCloud> toWorld(const Frame& f, std::string& problem, std::size_t CameraCounts::*& counter);
  void expirePending(const ros::SteadyTimerEvent&);
  void drop(std::size_t CameraCounts::*counter, const std::string& why);

  CameraParams p_;
  tf2_ros::Buffer& tf_;
  message_filters::Subscriber<sensor_msgs::PointCloud2> sub_;
  tf2_ros::MessageFilter<sensor_msgs::PointCloud2> filter_;
  message_filters::Subscriber<sensor_msgs::Image> image_sub_;
  tf2_ros::MessageFilter<sensor_msgs::Image> image_filter_;
  ros::Subscriber info_sub_;
  sensor_msgs::CameraInfoConstPtr latest_info_;
  ros::SteadyTimer expiry_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  /// Clouds received and not yet through the filter: (stamp, frame, wall time of arrival).
  struct Pending {
    ros::Time stamp;
    std::string frame;
    ros::SteadyTime arrived;
  };
  std::deque<Pending> pending_;
  Frame latest_;  ///< newest frame through the filter
  std::uint64_t latest_seq_ = 0;
  CameraCounts counts_;
};

struct ArmParams {
  trajectory::FollowLimits follow;  ///< arrival, stall and joint_states timeouts (ROS time)
  double velocity_scale = 0.5;      ///< fraction of the velocity limits the trajectory uses
  double acceleration_scale = 0.5;  ///< fraction of the robot file's acceleration limits
  /// true: FollowJointTrajectory action client on `action_ns`; false: JointTrajectory on
  /// arm_controller/command.
  bool use_action = true;
  std::string action_ns = "arm_controller/follow_joint_trajectory";
  double action_server_timeout_s = 5.0;  ///< wait for the action server before a goal
  std::string robot_file;                ///< names the file in limit errors
};

/// The arm's private parameters (docs/ROS.md): ~goal_tolerance_rad, ~velocity_scale,
/// ~acceleration_scale, ~stall_timeout_s, ~joint_states_timeout, ~trajectory_interface (action |
/// topic), ~follow_joint_trajectory_action, ~action_server_timeout_s. InputError naming the parameter on a bad value.
ArmParams readArmParams(const ros::NodeHandle& pnh, const std::string& robot_file);

class RosArm : public exploration::ArmInterface {
 public:
  RosArm(ros::NodeHandle& nh, ArmParams params);
  ~RosArm() override;
  /// The robot the joint names and limits come from; set before the first motion. InputError
  /// naming the robot file when a joint has no acceleration limit.
  void setRobot(const robot::RobotModel* robot);

  /// The last joint_states of the robot's joints, in the model's order. RunError when none came
  /// or a joint is missing.
  VectorX joints() const override;
  /// Sends the path time-parameterised within the scaled velocity and acceleration limits
  /// (nbv::trajectory::parameterise) and follows the arm on joint_states: at_waypoint(i) as the
  /// arm passes waypoint i, and at the goal once every joint is within goal_tolerance_rad. A
  /// slowed or paused arm is waited for; no progress for stall_timeout_s (ROS time), stale
  /// joint_states, an aborted or rejected action goal (its error code by name) or abort() stop the
  /// arm (a cancelled goal / an empty trajectory: the controller holds position) and return
  /// completed = false with the reason.
  exploration::ExecutionResult followPath(const std::vector<VectorX>& path,
                                          const std::function<void(std::size_t)>& at_waypoint) override;
  /// The trajectory followPath() sends for `path` (parameterised within the scaled limits), with
  /// its start at t = 0 too when `with_start` (~next_best_view's planned path, for a caller that
  /// executes or checks it itself). RunError before setRobot().
  trajectory_msgs::JointTrajectory trajectoryFor(const std::vector<VectorX>& path, bool with_start = false) const;
  /// Stops a motion in progress at once (a preempted goal); cleared by clearAbort().
  void abort() { abort_ = true; }
  void clearAbort() { abort_ = false; }
  /// Waits up to timeout_s for a joint_states message covering the robot's joints.
  bool waitForJointStates(double timeout_s) const;
  const ArmParams& params() const { return p_; }

 private:
  struct Action;
  void onJointStates(const sensor_msgs::JointStateConstPtr& msg);
  void stop();
  /// Sends the trajectory; empty on success, else why not.
  std::string send(const trajectory_msgs::JointTrajectory& traj);
  /// Why the controller gave up on the running goal, empty while it has not.
  std::string controllerFault();

  ArmParams p_;
  const robot::RobotModel* robot_ = nullptr;
  trajectory::JointLimits limits_;
  ros::NodeHandle nh_;
  ros::Publisher command_;
  ros::Subscriber states_;
  std::unique_ptr<Action> action_;
  mutable std::mutex mutex_;
  sensor_msgs::JointStateConstPtr last_;
  ros::Time last_arrival_;
  std::atomic<bool> abort_{false};
};

}  // namespace nbv::ros_node
