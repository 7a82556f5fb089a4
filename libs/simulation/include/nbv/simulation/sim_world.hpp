#pragma once
// The simulated world of one run, set up and checked once for every front end that simulates
// (`nbv explore`, the Python door, the ROS simulator node): the scene, its robot, the renderer,
// the ground-truth collision judge and, on request, the coverage oracle.

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "nbv/judge/collision_judge.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/scene/ray_caster.hpp"
#include "nbv/scene/scene.hpp"
#include "nbv/sensor_sim/depth_renderer.hpp"
#include "nbv/simulation/coverage_oracle.hpp"
#include "nbv/simulation/run_config.hpp"

namespace nbv::simulation {

/// How SimWorld::attachOracle finds the oracle.
struct OracleOptions {
  /// Where cached oracles live (defaultCacheDir()); empty: compute it and store nothing.
  std::string cache_dir;
  /// Told a line when the oracle is computed and when it is ready; null: silent.
  std::function<void(const std::string&)> log;
  /// Asked while the oracle is computed (and by SimulatedRun between its set-up steps); true:
  /// the set-up ends with nbv::Interrupted. Empty: never. Called on the set-up's thread.
  std::function<bool()> stop_requested;
};

/// The scene, the robot at its base pose, the ray caster and depth renderer of `config`, and the
/// judge. Owns them; front ends borrow. Not copyable (the renderer and judge refer to the scene).
class SimWorld {
 public:
  /// Loads the scene (a built-in name or a YAML file) and its robot and checks the start
  /// configuration: within the joint limits and free of the scene. InputError naming the file and
  /// key (robot.start_joints) otherwise.
  SimWorld(const std::string& scene_name_or_file, const RunConfig& config);
  ~SimWorld();
  SimWorld(const SimWorld&) = delete;
  SimWorld& operator=(const SimWorld&) = delete;

  const scene::Scene& scene() const { return scene_; }
  const robot::RobotConfig& robotConfig() const { return robot_config_; }
  const robot::RobotModel& robot() const { return *robot_; }
  const scene::RayCaster& caster() const { return *caster_; }
  const sensor_sim::DepthRenderer& renderer() const { return *renderer_; }
  const judge::CollisionJudge& judge() const { return *judge_; }
  const RunConfig& config() const { return config_; }
  /// The scene's start configuration (robot.start_joints).
  const VectorX& startJoints() const { return q0_; }
  /// worldDigest(scene, robot): what a resumed run checks it still explores.
  const std::string& digest() const { return digest_; }
  /// The seed of the simulated camera's noise streams: the same config seed draws the same noise
  /// per frame in every front end.
  std::uint64_t cameraSeed() const;

  /// How this run's coverage oracle senses: the config's sensor section, the arm rendered.
  OracleSensing oracleSensing() const;
  /// Computes the coverage oracle for this world and config, or reads it from the cache (keyed by
  /// the world, the config's camera, map and oracle sections and the running code).
  void attachOracle(const OracleOptions& options);
  /// Null until attachOracle.
  const CoverageOracle* oracle() const { return oracle_ ? &*oracle_ : nullptr; }

 private:
  RunConfig config_;
  scene::Scene scene_;
  robot::RobotConfig robot_config_;
  std::unique_ptr<robot::RobotModel> robot_;
  VectorX q0_;
  std::string digest_;
  std::unique_ptr<scene::RayCaster> caster_;
  std::unique_ptr<sensor_sim::DepthRenderer> renderer_;
  std::unique_ptr<judge::CollisionJudge> judge_;
  std::optional<CoverageOracle> oracle_;
};

/// The code that computes a coverage oracle, for its cache key: the executable's bytes and every
/// shared library mapped into the process (path, size, modification time), so that a rebuild or
/// an upgraded library gives new keys.
std::string runningCodeVersion();

}  // namespace nbv::simulation
