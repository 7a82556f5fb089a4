#include "explorer_node.hpp"

#include <geometry_msgs/PoseArray.h>
#include <nav_msgs/Path.h>
#include <octomap_msgs/Octomap.h>
#include <tf2_eigen/tf2_eigen.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <tuple>

#include "conversions.hpp"
#include "nbv/core/data_path.hpp"
#include "nbv/core/error.hpp"
#include "nbv/core/yaml.hpp"
#include "nbv/io/engine_config.hpp"
#include "nbv/io/run_writer.hpp"
#include "nbv/planning/motion_planner.hpp"
#include "nbv/robot/hand_eye.hpp"

namespace nbv::ros_node {

namespace {

// Sections of `nbv explore --config` that belong to the simulator: accepted, so one file serves
// both front ends, and ignored here (a real camera has its own noise; there is no ground truth).
const std::vector<std::string> kSimulatorSections = {"noise", "oracle"};

template <typename T>
T param(const ros::NodeHandle& pnh, const std::string& name, const T& fallback) {
  T v = fallback;
  pnh.param(name, v, fallback);
  return v;
}

double positive(const ros::NodeHandle& pnh, const std::string& name, double fallback) {
  const double v = param(pnh, name, fallback);
  if (!(v > 0) || !std::isfinite(v))
    throw InputError("~" + name, "", "must be a positive number, got " + std::to_string(v));
  return v;
}

Vec3 vec3Param(const ros::NodeHandle& pnh, const std::string& name) {
  std::vector<double> v;
  if (!pnh.getParam(name, v)) throw InputError("~" + name, "", "required: [x, y, z] in the world frame (metres)");
  if (v.size() != 3) throw InputError("~" + name, "", "expected 3 numbers, got " + std::to_string(v.size()));
  return Vec3(v[0], v[1], v[2]);
}

/// ~next_best_view's words on its plan: where the path goes, or how each attempt failed.
/// `rank`: the planned candidate's place in prop.order (-1: none).
std::string planMessage(const exploration::ViewProposal& prop, int rank) {
  if (rank >= 0)
    return "; planned " + std::to_string(prop.path.size()) + " waypoints to candidate " + std::to_string(rank);
  std::string why = "; no path: every plan failed (";
  for (std::size_t k = 0; k < prop.order.size(); ++k) {
    const planning::PlanStatus st = prop.record.candidates[prop.order[k]].plan_status;
    if (st == planning::PlanStatus::NotTried) break;
    why += (k ? ", " : "") + std::string("candidate ") + std::to_string(k) + ": " + planning::toString(st);
  }
  return why + ")";
}

}  // namespace

NodeParams readParams(const ros::NodeHandle& pnh) {
  NodeParams p;
  const std::string file = param<std::string>(pnh, "config_file", "");
  if (!file.empty()) {
    // Read as the CLI reads it, so a bad value gives the CLI's message naming this file.
    p.config = io::readExplorationConfig(YamlReader::fromFile(file), kSimulatorSections);
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    p.config_text = text.str();
    p.config_name = file;
  } else if (pnh.hasParam("config")) {
    XmlRpc::XmlRpcValue v;
    pnh.getParam("config", v);
    p.config_name = pnh.resolveName("config") + " (parameter server)";
    p.config_text = toYaml(v);
    p.config = io::readExplorationConfig(YamlReader::fromString(p.config_text, p.config_name), kSimulatorSections);
  } else {
    p.config_name = "defaults";
    p.config = io::readExplorationConfig(YamlReader::fromString("", p.config_name));
  }
  p.config.validate(p.config_name);

  p.robot = robot::loadRobotConfig(param<std::string>(pnh, "robot_file", dataPath("robots/ur10e.yaml")));
  p.base_frame = param<std::string>(pnh, "base_frame", p.robot.base_link);
  p.exploration_volume = Aabb{vec3Param(pnh, "exploration_volume/min"), vec3Param(pnh, "exploration_volume/max")};
  if (!(p.exploration_volume.min.array() < p.exploration_volume.max.array()).all())
    throw InputError("~exploration_volume", "", "min must be below max on every axis");
  p.robot_tf_timeout_s = positive(pnh, "robot_tf_timeout", 5.0);
  p.camera_frame = param<std::string>(pnh, "camera_frame", param<std::string>(pnh, "sensor_frame", ""));
  p.run_dir = param<std::string>(pnh, "run_dir", "");
  p.publish_free_and_unknown = param(pnh, "publish_free_and_unknown", true);
  p.capture_settle_s = positive(pnh, "capture_settle_s", p.capture_settle_s);
  p.capture_settle_tolerance_rad = positive(pnh, "capture_settle_tolerance_rad", p.capture_settle_tolerance_rad);
  p.capture_timeout_s = positive(pnh, "capture_timeout_s", p.capture_timeout_s);
  p.capture_while_moving = param(pnh, "capture_while_moving", false);

  p.camera.world_frame = param<std::string>(pnh, "world_frame", "world");
  p.camera.sensor_frame = param<std::string>(pnh, "sensor_frame", "");
  p.camera.tf_timeout_s = positive(pnh, "tf_timeout", 0.5);
  p.camera.cloud_timeout_s = positive(pnh, "cloud_timeout", 3.0);
  if (p.camera.world_frame.empty()) throw InputError("~world_frame", "", "must not be empty");
  p.camera.depth_image = param(pnh, "depth_image", false);
  p.camera.no_return_depth_m = p.config.reportsNoReturn() ? p.config.camera.max_range_m : 0.0;

  p.arm = readArmParams(pnh, p.robot.file);
  return p;
}

exploration::ExplorationConfig goalConfig(const NodeParams& p, const std::string& overrides_yaml) {
  if (overrides_yaml.empty()) return p.config;
  const std::string name = p.config_name + " + goal config_overrides_yaml";
  const std::string merged = mergeYaml(p.config_text, overrides_yaml, name);
  exploration::ExplorationConfig c =
      io::readExplorationConfig(YamlReader::fromString(merged, name), kSimulatorSections);
  c.validate(name);
  return c;
}

/// The node's output topics, and the observer that feeds them and the action's feedback.
class ExplorerNode::Publisher {
 public:
  Publisher(ros::NodeHandle& pnh, const NodeParams& p) : p_(p) {
    markers_ = pnh.advertise<visualization_msgs::MarkerArray>("markers", 1, true);
    candidates_ = pnh.advertise<geometry_msgs::PoseArray>("candidates", 1, true);
    path_ = pnh.advertise<nav_msgs::Path>("path", 1, true);
    octomap_ = pnh.advertise<octomap_msgs::Octomap>("octomap", 1, true);
  }

