// nbv_ros2's Explore action (/nbv_explorer/explore, the project's Explore.action, the ROS 1 node's)
// and its reset service (/nbv_explorer/reset, std_srvs/srv/Trigger), as the ROS 1 node serves them
// (docs/ROS2.md): one goal at a time, each a new exploration through Explorer::run into its own run
// directory, feedback per stage and iteration, the result with the stop reason; a cancel stops the
// loop at its next safe point and the arm at once, and ends the goal canceled ("preempted").
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <string>

#include "ros2_interfaces.hpp"
#include "nbv/ros2/action.hpp"
#include "nbv_explorer/action/Explore_rpc.h"
#include "std_srvs/srv/Trigger_rpc.h"
#include "node_state.hpp"

namespace nbv::ros2 {

NBV_ROS2_ACTION_TRAITS(ExploreAction, nbv_explorer, Explore);

class ExploreServer {
 public:
  // Goals write run_dir/goal_<k>; `maps` hears every goal's run (the map topic).
  ExploreServer(Participant& p, Subscriptions& calls, Shared& shared, Ros2Arm& arm,
                exploration::ExplorationObserver& maps, exploration::ExplorationConfig config, std::string run_dir);
  // Goals are accepted only while serve() runs (the node's --wait-for-goals); rejected otherwise.
  // Runs them one at a time on the caller's thread until `stop`.
  void serve(const std::atomic<bool>& stop);

 private:
  struct Pending {
    GoalId id;
    std::string overrides_yaml;
    std::uint32_t max_iterations;
  };
  bool onGoal(const GoalId& id, const ExploreAction::Goal& goal);
  void onCancel(const GoalId& id);
  void run(const Pending& goal, const std::atomic<bool>& stop);
  Shared& shared_;
  Ros2Arm& arm_;
  exploration::ExplorationObserver& maps_;
  const exploration::ExplorationConfig config_;
  const std::string run_dir_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool serving_ = false, active_ = false;
  std::deque<Pending> queue_;
  std::atomic<bool> cancel_{false};
  std::atomic<exploration::Explorer*> running_{nullptr};
  int goals_ = 0;
  // Last: its callbacks reach the members above.
  ActionServer<ExploreAction> server_;
  std::unique_ptr<ServiceServer<nbv_rpc_std_srvs_srv_Trigger_Request_, nbv_rpc_std_srvs_srv_Trigger_Response_>> reset_;
};

}  // namespace nbv::ros2
