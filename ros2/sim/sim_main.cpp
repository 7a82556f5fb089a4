// nbv_ros2_sim: the built-in simulator behind ROS 2 topics over Cyclone DDS, so nbv_ros2 (or any
// ROS 2 client) runs with no robot (docs/ROS2.md). The world is the CLI's (simulation::SimWorld:
// the same scene, config and seed draw the same camera noise). It publishes
//   /cloud         PointCloud2 in the camera's optical frame, stamped with the joint state it was
//                  rendered from (sensor-data QoS);
//   /joint_states  at the control rate (sensor-data QoS);
//   /tf            base -> tip at each joint state's stamp: robot_state_publisher's part, reduced
//                  to the chain the camera hangs on;
//   /tf_static     world -> base and tip -> camera (transient local);
// and executes trajectory_msgs/JointTrajectory on /arm_controller/joint_trajectory, and the goals of
// the FollowJointTrajectory action /arm_controller/follow_joint_trajectory, as ros2_control's
// joint_trajectory_controller does (nbv/trajectory/trajectory_player.hpp, shared with the ROS 1 simulator). The
// ground-truth judge checks every state the arm passes through; its report goes to --report.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "nbv/core/error.hpp"
#include "nbv/core/exit_status.hpp"
#include "nbv/ros2/endpoints.hpp"
#include "nbv/ros2/follow_joint_trajectory.hpp"
#include "nbv/ros2/messages.hpp"
#include "nbv/simulation/run_config.hpp"
#include "nbv/simulation/sim_world.hpp"
#include "nbv/simulation/simulated_robot.hpp"
#include "nbv/simulation/snapshot_arm.hpp"
#include "depth_images.hpp"
#include "nbv/trajectory/trajectory_player.hpp"

namespace {

using namespace nbv;

std::atomic<bool> g_stop{false};
extern "C" void onSignal(int) { g_stop = true; }

struct Options {
  std::string scene = scene::kDefaultScene, config_file, report, world_frame = "world",
              camera_frame = "camera_optical_frame";
  std::string depth_images;  // empty, or each frame also as a depth image in this encoding
  double cloud_rate_hz = 5.0, joint_state_rate_hz = 50.0, judge_step_rad = 0.01;
  bool no_tf = false, nan_clouds = false, drop_commands = false, abort_trajectories = false;
};

class Sim {
 public:
  Sim(const Options& o, simulation::RunConfig cfg)
      : o_(o), world_(o.scene, cfg), robot_(world_.robot()),
        arm_(robot_, world_.startJoints(), &world_.judge()), snapshot_(world_.startJoints()),
        camera_(world_.renderer(), robot_, snapshot_, world_.cameraSeed()),
        participant_(ros2::domainFromEnvironment()), subs_(participant_),
        cloud_(participant_, spec("/cloud")), joints_(participant_, spec("/joint_states")),
        tf_(participant_, spec("/tf")), tf_static_(participant_, spec("/tf_static")),
        fjt_(participant_, subs_, "/arm_controller/follow_joint_trajectory",
             [this](const ros2::GoalId& id, const ros2::FollowJointTrajectoryAction::Goal& g) { return onGoal(id, g); },
             [this](const ros2::GoalId& id) { onCancel(id); }) {
    qd_ = VectorX::Zero(robot_.dof());
    if (!o.depth_images.empty())
      depth_ = std::make_unique<ros2::DepthImagePublisher>(participant_, o.depth_images, o.camera_frame);
    subs_.add<trajectory_msgs_msg_dds__JointTrajectory_>(
        spec("/arm_controller/joint_trajectory"),
        [this](const trajectory_msgs_msg_dds__JointTrajectory_& m) { onTrajectory(m); });
  }

  void run() {
    const double t0 = ros2::now();
    std::vector<ros2::StampedTransform> statics{
        {o_.world_frame, world_.robotConfig().base_link, t0, robot_.T_W_B()}};
    if (!o_.no_tf) statics.push_back({world_.robotConfig().tip_link, o_.camera_frame, t0, robot_.T_F_C()});
    tf_static_.write(&ros2::tfMessage(statics)->msg);
    writeReport();
    subs_.start();
    std::cerr << "nbv_ros2_sim: scene '" << world_.scene().name << "', " << robot_.dof() << " joints, clouds at "
              << o_.cloud_rate_hz << " Hz in '" << o_.camera_frame << "', seed " << world_.config().exploration.seed
              << (o_.no_tf ? ", NO CAMERA TF" : "") << (o_.nan_clouds ? ", NaN CLOUDS" : "")
              << (o_.drop_commands ? ", DROPPING COMMANDS" : "") << "\n";
    std::thread clouds([this] { cloudLoop(); });
    const auto period = std::chrono::duration<double>(1.0 / o_.joint_state_rate_hz);
    auto next = std::chrono::steady_clock::now();
    while (!g_stop) {
      tick();
      endGoals();
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
      std::this_thread::sleep_until(next);
    }
    clouds.join();
    subs_.stop();
    writeReport();
  }

