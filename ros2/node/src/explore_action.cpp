#include "explore_action.hpp"

#include <nlohmann/json.hpp>

#include <iostream>
#include <thread>

#include "nbv/core/error.hpp"
#include "nbv/io/engine_config.hpp"
#include "nbv/io/run_writer.hpp"

namespace nbv::ros2 {

namespace {

// The goal's feedback from the loop's events (on the loop's thread), as the ROS 1 node's.
class FeedbackObserver : public exploration::ExplorationObserver {
 public:
  FeedbackObserver(ActionServer<ExploreAction>& server, const GoalId& id) : server_(server), id_(id) {}
  void onStart(const map::OccupancyMap& m, const Isometry3&) override {
    known_ = m.stats().knownFraction();
    send(0, "start");
  }
  void onStage(int iteration, const char* stage) override { send(iteration, stage); }
  void onIteration(const exploration::IterationRecord& r, const map::OccupancyMap&) override {
    known_ = r.stats_after.knownFraction();
    best_ = r.best_score;
    if (!r.fault.empty()) last_fault_ = r.fault;
    send(r.iteration, "iteration");
  }
  const std::string& lastFault() const { return last_fault_; }

 private:
  void send(int iteration, const char* stage) {
    server_.publishFeedback(id_, [&](ExploreAction::Feedback& f, SampleStorage& storage) {
      f.iteration_ = static_cast<std::uint32_t>(std::max(0, iteration));
      f.known_fraction_ = known_;
      f.best_score_ = best_;
      f.stage_ = storage.text(stage);
    });
  }
  ActionServer<ExploreAction>& server_;
  GoalId id_;
  double known_ = 0, best_ = 0;
  std::string last_fault_;
};

}  // namespace

ExploreServer::ExploreServer(Participant& p, Subscriptions& calls, Shared& shared, Ros2Arm& arm,
                             exploration::ExplorationObserver& maps, exploration::ExplorationConfig config,
                             std::string run_dir)
    : shared_(shared),
      arm_(arm),
      maps_(maps),
      config_(std::move(config)),
      run_dir_(std::move(run_dir)),
      server_(
          p, calls, "/nbv_explorer/explore",
          [this](const GoalId& id, const ExploreAction::Goal& g) { return onGoal(id, g); },
          [this](const GoalId& id) { onCancel(id); }) {
  static const RpcType request(nbv_rpc_std_srvs_srv_Trigger_Request__desc, std_srvs_srv_dds__Trigger_Request__desc);
  static const RpcType reply(nbv_rpc_std_srvs_srv_Trigger_Response__desc, std_srvs_srv_dds__Trigger_Response__desc);
  // ~reset (ROS 1's): the map and the exploration state cleared; the next capture, next_best_view
  // or goal starts afresh.
  reset_ = std::make_unique<ServiceServer<nbv_rpc_std_srvs_srv_Trigger_Request_, nbv_rpc_std_srvs_srv_Trigger_Response_>>(
      p, calls, "/nbv_explorer/reset", request, reply,
      [this](const nbv_rpc_std_srvs_srv_Trigger_Request_&, nbv_rpc_std_srvs_srv_Trigger_Response_& res,
             SampleStorage& storage) {
        std::string message = "map and exploration state cleared";
        res.response.success_ = false;
        {
          std::lock_guard<std::mutex> lock(mutex_);
          if (active_ || !queue_.empty()) message = "busy: an Explore goal is running (cancel it first)";
        }
        if (message.rfind("busy", 0) != 0) {
          std::lock_guard<std::mutex> lock(shared_.mutex);
          if (shared_.exploring) {
            message = "busy: the node is exploring (stop it first)";
          } else if (!shared_.make) {
            message = "not ready: the node is still setting up (tf, joint_states)";
          } else {
            shared_.explorer = nullptr;
            shared_.owned = shared_.make(config_);
            shared_.explorer = shared_.owned.get();
            shared_.started = false;
            res.response.success_ = true;
          }
        }
        res.response.message_ = storage.text(message);
      });
}

bool ExploreServer::onGoal(const GoalId& id, const ExploreAction::Goal& g) {
  std::lock_guard<std::mutex> lock(mutex_);
  // One goal at a time, as the ROS 1 node's SimpleActionServer (which preempts instead).
  if (!serving_ || active_ || !queue_.empty()) return false;
  queue_.push_back({id, g.config_overrides_yaml_ ? g.config_overrides_yaml_ : "", g.max_iterations_});
  cv_.notify_all();
  return true;
}

void ExploreServer::onCancel(const GoalId&) {
  // Between stages the loop stops at its next safe point; a motion in progress is stopped now.
  cancel_ = true;
  if (auto* e = running_.load()) e->requestStop();
  arm_.abort();
}

void ExploreServer::serve(const std::atomic<bool>& stop) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    serving_ = true;
  }
  std::cerr << "nbv_ros2: waiting for Explore goals on /nbv_explorer/explore\n";
  while (!stop) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!cv_.wait_for(lock, std::chrono::milliseconds(50), [&] { return !queue_.empty(); })) continue;
    const Pending goal = queue_.front();
    queue_.pop_front();
    active_ = true;
    lock.unlock();
    run(goal, stop);
    lock.lock();
    active_ = false;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  serving_ = false;
}

