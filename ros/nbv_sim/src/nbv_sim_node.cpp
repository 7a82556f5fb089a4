// nbv_sim: the built-in simulator behind ROS topics, so the nbv_explorer node (or any ROS client)
// can be run with no robot. A depth camera (the library's renderer and noise model) publishes
// PointCloud2 in its optical frame, the arm publishes joint_states and executes JointTrajectory
// commands and FollowJointTrajectory goals in time (at a speed scaling, pausable, like a UR's
// scaled controller), and the ground-truth collision judge checks every state the arm passes through.
// The arm's link tf comes from robot_state_publisher (sim.launch); this node adds the two static
// frames the URDF does not know: world -> base and flange -> camera optical frame.
#include <geometry_msgs/TransformStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <std_msgs/String.h>
#include <std_msgs/UInt32.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <actionlib/server/simple_action_server.h>
#include <control_msgs/FollowJointTrajectoryAction.h>
#include <std_srvs/SetBool.h>
#include <trajectory_msgs/JointTrajectory.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "nbv/core/error.hpp"
#include "nbv/core/exit_status.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/simulation/run_config.hpp"
#include "nbv/simulation/sim_world.hpp"
#include "nbv/simulation/simulated_robot.hpp"
#include "nbv/simulation/snapshot_arm.hpp"
#include "nbv/sensor_sim/depth_image_frame.hpp"
#include "nbv/trajectory/trajectory_player.hpp"