 private:
  static ros2::TopicSpec spec(const std::string& name) {
    return ros2::topicSpec(ros2::explorerTopics(), name, /*reverse=*/true);
  }

  void onTrajectory(const trajectory_msgs_msg_dds__JointTrajectory_& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++received_;
    if (o_.drop_commands) {
      ++dropped_;
      std::cerr << "nbv_ros2_sim: drop_commands is set: ignoring a trajectory\n";
    } else if (const std::string why = accept(msg); !why.empty()) {
      ++rejected_;
      std::cerr << "nbv_ros2_sim: trajectory rejected: " << why << "\n";
    }
    report_due_ = true;
  }

  // A FollowJointTrajectory goal: its trajectory is started as a command on the topic is (a new
  // goal preempts the one in progress, which ends aborted); an invalid one is rejected.
  bool onGoal(const ros2::GoalId& id, const ros2::FollowJointTrajectoryAction::Goal& goal) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++received_;
    report_due_ = true;
    if (o_.drop_commands) {
      ++dropped_;
      std::cerr << "nbv_ros2_sim: drop_commands is set: accepting a trajectory goal and ignoring it\n";
      return true;
    }
    if (const std::string why = accept(goal.trajectory_); !why.empty()) {
      ++rejected_;
      std::cerr << "nbv_ros2_sim: trajectory goal rejected: " << why << "\n";
      return false;
    }
    ++goals_;
    if (goal_) ending_.push_back({*goal_, ros2::GoalStatus::Aborted, kInvalidGoal,
                                   "Current goal cancelled due to new incoming action."});
    goal_ = id;
    starting_.push_back(id);
    return true;
  }

