#include "nbv/views/view_sampler.hpp"

#include <algorithm>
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

double reachPastVolumeTop(const robot::RobotModel& robot, const SamplingConfig& cfg, const Aabb& vol) {
  const Vec3 shoulder = robot.T_W_B() * cfg.shoulder_offset_B;
  const Vec3 top_nearest(std::clamp(shoulder.x(), vol.min.x(), vol.max.x()),
                         std::clamp(shoulder.y(), vol.min.y(), vol.max.y()), vol.max.z());
  return cfg.max_reach_m.value_or(robot.reachRadius()) - (top_nearest - shoulder).norm();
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

/// What every attempt of one sampling reads: the reach shell around the shoulder, the front
/// hemisphere, the camera and the iteration's unknown centres.
struct SamplingFrame {
  const robot::RobotModel* robot;
  const sensor::CameraIntrinsics* camera;
  const SamplingConfig* cfg;
  const VectorX* current_joints;
  const GoalCheck* goal_valid;
  const std::vector<Vec3>* all_unknown;
  Vec3 shoulder, front;
  double r_min = 0, r_max = 0, min_dist = 0;
  /// The shell does not reach the exploration volume's top face anywhere (look_at "reach").
  bool below_volume_top = false;
  robot::IkOptions ik;
};

SamplingFrame samplingFrame(const map::OccupancyMap& map, const robot::RobotModel& robot, const sensor::CameraIntrinsics& camera,
                            const SamplingConfig& cfg) {
  SamplingFrame f;
  f.robot = &robot;
  f.camera = &camera;
  f.cfg = &cfg;
  f.shoulder = robot.T_W_B() * cfg.shoulder_offset_B;
  f.r_min = cfg.min_reach_m;
  f.r_max = cfg.max_reach_m.value_or(robot.reachRadius());
  if (!(f.r_max > f.r_min))
    throw InputError("", "sampling.max_reach_m",
                     "reach shell is empty: max " + std::to_string(f.r_max) + " <= min " + std::to_string(f.r_min));
  f.front = cfg.front_direction_W.value_or(map.explorationVolume().center() - f.shoulder);
  if (!cfg.front_direction_W) f.front.z() = 0;
  if (f.front.norm() < 1e-9) f.front = Vec3::UnitX();
  f.front.normalize();
  f.min_dist = cfg.min_distance_to_target_m.value_or(camera.min_range_m);
  f.below_volume_top = reachPastVolumeTop(robot, cfg, map.explorationVolume()) < 0;
  f.ik.max_restarts = cfg.ik_max_restarts;
  return f;
}

/// The workspace tests of a camera position that every view passes: the front hemisphere and
/// the minimum height (the reach shell holds by construction for a sampled one).
Outcome workspace(const SamplingFrame& f, const Vec3& p) {
  if (f.cfg->front_hemisphere && (p - f.shoulder).dot(f.front) <= 0) return Outcome::OutOfHemisphere;
  if (p.z() < f.cfg->min_height_m) return Outcome::TooLow;
  return Outcome::Kept;
}

/// The reach tests of a camera pose: some IK solution, and one that passes the goal check. `q`
/// gets the valid solution nearest the current joints, `nearest` the nearest solution of all.
Outcome solve(const SamplingFrame& f, const Isometry3& T, Rng& r, VectorX& q, VectorX& nearest) {
  const std::vector<VectorX> solutions = f.robot->inverseKinematicsAll(T, *f.current_joints, r, f.ik);
  if (solutions.empty()) return Outcome::Unreachable;
  nearest = solutions.front();
  // Nearest first: the first valid solution is the shortest move among the valid ones.
  for (const VectorX& s : solutions) {
    if (*f.goal_valid && !(*f.goal_valid)(s)) continue;
    q = s;
    return Outcome::Kept;
  }
  return Outcome::GoalInCollision;
}

/// One attempt (paper 3.3): a position uniform in the reach shell, looking at the cluster's
/// centroid, kept when it sees an unknown centre and some IK solution passes the goal check.
Outcome attempt(const SamplingFrame& f, const Vec3& target, const std::vector<Vec3>& cluster_centres, int cluster,
                Rng& r, Candidate& out) {
  const double u = r.uniform();
  const double r3 = f.r_min * f.r_min * f.r_min;
  const double rad = std::cbrt(u * (f.r_max * f.r_max * f.r_max - r3) + r3);
  const Vec3 p = f.shoulder + rad * r.unitVector();
  if (const Outcome o = workspace(f, p); o != Outcome::Kept) return o;
  if ((target - p).norm() < std::max(f.min_dist, 1e-6)) return Outcome::TooClose;
  const Isometry3 T = lookAtPose(p, target, r);
  if (!plausible(sensor::Frustum(*f.camera, T), cluster_centres, *f.all_unknown)) return Outcome::Implausible;
  VectorX nearest;
  const Outcome o = solve(f, T, r, out.joints, nearest);
  if (o == Outcome::Kept) {
    out.T_W_C = T;
    out.cluster = cluster;
  }
  return o;
}

void count(SamplingStats& stats, Outcome o) {
  switch (o) {
    case Outcome::Kept: break;
    case Outcome::OutOfHemisphere: ++stats.out_of_hemisphere; break;
    case Outcome::TooLow: ++stats.too_low; break;
    case Outcome::TooClose: ++stats.too_close; break;
    case Outcome::Implausible: ++stats.implausible; break;
    case Outcome::Unreachable: ++stats.unreachable; break;
    case Outcome::GoalInCollision: ++stats.goal_in_collision; break;
  }
}

/// The centres of the cluster's voxels that really are unknown exploration voxels: only those make
/// a view plausible (clusters built by hand, or from an older map, may hold others).
std::vector<Vec3> unknownCentres(const map::OccupancyMap& map, const map::Cluster& cluster) {
  const map::VoxelGrid& eg = map.explorationGrid();
  const std::vector<map::VoxelState>& states = map.explorationStates();
  std::vector<Vec3> out;
  out.reserve(cluster.voxels.size());
  for (const map::VoxelIndex& v : cluster.voxels)
    if (eg.contains(v) && states[eg.linear(v)] == map::VoxelState::Unknown) out.push_back(eg.center(v));
  return out;
}

/// The cluster's unknown exploration voxels with a free 6-neighbour: where unknown space meets
/// space the camera's rays have already crossed, so a view aimed there can see into it (the
/// cluster's interior, behind surfaces, is often unobservable from anywhere).
std::vector<Vec3> frontierCentres(const map::OccupancyMap& map, const map::Cluster& cluster) {
  const map::VoxelGrid& eg = map.explorationGrid();
  const std::vector<map::VoxelState>& states = map.explorationStates();
  static const map::VoxelIndex kSteps[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  std::vector<Vec3> out;
  for (const map::VoxelIndex& v : cluster.voxels) {
    if (!eg.contains(v) || states[eg.linear(v)] != map::VoxelState::Unknown) continue;
    for (const map::VoxelIndex& d : kSteps) {
      const map::VoxelIndex n = v + d;
      if (eg.contains(n) && states[eg.linear(n)] == map::VoxelState::Free) {
        out.push_back(eg.center(v));
        break;
      }
    }
  }
  return out;
}

/// Where the attempts of one cluster look (SamplingConfig::look_at): its centroid, or points drawn
/// from `targets` (empty: the centroid).
struct ClusterTargets {
  Vec3 centroid;
  std::vector<Vec3> targets;
};

ClusterTargets clusterTargets(const SamplingFrame& f, const map::OccupancyMap& map, const map::Cluster& cluster,
                              const std::vector<Vec3>& cluster_centres) {
  ClusterTargets t{cluster.centroid_W, {}};
  const std::string& rule = f.cfg->look_at;
  if (rule == "cluster_voxel") t.targets = cluster_centres;
  // An arm whose camera cannot rise to the volume's top looks at a cluster's centroid from below
  // and beside it only: its frustum keeps covering the cluster's middle, not the upper and far
  // parts it could see from the same poses aimed elsewhere. Such a short arm aims at the
  // cluster's frontier; an arm that reaches the top keeps the paper's rule.
  if (rule == "frontier_voxel" || (rule == "reach" && f.below_volume_top))
    t.targets = frontierCentres(map, cluster);
  return t;
}

/// Attempts for cluster c in batches, judged in order, until its quota is kept or its budget is
/// spent; appends the kept candidates. @return how many were kept.
int sampleCluster(const SamplingFrame& f, const map::OccupancyMap& map, const map::Cluster& cluster, int c, int quota,
                  const Rng& cluster_rng, SamplingResult& res) {
  struct Attempt {
    Outcome outcome = Outcome::Unreachable;
    Candidate cand;
  };
  const std::vector<Vec3> cluster_centres = unknownCentres(map, cluster);
  const ClusterTargets targets = clusterTargets(f, map, cluster, cluster_centres);
  const long budget = static_cast<long>(quota) * f.cfg->max_attempts_per_candidate;
  int kept = 0;
  long next = 0;
  while (kept < quota && next < budget) {
    // Batch size depends only on the remaining quota, never on the thread count.
    const long batch = std::min<long>(budget - next, std::max<long>(8, 2L * (quota - kept)));
    std::vector<Attempt> att(static_cast<std::size_t>(batch));
    parallelFor(att.size(), f.cfg->threads, [&](std::size_t i) {
      Rng r = cluster_rng.fork(static_cast<std::uint64_t>(next) + i);
      const std::vector<Vec3>& tv = targets.targets;
      const Vec3 target =
          tv.empty() ? targets.centroid : tv[static_cast<std::size_t>(r.uniformInt(0, static_cast<std::int64_t>(tv.size()) - 1))];
      att[i].outcome = attempt(f, target, cluster_centres, c, r, att[i].cand);
    });
    for (Attempt& a : att) {
      ++res.stats.attempts;
      count(res.stats, a.outcome);
      if (a.outcome == Outcome::Kept) {
        res.candidates.push_back(std::move(a.cand));
        ++kept;
      }
      if (kept == quota) break;
    }
    next += batch;
  }
  return kept;
}

}  // namespace

SamplingResult sampleViews(const map::OccupancyMap& map, const std::vector<map::Cluster>& clusters,
                           const robot::RobotModel& robot, const sensor::CameraIntrinsics& camera,
                           const VectorX& current_joints, const SamplingConfig& cfg, Rng& rng,
                           const GoalCheck& goal_valid, const std::vector<double>& cluster_weights) {
  return sampleViews(map, map::UnknownSet::of(map), clusters, robot, camera, current_joints, cfg, rng, goal_valid,
                     cluster_weights);
}

SamplingResult sampleViews(const map::OccupancyMap& map, const map::UnknownSet& unknown,
                           const std::vector<map::Cluster>& clusters, const robot::RobotModel& robot,
                           const sensor::CameraIntrinsics& camera, const VectorX& current_joints,
                           const SamplingConfig& cfg, Rng& rng, const GoalCheck& goal_valid,
                           const std::vector<double>& cluster_weights) {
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
  SamplingFrame f = samplingFrame(map, robot, camera, cfg);
  f.current_joints = &current_joints;
  f.goal_valid = &goal_valid;
  f.all_unknown = &unknown.centres;
  for (std::size_t c = 0; c < nc; ++c)
    res.stats.kept_per_cluster[c] =
        sampleCluster(f, map, clusters[c], static_cast<int>(c), res.stats.quota_per_cluster[c], base.fork(c), res);
  return res;
}

PoseCheck checkViewPose(const map::OccupancyMap& map, const robot::RobotModel& robot,
                        const sensor::CameraIntrinsics& camera, const VectorX& current_joints,
                        const SamplingConfig& cfg, const Isometry3& T_W_C, Rng& rng, const GoalCheck& goal_valid) {
  cfg.validate("sampling");
  SamplingFrame f = samplingFrame(map, robot, camera, cfg);
  f.current_joints = &current_joints;
  f.goal_valid = &goal_valid;
  PoseCheck c;
  const Vec3 p = T_W_C.translation();
  c.shoulder_distance_m = (p - f.shoulder).norm();
  c.reach_m = {f.r_min, f.r_max};
  if (c.shoulder_distance_m < f.r_min || c.shoulder_distance_m > f.r_max) {
    c.refusal = PoseRefusal::OutsideReach;
    return c;
  }
  Outcome o = workspace(f, p);
  if (o == Outcome::Kept) o = solve(f, T_W_C, rng, c.joints, c.nearest_solution);
  switch (o) {
    case Outcome::OutOfHemisphere: c.refusal = PoseRefusal::OutOfHemisphere; break;
    case Outcome::TooLow: c.refusal = PoseRefusal::TooLow; break;
    case Outcome::Unreachable: c.refusal = PoseRefusal::Unreachable; break;
    case Outcome::GoalInCollision: c.refusal = PoseRefusal::GoalInCollision; break;
    default: c.refusal = PoseRefusal::None; break;
  }
  return c;
}

}  // namespace nbv::views