namespace nbv::ros_sim {
using trajectory::TrajectoryKnot;
using trajectory::TrajectoryPlayer;
using trajectory::TrajectorySample;
namespace {

/// The node's private parameters (docs/ROS_SIM.md).
struct SimParams {
  std::string scene = scene::kDefaultScene;
  std::string config_file;            ///< empty: the defaults, as `nbv explore` without --config
  std::optional<std::uint64_t> seed;  ///< overrides the config's seed, as --seed
  double cloud_rate_hz = 5.0;
  double joint_state_rate_hz = 50.0;
  double judge_step_rad = 0.01;       ///< largest joint step between two judged states
  std::string world_frame = "world";
  std::string camera_frame = "camera_optical_frame";
  bool drop_commands = false;         ///< failure injection: ignore every trajectory
  bool nan_clouds = false;            ///< failure injection: every cloud point is NaN
  bool no_tf = false;                 ///< failure injection: no flange -> camera transform
  /// Trajectory time per second of ROS time (a UR's speed slider); re-read every tick.
  double speed_scaling = 1.0;
  /// failure injection: a FollowJointTrajectory goal is aborted (PATH_TOLERANCE_VIOLATED) after
  /// this many seconds of trajectory time; 0 = never.
  double abort_goals_after_s = 0.0;
  /// Also publish each frame as a depth image (depth/image + depth/camera_info, in camera_frame):
  /// "" = no, "16UC1" (mm, 0 = no return) or "32FC1" (m, NaN = no return).
  std::string depth_image;
};

/// Reads ~name into `value` when set; a value of the wrong type is bad input, not a default.
template <class T>
void readParam(const ros::NodeHandle& nh, const std::string& name, T& value) {
  if (!nh.hasParam(name)) return;
  if (!nh.getParam(name, value)) throw InputError("~" + name, "", "has the wrong type");
}

SimParams readParams(const ros::NodeHandle& nh) {
  SimParams p;
  readParam(nh, "scene", p.scene);
  readParam(nh, "config_file", p.config_file);
  readParam(nh, "cloud_rate_hz", p.cloud_rate_hz);
  readParam(nh, "joint_state_rate_hz", p.joint_state_rate_hz);
  readParam(nh, "judge_step_rad", p.judge_step_rad);
  readParam(nh, "world_frame", p.world_frame);
  readParam(nh, "camera_frame", p.camera_frame);
  readParam(nh, "drop_commands", p.drop_commands);
  readParam(nh, "nan_clouds", p.nan_clouds);
  readParam(nh, "no_tf", p.no_tf);
  readParam(nh, "speed_scaling", p.speed_scaling);
  readParam(nh, "abort_goals_after_s", p.abort_goals_after_s);
  readParam(nh, "depth_image", p.depth_image);
  if (!p.depth_image.empty() && p.depth_image != "16UC1" && p.depth_image != "32FC1")
    throw InputError("~depth_image", "", "must be empty, 16UC1 or 32FC1, got '" + p.depth_image + "'");
  // The parameter server's integers are 32-bit: a seed may also be given as a string, so every
  // seed the CLI takes can be passed. Either way it must be a non-negative integer.
  XmlRpc::XmlRpcValue seed;
  if (nh.getParam("seed", seed)) {
    if (seed.getType() == XmlRpc::XmlRpcValue::TypeInt) {
      if (static_cast<int>(seed) < 0) throw InputError("~seed", "", "must be >= 0, got " + std::to_string(int(seed)));
      p.seed = static_cast<std::uint64_t>(static_cast<int>(seed));
    } else if (seed.getType() == XmlRpc::XmlRpcValue::TypeString) {
      const std::string s = seed;
      std::size_t used = 0;
      try {
        if (s.empty() || s[0] == '-') throw std::invalid_argument(s);
        p.seed = std::stoull(s, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != s.size()) throw InputError("~seed", "", "not a non-negative integer: '" + s + "'");
    } else {
      throw InputError("~seed", "", "must be an integer");
    }
  }
  auto positive = [](const char* name, double v) {
    if (!(v > 0) || !std::isfinite(v)) throw InputError(std::string("~") + name, "", "must be > 0, got " + std::to_string(v));
  };
  positive("cloud_rate_hz", p.cloud_rate_hz);
  positive("joint_state_rate_hz", p.joint_state_rate_hz);
  positive("judge_step_rad", p.judge_step_rad);
  if (!(p.speed_scaling > 0 && p.speed_scaling <= 1))
    throw InputError("~speed_scaling", "", "must be in (0, 1], got " + std::to_string(p.speed_scaling));
  if (!(p.abort_goals_after_s >= 0)) throw InputError("~abort_goals_after_s", "", "must be >= 0 (0 = never)");
  if (p.world_frame.empty() || p.camera_frame.empty()) throw InputError("~world_frame/~camera_frame", "", "must not be empty");
  return p;
}

geometry_msgs::TransformStamped toTransform(const Isometry3& T, const std::string& parent, const std::string& child,
                                            const ros::Time& stamp) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  const Eigen::Quaterniond r(T.rotation());
  t.transform.translation.x = T.translation().x();
  t.transform.translation.y = T.translation().y();
  t.transform.translation.z = T.translation().z();
  t.transform.rotation.w = r.w();
  t.transform.rotation.x = r.x();
  t.transform.rotation.y = r.y();
  t.transform.rotation.z = r.z();
  return t;
}

/// The node's config file (the defaults without one), with ~seed over its seed.
simulation::RunConfig runConfig(const SimParams& p) {
  simulation::RunConfig cfg =
      p.config_file.empty() ? simulation::parseRunConfig("", "defaults") : simulation::loadRunConfig(p.config_file);
  if (p.seed) cfg.exploration.seed = *p.seed;
  return cfg;
}

/// The simulated world and its ROS interface.
class SimNode {
 public:
  SimNode(ros::NodeHandle nh, ros::NodeHandle pnh, SimParams params)
      : nh_(nh), pnh_(pnh), p_(std::move(params)),
        world_(std::make_unique<simulation::SimWorld>(p_.scene, runConfig(p_))), cfg_(world_->config()),
        scene_(world_->scene()), robot_config_(world_->robotConfig()), robot_(world_->robot()) {
    const VectorX& q0 = world_->startJoints();
    arm_ = std::make_unique<simulation::SimulatedArm>(robot_, q0, &world_->judge());
    qd_ = VectorX::Zero(robot_.dof());
    snapshot_arm_ = std::make_unique<simulation::SnapshotArm>(q0);
    camera_ = std::make_unique<simulation::SimulatedCamera>(world_->renderer(), robot_, *snapshot_arm_,
                                                           world_->cameraSeed());
    checkRobotDescription();
  }

