#pragma once
// The nbv_explorer node: the engine's Explorer behind an actionlib Explore action, the
// ~next_best_view, ~save_map and ~reset services, and RViz topics (docs/ROS.md). A thin layer:
// every decision is the engine's; this file wires ROS to CameraInterface/ArmInterface and the
// observer, and owns which Explorer (map) is current.

#include <actionlib/server/simple_action_server.h>
#include <nbv_explorer/Capture.h>
#include <nbv_explorer/ExploreAction.h>
#include <nbv_explorer/NextBestView.h>
#include <nbv_explorer/SaveMap.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "nbv/exploration/explorer.hpp"
#include "nbv/io/run_directory.hpp"
#include "nbv/robot/robot_model.hpp"
#include "ros_interfaces.hpp"

namespace nbv::ros_node {

/// Everything the node reads at start-up (private parameters, docs/ROS.md).
struct NodeParams {
  std::string config_text;  ///< the engine's YAML (from ~config_file or ~config)
  std::string config_name;  ///< where it came from, for error messages
  exploration::ExplorationConfig config;  ///< parsed and validated at start-up
  robot::RobotConfig robot;
  std::string base_frame;
  Aabb exploration_volume;
  double robot_tf_timeout_s = 5.0;
  /// The camera's optical frame in tf (~camera_frame, default ~sensor_frame): the hand-eye
  /// transform the robot file gives is checked against tf's tip_link -> this frame at the start;
  /// empty = no check.
  std::string camera_frame;
  std::string run_dir;
  bool publish_free_and_unknown = true;
  /// ~capture: joint_states must stay within the tolerance for settle_s before the frame is taken,
  /// and settle within timeout_s.
  double capture_settle_s = 0.3, capture_settle_tolerance_rad = 0.002, capture_timeout_s = 10.0;
  /// Advisor mode's sensing on the way: after the first ~capture, every cloud that comes while
  /// the user's motion stack moves the arm is integrated (no view, no distance).
  bool capture_while_moving = false;
  CameraParams camera;
  ArmParams arm;
};

/// Reads and checks every parameter; InputError with the CLI's message for a bad config value,
/// naming the parameter otherwise.
NodeParams readParams(const ros::NodeHandle& pnh);
/// The engine config of a goal: overrides (YAML) merged over the node's config; InputError naming
/// the goal's field for a bad value.
exploration::ExplorationConfig goalConfig(const NodeParams& p, const std::string& overrides_yaml);

class ExplorerNode {
 public:
  ExplorerNode(ros::NodeHandle nh, ros::NodeHandle pnh, NodeParams params);
  ~ExplorerNode();

 private:
  using Server = actionlib::SimpleActionServer<nbv_explorer::ExploreAction>;
  class Publisher;

  void execute(const nbv_explorer::ExploreGoalConstPtr& goal);
  void onPreempt();
  bool nextBestView(nbv_explorer::NextBestView::Request& req, nbv_explorer::NextBestView::Response& res);
  bool capture(nbv_explorer::Capture::Request& req, nbv_explorer::Capture::Response& res);
  /// The explorer of the node's config, started (its first frame taken): for ~next_best_view and
  /// ~capture outside an Explore goal.
  exploration::Explorer& startedExplorer();
  /// Waits until joint_states stay within `tolerance_rad` for `settle_s`; RunError after timeout_s.
  void waitForStillArm(double settle_s, double tolerance_rad, double timeout_s);
  /// The capture_while_moving thread: a frame whenever the joints moved since the last one.
  void followMotion();
  bool saveMap(nbv_explorer::SaveMap::Request& req, nbv_explorer::SaveMap::Response& res);
  bool reset(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  /// The robot placed where tf says its base is; RunError when tf has no world -> base.
  const robot::RobotModel& robot();
  /// Compares the robot file's hand-eye transform with tf's tip_link -> camera_frame and logs an
  /// error naming both when they differ (robot::handEyeMismatch); a warning when tf has none.
  void checkHandEye(const robot::RobotModel& robot);
  /// A new Explorer (new map) on `config`, after the first joint_states.
  std::unique_ptr<exploration::Explorer> makeExplorer(const exploration::ExplorationConfig& config);
  /// The next goal's run directory, claimed by the CLI's rule (io::claimNewRunDirectory: its
  /// run.lock held until the returned lock is dropped): goal_K under ~run_dir for the first K
  /// after the last one used whose directory may take a new run. A directory another run holds,
  /// or one with an earlier run's results, is skipped, so two nodes, or a restarted node, on one
  /// ~run_dir never write into the same directory. RunError after 1000 refusals in a row.
  std::pair<std::string, io::RunDirectoryLock> claimRunDir();

  ros::NodeHandle nh_, pnh_;
  NodeParams p_;
  tf2_ros::Buffer tf_;
  tf2_ros::TransformListener tf_listener_;
  RosCamera camera_;
  RosArm arm_;
  std::unique_ptr<robot::RobotModel> robot_;
  std::unique_ptr<Publisher> pub_;

  std::mutex explorer_mutex_;  ///< guards explorer_ and its map, held per loop stage
  std::unique_ptr<exploration::Explorer> explorer_;
  exploration::ExplorationConfig explorer_config_;
  bool explorer_started_ = false;
  std::atomic<bool> goal_active_{false};
  std::atomic<exploration::Explorer*> running_{nullptr};
  int goals_ = 0;

  ros::ServiceServer nbv_srv_, capture_srv_, save_srv_, reset_srv_;
  std::atomic<bool> quit_{false};
  std::thread follow_thread_;  // capture_while_moving
  Server server_;  // last: its thread may call into everything above
};

}  // namespace nbv::ros_node