  void map(const map::OccupancyMap& m) { octomap_.publish(toOctomapMsg(m, p_.camera.world_frame)); }

  void iteration(const map::OccupancyMap& m, const exploration::IterationRecord* rec, const sensor::CameraIntrinsics& cam,
                 const robot::RobotModel& robot) {
    markers_.publish(iterationMarkers(m, rec, cam, p_.camera.world_frame, p_.publish_free_and_unknown));
    if (!rec) return;
    geometry_msgs::PoseArray poses;
    poses.header.frame_id = p_.camera.world_frame;
    poses.header.stamp = ros::Time::now();
    for (const auto& c : rec->candidates) poses.poses.push_back(toPose(c.candidate.T_W_C));
    candidates_.publish(poses);
    if (!rec->joint_path.empty()) {
      std::vector<Isometry3> camera;
      for (const VectorX& q : rec->joint_path) camera.push_back(robot.cameraPose(q));
      path_.publish(cameraPath(camera, p_.camera.world_frame));
    }
  }

 private:
  const NodeParams& p_;
  ros::Publisher markers_, candidates_, path_, octomap_;
};

namespace {

/// Action feedback and topics from the loop's events (on the loop's thread).
class RosObserver : public exploration::ExplorationObserver {
 public:
  using Feedback = nbv_explorer::ExploreFeedback;
  RosObserver(std::function<void(const Feedback&)> feedback, std::function<void(const map::OccupancyMap&)> on_map,
              std::function<void(const map::OccupancyMap&, const exploration::IterationRecord*)> on_iteration)
      : feedback_(std::move(feedback)), on_map_(std::move(on_map)), on_iteration_(std::move(on_iteration)) {}
  void onStart(const map::OccupancyMap& m, const Isometry3&) override {
    known_ = m.stats().knownFraction();
    on_iteration_(m, nullptr);
    on_map_(m);
    send(0, "start");
  }
  void onStage(int iteration, const char* stage) override { send(iteration, stage); }
  void onIteration(const exploration::IterationRecord& r, const map::OccupancyMap& m) override {
    known_ = r.stats_after.knownFraction();
    best_ = r.best_score;
    if (!r.fault.empty()) last_fault_ = r.fault;
    on_iteration_(m, &r);
    on_map_(m);
    send(r.iteration, "iteration");
  }
  /// The last fault of the world an iteration met (the arm's reason), empty when none.
  const std::string& lastFault() const { return last_fault_; }
  void onFinish(const exploration::RunSummary&, const map::OccupancyMap& m) override { on_map_(m); }

