#pragma once
// The autonomous exploration loop of the paper's Fig. 1:
//   sense -> unknown voxels and clusters (3.2) -> sample views (3.3, Eq. 1) -> evaluate
//   (3.5, Algorithm 1) -> score (3.6, Eq. 2) -> plan to the best, falling back to the next best
//   -> move while sensing (4.1) -> repeat until the best score is below the threshold.

#include <functional>
#include <memory>

#include "nbv/exploration/config.hpp"
#include "nbv/exploration/interfaces.hpp"
#include "nbv/exploration/records.hpp"
#include "nbv/robot/robot_model.hpp"

namespace nbv::exploration {

/// Receives the loop's progress; the CLI writes files and prints from it. Called on the loop's
/// thread; the map passed is valid only during the call.
class ExplorationObserver {
 public:
  virtual ~ExplorationObserver() = default;
  /// After the first frame at the start configuration, before iteration 0.
  virtual void onStart(const map::OccupancyMap& /*map*/, const Isometry3& /*T_W_C*/) {}
  /// A stage of an iteration begins ("sample", "evaluate", "plan", "move").
  virtual void onStage(int /*iteration*/, const char* /*stage*/) {}
  virtual void onIteration(const IterationRecord& /*record*/, const map::OccupancyMap& /*map*/) {}
  virtual void onFinish(const RunSummary& /*summary*/, const map::OccupancyMap& /*map*/) {}
};

/// Runs one exploration. Not thread-safe; one run per object.
class Explorer {
 public:
  Explorer(ExplorationConfig config, const robot::RobotModel& robot, const Aabb& exploration_volume,
           CameraInterface& camera, ArmInterface& arm);
  ~Explorer();

  /// Runs to a stop condition. Failures of the world (a camera with no frame, a planner error)
  /// end the run with StopReason::Error and the message in RunSummary::error; what was recorded so
  /// far has already gone to the observer. InputError (bad config) propagates.
  RunSummary run(ExplorationObserver* observer = nullptr);

  const map::OccupancyMap& map() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nbv::exploration

namespace nbv::exploration {

/// Forwards every event to several observers in order (e.g. the file writer and a progress line).
class ObserverList : public ExplorationObserver {
 public:
  explicit ObserverList(std::vector<ExplorationObserver*> observers) : observers_(std::move(observers)) {}
  void onStart(const map::OccupancyMap& m, const Isometry3& T) override {
    for (auto* o : observers_) o->onStart(m, T);
  }
  void onStage(int i, const char* s) override {
    for (auto* o : observers_) o->onStage(i, s);
  }
  void onIteration(const IterationRecord& r, const map::OccupancyMap& m) override {
    for (auto* o : observers_) o->onIteration(r, m);
  }
  void onFinish(const RunSummary& s, const map::OccupancyMap& m) override {
    for (auto* o : observers_) o->onFinish(s, m);
  }

 private:
  std::vector<ExplorationObserver*> observers_;
};

}  // namespace nbv::exploration