void ExploreServer::run(const Pending& goal, const std::atomic<bool>& stop) {
  ++goals_;
  cancel_ = false;
  arm_.clearAbort();
  nlohmann::json summary_json;
  std::string stop_reason = "error", message;
  exploration::RunSummary summary;
  GoalStatus end = GoalStatus::Aborted;
  bool ran = false;
  try {
    server_.setExecuting(goal.id);
  } catch (const std::logic_error&) {
    // Canceled before it started.
    server_.finish(goal.id, GoalStatus::Canceled, [](ExploreAction::Result& r, SampleStorage& s) {
      r.stop_reason_ = s.text("interrupted");
      r.summary_json_ = s.text("{}");
    });
    return;
  }
  FeedbackObserver feedback(server_, goal.id);
  try {
    if (!goal.overrides_yaml.empty())
      throw InputError("config_overrides_yaml", "", "not supported by nbv_ros2 (give the node --config instead)");
    exploration::ExplorationConfig cfg = config_;
    if (goal.max_iterations > 0) cfg.stop.max_iterations = static_cast<int>(goal.max_iterations);
    const std::string dir = run_dir_ + "/goal_" + std::to_string(goals_);
    std::unique_lock<std::mutex> lock(shared_.mutex);
    if (!shared_.make) throw RunError("not ready: the node is still setting up (tf, joint_states)");
    shared_.explorer = nullptr;
    shared_.owned = shared_.make(cfg);
    shared_.explorer = shared_.owned.get();
    shared_.started = false;
    shared_.exploring = true;
    exploration::Explorer& ex = *shared_.owned;
    io::RunMetadata meta{"ros2", "", cfg.seed, io::toJson(cfg), io::toYaml(cfg), /*world_digest=*/""};
    io::RunWriter writer(dir, meta, io::RunJudges{});
    std::cerr << "nbv_ros2: goal " << goals_ << " (" << toString(goal.id) << "): exploring (up to "
              << cfg.stop.max_iterations << " iterations), run directory " << dir << "\n";
    exploration::ObserverList observers({&writer, &maps_, &feedback});
    running_ = &ex;
    if (cancel_ || stop) ex.requestStop();
    ran = true;
    try {
      summary = ex.run(&observers, [&] {
        shared_.started = true;
        if (cancel_ || stop) ex.requestStop();
        // The map is the services' between iterations (save_map, as during the start-up run).
        lock.unlock();
        std::this_thread::yield();
        lock.lock();
      });
    } catch (const std::exception& e) {
      running_ = nullptr;
      shared_.started = true;
      shared_.exploring = false;
      writer.writeFailure(e.what());
      summary_json = writer.summary();
      throw;
    }
    running_ = nullptr;
    shared_.started = true;
    shared_.exploring = false;
    summary_json = writer.summary();
    summary_json["ros2"] = {{"run_dir", dir}, {"last_fault", feedback.lastFault()}};
    stop_reason = exploration::toString(summary.stop_reason);
    message = stop_reason + " after " + std::to_string(summary.iterations) + " iterations";
    if (!summary.error.empty()) message += ": " + summary.error;
    if (summary.stop_reason == exploration::StopReason::ArmFailure && !feedback.lastFault().empty())
      message += " (last fault: " + feedback.lastFault() + ")";
    if (summary.stop_reason == exploration::StopReason::Interrupted && cancel_)
      end = GoalStatus::Canceled;
    else if (exploration::isFailure(summary.stop_reason) || summary.stop_reason == exploration::StopReason::Interrupted)
      end = GoalStatus::Aborted;
    else
      end = GoalStatus::Succeeded;
  } catch (const std::exception& e) {
    message = (ran ? std::string() : std::string("bad goal: ")) + e.what();
    if (summary_json.is_null()) summary_json = {{"status", "failed"}, {"error", message}};
    end = GoalStatus::Aborted;
  }
  std::cerr << "nbv_ros2: goal " << goals_ << ": " << toString(end) << ": " << message << ", known "
            << 100 * summary.final_stats.knownFraction() << " %\n";
  server_.finish(goal.id, end, [&](ExploreAction::Result& r, SampleStorage& s) {
    r.stop_reason_ = s.text(stop_reason);
    r.iterations_ = static_cast<std::uint32_t>(summary.iterations);
    r.known_fraction_ = summary.final_stats.knownFraction();
    r.pose_distance_m_ = summary.pose_distance_m;
    r.camera_path_m_ = summary.camera_path_m;
    r.summary_json_ = s.text(summary_json.dump());
  });
}

}  // namespace nbv::ros2