 private:
  void send(int iteration, const char* stage) {
    Feedback f;
    f.iteration = static_cast<std::uint32_t>(std::max(0, iteration));
    f.known_fraction = known_;
    f.best_score = best_;
    f.stage = stage;
    feedback_(f);
  }
  std::function<void(const Feedback&)> feedback_;
  std::function<void(const map::OccupancyMap&)> on_map_;
  std::function<void(const map::OccupancyMap&, const exploration::IterationRecord*)> on_iteration_;
  double known_ = 0, best_ = 0;
  std::string last_fault_;
};

}  // namespace

ExplorerNode::ExplorerNode(ros::NodeHandle nh, ros::NodeHandle pnh, NodeParams params)
    : nh_(nh),
      pnh_(pnh),
      p_(std::move(params)),
      tf_listener_(tf_),
      camera_(nh_, tf_, p_.camera),
      arm_(nh_, p_.arm),
      pub_(std::make_unique<Publisher>(pnh_, p_)),
      explorer_config_(p_.config),
      server_(pnh_, "explore", [this](const nbv_explorer::ExploreGoalConstPtr& g) { execute(g); }, false) {
  nbv_srv_ = pnh_.advertiseService("next_best_view", &ExplorerNode::nextBestView, this);
  capture_srv_ = pnh_.advertiseService("capture", &ExplorerNode::capture, this);
  save_srv_ = pnh_.advertiseService("save_map", &ExplorerNode::saveMap, this);
  reset_srv_ = pnh_.advertiseService("reset", &ExplorerNode::reset, this);
  server_.registerPreemptCallback([this] { onPreempt(); });
  server_.start();
  if (p_.capture_while_moving) follow_thread_ = std::thread([this] { followMotion(); });
  ROS_INFO("nbv_explorer: ready (config %s, world frame '%s', action %s)", p_.config_name.c_str(),
           p_.camera.world_frame.c_str(), pnh_.resolveName("explore").c_str());
}

ExplorerNode::~ExplorerNode() {
  quit_ = true;
  if (follow_thread_.joinable()) follow_thread_.join();
  if (auto* e = running_.load()) e->requestStop();
  arm_.abort();
  server_.shutdown();
}

const robot::RobotModel& ExplorerNode::robot() {
  if (robot_) return *robot_;
  std::string err;
  if (!tf_.canTransform(p_.camera.world_frame, p_.base_frame, ros::Time(0), ros::Duration(p_.robot_tf_timeout_s), &err))
    throw RunError("no transform from the robot's base frame '" + p_.base_frame + "' to the world frame '" +
                   p_.camera.world_frame + "' within " + std::to_string(p_.robot_tf_timeout_s) +
                   " s (robot_tf_timeout): " + err);
  const Isometry3 T_W_B = tf2::transformToEigen(tf_.lookupTransform(p_.camera.world_frame, p_.base_frame, ros::Time(0)));
  robot_ = std::make_unique<robot::RobotModel>(p_.robot, T_W_B);
  arm_.setRobot(robot_.get());
  checkHandEye(*robot_);
  return *robot_;
}

void ExplorerNode::checkHandEye(const robot::RobotModel& r) {
  if (p_.camera_frame.empty()) return;
  const std::string& tip = p_.robot.tip_link;
  std::string err;
  if (!tf_.canTransform(tip, p_.camera_frame, ros::Time(0), ros::Duration(p_.robot_tf_timeout_s), &err)) {
    ROS_WARN("nbv_explorer: cannot check the hand-eye transform: no tf from '%s' to '%s' (%s); using %s's",
             tip.c_str(), p_.camera_frame.c_str(), err.c_str(), p_.robot.file.c_str());
    return;
  }
  const Isometry3 T_tf = tf2::transformToEigen(tf_.lookupTransform(tip, p_.camera_frame, ros::Time(0)));
  if (const auto differ = robot::handEyeMismatch(r.T_F_C(), p_.robot.file, T_tf, "tf " + tip + " -> " + p_.camera_frame))
    ROS_ERROR("nbv_explorer: %s; the views are planned with %s's: fix the robot file or the tf tree",
              differ->c_str(), p_.robot.file.c_str());
  else  // said, so a log shows the check ran (a missing tf only warns)
    ROS_INFO("nbv_explorer: the hand-eye transform of %s agrees with tf %s -> %s", p_.robot.file.c_str(), tip.c_str(),
             p_.camera_frame.c_str());
}

std::unique_ptr<exploration::Explorer> ExplorerNode::makeExplorer(const exploration::ExplorationConfig& config) {
  const robot::RobotModel& r = robot();
  if (!arm_.waitForJointStates(p_.arm.follow.joint_states_timeout_s))
    throw RunError("no joint_states with the arm's joints on '" + nh_.resolveName("joint_states") + "' within " +
                   std::to_string(p_.arm.follow.joint_states_timeout_s) + " s (joint_states_timeout)");
  return std::make_unique<exploration::Explorer>(config, r, p_.exploration_volume, camera_, arm_);
}

std::pair<std::string, io::RunDirectoryLock> ExplorerNode::claimRunDir() {
  namespace fs = std::filesystem;
  // Enough for any run directory shared by a few nodes; a bound so a directory we may never write
  // ends the goal with a named error instead of a search.
  constexpr int kMaxSkippedRunDirs = 1000;
  if (p_.run_dir.empty()) {
    std::string tmpl = (fs::temp_directory_path() / "nbv_explorer_XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw RunError("cannot create a run directory under " + fs::temp_directory_path().string());
    p_.run_dir = tmpl;
    ROS_INFO("nbv_explorer: run directories under %s (~run_dir)", p_.run_dir.c_str());
  }
  std::string refused;
  for (int skipped = 0; skipped < kMaxSkippedRunDirs; ++skipped) {
    const std::string dir = (fs::path(p_.run_dir) / ("goal_" + std::to_string(++goals_))).string();
    try {
      return {dir, io::claimNewRunDirectory(dir, /*force=*/false)};
    } catch (const InputError& e) {
      refused = e.what();
      ROS_INFO("nbv_explorer: skipping run directory %s: %s", dir.c_str(), e.what());
    }
  }
  throw RunError("no free run directory under ~run_dir " + p_.run_dir + " after " + std::to_string(kMaxSkippedRunDirs) +
                 " tries; the last: " + refused);
}

void ExplorerNode::onPreempt() {
  // Between stages the loop stops at its next safe point; a motion in progress is stopped now.
  if (auto* e = running_.load()) e->requestStop();
  if (goal_active_) arm_.abort();
}

void ExplorerNode::execute(const nbv_explorer::ExploreGoalConstPtr& goal) {
  goal_active_ = true;
  arm_.clearAbort();
  nbv_explorer::ExploreResult result;
  auto finishWith = [&](const std::string& reason, const std::string& message, bool aborted) {
    result.stop_reason = reason;
    if (result.summary_json.empty()) result.summary_json = nlohmann::json{{"status", "failed"}, {"error", message}}.dump();
    running_ = nullptr;
    goal_active_ = false;
    if (aborted) server_.setAborted(result, message);
  };
  std::unique_lock<std::mutex> lock(explorer_mutex_);
  std::unique_ptr<io::RunWriter> writer;
  io::RunDirectoryLock run_lock;  // held until the goal ends, as the CLI holds its --out
  try {
    exploration::ExplorationConfig cfg = goalConfig(p_, goal->config_overrides_yaml);
    if (goal->max_iterations > 0) cfg.stop.max_iterations = static_cast<int>(goal->max_iterations);
    explorer_.reset();
    explorer_started_ = false;
    explorer_ = makeExplorer(cfg);
    explorer_config_ = cfg;
    std::string dir;
    std::tie(dir, run_lock) = claimRunDir();
    io::RunMetadata meta{"ros", "", cfg.seed, io::toJson(cfg), io::toYaml(cfg), /*world_digest=*/""};
    writer = std::make_unique<io::RunWriter>(dir, meta, io::RunJudges{});
    ROS_INFO("nbv_explorer: goal %d: exploring (up to %d iterations), run directory %s", goals_,
             cfg.stop.max_iterations, dir.c_str());
  } catch (const InputError& e) {
    return finishWith("error", std::string("bad goal: ") + e.what(), true);
  } catch (const std::exception& e) {
    return finishWith("error", e.what(), true);
  }

  exploration::Explorer& ex = *explorer_;
  running_ = &ex;
  if (server_.isPreemptRequested()) ex.requestStop();
  const robot::RobotModel& r = *robot_;
  const sensor::CameraIntrinsics cam = explorer_config_.camera;
  RosObserver ros_obs([this](const nbv_explorer::ExploreFeedback& f) { server_.publishFeedback(f); },
                      [this](const map::OccupancyMap& m) { pub_->map(m); },
                      [this, &cam, &r](const map::OccupancyMap& m, const exploration::IterationRecord* rec) {
                        pub_->iteration(m, rec, cam, r);
                      });
  exploration::ObserverList obs({writer.get(), &ros_obs});
  exploration::RunSummary summary;
  try {
    summary = ex.run(&obs, [&] {
      explorer_started_ = true;
      if (!ros::ok() || server_.isPreemptRequested()) ex.requestStop();
      // The mutex is released between iterations so ~save_map can take the map in between.
      lock.unlock();
      std::this_thread::yield();
      lock.lock();
    });
    explorer_started_ = true;
  } catch (const std::exception& e) {
    // InputError from the loop (a config the engine rejects late): the run ends, named.
    writer->writeFailure(e.what());
    result.summary_json = writer->summary().dump();
    return finishWith("error", e.what(), true);
  }

  nlohmann::json s = writer->summary();
  const CameraCounts cc = camera_.counts();
  s["ros"] = {{"clouds_received", cc.received},
              {"clouds_integrated", cc.integrated},
              {"clouds_dropped_no_transform", cc.dropped_no_tf},
              {"clouds_dropped_no_finite_point", cc.dropped_no_finite_point},
              {"clouds_dropped_malformed", cc.dropped_bad},
              {"camera_last_problem", cc.last_problem},
              {"last_fault", ros_obs.lastFault()},
              {"run_dir", writer->outDir()}};
  const exploration::StopReason reason = summary.stop_reason;
  result.stop_reason = exploration::toString(reason);
  result.iterations = static_cast<std::uint32_t>(summary.iterations);
  result.known_fraction = summary.final_stats.knownFraction();
  result.pose_distance_m = summary.pose_distance_m;
  result.camera_path_m = summary.camera_path_m;
  result.summary_json = s.dump();
  running_ = nullptr;
  goal_active_ = false;
  std::string message = std::string(exploration::toString(reason)) + " after " + std::to_string(summary.iterations) +
                        " iterations";
  if (!summary.error.empty()) message += ": " + summary.error;
  if (reason == exploration::StopReason::SensorFailure && !cc.last_problem.empty())
    message += " (camera: " + cc.last_problem + ")";
  if (reason == exploration::StopReason::ArmFailure && !ros_obs.lastFault().empty())
    message += " (last fault: " + ros_obs.lastFault() + ")";
  ROS_INFO("nbv_explorer: goal %d: %s, known %.1f%%", goals_, message.c_str(), 100 * result.known_fraction);
  if (reason == exploration::StopReason::Interrupted && server_.isPreemptRequested()) {
    server_.setPreempted(result, message);
  } else if (exploration::isFailure(reason) || reason == exploration::StopReason::Interrupted) {
    server_.setAborted(result, message);
  } else {
    server_.setSucceeded(result, message);
  }
}

bool ExplorerNode::nextBestView(nbv_explorer::NextBestView::Request& req, nbv_explorer::NextBestView::Response& res) {
  if (goal_active_) {
    res.ok = false;
    res.message = "busy: an Explore goal is running (its candidates are on ~candidates and ~markers)";
    return true;
  }
  std::lock_guard<std::mutex> lock(explorer_mutex_);
  try {
    const exploration::ViewProposal prop = startedExplorer().proposeViews(
        req.plan_path ? exploration::ProposalPath::Plan : exploration::ProposalPath::None);
    pub_->iteration(explorer_->map(), &prop.record, explorer_config_.camera, robot());
    res.header.frame_id = p_.camera.world_frame;
    res.header.stamp = ros::Time::now();
    res.joint_names = robot().jointNames();
    std::size_t n = req.max_candidates ? std::min<std::size_t>(req.max_candidates, prop.order.size())
                                       : prop.order.size();
    res.path_candidate = -1;
    if (prop.record.chosen) {
      const std::size_t rank =
          static_cast<std::size_t>(std::find(prop.order.begin(), prop.order.end(), *prop.record.chosen) - prop.order.begin());
      res.path_candidate = static_cast<std::int32_t>(rank);
      n = std::max(n, rank + 1);
      res.path = arm_.trajectoryFor(prop.path, /*with_start=*/true);
    }
    for (std::size_t k = 0; k < n; ++k) {
      const exploration::CandidateRecord& c = prop.record.candidates[prop.order[k]];
      res.poses.push_back(toPose(c.candidate.T_W_C));
      res.scores.push_back(c.score);
      res.utilities.push_back(c.utility);
      res.joint_positions.insert(res.joint_positions.end(), c.candidate.joints.data(),
                                 c.candidate.joints.data() + c.candidate.joints.size());
    }
    res.ok = true;
    res.done = prop.done;
    res.message = std::to_string(prop.order.size()) + " candidates" +
                  (prop.order.empty() ? " (no reachable candidate view)" : ", best score " + std::to_string(prop.record.best_score));
    if (req.plan_path && !prop.order.empty()) res.message += planMessage(prop, res.path_candidate);
  } catch (const std::exception& e) {
    res.ok = false;
    res.message = e.what();
  }
  return true;
}

exploration::Explorer& ExplorerNode::startedExplorer() {
  if (!explorer_) explorer_ = makeExplorer(explorer_config_);
  if (!explorer_started_) {
    const exploration::StopReason r = explorer_->start(nullptr);
    if (r != exploration::StopReason::None) {
      explorer_.reset();
      throw RunError(std::string("the first frame failed: ") + exploration::toString(r) +
                     (camera_.counts().last_problem.empty() ? "" : " (camera: " + camera_.counts().last_problem + ")"));
    }
    explorer_started_ = true;
    pub_->map(explorer_->map());
  }
  return *explorer_;
}

void ExplorerNode::waitForStillArm(double settle_s, double tolerance_rad, double timeout_s) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_s);
  VectorX anchor = arm_.joints();
  ros::WallTime still_since = ros::WallTime::now();
  while (ros::ok()) {
    const VectorX q = arm_.joints();
    if ((q - anchor).cwiseAbs().maxCoeff() > tolerance_rad) {
      anchor = q;
      still_since = ros::WallTime::now();
    } else if ((ros::WallTime::now() - still_since).toSec() >= settle_s) {
      return;
    }
    if (ros::WallTime::now() > end)
      throw RunError("the arm did not settle within capture_timeout_s = " + std::to_string(timeout_s) +
                     " s (joints moving by more than capture_settle_tolerance_rad = " + std::to_string(tolerance_rad) +
                     " rad)");
    ros::WallDuration(0.01).sleep();
  }
  throw RunError("shutting down");
}