  void start() {
    cloud_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("cloud", 2);
    if (!p_.depth_image.empty()) {
      depth_pub_ = nh_.advertise<sensor_msgs::Image>("depth/image", 2);
      info_pub_ = nh_.advertise<sensor_msgs::CameraInfo>("depth/camera_info", 2);
    }
    joint_pub_ = nh_.advertise<sensor_msgs::JointState>("joint_states", 10);
    collisions_pub_ = pnh_.advertise<std_msgs::UInt32>("collisions", 1, /*latch=*/true);
    report_pub_ = pnh_.advertise<std_msgs::String>("judge_report", 1, /*latch=*/true);
    traj_sub_ = nh_.subscribe("arm_controller/command", 10, &SimNode::onTrajectory, this);
    action_ = std::make_unique<ActionServer>(nh_, "arm_controller/follow_joint_trajectory", false);
    action_->registerGoalCallback([this] { onGoal(); });
    action_->registerPreemptCallback([this] { onCancel(); });
    action_->start();
    pause_srv_ = pnh_.advertiseService("pause", &SimNode::onPause, this);
    publishStaticFrames();
    publishJudge();
    tick_timer_ = nh_.createTimer(ros::Duration(1.0 / p_.joint_state_rate_hz), &SimNode::tick, this);
    tick(ros::TimerEvent{});
    cloud_thread_ = std::thread([this] { cloudLoop(); });
    ROS_INFO("nbv_sim: scene '%s' (%s), %d joints, camera %dx%d in frame '%s', clouds at %.1f Hz, seed %llu%s%s%s",
             scene_.name.c_str(), scene_.file.c_str(), robot_.dof(), cfg_.exploration.camera.width,
             cfg_.exploration.camera.height, p_.camera_frame.c_str(), p_.cloud_rate_hz,
             static_cast<unsigned long long>(cfg_.exploration.seed), p_.drop_commands ? ", DROPPING COMMANDS" : "",
             p_.nan_clouds ? ", NaN CLOUDS" : "", p_.no_tf ? ", NO CAMERA TF" : "");
  }

  ~SimNode() {
    stop_ = true;
    if (cloud_thread_.joinable()) cloud_thread_.join();
  }

 private:
  /// robot_state_publisher builds the link tf from robot_description; a different URDF there
  /// would put the camera somewhere the renderer is not.
  void checkRobotDescription() const {
    std::string description;
    if (!nh_.getParam("robot_description", description)) {
      ROS_WARN("nbv_sim: no robot_description parameter: robot_state_publisher cannot publish the arm's tf "
               "(sim.launch loads %s)", robot_config_.urdf_file.c_str());
      return;
    }
    std::ifstream in(robot_config_.urdf_file);
    std::stringstream urdf;
    urdf << in.rdbuf();
    if (urdf.str() != description)
      ROS_WARN("nbv_sim: robot_description differs from the scene's URDF %s: the tf of the arm may not match the "
               "simulated arm", robot_config_.urdf_file.c_str());
  }

  void publishStaticFrames() {
    const ros::Time now = ros::Time::now();
    std::vector<geometry_msgs::TransformStamped> frames{
        toTransform(robot_.T_W_B(), p_.world_frame, robot_config_.base_link, now)};
    if (!p_.no_tf) frames.push_back(toTransform(robot_.T_F_C(), robot_config_.tip_link, p_.camera_frame, now));
    static_tf_.sendTransform(frames);
  }

  using ActionServer = actionlib::SimpleActionServer<control_msgs::FollowJointTrajectoryAction>;

  /// Ends the running FollowJointTrajectory goal, if any: code SUCCESSFUL succeeds, others abort.
  void endGoal(int code, const std::string& text) {
    if (!action_ || !action_->isActive()) return;
    control_msgs::FollowJointTrajectoryResult r;
    r.error_code = code;
    r.error_string = text;
    if (code == control_msgs::FollowJointTrajectoryResult::SUCCESSFUL) {
      action_->setSucceeded(r, text);
    } else {
      action_->setAborted(r, text);
    }
  }

