#include "nbv/simulation/coverage_oracle.hpp"

#include <spdlog/spdlog.h>

#include <optional>

#include "nbv/core/error.hpp"
#include "nbv/core/parallel.hpp"
#include "nbv/core/rng.hpp"
#include "nbv/exploration/self_filter.hpp"
#include "nbv/simulation/arm_geometry.hpp"
#include "nbv/sensor_sim/depth_renderer.hpp"
#include "nbv/views/view_sampler.hpp"

namespace nbv::simulation {

void OracleConfig::validate(const std::string& where) const { config::validate(*this, where); }

OracleConfig loadOracleConfig(const YamlReader& r) { return config::load<OracleConfig>(r); }

map::MapConfig CoverageOracle::mapConfig(const map::MapConfig& run_map) {
  map::MapConfig mc = run_map;
  mc.backend = "fast";
  mc.discretize = false;
  mc.threads = 0;  // results do not depend on it
  return mc;
}

struct OracleCamera::Impl {
  Impl(const scene::RayCaster& caster, const robot::RobotModel& r, const sensor::CameraIntrinsics& camera,
       const OracleSensing& sensing, unsigned threads)
      : robot(r), render_arm(sensing.render_arm),
        // The no-return rays only where the run's map clears along them (the loop drops them otherwise).
        renderer(caster, camera, noNoise(), threads, sensing.sensor.clearsNoReturn()) {
    if (sensing.sensor.self_filter) self_filter.emplace(robot, sensing.sensor.self_filter_padding_m);
  }
  static sensor_sim::DepthNoise noNoise() {
    sensor_sim::DepthNoise n;
    n.enabled = false;
    return n;
  }
  const robot::RobotModel& robot;
  bool render_arm;
  sensor_sim::DepthRenderer renderer;
  std::optional<exploration::SelfFilter> self_filter;
};

OracleCamera::OracleCamera(const scene::RayCaster& caster, const robot::RobotModel& robot,
                           const sensor::CameraIntrinsics& camera, const OracleSensing& sensing, unsigned threads)
    : impl_(std::make_unique<Impl>(caster, robot, camera, sensing, threads)) {}

OracleCamera::~OracleCamera() = default;

PointCloud OracleCamera::sense(const Isometry3& T_W_C, const VectorX& q, Rng& rng) const {
  std::optional<ArmGeometry> arm;
  if (impl_->render_arm) arm.emplace(impl_->robot, q);
  PointCloud cloud = impl_->renderer.render(T_W_C, rng, arm ? &*arm : nullptr).cloud;
  if (impl_->self_filter) impl_->self_filter->apply(cloud, q);
  return cloud;
}

CoverageOracle CoverageOracle::compute(const scene::RayCaster& caster, const robot::RobotModel& robot,
                                       const judge::CollisionJudge& judge,
                                       const sensor::CameraIntrinsics& camera,
                                       const map::MapConfig& map_config, const Aabb& volume,
                                       const OracleConfig& cfg, const OracleSensing& sensing,
                                       const std::function<bool()>& stop_requested, const PoseObserver& on_pose) {
  cfg.validate("oracle");
  const map::MapConfig mc = mapConfig(map_config);
  auto truth = map::makeOccupancyMap(mc, volume);
  // Parallelism is across poses; each render then runs on one thread.
  const OracleCamera oracle_camera(caster, robot, camera, sensing, 1);

  const Rng root(cfg.seed);
  const Vec3 base = robot.T_W_B().translation();
  const Vec3 front = robot.T_W_B().rotation().col(0);
  const double reach = robot.reachRadius();
  const VectorX seed_q = 0.5 * (robot.lowerLimits() + robot.upperLimits());

  CoverageOracle oracle;
  const unsigned threads = resolveThreadCount(0);
  const std::size_t batch = 4 * threads;
  std::size_t attempt = 0;
  while (oracle.poses_used_ < static_cast<std::size_t>(cfg.n_poses) &&
         attempt < static_cast<std::size_t>(cfg.max_attempts)) {
    if (stop_requested && stop_requested()) throw Interrupted("interrupted while computing the coverage oracle");
    const std::size_t n = std::min<std::size_t>(batch, static_cast<std::size_t>(cfg.max_attempts) - attempt);
    std::vector<std::optional<PointCloud>> clouds(n);
    std::vector<Isometry3> poses(n);
    parallelFor(n, threads, [&](std::size_t k) {
      Rng rng = root.fork(attempt + k);
      // Uniform in the ball of the arm's reach, restricted like the view sampler.
      Vec3 p;
      for (;;) {
        p = base + reach * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
        const double r = (p - base).norm();
        if (r > reach || r < cfg.min_reach_m) continue;
        if (cfg.front_hemisphere && (p - base).dot(front) < 0) continue;
        if (p.z() < base.z()) continue;
        break;
      }
      const Vec3 target(rng.uniform(volume.min.x(), volume.max.x()), rng.uniform(volume.min.y(), volume.max.y()),
                        rng.uniform(volume.min.z(), volume.max.z()));
      if ((target - p).norm() < camera.min_range_m) return;
      const Isometry3 T_W_C = views::lookAtPose(p, target, rng);
      const auto q = robot.inverseKinematics(T_W_C, seed_q, rng);
      if (!q || judge.collides(*q)) return;
      Rng noise_rng = rng.fork(0);
      clouds[k] = oracle_camera.sense(T_W_C, *q, noise_rng);
      poses[k] = T_W_C;
    });
    for (std::size_t k = 0; k < n && oracle.poses_used_ < static_cast<std::size_t>(cfg.n_poses); ++k) {
      if (!clouds[k]) continue;
      truth->integrate(*clouds[k]);
      if (on_pose) on_pose(poses[k], *clouds[k]);
      ++oracle.poses_used_;
    }
    attempt += n;
  }
  if (oracle.poses_used_ < static_cast<std::size_t>(cfg.n_poses))
    spdlog::warn("coverage oracle: only {} of {} poses reachable within {} attempts", oracle.poses_used_,
                 cfg.n_poses, cfg.max_attempts);

  oracle.grid_ = truth->explorationGrid();
  const auto& states = truth->explorationStates();
  oracle.observable_.resize(states.size());
  for (std::size_t i = 0; i < states.size(); ++i) {
    oracle.observable_[i] = states[i] != map::VoxelState::Unknown;
    oracle.observable_count_ += oracle.observable_[i];
  }
  return oracle;
}

double CoverageOracle::observableKnownFraction(const map::OccupancyMap& map) const {
  if (observable_count_ == 0) return 0.0;
  const auto& states = map.explorationStates();
  if (states.size() != observable_.size())
    throw std::logic_error("coverage oracle: map grid differs from the oracle's");
  std::size_t known = 0;
  for (std::size_t i = 0; i < states.size(); ++i)
    known += observable_[i] && states[i] != map::VoxelState::Unknown;
  return double(known) / double(observable_count_);
}

}  // namespace nbv::simulation