  void onCancel(const ros2::GoalId& id) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (goal_ != id) return;
    accept(trajectory_msgs_msg_dds__JointTrajectory_{});  // stop where the arm is
    ending_.push_back({id, ros2::GoalStatus::Canceled, 0, ""});
    goal_.reset();
  }

  // The goals' transitions, outside mutex_: the action server's callbacks take its own lock first.
  void endGoals() {
    std::vector<ros2::GoalId> starting;
    std::vector<Ending> ending;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      starting.swap(starting_);
      ending.swap(ending_);
    }
    for (const auto& id : starting) {
      try {
        fjt_.setExecuting(id);
      } catch (const std::logic_error&) {
        // canceled before it started
      }
    }
    for (const Ending& e : ending)
      fjt_.finish(e.id, e.status, [&](ros2::FollowJointTrajectoryAction::Result& r, ros2::SampleStorage& storage) {
        r.error_code_ = e.error_code;
        r.error_string_ = storage.text(e.error);
      });
  }

  // Starts a trajectory (header.stamp 0 = now; a later stamp is not supported and is refused);
  // an empty one stops the arm where it is (the controller's rule). Returns why it was refused.
  std::string accept(const trajectory_msgs_msg_dds__JointTrajectory_& msg) {
    if (msg.points_._length == 0) {
      if (player_.active()) ++preempted_;
      player_.clear();
      qd_.setZero();
      return {};
    }
    if (ros2::seconds(msg.header_.stamp_) > ros2::now()) return "a start time in the future is not supported";
    const auto& names = robot_.jointNames();
    std::vector<std::size_t> column(names.size());
    for (std::size_t j = 0; j < names.size(); ++j) {
      std::uint32_t c = 0;
      while (c < msg.joint_names_._length && names[j] != msg.joint_names_._buffer[c]) ++c;
      if (c == msg.joint_names_._length) return "joint '" + names[j] + "' is missing from joint_names";
      column[j] = c;
    }
    std::vector<trajectory::TrajectoryKnot> knots;
    for (std::uint32_t i = 0; i < msg.points_._length; ++i) {
      const auto& pt = msg.points_._buffer[i];
      const std::uint32_t n = msg.joint_names_._length;
      if (pt.positions_._length != n) return "point " + std::to_string(i) + " has the wrong number of positions";
      const bool vel = pt.velocities_._length > 0, acc = pt.accelerations_._length > 0;
      if ((vel && pt.velocities_._length != n) || (acc && pt.accelerations_._length != n))
        return "point " + std::to_string(i) + " has the wrong number of velocities or accelerations";
      trajectory::TrajectoryKnot k;
      k.t = pt.time_from_start_.sec_ + 1e-9 * pt.time_from_start_.nanosec_;
      k.q.resize(robot_.dof());
      if (vel) k.qd.resize(robot_.dof());
      if (acc) k.qdd.resize(robot_.dof());
      for (std::size_t j = 0; j < names.size(); ++j) {
        k.q[Eigen::Index(j)] = pt.positions_._buffer[column[j]];
        if (vel) k.qd[Eigen::Index(j)] = pt.velocities_._buffer[column[j]];
        if (acc) k.qdd[Eigen::Index(j)] = pt.accelerations_._buffer[column[j]];
      }
      if (!robot_.withinLimits(k.q)) return "point " + std::to_string(i) + " is outside the joint limits";
      knots.push_back(std::move(k));
    }
    const bool was_active = player_.active();
    if (std::string why = player_.start(0.0, arm_.joints(), qd_, std::move(knots)); !why.empty()) return why;
    if (was_active) ++preempted_;
    play_time_ = 0;
    last_tick_ = ros2::now();
    std::cerr << "nbv_ros2_sim: executing a trajectory of " << msg.points_._length << " points over "
              << player_.endTime() << " s\n";
    return {};
  }

  // The control loop: advance the trajectory, judge every state passed through, publish the
  // joint state and the arm's tf, hand the camera thread the state it renders from.
  void tick() {
    std::lock_guard<std::mutex> lock(mutex_);
    const double t = ros2::now();
    if (player_.active()) {
      play_time_ += t - last_tick_;
      const trajectory::TrajectorySample s = player_.sample(play_time_);
      moveTo(s.q);
      qd_ = s.qd;
      if (s.done) {
        player_.clear();
        qd_.setZero();
        ++executed_;
        report_due_ = true;
        if (goal_) ending_.push_back({*goal_, ros2::GoalStatus::Succeeded, 0, ""});
        goal_.reset();
      } else if (goal_ && o_.abort_trajectories && play_time_ > 0.3) {
        // As the controller aborts a goal whose path tolerance is violated, mid-way.
        player_.clear();
        qd_.setZero();
        ending_.push_back({*goal_, ros2::GoalStatus::Aborted, kPathToleranceViolated,
                           "nbv_ros2_sim --abort-trajectories: path tolerance violated (failure injection)"});
        goal_.reset();
        report_due_ = true;
      }
    }
    last_tick_ = t;
    const VectorX q = arm_.joints();
    joints_.write(&ros2::jointStateMessage(robot_.jointNames(), q, qd_, t)->msg);
    const Isometry3 T_B_F = robot_.T_W_B().inverse() * robot_.flangePose(q);
    tf_.write(&ros2::tfMessage({{world_.robotConfig().base_link, world_.robotConfig().tip_link, t, T_B_F}})->msg);
    snapshot_q_ = q;
    snapshot_stamp_ = t;
    if (report_due_) writeReport();
  }

  // Moves the simulated arm to q in steps of at most judge_step_rad per joint; the judge checks
  // each. A contact is a run of consecutive colliding states.
  void moveTo(const VectorX& q) {
    const VectorX from = arm_.joints();
    const int steps = std::max(1, int(std::ceil((q - from).cwiseAbs().maxCoeff() / o_.judge_step_rad)));
    for (int k = 1; k <= steps; ++k) {
      const std::size_t before = arm_.collisions().size();
      arm_.followPath({VectorX(from + (q - from) * (double(k) / steps))}, nullptr);
      const bool colliding = arm_.collisions().size() > before;
      if (colliding && !in_contact_) {
        ++contacts_;
        report_due_ = true;
        std::cerr << "nbv_ros2_sim: collision " << contacts_ << ": " << arm_.collisions().back().link << " touches "
                  << arm_.collisions().back().object << "\n";
      }
      in_contact_ = colliding;
    }
  }

  void cloudLoop() {
    const auto period = std::chrono::duration<double>(1.0 / o_.cloud_rate_hz);
    auto next = std::chrono::steady_clock::now();
    while (!g_stop) {
      VectorX q;
      double stamp;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        q = snapshot_q_;
        stamp = snapshot_stamp_;
      }
      if (q.size() != 0) {
        snapshot_.set(q);
        const std::optional<PointCloud> cloud = camera_.capture();
        const Isometry3 T_C_W = robot_.cameraPose(q).inverse();
        std::vector<Vec3f> points;
        const float nan = std::numeric_limits<float>::quiet_NaN();
        if (cloud)
          for (const Vec3f& pw : cloud->points_W)
            points.push_back(o_.nan_clouds ? Vec3f(nan, nan, nan) : (T_C_W * pw.cast<double>()).cast<float>());
        cloud_.write(&ros2::cloudMessage(points, o_.camera_frame, stamp)->msg);
        if (depth_) depth_->publish(cloud ? *cloud : PointCloud{}, T_C_W, world_.config().exploration.camera, stamp);
        ++clouds_;
      }
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
      std::this_thread::sleep_until(next);
    }
  }

  // Called with mutex_ held (or before the threads start). Written whole, then renamed.
  void writeReport() {
    report_due_ = false;
    if (o_.report.empty()) return;
    const nlohmann::json r = {{"scene", world_.scene().name},
                              {"collisions", contacts_},
                              {"colliding_states", arm_.collisions().size()},
                              {"states_checked", arm_.statesChecked()},
                              {"trajectories",
                               {{"received", received_},
                                {"executed", executed_},
                                {"dropped", dropped_},
                                {"rejected", rejected_},
                                {"preempted", preempted_},
                                {"action_goals", goals_}}},
                              {"clouds_published", clouds_.load()}};
    const std::string tmp = o_.report + ".tmp";
    std::ofstream(tmp) << r.dump() << "\n";
    std::filesystem::rename(tmp, o_.report);
  }

  Options o_;
  simulation::SimWorld world_;
  const robot::RobotModel& robot_;
  simulation::SimulatedArm arm_;       // control loop only
  simulation::SnapshotArm snapshot_;   // camera thread only
  simulation::SimulatedCamera camera_;  // camera thread only
  ros2::Participant participant_;
  ros2::Subscriptions subs_;
  ros2::Writer cloud_, joints_, tf_, tf_static_;
  std::unique_ptr<ros2::DepthImagePublisher> depth_;  // --depth-images

  // control_msgs/action/FollowJointTrajectory's result codes.
  static constexpr std::int32_t kPathToleranceViolated = -4, kInvalidGoal = -1;
  struct Ending {
    ros2::GoalId id;
    ros2::GoalStatus status;
    std::int32_t error_code;
    std::string error;
  };
  ros2::ActionServer<ros2::FollowJointTrajectoryAction> fjt_;

  std::mutex mutex_;  // the arm's state, shared by the control loop and the command callback
  std::optional<ros2::GoalId> goal_;  // the FollowJointTrajectory goal being played
  std::vector<ros2::GoalId> starting_;
  std::vector<Ending> ending_;
  trajectory::TrajectoryPlayer player_;
  double play_time_ = 0, last_tick_ = 0;
  VectorX qd_;
  bool in_contact_ = false, report_due_ = false;
  std::size_t contacts_ = 0, received_ = 0, executed_ = 0, dropped_ = 0, rejected_ = 0, preempted_ = 0;
  std::size_t goals_ = 0;  // FollowJointTrajectory goals started
  std::atomic<std::size_t> clouds_{0};
  VectorX snapshot_q_;
  double snapshot_stamp_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  std::uint64_t seed = 0;
  CLI::App app{"nbv_ros2_sim: the built-in simulator behind ROS 2 topics over Cyclone DDS (docs/ROS2.md)"};
  app.add_option("--scene", o.scene, "a built-in scene name or a scene YAML file");
  app.add_option("--config", o.config_file, "the run's config file, as `nbv explore --config`")->check(CLI::ExistingFile);
  auto* seed_opt = app.add_option("--seed", seed, "overrides the config's seed, as `nbv explore --seed`");
  app.add_option("--report", o.report, "the judge's report (JSON), rewritten on every change");
  app.add_option("--world-frame", o.world_frame, "the world frame of tf");
  app.add_option("--camera-frame", o.camera_frame, "the clouds' frame");
  app.add_option("--cloud-rate", o.cloud_rate_hz, "clouds per second")->check(CLI::PositiveNumber);
  app.add_option("--joint-state-rate", o.joint_state_rate_hz, "joint states per second")->check(CLI::PositiveNumber);
  app.add_option("--depth-images", o.depth_images, "also publish each frame on /depth/image (16UC1 or 32FC1) with "
                 "/depth/camera_info")->check(CLI::IsMember({"16UC1", "32FC1"}));
  app.add_flag("--no-tf", o.no_tf, "failure injection: no tip -> camera transform");
  app.add_flag("--nan-clouds", o.nan_clouds, "failure injection: every cloud point is NaN");
  app.add_flag("--drop-commands", o.drop_commands, "failure injection: ignore every trajectory");
  app.add_flag("--abort-trajectories", o.abort_trajectories,
               "failure injection: abort every FollowJointTrajectory goal 0.3 s into it (PATH_TOLERANCE_VIOLATED)");
  CLI11_PARSE(app, argc, argv);
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  return nbv::runReportingErrors([&] {
    nbv::simulation::RunConfig cfg = o.config_file.empty() ? nbv::simulation::parseRunConfig("", "defaults")
                                                           : nbv::simulation::loadRunConfig(o.config_file);
    if (*seed_opt) cfg.exploration.seed = seed;
    Sim sim(o, cfg);
    sim.run();
    return 0;
  });
}
