#pragma once
// One simulated exploration and its run directory (docs/RUN_OUTPUT.md), resumable after every
// completed iteration: the orchestration behind `nbv explore` and the Python door. It composes the
// simulated world (SimWorld), the simulator's arm and camera, the loop (exploration::Explorer) and
// the run writer and checkpoint (nbv::io); the loop itself is Explorer::run, the only one.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "nbv/exploration/explorer.hpp"
#include "nbv/io/checkpoint.hpp"
#include "nbv/io/run_directory.hpp"
#include "nbv/io/run_writer.hpp"
#include "nbv/simulation/run_config.hpp"
#include "nbv/simulation/sim_world.hpp"
#include "nbv/simulation/simulated_robot.hpp"

namespace nbv::simulation {

/// What a new simulated run is.
struct SimulatedRunOptions {
  std::string scene = scene::kDefaultScene;  ///< a built-in scene name or a scene YAML file
  RunConfig config;                          ///< effective config (its seed is the run's)
  /// The file `config` was read from, for messages (empty: defaults or built in code).
  std::string config_file;
  std::string out_dir;                       ///< the run directory (io::claimNewRunDirectory's rule)
  /// Delete a run directory already in out_dir (never a directory that is not a run's, never one
  /// a running process holds).
  bool force = false;
  /// Judge coverage with the oracle (also needs config.oracle_enabled).
  bool oracle = true;
  OracleOptions oracle_options;
};

/// A run in progress. Not thread-safe, except requestStop() (async-signal-safe).
class SimulatedRun {
 public:
  /// A new run: claims the run directory first (io::claimNewRunDirectory: InputError, nothing
  /// written, when another run holds it or it is not this run's), then sets up and checks the
  /// world (InputError naming the file and key), attaches the oracle when asked, and writes
  /// summary.json and config.yaml. A set-up that fails for bad input or is interrupted
  /// (oracle_options.stop_requested: nbv::Interrupted) leaves summary.json saying so (status
  /// failed or interrupted) before the exception propagates. The directory stays held by this
  /// object for its life.
  explicit SimulatedRun(const SimulatedRunOptions& options);
  /// Continues the interrupted run in `dir` (io::openForResume, read after the directory is
  /// claimed: InputError naming the holder's pid when a process runs it) with its own scene,
  /// config and seed, and the oracle choice it began with: the arm where it was, the camera's
  /// noise streams after the frames already taken, the loop and the writer from the checkpoint.
  /// InputError naming what changed when the config (config.yaml) or the world is not the one the
  /// run began with; such a refusal writes nothing.
  SimulatedRun(const std::string& dir, const OracleOptions& oracle_options);
  ~SimulatedRun();
  SimulatedRun(const SimulatedRun&) = delete;
  SimulatedRun& operator=(const SimulatedRun&) = delete;

  /// Runs to a stop condition with Explorer::run, saving the checkpoint after the first frame
  /// and after every completed iteration. `observer` (may be null) is told every event after the
  /// run writer. A world failure ends the run with a named stop reason; InputError propagates.
  /// `between_iterations` (may be empty) is called after each checkpoint, when the run directory
  /// is resumable: the place a front end reacts to its own stop request (Python's Ctrl-C).
  exploration::RunSummary run(exploration::ExplorationObserver* observer = nullptr,
                              const std::function<void()>& between_iterations = {});

  /// The same run one iteration at a time (a notebook, a GUI): begin() takes the first frame
  /// (nothing for a resumed run), step() does one iteration; each saves the checkpoint when it
  /// returns StopReason::None; finish() ends the run.
  exploration::StopReason begin(exploration::ExplorationObserver* observer = nullptr);
  exploration::StopReason step(exploration::ExplorationObserver* observer = nullptr);
  exploration::RunSummary finish(exploration::StopReason reason, exploration::ExplorationObserver* observer = nullptr);

  /// Ends this run's hold on its directory (io::RunDirectoryLock) before the object dies: for a
  /// front end that keeps the object after finish() (the Python Explorer keeps its map). Nothing
  /// may be written into the directory after it.
  void releaseDirectory() { lock_ = io::RunDirectoryLock(); }

  /// The loop stops at its next safe point (StopReason::Interrupted). Lock-free, async-signal-safe.
  void requestStop() noexcept { explorer_->requestStop(); }

  exploration::Explorer& explorer() { return *explorer_; }
  const SimWorld& world() const { return *world_; }
  io::RunWriter& writer() { return *writer_; }
  const SimulatedArm& arm() const { return *arm_; }
  bool resumed() const { return resumed_; }
  /// Ground-truth collisions in the whole run (before a resume too).
  int collisions() const;
  /// One line per contiguous stretch of colliding states of this process's part of the run.
  std::vector<std::string> collisionSummary() const;

 private:
  void build(const RunConfig& config, const std::string& config_file, const std::string& scene,
             const std::string& out_dir, bool oracle, const OracleOptions& oracle_options,
             const nlohmann::json* writer_state);
  void checkpoint();
  exploration::ExplorationObserver* observers(exploration::ExplorationObserver* extra);

  void resumeFrom(const io::ResumableRun& run, const OracleOptions& oracle_options);
  /// Records in summary.json how a set-up ended that never reached the loop.
  void recordSetupEnd(const SimulatedRunOptions& o, bool interrupted, const std::string& message);

  io::RunDirectoryLock lock_;  ///< first: held before anything is written, released last
  std::unique_ptr<SimWorld> world_;
  std::unique_ptr<SimulatedArm> arm_;
  std::unique_ptr<SimulatedCamera> camera_;
  std::unique_ptr<io::RunWriter> writer_;
  std::unique_ptr<io::CheckpointWriter> checkpoints_;
  std::unique_ptr<exploration::Explorer> explorer_;
  std::unique_ptr<exploration::ObserverList> observer_list_;
  VectorX q_start_;
  std::size_t frames_before_ = 0;
  int collisions_before_ = 0;
  bool resumed_ = false;
};

}  // namespace nbv::simulation
