#include "nbv/simulation/simulated_run.hpp"

#include "nbv/core/error.hpp"
#include "nbv/io/checkpoint.hpp"

namespace nbv::simulation {
namespace {

bool validUtf8(const std::string& s) {
  try {
    (void)nlohmann::json(s).dump();
    return true;
  } catch (const nlohmann::json::type_error&) {
    return false;
  }
}

}  // namespace

SimulatedRun::SimulatedRun(const SimulatedRunOptions& o) : lock_(io::claimNewRunDirectory(o.out_dir, o.force)) {
  try {
    build(o.config, o.config_file, o.scene, o.out_dir, o.config.oracle_enabled && o.oracle, o.oracle_options, nullptr);
  } catch (const InputError& e) {
    recordSetupEnd(o, false, std::string("bad input: ") + e.what());
    throw;
  } catch (const Interrupted& e) {
    recordSetupEnd(o, true, e.what());
    throw;
  }
}

void SimulatedRun::recordSetupEnd(const SimulatedRunOptions& o, bool interrupted, const std::string& message) {
  try {
    std::unique_ptr<io::RunWriter> fresh;
    if (!writer_) {
      io::RunMetadata meta;
      meta.scene = world_ ? world_->scene().name : o.scene;
      meta.scene_file = world_ ? world_->scene().file : "";
      meta.seed = o.config.exploration.seed;
      fresh = std::make_unique<io::RunWriter>(o.out_dir, meta, io::RunJudges{});
    }
    io::RunWriter& w = writer_ ? *writer_ : *fresh;
    interrupted ? w.writeInterrupted(message) : w.writeFailure(message);
  } catch (const std::exception&) {
    // The set-up's own error is the one to report; a directory that cannot take it is told by it.
  }
}

SimulatedRun::SimulatedRun(const std::string& dir, const OracleOptions& oracle_options)
    : lock_(io::claimRunDirectoryToResume(dir)) {
  // Read under the lock: no other process moves the run on while it is resumed.
  resumeFrom(io::openForResume(dir), oracle_options);
}

void SimulatedRun::resumeFrom(const io::ResumableRun& run, const OracleOptions& oracle_options) {
  const RunConfig config = loadRunConfig(run.config_file);
  // The simulator's own state in the checkpoint: where the arm is, how many frames the camera took
  // (its noise is seeded per frame) and the collisions the judge saw before.
  const nlohmann::json& fe = run.checkpoint.front_end;
  std::vector<double> q;
  try {
    q = fe.at("arm_joints").get<std::vector<double>>();
    frames_before_ = fe.at("frames_captured").get<std::size_t>();
    collisions_before_ = fe.at("collisions").get<int>();
  } catch (const std::exception& e) {
    throw InputError(run.dir, "checkpoint/state.json front_end", e.what());
  }
  q_start_ = Eigen::Map<const VectorX>(q.data(), static_cast<Eigen::Index>(q.size()));
  resumed_ = true;
  // Coverage judged for half a run is no figure: the run keeps the oracle choice it began with,
  // which its start recorded as observable voxels.
  world_ = std::make_unique<SimWorld>(run.scene_file, config);
  io::checkResumedRunIsUnchanged(run, toJson(config), world_->digest());
  build(config, run.config_file, run.scene_file, run.dir, run.summary.value("observable_voxels", 0) > 0, oracle_options,
        &run.checkpoint.writer);
  explorer_->resume(run.checkpoint.loop,
                    io::loadCheckpointMap(run.checkpoint, config.exploration.map, world_->scene().exploration_volume));
}

SimulatedRun::~SimulatedRun() = default;

void SimulatedRun::build(const RunConfig& config, const std::string& config_file, const std::string& scene,
                         const std::string& out_dir, bool oracle, const OracleOptions& oracle_options,
                         const nlohmann::json* writer_state) {
  // summary.json records the scene's path: JSON strings are UTF-8, and a path that is not could
  // neither be written nor found again by --resume.
  if (!validUtf8(scene))
    throw InputError("scene", "", nlohmann::json(scene).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) +
                                      " is not valid UTF-8 (invalid bytes shown as U+FFFD); a run directory records "
                                      "its scene's path in JSON: rename the file or pass another path");
  if (!world_) world_ = std::make_unique<SimWorld>(scene, config);
  // The map refuses a resolution that does not fit the volume naming the key; here the files are
  // known too: the config's and the scene's, whose exploration_volume it is.
  if (auto problem = map::resolutionProblem(config.exploration.map, world_->scene().exploration_volume))
    throw InputError(config_file.empty() ? std::string("(the default config)") : config_file, "map.resolution_m",
                     *problem + "; the exploration_volume is " + world_->scene().file + "'s");
  const robot::RobotModel& robot = world_->robot();
  if (!resumed_) q_start_ = world_->startJoints();
  if (q_start_.size() != robot.dof())
    throw InputError(out_dir, "checkpoint/state.json front_end.arm_joints",
                     "has " + std::to_string(q_start_.size()) + " joints, the robot " + std::to_string(robot.dof()));
  // A stop asked during the set-up: the oracle checks between its batches, and here is the last
  // check before anything of the run is written.
  if (oracle) world_->attachOracle(oracle_options);
  if (oracle_options.stop_requested && oracle_options.stop_requested())
    throw Interrupted("interrupted during the run's set-up");

