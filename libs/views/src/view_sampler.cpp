#include "nbv/views/view_sampler.hpp"

#include <cmath>

#include "nbv/core/error.hpp"
#include "nbv/core/parallel.hpp"

namespace nbv::views {

void SamplingConfig::validate(const std::string& where) const { config::validate(*this, where); }

SamplingConfig loadSamplingConfig(const YamlReader& r) { return config::load<SamplingConfig>(r); }

int posesPerCluster(int n_poses, std::size_t n_clusters) {
  if (n_clusters == 0) return 0;
  const long q = std::lround(static_cast<double>(n_poses) / static_cast<double>(n_clusters));
  return static_cast<int>(std::max(1L, q));
}

std::vector<int> clusterQuotas(int n_poses, const std::vector<double>& sizes, const std::string& rule) {
  if (rule == "equal") return std::vector<int>(sizes.size(), posesPerCluster(n_poses, sizes.size()));
  const bool by_sqrt = rule == "sqrt_size" || rule == "learnt_sqrt_size";
  if (!by_sqrt && rule != "size" && rule != "learnt_size")
    throw InputError("", "sampling.quota",
                     "must be equal, size, sqrt_size, learnt_size or learnt_sqrt_size, got '" + rule + "'");
  std::vector<double> s(sizes.size());
  double total = 0;
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    if (!(sizes[i] >= 0)) throw InputError("clusterQuotas: cluster " + std::to_string(i) + " has a negative size");
    s[i] = by_sqrt ? std::sqrt(sizes[i]) : sizes[i];
    total += s[i];
  }
  std::vector<int> q(sizes.size(), 1);
  if (total <= 0) return q;
  for (std::size_t i = 0; i < sizes.size(); ++i)
    q[i] = static_cast<int>(std::max(1L, std::lround(static_cast<double>(n_poses) * s[i] / total)));
  return q;
}

Isometry3 lookAtPose(const Vec3& position_W, const Vec3& target_W, Rng& rng) {
  const Vec3 z = (target_W - position_W).normalized();
  Vec3 y;
  for (;;) {
    y = z.cross(rng.unitVector());
    if (y.norm() > 1e-3) break;
  }
  y.normalize();
  const Vec3 x = y.cross(z).normalized();
  Isometry3 T = Isometry3::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = position_W;
  return T;
}

namespace {

enum class Outcome { Kept, OutOfHemisphere, TooLow, TooClose, Implausible, Unreachable, GoalInCollision };

/// True when some unknown centre lies in the frustum; tries the target cluster first since the
/// camera looks at its centroid (early exit).
bool plausible(const sensor::Frustum& fr, const std::vector<Vec3>& cluster_centres,
               const std::vector<Vec3>& all_unknown) {
  for (const Vec3& c : cluster_centres)
    if (fr.contains(c)) return true;
  for (const Vec3& c : all_unknown)
    if (fr.contains(c)) return true;
  return false;
}

}  // namespace