  void onGoal() {
    // A new goal replaces the running one (the controller's rule); SimpleActionServer has
    // preempted that already.
    const auto goal = action_->acceptNewGoal();
    ++received_;
    if (p_.drop_commands) {
      ++dropped_;
      ROS_WARN("nbv_sim: drop_commands is set: ignoring a goal of %zu points", goal->trajectory.points.size());
      publishJudge();
      return;  // accepted and never moved: the client's stall timeout has to catch it
    }
    const std::string why = accept(goal->trajectory);
    if (!why.empty()) {
      ++rejected_;
      ROS_ERROR("nbv_sim: goal rejected: %s", why.c_str());
      endGoal(control_msgs::FollowJointTrajectoryResult::INVALID_GOAL, why);
    } else if (goal->trajectory.points.empty()) {
      endGoal(control_msgs::FollowJointTrajectoryResult::SUCCESSFUL, "empty trajectory: holding position");
    }
    publishJudge();
  }

  void onCancel() {
    if (player_.active()) ++preempted_;
    player_.clear();
    qd_.setZero();
    control_msgs::FollowJointTrajectoryResult r;
    action_->setPreempted(r, "cancelled: holding position");
    publishJudge();
  }

  bool onPause(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
    paused_ = req.data;
    res.success = true;
    res.message = paused_ ? "paused: trajectory time stands still" : "resumed";
    ROS_INFO("nbv_sim: %s", res.message.c_str());
    return true;
  }

  void onTrajectory(const trajectory_msgs::JointTrajectory& msg) {
    ++received_;
    endGoal(control_msgs::FollowJointTrajectoryResult::INVALID_GOAL,
            "replaced by a trajectory on " + traj_sub_.getTopic());
    if (p_.drop_commands) {
      ++dropped_;
      ROS_WARN("nbv_sim: drop_commands is set: ignoring a trajectory of %zu points", msg.points.size());
      publishJudge();
      return;
    }
    const std::string why = accept(msg);
    if (!why.empty()) {
      ++rejected_;
      ROS_ERROR("nbv_sim: trajectory rejected: %s", why.c_str());
    }
    publishJudge();
  }

  /// Starts a trajectory; returns why it was refused, empty when accepted. An empty trajectory
  /// stops the arm where it is (the controller's rule).
  std::string accept(const trajectory_msgs::JointTrajectory& msg) {
    const ros::Time now = ros::Time::now();
    if (msg.points.empty()) {
      if (player_.active()) ++preempted_;
      player_.clear();
      qd_.setZero();
      return {};
    }
    const auto& names = robot_.jointNames();
    std::vector<std::size_t> column(names.size());
    for (std::size_t j = 0; j < names.size(); ++j) {
      auto it = std::find(msg.joint_names.begin(), msg.joint_names.end(), names[j]);
      if (it == msg.joint_names.end()) return "joint '" + names[j] + "' is missing from joint_names";
      column[j] = static_cast<std::size_t>(it - msg.joint_names.begin());
    }
    const ros::Time t0 = msg.header.stamp.isZero() ? now : msg.header.stamp;
    std::vector<TrajectoryKnot> knots;
    for (std::size_t i = 0; i < msg.points.size(); ++i) {
      const auto& pt = msg.points[i];
      if (pt.positions.size() != msg.joint_names.size())
        return "point " + std::to_string(i) + " has " + std::to_string(pt.positions.size()) + " positions for " +
               std::to_string(msg.joint_names.size()) + " joints";
      const bool vel = !pt.velocities.empty();
      if (vel && pt.velocities.size() != msg.joint_names.size())
        return "point " + std::to_string(i) + " has the wrong number of velocities";
      const bool acc = !pt.accelerations.empty();
      if (acc && pt.accelerations.size() != msg.joint_names.size())
        return "point " + std::to_string(i) + " has the wrong number of accelerations";
      TrajectoryKnot k;
      k.t = (t0 + pt.time_from_start - now).toSec();
      k.q.resize(robot_.dof());
      if (vel) k.qd.resize(robot_.dof());
      if (acc) k.qdd.resize(robot_.dof());
      for (std::size_t j = 0; j < names.size(); ++j) {
        k.q[j] = pt.positions[column[j]];
        if (vel) k.qd[j] = pt.velocities[column[j]];
        if (acc) k.qdd[j] = pt.accelerations[column[j]];
      }
      if (!robot_.withinLimits(k.q)) return "point " + std::to_string(i) + " is outside the joint limits";
      knots.push_back(std::move(k));
    }
    // A start in the future: hold where the arm is until then (the controller's rule).
    if (t0 > now) {
      const bool velocities = std::all_of(knots.begin(), knots.end(), [](const TrajectoryKnot& k) { return k.qd.size(); });
      const VectorX here = arm_->joints();
      const VectorX still = velocities ? VectorX::Zero(robot_.dof()) : VectorX();
      if ((t0 - now).toSec() < knots.front().t) knots.insert(knots.begin(), TrajectoryKnot{(t0 - now).toSec(), here, still});
    }
    const bool was_active = player_.active();
    std::string why = player_.start(0.0, arm_->joints(), qd_, std::move(knots));
    if (!why.empty()) return why;
    if (was_active) ++preempted_;
    play_time_ = 0;
    last_tick_ = now;
    ROS_INFO("nbv_sim: executing a trajectory of %zu points over %.2f s", msg.points.size(), player_.endTime());
    return {};
  }