  arm_ = std::make_unique<SimulatedArm>(robot, q_start_, &world_->judge());
  camera_ = std::make_unique<SimulatedCamera>(world_->renderer(), robot, *arm_, world_->cameraSeed());
  camera_->resumeAfter(frames_before_);

  const scene::Scene& sc = world_->scene();
  io::RunMetadata meta{sc.name, sc.file, config.exploration.seed, toJson(config), toYaml(config), world_->digest()};
  io::RunJudges judges;
  judges.collisions = [this] { return collisions(); };
  if (const CoverageOracle* o = world_->oracle()) {
    judges.observable_known_fraction = [o](const map::OccupancyMap& m) { return o->observableKnownFraction(m); };
    judges.observable_voxels = o->observableCount();
  }
  writer_ = writer_state ? std::make_unique<io::RunWriter>(out_dir, meta, judges, *writer_state)
                         : std::make_unique<io::RunWriter>(out_dir, meta, judges);
  explorer_ = std::make_unique<exploration::Explorer>(config.exploration, robot, sc.exploration_volume, *camera_, *arm_);
  checkpoints_ = std::make_unique<io::CheckpointWriter>(writer_->outDir(), config.checkpoint);
}

int SimulatedRun::collisions() const { return collisions_before_ + static_cast<int>(arm_->collisions().size()); }

std::vector<std::string> SimulatedRun::collisionSummary() const {
  std::vector<std::string> lines;
  const auto& hits = arm_->collisions();
  for (std::size_t i = 0; i < hits.size(); ++i) {
    if (i > 0 && hits[i].path_index == hits[i - 1].path_index + 1 && hits[i].link == hits[i - 1].link) continue;
    std::size_t n = 1;
    while (i + n < hits.size() && hits[i + n].path_index == hits[i + n - 1].path_index + 1) ++n;
    lines.push_back(hits[i].link + " touched " + hits[i].object + " for " + std::to_string(n) +
                    " interpolated state(s) from waypoint " + std::to_string(hits[i].path_index));
  }
  return lines;
}

void SimulatedRun::checkpoint() {
  const VectorX q = arm_->joints();
  const nlohmann::json front_end = {{"arm_joints", std::vector<double>(q.data(), q.data() + q.size())},
                                    {"frames_captured", camera_->framesCaptured()},
                                    {"collisions", collisions()}};
  checkpoints_->save(explorer_->state(), explorer_->map(), front_end, writer_->state());
}

exploration::ExplorationObserver* SimulatedRun::observers(exploration::ExplorationObserver* extra) {
  std::vector<exploration::ExplorationObserver*> list{writer_.get()};
  if (extra) list.push_back(extra);
  observer_list_ = std::make_unique<exploration::ObserverList>(std::move(list));
  return observer_list_.get();
}

exploration::RunSummary SimulatedRun::run(exploration::ExplorationObserver* observer,
                                          const std::function<void()>& between_iterations) {
  // After the first frame and after every completed iteration the run can be resumed from disk.
  // An interrupted step completed nothing, so the checkpoint before it is already the run's state.
  return explorer_->run(observers(observer), [this, &between_iterations] {
    checkpoint();
    if (between_iterations) between_iterations();
  });
}

exploration::StopReason SimulatedRun::begin(exploration::ExplorationObserver* observer) {
  const exploration::StopReason r = resumed_ ? exploration::StopReason::None : explorer_->start(observers(observer));
  if (r == exploration::StopReason::None) checkpoint();
  return r;
}

exploration::StopReason SimulatedRun::step(exploration::ExplorationObserver* observer) {
  const exploration::StopReason r = explorer_->step(observers(observer));
  if (r == exploration::StopReason::None) checkpoint();
  return r;
}

exploration::RunSummary SimulatedRun::finish(exploration::StopReason reason, exploration::ExplorationObserver* observer) {
  return explorer_->finish(reason, observers(observer));
}

}  // namespace nbv::simulation
