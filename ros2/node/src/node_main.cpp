// nbv_ros2: the exploration engine as a ROS 2 node over Cyclone DDS (docs/ROS2.md). It joins the
// domain ROS_DOMAIN_ID names (Cyclone reads CYCLONEDDS_URI), takes clouds, joint_states and tf from
// the graph, commands the arm on the controller's trajectory topic, runs one exploration through
// the shared loop (Explorer::run) into a run directory, and serves the map transient-local on
// /nbv_explorer/octomap until it is stopped (SIGINT or SIGTERM). A thin layer: every decision is
// the engine's.
#include <CLI/CLI.hpp>

#include <cmath>
#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "cli_parameters.hpp"
#include "explore_action.hpp"
#include "ros2_interfaces.hpp"
#include "nbv/core/data_path.hpp"
#include "nbv/core/error.hpp"
#include "nbv/core/exit_status.hpp"
#include "nbv/core/yaml.hpp"
#include "nbv/exploration/explorer.hpp"
#include "nbv/io/engine_config.hpp"
#include "nbv/io/run_writer.hpp"
#include "nbv_explorer/srv/Capture_rpc.h"
#include "nbv_explorer/srv/NextBestView_rpc.h"
#include "nbv_explorer/srv/SaveMap_rpc.h"

namespace {

std::atomic<bool> g_stop{false};
std::atomic<nbv::exploration::Explorer*> g_running{nullptr};

extern "C" void onSignal(int) {
  g_stop = true;
  if (auto* e = g_running.load()) e->requestStop();
}

// Sections of `nbv explore --config` that belong to the simulator: accepted, so one file serves
// both front ends, and ignored here (as the ROS 1 node does).
const std::vector<std::string> kSimulatorSections = {"noise", "oracle"};

struct Options {
  std::string config_file, robot_file = nbv::dataPath("robots/ur10e.yaml"), base_frame, run_dir;
  std::vector<double> volume_min, volume_max;
  double robot_tf_timeout_s = 5.0;
  // Advisor mode (the ROS 1 node's ~capture): no exploration at start-up; the user's motion stack
  // moves the arm and calls capture, which waits for the joints to settle and integrates a frame.
  bool advisor = false;
  // The ROS 1 node's behaviour: no exploration at start-up; each Explore goal runs one.
  bool wait_for_goals = false;
  double capture_settle_s = 0.3, capture_settle_tolerance_rad = 0.002, capture_timeout_s = 10.0;
  // Advisor mode: after the first capture, a frame whenever the joints moved (the ROS 1 node's
  // ~capture_while_moving).
  bool capture_while_moving = false;
  nbv::ros2::CameraParams camera;
  nbv::ros2::ArmParams arm;
  // ROS 2's side: the node's names and remapping rules, and the parameters that are engine config
  // keys (ros_arguments.hpp, cli_parameters.hpp).
  nbv::ros2::NodeNames names;
  std::vector<nbv::ros2::Parameter> engine_params;
};

// The engine's config: the --config file (or the defaults) with the engine keys among the ROS 2
// parameters over it. Each source is read alone first, so that an unknown key is named with the
// file (or -p argument) that gave it.
nbv::exploration::ExplorationConfig readConfig(const Options& o) {
  using namespace nbv;
  std::string base, name = o.config_file.empty() ? "defaults" : o.config_file;
  if (!o.config_file.empty()) {
    std::ifstream in(o.config_file);
    std::stringstream text;
    text << in.rdbuf();
    base = text.str();
    io::readExplorationConfig(YamlReader::fromString(base, o.config_file), kSimulatorSections);
  }
  std::vector<std::string> sources;
  for (const ros2::Parameter& p : o.engine_params) {
    if (std::find(sources.begin(), sources.end(), p.source) != sources.end()) continue;
    sources.push_back(p.source);
    std::vector<ros2::Parameter> from_source;
    for (const ros2::Parameter& q : o.engine_params)
      if (q.source == p.source) from_source.push_back(q);
    io::readExplorationConfig(YamlReader::fromString(ros2::parametersAsYaml(from_source), p.source),
                              kSimulatorSections);
    name += " + " + p.source;
  }
  exploration::ExplorationConfig cfg =
      io::readExplorationConfig(YamlReader::fromString(ros2::parametersAsYaml(o.engine_params, base), name),
                                kSimulatorSections);
  cfg.validate(name);
  return cfg;
}

// The map on /nbv_explorer/octomap after the first frame and every iteration.
class MapPublisher : public nbv::exploration::ExplorationObserver {
 public:
  MapPublisher(nbv::ros2::Participant& p, const std::string& frame)
      : writer_(p, nbv::ros2::topicSpec(nbv::ros2::explorerTopics(), "/nbv_explorer/octomap")), frame_(frame) {}
  void onStart(const nbv::map::OccupancyMap& m, const nbv::Isometry3&) override { publish(m); }
  void onIteration(const nbv::exploration::IterationRecord& r, const nbv::map::OccupancyMap& m) override {
    if (!r.fault.empty()) last_fault_ = r.fault;
    publish(m);
  }
  void onFinish(const nbv::exploration::RunSummary&, const nbv::map::OccupancyMap& m) override { publish(m); }
  const std::string& lastFault() const { return last_fault_; }
  void publish(const nbv::map::OccupancyMap& m) { writer_.write(&nbv::ros2::octomapMessage(m, frame_, nbv::ros2::now())->msg); }