  /// The control loop: advance the trajectory, judge every state passed through, publish
  /// joint_states, hand the camera thread the state it renders from.
  void tick(const ros::TimerEvent&) {
    const ros::Time now = ros::Time::now();
    if (player_.active()) {
      // Trajectory time runs at the speed scaling and stands still while paused, so the arm
      // stays on the path and arrives late (a UR's scaled_pos_joint_traj_controller).
      double scaling = p_.speed_scaling;
      pnh_.getParamCached("speed_scaling", scaling);
      if (!(scaling > 0 && scaling <= 1)) scaling = p_.speed_scaling;
      if (!paused_) play_time_ += (now - last_tick_).toSec() * scaling;
      const TrajectorySample s = player_.sample(play_time_);
      moveTo(s.q);
      qd_ = paused_ ? VectorX::Zero(robot_.dof()) : VectorX(s.qd * scaling);
      if (s.done) {
        player_.clear();
        ++executed_;
        endGoal(control_msgs::FollowJointTrajectoryResult::SUCCESSFUL, "");
        publishJudge();
      } else if (p_.abort_goals_after_s > 0 && action_->isActive() && play_time_ > p_.abort_goals_after_s) {
        player_.clear();
        qd_.setZero();
        ++preempted_;
        char buf[160];
        std::snprintf(buf, sizeof buf, "failure injection: abort_goals_after_s %.2f s (joint error beyond the path "
                      "tolerance)", p_.abort_goals_after_s);
        endGoal(control_msgs::FollowJointTrajectoryResult::PATH_TOLERANCE_VIOLATED, buf);
        publishJudge();
      }
    }
    last_tick_ = now;
    sensor_msgs::JointState js;
    js.header.stamp = now;
    js.name = robot_.jointNames();
    const VectorX q = arm_->joints();
    js.position.assign(q.data(), q.data() + q.size());
    js.velocity.assign(qd_.data(), qd_.data() + qd_.size());
    joint_pub_.publish(js);
    std::lock_guard<std::mutex> lock(snapshot_mutex_);
    snapshot_q_ = q;
    snapshot_stamp_ = now;
  }