SamplingResult sampleViews(const map::OccupancyMap& map, const std::vector<map::Cluster>& clusters,
                           const robot::RobotModel& robot, const sensor::CameraIntrinsics& camera,
                           const VectorX& current_joints, const SamplingConfig& cfg, Rng& rng,
                           const GoalCheck& goal_valid, const std::vector<double>& cluster_weights) {
  cfg.validate("sampling");
  SamplingResult res;
  const std::size_t nc = clusters.size();
  if (!cluster_weights.empty() && cluster_weights.size() != nc)
    throw InputError("sampleViews: " + std::to_string(cluster_weights.size()) + " cluster weights for " +
                     std::to_string(nc) + " clusters");
  std::vector<double> sizes(nc);
  for (std::size_t c = 0; c < nc; ++c)
    sizes[c] = cluster_weights.empty() ? static_cast<double>(clusters[c].size()) : cluster_weights[c];
  res.stats.quota_per_cluster = clusterQuotas(cfg.n_candidates, sizes, cfg.quota);
  res.stats.kept_per_cluster.assign(nc, 0);
  if (nc == 0) return res;

  const Rng base(rng.engine()());
  const map::VoxelGrid& eg = map.explorationGrid();
  std::vector<Vec3> all_unknown;
  for (const map::VoxelIndex& v : map.unknownVoxels()) all_unknown.push_back(eg.center(v));

  const Vec3 shoulder = robot.T_W_B() * cfg.shoulder_offset_B;
  const double r_min = cfg.min_reach_m;
  const double r_max = cfg.max_reach_m.value_or(robot.reachRadius());
  if (!(r_max > r_min))
    throw InputError("", "sampling.max_reach_m",
                     "reach shell is empty: max " + std::to_string(r_max) + " <= min " + std::to_string(r_min));
  Vec3 front = cfg.front_direction_W.value_or(map.explorationVolume().center() - shoulder);
  if (!cfg.front_direction_W) front.z() = 0;
  if (front.norm() < 1e-9) front = Vec3::UnitX();
  front.normalize();
  const double min_dist = cfg.min_distance_to_target_m.value_or(camera.min_range_m);
  robot::IkOptions ik;
  ik.max_restarts = cfg.ik_max_restarts;

  struct Attempt {
    Outcome outcome = Outcome::Unreachable;
    Candidate cand;
  };

  for (std::size_t c = 0; c < nc; ++c) {
    const Vec3 target = clusters[c].centroid_W;
    std::vector<Vec3> cluster_centres;
    cluster_centres.reserve(clusters[c].voxels.size());
    // Only voxels that really are unknown exploration voxels make a view plausible (clusters built
    // by hand, or from an older map, may hold others).
    const std::vector<map::VoxelState>& states = map.explorationStates();
    for (const map::VoxelIndex& v : clusters[c].voxels)
      if (eg.contains(v) && states[eg.linear(v)] == map::VoxelState::Unknown) cluster_centres.push_back(eg.center(v));
    const Rng cluster_rng = base.fork(c);
    const int ppc = res.stats.quota_per_cluster[c];
    const long budget = static_cast<long>(ppc) * cfg.max_attempts_per_candidate;
    int kept = 0;
    long next = 0;
    while (kept < ppc && next < budget) {
      // Batch size depends only on the remaining quota, never on the thread count.
      const long batch = std::min<long>(budget - next, std::max<long>(8, 2L * (ppc - kept)));
      std::vector<Attempt> att(static_cast<std::size_t>(batch));
      parallelFor(att.size(), cfg.threads, [&](std::size_t i) {
        Rng r = cluster_rng.fork(static_cast<std::uint64_t>(next) + i);
        Attempt& a = att[i];
        const double u = r.uniform();
        const double rad = std::cbrt(u * (r_max * r_max * r_max - r_min * r_min * r_min) + r_min * r_min * r_min);
        const Vec3 p = shoulder + rad * r.unitVector();
        if (cfg.front_hemisphere && (p - shoulder).dot(front) <= 0) {
          a.outcome = Outcome::OutOfHemisphere;
          return;
        }
        if (p.z() < cfg.min_height_m) {
          a.outcome = Outcome::TooLow;
          return;
        }
        if ((target - p).norm() < std::max(min_dist, 1e-6)) {
          a.outcome = Outcome::TooClose;
          return;
        }
        const Isometry3 T = lookAtPose(p, target, r);
        if (!plausible(sensor::Frustum(camera, T), cluster_centres, all_unknown)) {
          a.outcome = Outcome::Implausible;
          return;
        }
        const std::vector<VectorX> solutions = robot.inverseKinematicsAll(T, current_joints, r, ik);
        if (solutions.empty()) {
          a.outcome = Outcome::Unreachable;
          return;
        }
        // Nearest first: the first valid solution is the shortest move among the valid ones.
        for (const VectorX& q : solutions) {
          if (goal_valid && !goal_valid(q)) continue;
          a.outcome = Outcome::Kept;
          a.cand = Candidate{T, q, static_cast<int>(c)};
          return;
        }
        a.outcome = Outcome::GoalInCollision;
      });
      for (Attempt& a : att) {
        ++res.stats.attempts;
        switch (a.outcome) {
          case Outcome::Kept:
            res.candidates.push_back(std::move(a.cand));
            ++kept;
            break;
          case Outcome::OutOfHemisphere: ++res.stats.out_of_hemisphere; break;
          case Outcome::TooLow: ++res.stats.too_low; break;
          case Outcome::TooClose: ++res.stats.too_close; break;
          case Outcome::Implausible: ++res.stats.implausible; break;
          case Outcome::Unreachable: ++res.stats.unreachable; break;
          case Outcome::GoalInCollision: ++res.stats.goal_in_collision; break;
        }
        if (kept == ppc) break;
      }
      next += batch;
    }
    res.stats.kept_per_cluster[c] = kept;
  }
  return res;
}

}  // namespace nbv::views