 private:
  nbv::ros2::Writer writer_;
  std::string frame_;
  std::string last_fault_;
};

using nbv::ros2::Shared;

using SaveMapRequest = nbv_rpc_nbv_explorer_srv_SaveMap_Request_;
using SaveMapReply = nbv_rpc_nbv_explorer_srv_SaveMap_Response_;

// ~save_map (ROS 1's service, same definition): writes the current map, .bt or .ot by extension.
void saveMap(Shared& shared, const SaveMapRequest& req, SaveMapReply& res, nbv::ros2::SampleStorage& storage) {
  std::string message;
  try {
    std::lock_guard<std::mutex> lock(shared.mutex);
    const std::string path = req.request.path_ ? req.request.path_ : "";
    if (!shared.explorer || !shared.started) throw nbv::RunError("no map yet (the exploration has not taken its first frame)");
    if (path.empty()) throw nbv::InputError("path", "", "empty (give a .bt or .ot file)");
    shared.explorer->map().save(path);
    res.response.ok_ = true;
    message = "wrote " + path;
  } catch (const std::exception& e) {
    res.response.ok_ = false;
    message = e.what();
  }
  res.response.message_ = storage.text(message);
}

using CaptureRequest = nbv_rpc_nbv_explorer_srv_Capture_Request_;
using CaptureReply = nbv_rpc_nbv_explorer_srv_Capture_Response_;

// Waits until the joints stay within tolerance_rad for settle_s; RunError after timeout_s.
void waitForStillArm(const nbv::ros2::Ros2Arm& arm, double settle_s, double tolerance_rad, double timeout_s) {
  const double end = nbv::ros2::now() + timeout_s;
  nbv::VectorX anchor = arm.joints();
  double still_since = nbv::ros2::now();
  for (;;) {
    const nbv::VectorX q = arm.joints();
    if ((q - anchor).cwiseAbs().maxCoeff() > tolerance_rad) {
      anchor = q;
      still_since = nbv::ros2::now();
    } else if (nbv::ros2::now() - still_since >= settle_s) {
      return;
    }
    if (nbv::ros2::now() > end)
      throw nbv::RunError("the arm did not settle within capture_timeout_s = " + std::to_string(timeout_s) +
                          " s (joints moving by more than " + std::to_string(tolerance_rad) + " rad)");
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

// ~capture (ROS 1's Capture.srv): after the joints settle, one frame at the arm's pose.
void capture(Shared& shared, const Options& o, const nbv::ros2::Ros2Arm& arm, const nbv::ros2::Ros2Camera& camera,
             MapPublisher& maps, const CaptureRequest& req, CaptureReply& res, nbv::ros2::SampleStorage& storage) {
  std::string message;
  auto& r = res.response;
  try {
    std::lock_guard<std::mutex> lock(shared.mutex);
    if (!o.advisor) throw nbv::RunError("busy: the node explores by itself (not --advisor)");
    if (!shared.explorer) throw nbv::RunError("not ready: the node is still setting up (tf, joint_states)");
    const double settle = req.request.settle_s_;
    if (!(settle >= 0) || !std::isfinite(settle))
      throw nbv::InputError("settle_s", "", "must be >= 0 and finite, got " + std::to_string(settle));
    waitForStillArm(arm, settle > 0 ? settle : o.capture_settle_s, o.capture_settle_tolerance_rad, o.capture_timeout_s);
    const nbv::exploration::CaptureResult c = shared.explorer->capture(nbv::exploration::CaptureKind::View);
    shared.started = true;
    maps.publish(shared.explorer->map());
    r.revealed_voxels_ = c.revealed;
    r.unknown_voxels_ = c.stats_after.unknown;
    r.known_fraction_ = c.stats_after.knownFraction();
    r.pose_distance_m_ = c.pose_distance_m;
    r.self_filtered_points_ = c.self_filtered_points;
    r.header_.stamp_ = nbv::ros2::toStamp(nbv::ros2::now());
    r.header_.frame_id_ = storage.text(o.camera.world_frame);
    const Eigen::Quaterniond q(c.T_W_C.rotation());
    r.camera_pose_.position_ = {c.T_W_C.translation().x(), c.T_W_C.translation().y(), c.T_W_C.translation().z()};
    r.camera_pose_.orientation_ = {q.x(), q.y(), q.z(), q.w()};
    r.ok_ = true;
    message = "revealed " + std::to_string(c.revealed) + " voxels, known " +
              std::to_string(100 * r.known_fraction_) + " %";
  } catch (const std::exception& e) {
    r.ok_ = false;
    message = e.what();
    if (!camera.counts().last_problem.empty()) message += " (camera: " + camera.counts().last_problem + ")";
  }
  if (!r.header_.frame_id_) r.header_.frame_id_ = storage.text("");
  r.message_ = storage.text(message);
}

// capture_while_moving (the ROS 1 node's followMotion): once the first capture is in, every time
// the joints have moved by more than capture_settle_tolerance_rad since the last look, the frame
// now is integrated as one taken on the way (no view, no distance). Returns the frames integrated.
std::size_t followMotion(Shared& shared, const Options& o, const nbv::ros2::Ros2Arm& arm) {
  std::optional<nbv::VectorX> last;
  std::size_t frames = 0;
  double last_warning = 0;
  while (!g_stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::lock_guard<std::mutex> lock(shared.mutex);
    if (!shared.explorer || !shared.started) continue;
    try {
      const nbv::VectorX q = arm.joints();
      if (last && (q - *last).cwiseAbs().maxCoeff() <= o.capture_settle_tolerance_rad) continue;
      if (last) {
        shared.explorer->capture(nbv::exploration::CaptureKind::OnTheWay);
        ++frames;
      }
      last = q;
    } catch (const std::exception& e) {
      if (nbv::ros2::now() - last_warning > 5) {
        std::cerr << "nbv_ros2: capture_while_moving: " << e.what() << "\n";
        last_warning = nbv::ros2::now();
      }
    }
  }
  return frames;
}

using NbvRequest = nbv_rpc_nbv_explorer_srv_NextBestView_Request_;
using NbvReply = nbv_rpc_nbv_explorer_srv_NextBestView_Response_;

// ~next_best_view (ROS 1's NextBestView.srv): the ranked candidates of the next iteration, and
// with plan_path the timed path to the first the planner reaches; nothing moves.
void nextBestView(Shared& shared, const Options& o, const nbv::ros2::Ros2Arm& arm, MapPublisher& maps, const NbvRequest& req, NbvReply& res, nbv::ros2::SampleStorage& storage) {
  using namespace nbv;
  std::string message;
  auto& r = res.response;
  r.path_candidate_ = -1;
  std::vector<geometry_msgs_msg_dds__Pose_> poses;
  std::vector<double> scores, utilities, joints;
  trajectory::Trajectory path;
  std::vector<std::string> names;
  try {
    std::lock_guard<std::mutex> lock(shared.mutex);
    if (!o.advisor) throw RunError("busy: the node explores by itself (not --advisor)");
    if (!shared.explorer) throw RunError("not ready: the node is still setting up (tf, joint_states)");
    names = shared.robot->jointNames();
    if (!shared.started) {
      const exploration::StopReason first = shared.explorer->start(nullptr);
      if (first != exploration::StopReason::None)
        throw RunError(std::string("the first frame failed: ") + exploration::toString(first));
      shared.started = true;
      maps.publish(shared.explorer->map());
    }
    const exploration::ViewProposal prop = shared.explorer->proposeViews(
        req.request.plan_path_ ? exploration::ProposalPath::Plan : exploration::ProposalPath::None);
    std::size_t n = req.request.max_candidates_ ? std::min<std::size_t>(req.request.max_candidates_, prop.order.size())
                                                : prop.order.size();
    if (prop.record.chosen) {
      const auto rank = static_cast<std::size_t>(std::find(prop.order.begin(), prop.order.end(), *prop.record.chosen) -
                                                 prop.order.begin());
      r.path_candidate_ = static_cast<std::int32_t>(rank);
      n = std::max(n, rank + 1);
      path = arm.timed(prop.path);
    }
    for (std::size_t k = 0; k < n; ++k) {
      const exploration::CandidateRecord& c = prop.record.candidates[prop.order[k]];
      poses.push_back(ros2::toPose(c.candidate.T_W_C));
      scores.push_back(c.score);
      utilities.push_back(c.utility);
      joints.insert(joints.end(), c.candidate.joints.data(), c.candidate.joints.data() + c.candidate.joints.size());
    }
    r.ok_ = true;
    r.done_ = prop.done;
    message = std::to_string(prop.order.size()) + " candidates" +
              (prop.order.empty() ? " (no reachable candidate view)" : ", best score " + std::to_string(prop.record.best_score));
  } catch (const std::exception& e) {
    r.ok_ = false;
    message = e.what();
  }
  r.message_ = storage.text(message);
  r.header_.stamp_ = ros2::toStamp(ros2::now());
  r.header_.frame_id_ = storage.text(o.camera.world_frame);
  ros2::fill(r.poses_, storage, std::move(poses));
  ros2::fill(r.scores_, storage, std::move(scores));
  ros2::fill(r.utilities_, storage, std::move(utilities));
  ros2::fillStrings(r.joint_names_, storage, names);
  ros2::fill(r.joint_positions_, storage, std::move(joints));
  ros2::fillJointTrajectory(r.path_, storage, path, names, /*with_start=*/true);
}

int run(const Options& o) {
  using namespace nbv;
  const exploration::ExplorationConfig cfg = readConfig(o);
  const robot::RobotConfig robot_config = robot::loadRobotConfig(o.robot_file);
  const std::string base_frame = o.base_frame.empty() ? robot_config.base_link : o.base_frame;
  const Aabb volume{Vec3(o.volume_min[0], o.volume_min[1], o.volume_min[2]),
                    Vec3(o.volume_max[0], o.volume_max[1], o.volume_max[2])};
  if (!(volume.min.array() < volume.max.array()).all())
    throw InputError("--exploration-volume-min/max", "", "min must be below max on every axis");

  const auto& topics = ros2::explorerTopics();
  ros2::Participant participant(ros2::domainFromEnvironment());
  participant.setNames(o.names);
  ros2::Subscriptions subs(participant);
  ros2::TfBuffer tf(subs, topics);
  ros2::CameraParams camera_params = o.camera;
  camera_params.no_return_depth_m = cfg.reportsNoReturn() ? cfg.camera.max_range_m : 0.0;
  ros2::Ros2Camera camera(subs, topics, tf, camera_params);
  ros2::Ros2Arm arm(participant, subs, topics, o.arm);
  MapPublisher maps(participant, o.camera.world_frame);
  Shared shared;
  // Service calls on their own thread: a capture waits for joint_states and clouds, which the
  // topics' thread delivers meanwhile.
  ros2::Subscriptions calls(participant);
  static const ros2::RpcType save_request(nbv_rpc_nbv_explorer_srv_SaveMap_Request__desc,
                                          nbv_explorer_srv_dds__SaveMap_Request__desc);
  static const ros2::RpcType save_reply(nbv_rpc_nbv_explorer_srv_SaveMap_Response__desc,
                                        nbv_explorer_srv_dds__SaveMap_Response__desc);
  ros2::ServiceServer<SaveMapRequest, SaveMapReply> save_map(
      participant, calls, "/nbv_explorer/save_map", save_request, save_reply,
      [&shared](const SaveMapRequest& req, SaveMapReply& res, ros2::SampleStorage& storage) {
        saveMap(shared, req, res, storage);
      });
  static const ros2::RpcType capture_request(nbv_rpc_nbv_explorer_srv_Capture_Request__desc,
                                             nbv_explorer_srv_dds__Capture_Request__desc);
  static const ros2::RpcType capture_reply(nbv_rpc_nbv_explorer_srv_Capture_Response__desc,
                                           nbv_explorer_srv_dds__Capture_Response__desc);
  ros2::ServiceServer<CaptureRequest, CaptureReply> capture_service(
      participant, calls, "/nbv_explorer/capture", capture_request, capture_reply,
      [&](const CaptureRequest& req, CaptureReply& res, ros2::SampleStorage& storage) {
        capture(shared, o, arm, camera, maps, req, res, storage);
      });
  static const ros2::RpcType nbv_request(nbv_rpc_nbv_explorer_srv_NextBestView_Request__desc,
                                         nbv_explorer_srv_dds__NextBestView_Request__desc);
  static const ros2::RpcType nbv_reply(nbv_rpc_nbv_explorer_srv_NextBestView_Response__desc,
                                       nbv_explorer_srv_dds__NextBestView_Response__desc);
  ros2::ServiceServer<NbvRequest, NbvReply> nbv_service(
      participant, calls, "/nbv_explorer/next_best_view", nbv_request, nbv_reply,
      [&](const NbvRequest& req, NbvReply& res, ros2::SampleStorage& storage) {
        nextBestView(shared, o, arm, maps, req, res, storage);
      });
  ros2::ExploreServer explore(participant, calls, shared, arm, maps, cfg, o.run_dir);
  participant.announceNode();
  subs.start();
  calls.start();
  // The callbacks' targets (tf, camera, arm, the map, the services' state) were made after the
  // Subscriptions and die before them: both threads are stopped first, whichever way run() ends.
  struct StopThreads {
    ros2::Subscriptions &calls, &subs;
    ~StopThreads() {
      calls.stop();
      subs.stop();
    }
  } stop_threads{calls, subs};
  std::cerr << "nbv_ros2: on ROS domain " << ros2::domainFromEnvironment() << ", config "
            << (o.config_file.empty() ? "defaults" : o.config_file) << ", world frame '" << o.camera.world_frame << "'\n";

  // The robot where tf says its base is, as the ROS 1 node places it.
  std::string err;
  const auto T_W_B = tf.waitFor(o.camera.world_frame, base_frame, 0, o.robot_tf_timeout_s, &err);
  if (!T_W_B)
    throw RunError("no transform from the robot's base frame '" + base_frame + "' to the world frame '" +
                   o.camera.world_frame + "' within " + std::to_string(o.robot_tf_timeout_s) +
                   " s (--robot-tf-timeout): " + err);
  const robot::RobotModel robot(robot_config, *T_W_B);
  arm.setRobot(&robot, robot_config.file);
  if (!arm.waitForJointStates(o.arm.follow.joint_states_timeout_s))
    throw RunError("no joint_states with the arm's joints on /joint_states within " +
                   std::to_string(o.arm.follow.joint_states_timeout_s) + " s (--joint-states-timeout)");

  exploration::Explorer explorer(cfg, robot, volume, camera, arm);
  {
    std::lock_guard<std::mutex> lock(shared.mutex);
    shared.robot = &robot;
    shared.make = [&](const exploration::ExplorationConfig& c) {
      return std::make_unique<exploration::Explorer>(c, robot, volume, camera, arm);
    };
  }
  // An explorer the services or a goal made refers to the robot and the camera: it goes first.
  struct DropOwned {
    Shared& shared;
    ~DropOwned() {
      std::lock_guard<std::mutex> gone(shared.mutex);
      shared.explorer = nullptr;
      shared.owned.reset();
    }
  } drop_owned{shared};
  if (o.wait_for_goals) {
    explore.serve(g_stop);
    return 0;
  }
  io::RunMetadata meta{"ros2", "", cfg.seed, io::toJson(cfg), io::toYaml(cfg), /*world_digest=*/""};
  io::RunWriter writer(o.run_dir, meta, io::RunJudges{});
  exploration::ObserverList observers({&writer, &maps});
  g_running = &explorer;
  if (g_stop) explorer.requestStop();
  if (o.advisor) {
    {
      std::lock_guard<std::mutex> lock(shared.mutex);
      shared.explorer = &explorer;
      shared.robot = &robot;
    }
    std::cerr << "nbv_ros2: advisor mode: waiting for /nbv_explorer/capture calls\n";
    if (o.capture_while_moving) {
      const std::size_t frames = followMotion(shared, o, arm);
      std::cerr << "nbv_ros2: capture_while_moving: " << frames << " frames integrated on the way\n";
    }
    while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::lock_guard<std::mutex> gone(shared.mutex);
    shared.explorer = nullptr;
    return 0;
  }
  exploration::RunSummary summary;
  std::unique_lock<std::mutex> lock(shared.mutex);
  shared.explorer = &explorer;
  shared.robot = &robot;
  shared.exploring = true;
  // Every service call stays out of the loop's way: the map is theirs between iterations only.
  auto release = [&] {
    g_running = nullptr;
    shared.started = true;
    shared.exploring = false;
    if (lock.owns_lock()) lock.unlock();
  };
  try {
    summary = explorer.run(&observers, [&] {
      shared.started = true;
      lock.unlock();
      std::this_thread::yield();
      lock.lock();
    });
  } catch (const std::exception& e) {
    release();
    writer.writeFailure(e.what());
    std::lock_guard<std::mutex> gone(shared.mutex);
    shared.explorer = nullptr;
    throw;
  }
  release();
  const ros2::CameraCounts cc = camera.counts();
  std::string message = std::string(exploration::toString(summary.stop_reason)) + " after " +
                        std::to_string(summary.iterations) + " iterations";
  if (!summary.error.empty()) message += ": " + summary.error;
  if (summary.stop_reason == exploration::StopReason::SensorFailure && !cc.last_problem.empty())
    message += " (camera: " + cc.last_problem + ")";
  if (summary.stop_reason == exploration::StopReason::ArmFailure && !maps.lastFault().empty())
    message += " (last fault: " + maps.lastFault() + ")";
  std::cerr << "nbv_ros2: " << message << ", known " << 100 * summary.final_stats.knownFraction() << " %, clouds "
            << cc.received << " received, " << cc.integrated << " integrated, " << cc.dropped_no_tf
            << " dropped without transform, " << cc.dropped_no_finite_point << " with no finite point; run directory "
            << o.run_dir << "\n";
  // A ROS node stays on the graph: the map stays served (transient local) until it is stopped.
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  {
    std::lock_guard<std::mutex> gone(shared.mutex);
    shared.explorer = nullptr;
  }
  return exploration::isFailure(summary.stop_reason) ? 3 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"nbv_ros2: next-best-view exploration as a ROS 2 node over Cyclone DDS (docs/ROS2.md)"};
  app.add_option("--config", o.config_file, "the engine's config file, as `nbv explore --config`")->check(CLI::ExistingFile);
  app.add_option("--robot-file", o.robot_file, "the robot file (robots/*.yaml)")->check(CLI::ExistingFile);
  app.add_option("--base-frame", o.base_frame, "the robot's base frame in tf (default: the robot file's base link)");
  app.add_option("--world-frame", o.camera.world_frame, "the map's frame");
  app.add_option("--exploration-volume-min", o.volume_min, "x y z in the world frame (m)")->expected(3)->required();
  app.add_option("--exploration-volume-max", o.volume_max, "x y z in the world frame (m)")->expected(3)->required();
  app.add_option("--run-dir", o.run_dir, "the run directory (docs/RUN_OUTPUT.md)")->required();
  app.add_option("--robot-tf-timeout", o.robot_tf_timeout_s, "wait for world -> base (s)")->check(CLI::PositiveNumber);
  app.add_option("--tf-timeout", o.camera.tf_timeout_s, "a cloud's transform may come this late (s)")->check(CLI::PositiveNumber);
  app.add_option("--cloud-timeout", o.camera.cloud_timeout_s, "a capture gives up after (s)")->check(CLI::PositiveNumber);
  app.add_option("--joint-states-timeout", o.arm.follow.joint_states_timeout_s, "joint_states older than this while moving: a fault (s)")
      ->check(CLI::PositiveNumber);
  app.add_option("--stall-timeout", o.arm.follow.stall_timeout_s, "no progress for this long: an arm fault (s)")->check(CLI::PositiveNumber);
  app.add_option("--velocity-scale", o.arm.velocity_scale, "fraction of the velocity limits")->check(CLI::Range(1e-6, 1.0));
  app.add_option("--acceleration-scale", o.arm.acceleration_scale, "fraction of the acceleration limits")
      ->check(CLI::Range(1e-6, 1.0));
  app.add_option("--goal-tolerance", o.arm.follow.goal_tolerance_rad, "arrived when every joint is within this (rad)")
      ->check(CLI::PositiveNumber);
  app.add_option("--trajectory-action", o.arm.trajectory_action,
                 "command the arm by this FollowJointTrajectory action (e.g. /arm_controller/follow_joint_trajectory) "
                 "instead of the controller's topic");
  app.add_flag("--wait-for-goals", o.wait_for_goals,
               "no exploration at start-up: each Explore goal on /nbv_explorer/explore runs one (the ROS 1 node's way)");
  app.add_flag("--depth-image", o.camera.depth_image,
               "frames from /depth/image + /depth/camera_info (16UC1 or 32FC1) instead of /cloud");
  auto* advisor = app.add_flag("--advisor", o.advisor, "advisor mode: no exploration at start-up; /nbv_explorer/capture integrates a frame");
  advisor->excludes("--wait-for-goals");
  app.add_flag("--capture-while-moving", o.capture_while_moving,
               "advisor mode: after the first capture, integrate a frame whenever the joints moved");
  app.add_option("--capture-settle", o.capture_settle_s, "capture: joints still for this long first (s)")
      ->check(CLI::PositiveNumber);
  app.add_option("--capture-timeout", o.capture_timeout_s, "capture: the joints must settle within (s)")
      ->check(CLI::PositiveNumber);
  // ROS 2's arguments first (--ros-args ... [--]); the parameters that are options become arguments.
  std::vector<std::string> args(argv + 1, argv + argc);
  try {
    const nbv::ros2::RosArguments ros = nbv::ros2::takeRosArguments(args);
    o.names = ros.names;
    const std::vector<std::string> given =
        nbv::ros2::optionArguments(app, nbv::ros2::nodeParameters(ros), args, o.engine_params);
    args.insert(args.begin(), given.begin(), given.end());
  } catch (const nbv::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  std::reverse(args.begin(), args.end());  // CLI11 takes a vector in reverse order
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  // The CLI's wording and exit codes (apps/nbv/main.cpp).
  return nbv::runReportingErrors([&] { return run(o); });
}