void ExplorerNode::followMotion() {
  std::optional<VectorX> last;
  while (!quit_ && ros::ok()) {
    ros::WallDuration(0.02).sleep();
    if (goal_active_) continue;
    std::unique_lock<std::mutex> lock(explorer_mutex_);
    if (!explorer_ || !explorer_started_) continue;
    try {
      const VectorX q = arm_.joints();
      if (last && (q - *last).cwiseAbs().maxCoeff() <= p_.capture_settle_tolerance_rad) continue;
      if (last) explorer_->capture(exploration::CaptureKind::OnTheWay);
      last = q;
    } catch (const std::exception& e) {
      ROS_WARN_THROTTLE(5, "nbv_explorer: capture_while_moving: %s", e.what());
    }
  }
}

bool ExplorerNode::capture(nbv_explorer::Capture::Request& req, nbv_explorer::Capture::Response& res) {
  if (goal_active_) {
    res.ok = false;
    res.message = "busy: an Explore goal is running (it moves the arm itself)";
    return true;
  }
  std::lock_guard<std::mutex> lock(explorer_mutex_);
  try {
    if (!(req.settle_s >= 0) || !std::isfinite(req.settle_s))
      throw InputError("settle_s", "", "must be >= 0 and finite, got " + std::to_string(req.settle_s));
    if (!explorer_) explorer_ = makeExplorer(explorer_config_);
    waitForStillArm(req.settle_s > 0 ? req.settle_s : p_.capture_settle_s, p_.capture_settle_tolerance_rad,
                    p_.capture_timeout_s);
    const exploration::CaptureResult c = explorer_->capture(exploration::CaptureKind::View);
    explorer_started_ = true;
    pub_->map(explorer_->map());
    res.revealed_voxels = c.revealed;
    res.unknown_voxels = c.stats_after.unknown;
    res.known_fraction = c.stats_after.knownFraction();
    res.pose_distance_m = c.pose_distance_m;
    res.self_filtered_points = c.self_filtered_points;
    res.header.frame_id = p_.camera.world_frame;
    res.header.stamp = ros::Time::now();
    res.camera_pose = toPose(c.T_W_C);
    res.ok = true;
    res.message = "revealed " + std::to_string(c.revealed) + " voxels, known " +
                  std::to_string(100 * res.known_fraction) + " %";
  } catch (const std::exception& e) {
    if (!explorer_started_) explorer_.reset();  // no first frame: the next call starts afresh
    res.ok = false;
    res.message = e.what();
    if (!camera_.counts().last_problem.empty()) res.message += " (camera: " + camera_.counts().last_problem + ")";
  }
  return true;
}

bool ExplorerNode::saveMap(nbv_explorer::SaveMap::Request& req, nbv_explorer::SaveMap::Response& res) {
  std::lock_guard<std::mutex> lock(explorer_mutex_);
  try {
    if (!explorer_ || !explorer_started_) throw RunError("no map yet (run an Explore goal or call ~next_best_view)");
    if (req.path.empty()) throw InputError("path", "", "empty (give a .bt or .ot file)");
    explorer_->map().save(req.path);
    res.ok = true;
    res.message = "wrote " + req.path;
  } catch (const std::exception& e) {
    res.ok = false;
    res.message = e.what();
  }
  return true;
}

bool ExplorerNode::reset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  if (goal_active_) {
    res.success = false;
    res.message = "busy: an Explore goal is running (cancel it first)";
    return true;
  }
  std::lock_guard<std::mutex> lock(explorer_mutex_);
  explorer_.reset();
  explorer_started_ = false;
  explorer_config_ = p_.config;
  res.success = true;
  res.message = "map and exploration state cleared";
  return true;
}

}  // namespace nbv::ros_node