  /// Moves the simulated arm to q in steps of at most judge_step_rad per joint; the arm's judge
  /// checks each. A contact is a run of consecutive colliding states.
  void moveTo(const VectorX& q) {
    const VectorX from = arm_->joints();
    const double largest = (q - from).cwiseAbs().maxCoeff();
    const int steps = std::max(1, static_cast<int>(std::ceil(largest / p_.judge_step_rad)));
    bool changed = false;
    for (int k = 1; k <= steps; ++k) {
      const VectorX qk = from + (q - from) * (double(k) / steps);
      const std::size_t before = arm_->collisions().size();
      const auto result = arm_->followPath({qk}, nullptr);
      if (!result.completed) {
        ROS_ERROR_THROTTLE(1.0, "nbv_sim: %s", result.message.c_str());
        return;
      }
      const bool colliding = arm_->collisions().size() > before;
      if (colliding && !in_contact_) {
        const auto& c = arm_->collisions().back();
        contacts_.push_back({ros::Time::now().toSec(), c.link, c.object,
                             std::vector<double>(qk.data(), qk.data() + qk.size())});
        ROS_WARN("nbv_sim: collision %zu: %s touches %s", contacts_.size(), c.link.c_str(), c.object.c_str());
        changed = true;
      }
      in_contact_ = colliding;
    }
    if (changed) publishJudge();
  }

  struct Contact {
    double time_s;
    std::string link, object;
    std::vector<double> joints;
  };

  void publishJudge() {
    std_msgs::UInt32 n;
    n.data = static_cast<std::uint32_t>(contacts_.size());
    collisions_pub_.publish(n);
    nlohmann::json report = {{"scene", scene_.name},
                             {"scene_file", scene_.file},
                             {"collisions", contacts_.size()},
                             {"colliding_states", arm_->collisions().size()},
                             {"states_checked", arm_->statesChecked()},
                             {"trajectories",
                              {{"received", received_},
                               {"executed", executed_},
                               {"dropped", dropped_},
                               {"rejected", rejected_},
                               {"preempted", preempted_}}},
                             {"clouds_published", clouds_.load()}};
    nlohmann::json list = nlohmann::json::array();
    for (const Contact& c : contacts_)
      list.push_back({{"time_s", c.time_s}, {"link", c.link}, {"object", c.object}, {"joints", c.joints}});
    report["contacts"] = list;
    std_msgs::String s;
    s.data = report.dump();
    report_pub_.publish(s);
  }

  /// Renders at cloud_rate_hz from the latest published joint state, stamped with that state's
  /// time, so a tf lookup at the cloud's stamp finds exactly the pose it was rendered from.
  void cloudLoop() {
    ros::WallRate rate(p_.cloud_rate_hz);
    while (!stop_ && ros::ok()) {
      VectorX q;
      ros::Time stamp;
      {
        std::lock_guard<std::mutex> lock(snapshot_mutex_);
        q = snapshot_q_;
        stamp = snapshot_stamp_;
      }
      if (q.size() != 0) {
        snapshot_arm_->set(q);
        const std::optional<PointCloud> cloud = camera_->capture();
        publishCloud(cloud ? *cloud : PointCloud{}, robot_.cameraPose(q).inverse(), stamp);
        if (!p_.depth_image.empty()) publishDepth(cloud ? *cloud : PointCloud{}, robot_.cameraPose(q).inverse(), stamp);
      }
      rate.sleep();
    }
  }

  void publishCloud(const PointCloud& cloud, const Isometry3& T_C_W, const ros::Time& stamp) {
    sensor_msgs::PointCloud2 msg;
    msg.header.stamp = stamp;
    msg.header.frame_id = p_.camera_frame;
    sensor_msgs::PointCloud2Modifier modifier(msg);
    modifier.setPointCloud2FieldsByString(1, "xyz");
    modifier.resize(cloud.size());
    msg.height = 1;
    msg.width = static_cast<std::uint32_t>(cloud.size());
    msg.is_dense = !p_.nan_clouds;
    sensor_msgs::PointCloud2Iterator<float> x(msg, "x"), y(msg, "y"), z(msg, "z");
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (const Vec3f& pw : cloud.points_W) {
      const Vec3 pc = T_C_W * pw.cast<double>();
      *x = p_.nan_clouds ? nan : static_cast<float>(pc.x());
      *y = p_.nan_clouds ? nan : static_cast<float>(pc.y());
      *z = p_.nan_clouds ? nan : static_cast<float>(pc.z());
      ++x, ++y, ++z;
    }
    cloud_pub_.publish(msg);
    ++clouds_;
  }

