#include "nbv/simulation/sim_world.hpp"

#include <filesystem>
#include <fstream>
#include <set>

#include "nbv/core/error.hpp"
#include "nbv/core/rng.hpp"
#include "nbv/core/timer.hpp"
#include "nbv/robot_meshes/robot_meshes.hpp"
#include "nbv/simulation/oracle_cache.hpp"

namespace nbv::simulation {

SimWorld::SimWorld(const std::string& scene_name_or_file, const RunConfig& config)
    : config_(config), scene_(scene::loadScene(scene_name_or_file)),
      robot_config_(robot::loadRobotConfig(scene_.robot.robot_file)) {
  // The simulator reads the scene's meshes with the same reader; an arm's URDF meshes too.
  robot_meshes::install();
  robot_ = std::make_unique<robot::RobotModel>(robot_config_, scene_.robot.T_W_B);
  scene::checkStartJoints(scene_, robot_->dof());
  q0_ = Eigen::Map<const VectorX>(scene_.robot.start_joints.data(), robot_->dof());
  if (!robot_->withinLimits(q0_)) throw InputError(scene_.file, "robot.start_joints", "outside the joint limits");
  digest_ = worldDigest(scene_, robot_config_);
  caster_ = std::make_unique<scene::RayCaster>(scene_);
  renderer_ = std::make_unique<sensor_sim::DepthRenderer>(*caster_, config_.exploration.camera, config_.noise, 0,
                                                          config_.exploration.reportsNoReturn());
  judge_ = std::make_unique<judge::CollisionJudge>(scene_, *robot_);
  if (auto link = judge_->collidingLink(q0_))
    throw InputError(scene_.file, "robot.start_joints", "the start configuration collides with the scene (" + *link + ")");
}

SimWorld::~SimWorld() = default;

std::uint64_t SimWorld::cameraSeed() const { return Rng(config_.exploration.seed).fork(99).seed(); }

OracleSensing SimWorld::oracleSensing() const {
  OracleSensing sensing;
  sensing.sensor = config_.exploration.sensor;
  return sensing;
}

void SimWorld::attachOracle(const OracleOptions& options) {
  Stopwatch sw;
  const OracleSensing sensing = oracleSensing();
  std::string key;
  if (!options.cache_dir.empty()) {
    OracleInputs in;
    in.scene = &scene_;
    in.robot = &robot_config_;
    in.judge_padding_m = 0;  // judge_ has none
    in.camera = config_.exploration.camera;
    in.map = config_.exploration.map;
    in.volume = scene_.exploration_volume;
    in.oracle = config_.oracle;
    in.sensing = sensing;
    in.code_version = runningCodeVersion();
    key = oracleCacheKey(in);
  }
  CachedOracle cached = loadOrComputeOracle(key, options.cache_dir, [&] {
    if (options.log)
      options.log("coverage oracle: sensing the true scene from " + std::to_string(config_.oracle.n_poses) +
                  " reachable poses...");
    return CoverageOracle::compute(*caster_, *robot_, *judge_, config_.exploration.camera, config_.exploration.map,
                                   scene_.exploration_volume, config_.oracle, sensing, options.stop_requested);
  });
  oracle_ = std::move(cached.oracle);
  if (options.log) {
    char line[200];
    std::snprintf(line, sizeof line, "coverage oracle: %zu observable voxels from %zu poses (%.1f s%s)",
                  oracle_->observableCount(), oracle_->posesUsed(), sw.elapsedS(), cached.from_cache ? ", cached" : "");
    options.log(line);
  }
}

std::string runningCodeVersion() {
  std::string v = "exe " + fileDigest("/proc/self/exe");
  std::ifstream maps("/proc/self/maps");
  std::set<std::string> libs;
  for (std::string line; std::getline(maps, line);) {
    const auto slash = line.find('/');
    if (slash != std::string::npos && line.find(".so", slash) != std::string::npos) libs.insert(line.substr(slash));
  }
  for (const auto& lib : libs) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(lib, ec);
    const auto mtime = std::filesystem::last_write_time(lib, ec).time_since_epoch().count();
    v += "\n" + lib + " " + std::to_string(size) + " " + std::to_string(mtime);
  }
  return v;
}

}  // namespace nbv::simulation