  /// The frame as a depth camera driver publishes it: each point back in the pixel it was rendered
  /// for (its ray through the pixel's centre), depth = its z; a pixel with no point is no return
  /// (also one whose surface was nearer than min range: a real sensor's 0 too).
  void publishDepth(const PointCloud& cloud, const Isometry3& T_C_W, const ros::Time& stamp) {
    sensor_sim::DepthImageFrame frame = sensor_sim::renderDepthImage(cloud, T_C_W, cfg_.exploration.camera, p_.depth_image);
    sensor_msgs::Image img;
    img.header.stamp = stamp;
    img.header.frame_id = p_.camera_frame;
    img.width = frame.width;
    img.height = frame.height;
    img.encoding = frame.encoding;
    img.is_bigendian = frame.big_endian;
    img.step = frame.step;
    img.data = std::move(frame.data);
    sensor_msgs::CameraInfo info;
    info.header = img.header;
    info.width = img.width;
    info.height = img.height;
    info.distortion_model = "plumb_bob";
    info.D.assign(5, 0.0);
    std::copy(frame.K.begin(), frame.K.end(), info.K.begin());
    info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    std::copy(frame.P.begin(), frame.P.end(), info.P.begin());
    info_pub_.publish(info);
    depth_pub_.publish(img);
  }

  ros::NodeHandle nh_, pnh_;
  SimParams p_;
  // The world as `nbv explore` sets it up (SimWorld): the same config and seed draw the same noise.
  std::unique_ptr<simulation::SimWorld> world_;
  const simulation::RunConfig& cfg_;
  const scene::Scene& scene_;
  const robot::RobotConfig& robot_config_;
  const robot::RobotModel& robot_;
  std::unique_ptr<simulation::SimulatedArm> arm_;  // control loop only
  std::unique_ptr<simulation::SnapshotArm> snapshot_arm_;  // camera thread only
  std::unique_ptr<simulation::SimulatedCamera> camera_;  // camera thread only

  TrajectoryPlayer player_;
  double play_time_ = 0;  ///< trajectory time of the running trajectory (scaled, paused)
  ros::Time last_tick_;
  bool paused_ = false;
  std::unique_ptr<ActionServer> action_;
  ros::ServiceServer pause_srv_;
  VectorX qd_;
  bool in_contact_ = false;
  std::vector<Contact> contacts_;
  std::size_t received_ = 0, executed_ = 0, dropped_ = 0, rejected_ = 0, preempted_ = 0;
  std::atomic<std::size_t> clouds_{0};

  std::mutex snapshot_mutex_;
  VectorX snapshot_q_;
  ros::Time snapshot_stamp_;
  std::atomic<bool> stop_{false};
  std::thread cloud_thread_;

  ros::Publisher depth_pub_, info_pub_;
  ros::Publisher cloud_pub_, joint_pub_, collisions_pub_, report_pub_;
  ros::Subscriber traj_sub_;
  ros::Timer tick_timer_;
  tf2_ros::StaticTransformBroadcaster static_tf_;
};

}  // namespace
}  // namespace nbv::ros_sim

int main(int argc, char** argv) {
  // rosconsole writes INFO to stdout: line-buffered, so a launch log shows it as it happens.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  ros::init(argc, argv, "nbv_sim");
  ros::NodeHandle nh, pnh("~");
  std::unique_ptr<nbv::ros_sim::SimNode> node;
  // Bad input stops the node at start-up with the CLI's message and exit code (2), so a launch
  // with a bad scene or config fails the way `nbv explore` would.
  const int status = nbv::runReportingErrors(
      [&] {
        node = std::make_unique<nbv::ros_sim::SimNode>(nh, pnh, nbv::ros_sim::readParams(pnh));
        return 0;
      },
      [](const char* what) { ROS_FATAL("nbv_sim: %s", what); });
  if (!node) return status;
  node->start();
  ros::spin();
  node.reset();
  return 0;
}
