#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>

#include "nbv/core/data_path.hpp"
#include "nbv/core/error.hpp"
#include "nbv/core/point_cloud.hpp"
#include "nbv/map/clusters.hpp"
#include "nbv/views/view_sampler.hpp"

using namespace nbv;
using namespace nbv::views;

namespace {

const Aabb kVolume{Vec3(0.5, -0.875, 0.0), Vec3(2.0, 0.875, 1.345)};  // shelf_cabinet's

struct World {
  std::unique_ptr<map::OccupancyMap> map;
  std::vector<map::Cluster> clusters;
  robot::RobotModel robot;
  VectorX q0;
  World()
      : robot(robot::loadRobotConfig(dataPath("robots/ur10e.yaml")), Isometry3::Identity()) {
    map::MapConfig mc;
    mc.resolution_m = 0.1;
    map = map::makeOccupancyMap(mc, kVolume);
    clusters = map::clusterUnknown(map->unknownVoxels(), map->explorationGrid());
    q0.resize(6);
    q0 << 0.0, -2.0, 1.05, -1.6, -1.5708, 0.0;
  }
};

World& world() {
  static World w;
  return w;
}

/// Fake clusters: one unknown voxel each, at the given centroids.
std::vector<map::Cluster> fakeClusters(const std::vector<Vec3>& centroids, const map::VoxelGrid& g) {
  std::vector<map::Cluster> out;
  for (const Vec3& c : centroids) {
    map::Cluster k;
    k.voxels.push_back(g.indexOf(c));
    k.centroid_W = c;
    out.push_back(k);
  }
  return out;
}

void expectValidCandidates(const World& w, const SamplingResult& r, const std::vector<map::Cluster>& clusters,
                           const SamplingConfig& cfg, const sensor::CameraIntrinsics& cam) {
  const double r_max = cfg.max_reach_m.value_or(w.robot.reachRadius());
  const std::vector<map::VoxelIndex> unknown = w.map->unknownVoxels();
  for (const Candidate& c : r.candidates) {
    ASSERT_GE(c.cluster, 0);
    ASSERT_LT(c.cluster, static_cast<int>(clusters.size()));
    const Vec3 p = c.T_W_C.translation();
    const double d = p.norm();  // shell centre: base origin (identity T_W_B, zero shoulder offset)
    EXPECT_GE(d, cfg.min_reach_m - 1e-9);
    EXPECT_LE(d, r_max + 1e-9);
    EXPECT_GE(p.z(), cfg.min_height_m);
    if (cfg.front_hemisphere) {
      EXPECT_GT(p.x(), 0.0) << "front = towards the volume = +x here";
    }
    const Mat3 R = c.T_W_C.linear();
    EXPECT_NEAR((R.transpose() * R - Mat3::Identity()).norm(), 0.0, 1e-9);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-9);
    const Vec3 to_target = (clusters[static_cast<std::size_t>(c.cluster)].centroid_W - p).normalized();
    EXPECT_NEAR(R.col(2).dot(to_target), 1.0, 1e-9) << "camera z must point at the cluster centroid";
    // Reachable: the joints place the camera exactly at the pose, within limits.
    EXPECT_TRUE(w.robot.withinLimits(c.joints));
    const Isometry3 fk = w.robot.cameraPose(c.joints);
    EXPECT_LT((fk.translation() - p).norm(), 1e-4);
    EXPECT_LT((fk.linear() - R).norm(), 1e-4);
    // Plausible: at least one unknown voxel in the frustum.
    const sensor::Frustum fr(cam, c.T_W_C);
    bool any = false;
    for (const auto& v : unknown)
      if (fr.contains(w.map->explorationGrid().center(v))) {
        any = true;
        break;
      }
    EXPECT_TRUE(any);
  }
  const SamplingStats& s = r.stats;
  std::size_t kept = 0;
  for (int k : s.kept_per_cluster) kept += static_cast<std::size_t>(k);
  EXPECT_EQ(kept, r.candidates.size());
  EXPECT_EQ(s.attempts, kept + s.unreachable + s.implausible + s.out_of_hemisphere + s.too_close + s.too_low);
  for (std::size_t c = 0; c < clusters.size(); ++c) EXPECT_LE(s.kept_per_cluster[c], s.quota_per_cluster[c]);
}

}  // namespace

TEST(Eq1, PosesPerCluster) {
  EXPECT_EQ(posesPerCluster(150, 0), 0);
  EXPECT_EQ(posesPerCluster(150, 1), 150);
  EXPECT_EQ(posesPerCluster(150, 4), 38);   // round(37.5)
  EXPECT_EQ(posesPerCluster(150, 7), 21);   // round(21.4)
  EXPECT_EQ(posesPerCluster(150, 200), 1);  // at least one
  for (std::size_t n = 1; n <= 150; ++n) {
    const int total = posesPerCluster(150, n) * static_cast<int>(n);
    EXPECT_LE(std::abs(total - 150), static_cast<int>(n) / 2 + 1) << n;
  }
}

TEST(Eq1, ClusterQuotasBySize) {
  const std::vector<double> sizes = {4000, 900, 100, 4};
  // equal is Eq. 1 whatever the sizes.
  EXPECT_EQ(clusterQuotas(150, sizes, "equal"), (std::vector<int>(4, 38)));
  // size: 150 x s / 5004 = 119.9, 27.0, 3.0, 0.12 -> at least 1.
  EXPECT_EQ(clusterQuotas(150, sizes, "size"), (std::vector<int>{120, 27, 3, 1}));
  // sqrt_size: sqrt = 63.2, 30, 10, 2 (sum 105.2) -> 90.1, 42.8, 14.3, 2.85.
  EXPECT_EQ(clusterQuotas(150, sizes, "sqrt_size"), (std::vector<int>{90, 43, 14, 3}));
  // The learnt rules are the same arithmetic on the weights the caller gives.
  EXPECT_EQ(clusterQuotas(150, sizes, "learnt_size"), clusterQuotas(150, sizes, "size"));
  EXPECT_EQ(clusterQuotas(150, {0, 0}, "learnt_size"), (std::vector<int>{1, 1}));
  EXPECT_THROW(clusterQuotas(150, {-1, 2}, "size"), InputError);
  EXPECT_TRUE(clusterQuotas(150, {}, "size").empty());
  EXPECT_THROW(clusterQuotas(150, sizes, "cubic"), InputError);
}

TEST(LookAt, PaperOrientation) {
  Rng rng(1);
  for (int i = 0; i < 100; ++i) {
    const Vec3 p = 2 * rng.unitVector(), t = rng.unitVector();
    const Isometry3 T = lookAtPose(p, t, rng);
    const Mat3 R = T.linear();
    EXPECT_NEAR(R.col(2).dot((t - p).normalized()), 1.0, 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    EXPECT_NEAR(R.col(0).cross(R.col(1)).dot(R.col(2)), 1.0, 1e-12);
    EXPECT_EQ(T.translation(), p);
  }
}

TEST(Sampling, OneClusterKeepsQuotaOfValidCandidates) {
  World& w = world();
  ASSERT_EQ(w.clusters.size(), 1u);
  SamplingConfig cfg;
  cfg.n_candidates = 20;
  const auto cam = sensor::CameraIntrinsics::defaults();
  Rng rng(5);
  const SamplingResult r = sampleViews(*w.map, w.clusters, w.robot, cam, w.q0, cfg, rng);
  EXPECT_EQ(r.stats.quota_per_cluster, std::vector<int>{20});
  EXPECT_EQ(r.candidates.size(), 20u);
  expectValidCandidates(w, r, w.clusters, cfg, cam);
  EXPECT_GT(r.stats.out_of_hemisphere, 0u);
  std::printf("[ sampling ] attempts %zu: unreachable %zu implausible %zu out_of_hemisphere %zu too_close %zu too_low %zu\n",
              r.stats.attempts, r.stats.unreachable, r.stats.implausible, r.stats.out_of_hemisphere,
              r.stats.too_close, r.stats.too_low);
}

TEST(Sampling, QuotaRuleSharesTheCandidatesByClusterSizeOrTheCallersWeights) {
  World& w = world();
  const auto cam = sensor::CameraIntrinsics::defaults();
  auto clusters = fakeClusters({Vec3(1.0, -0.4, 0.5), Vec3(1.2, 0.4, 0.8)}, w.map->explorationGrid());
  // Cluster 0 three voxels, cluster 1 one (sizes count voxels, not only unknown ones).
  clusters[0].voxels.push_back(clusters[0].voxels[0]);
  clusters[0].voxels.push_back(clusters[0].voxels[0]);
  SamplingConfig cfg;
  cfg.n_candidates = 8;
  Rng rng(5);
  EXPECT_EQ(sampleViews(*w.map, clusters, w.robot, cam, w.q0, cfg, rng).stats.quota_per_cluster,
            (std::vector<int>{4, 4}));
  cfg.quota = "size";
  EXPECT_EQ(sampleViews(*w.map, clusters, w.robot, cam, w.q0, cfg, rng).stats.quota_per_cluster,
            (std::vector<int>{6, 2}));
  // learnt: the caller's weights are the sizes (cluster 0 learnt to be nearly empty).
  cfg.quota = "learnt_size";
  const SamplingResult r = sampleViews(*w.map, clusters, w.robot, cam, w.q0, cfg, rng, {}, {0.5, 3.5});
  EXPECT_EQ(r.stats.quota_per_cluster, (std::vector<int>{1, 7}));
  int to0 = 0;
  for (const Candidate& c : r.candidates) to0 += c.cluster == 0 ? 1 : 0;
  EXPECT_LE(to0, 1);
  EXPECT_THROW(sampleViews(*w.map, clusters, w.robot, cam, w.q0, cfg, rng, {}, {1.0}), InputError);
  cfg.quota = "cubic";
  EXPECT_THROW(sampleViews(*w.map, clusters, w.robot, cam, w.q0, cfg, rng), InputError);
}

TEST(Sampling, SameSeedSameCandidatesForAnyThreadCount) {
  World& w = world();
  const auto cam = sensor::CameraIntrinsics::defaults();
  const auto clusters = fakeClusters({Vec3(1.0, -0.4, 0.5), Vec3(1.2, 0.4, 0.8), Vec3(0.9, 0.0, 0.2)},
                                     w.map->explorationGrid());
  SamplingConfig cfg;
  cfg.n_candidates = 12;
  std::vector<SamplingResult> rs;
  for (unsigned t : {1u, 2u, 5u}) {
    cfg.threads = t;
    Rng rng(42);
    rs.push_back(sampleViews(*w.map, clusters, w.robot, cam, w.q0, cfg, rng));
  }
  for (std::size_t k = 1; k < rs.size(); ++k) {
    ASSERT_EQ(rs[k].candidates.size(), rs[0].candidates.size());
    for (std::size_t i = 0; i < rs[0].candidates.size(); ++i) {
      EXPECT_TRUE(rs[k].candidates[i].T_W_C.isApprox(rs[0].candidates[i].T_W_C, 0.0));
      EXPECT_EQ(rs[k].candidates[i].joints, rs[0].candidates[i].joints);
      EXPECT_EQ(rs[k].candidates[i].cluster, rs[0].candidates[i].cluster);
    }
    EXPECT_EQ(rs[k].stats.attempts, rs[0].stats.attempts);
    EXPECT_EQ(rs[k].stats.unreachable, rs[0].stats.unreachable);
  }
  // A different seed gives different candidates, and the caller's rng advances.
  Rng rng(43);
  const SamplingResult other = sampleViews(*w.map, clusters, w.robot, cam, w.q0, cfg, rng);
  ASSERT_FALSE(other.candidates.empty());
  EXPECT_FALSE(other.candidates[0].T_W_C.isApprox(rs[0].candidates[0].T_W_C));
  const SamplingResult again = sampleViews(*w.map, clusters, w.robot, cam, w.q0, cfg, rng);
  ASSERT_FALSE(again.candidates.empty());
  EXPECT_FALSE(again.candidates[0].T_W_C.isApprox(other.candidates[0].T_W_C));
}

TEST(Sampling, QuotasSpreadOverClustersAndRejectionsAreCounted) {
  World& w = world();
  const auto cam = sensor::CameraIntrinsics::defaults();
  std::vector<Vec3> cs;
  for (int i = 0; i < 7; ++i) cs.push_back(Vec3(0.8 + 0.1 * i, -0.6 + 0.2 * i, 0.2 + 0.1 * i));
  const auto clusters = fakeClusters(cs, w.map->explorationGrid());
  SamplingConfig cfg;
  cfg.n_candidates = 30;
  cfg.max_reach_m = 2.5;  // beyond the arm: some positions must fail IK
  cfg.min_distance_to_target_m = 0.6;
  Rng rng(9);
  const SamplingResult r = sampleViews(*w.map, clusters, w.robot, cam, w.q0, cfg, rng);
  EXPECT_EQ(r.stats.quota_per_cluster, std::vector<int>(7, 4));  // round(30 / 7)
  expectValidCandidates(w, r, clusters, cfg, cam);
  EXPECT_GT(r.stats.unreachable, 0u);
  EXPECT_GT(r.stats.too_close, 0u);
  EXPECT_GT(r.stats.out_of_hemisphere, 0u);
  EXPECT_GE(r.candidates.size(), 20u);
  for (const Candidate& c : r.candidates)
    EXPECT_GE((c.T_W_C.translation() - cs[static_cast<std::size_t>(c.cluster)]).norm(), 0.6);
}

TEST(Sampling, ImplausibleViewsAreRejected) {
  World& w = world();
  const auto cam = sensor::CameraIntrinsics::defaults();
  // A "cluster" below the floor and behind the robot: looking at it from most positions shows no
  // unknown voxel of the exploration volume.
  auto clusters = fakeClusters({Vec3(-0.8, 0.0, -0.5)}, w.map->explorationGrid());
  SamplingConfig cfg;
  cfg.n_candidates = 5;
  cfg.front_hemisphere = false;
  cfg.max_attempts_per_candidate = 20;
  Rng rng(3);
  const SamplingResult r = sampleViews(*w.map, clusters, w.robot, cam, w.q0, cfg, rng);
  EXPECT_GT(r.stats.implausible, 0u);
  EXPECT_EQ(r.stats.out_of_hemisphere, 0u);
  expectValidCandidates(w, r, clusters, cfg, cam);
}

TEST(Sampling, NoClustersNoCandidatesAndBudgetIsRespected) {
  World& w = world();
  const auto cam = sensor::CameraIntrinsics::defaults();
  SamplingConfig cfg;
  Rng rng(1);
  const SamplingResult none = sampleViews(*w.map, {}, w.robot, cam, w.q0, cfg, rng);
  EXPECT_TRUE(none.candidates.empty());
  EXPECT_EQ(none.stats.attempts, 0u);
  // Unreachable everywhere: a shell entirely beyond the arm's reach spends exactly the budget.
  cfg.n_candidates = 2;
  cfg.max_attempts_per_candidate = 3;
  cfg.min_reach_m = 3.0;
  cfg.max_reach_m = 3.2;
  const SamplingResult r = sampleViews(*w.map, w.clusters, w.robot, cam, w.q0, cfg, rng);
  EXPECT_TRUE(r.candidates.empty());
  EXPECT_EQ(r.stats.attempts, 6u);
}

TEST(Sampling, GoalCheckRejectsAreRedrawnAndCounted) {
  World& w = world();
  const auto cam = sensor::CameraIntrinsics::defaults();
  SamplingConfig cfg;
  cfg.n_candidates = 12;
  // An arbitrary rule independent of the sampler: the wrist-1 joint must be negative. Poses whose
  // every IK solution breaks it are rejected; the others use a solution that keeps it.
  std::atomic<std::size_t> calls{0};
  const GoalCheck check = [&calls](const VectorX& q) {
    ++calls;
    return q[3] < 0.0;
  };
  Rng rng(4);
  const SamplingResult unchecked = sampleViews(*w.map, w.clusters, w.robot, cam, w.q0, cfg, rng);
  Rng rng2(4);
  const SamplingResult r = sampleViews(*w.map, w.clusters, w.robot, cam, w.q0, cfg, rng2, check);
  ASSERT_FALSE(r.candidates.empty());
  EXPECT_GT(calls.load(), 0u);
  for (const Candidate& c : r.candidates) {
    EXPECT_LT(c.joints[3], 0.0);
    EXPECT_LT((w.robot.cameraPose(c.joints).translation() - c.T_W_C.translation()).norm(), 1e-5);
  }
  // Every cluster still gets its Eq. 1 quota where the budget allows it: rejects are redrawn.
  std::size_t quota = 0;
  for (int q : r.stats.quota_per_cluster) quota += static_cast<std::size_t>(q);
  EXPECT_EQ(r.candidates.size(), std::min(quota, unchecked.candidates.size()));
  // Each attempt counts once, under exactly one reason.
  const auto& st = r.stats;
  EXPECT_EQ(st.attempts, r.candidates.size() + st.unreachable + st.implausible + st.out_of_hemisphere +
                             st.too_close + st.too_low + st.goal_in_collision);
  // A check that rejects everything leaves no candidate and counts every reachable pose.
  Rng rng3(4);
  const SamplingResult none =
      sampleViews(*w.map, w.clusters, w.robot, cam, w.q0, cfg, rng3, [](const VectorX&) { return false; });
  EXPECT_TRUE(none.candidates.empty());
  EXPECT_GT(none.stats.goal_in_collision, 0u);
}

TEST(SamplingConfig, LoadsAndRejects) {
  const auto c = loadSamplingConfig(YamlReader::fromString(
      "n_candidates: 50\nfront_direction_W: [0, 1, 0]\nmax_reach_m: 1.2\nmin_height_m: 0.2\nthreads: 1\n", "s.yaml"));
  EXPECT_EQ(c.n_candidates, 50);
  ASSERT_TRUE(c.front_direction_W.has_value());
  EXPECT_EQ(*c.front_direction_W, Vec3(0, 1, 0));
  EXPECT_EQ(c.max_reach_m, 1.2);
  EXPECT_EQ(c.min_height_m, 0.2);
  EXPECT_THROW(loadSamplingConfig(YamlReader::fromString("n_candidate: 5\n", "s.yaml")), InputError);
  EXPECT_THROW(loadSamplingConfig(YamlReader::fromString("n_candidates: 0\n", "s.yaml")), InputError);
  EXPECT_THROW(loadSamplingConfig(YamlReader::fromString("min_reach_m: 1.0\nmax_reach_m: 0.5\n", "s.yaml")), InputError);
  EXPECT_THROW(loadSamplingConfig(YamlReader::fromString("front_direction_W: [0, 0, 0]\n", "s.yaml")), InputError);
}

/// A map whose front part was seen: a wall of points at x = 1.25 sensed from (0.3, 0, 0.7), so
/// the space before it is free and the unknown cluster behind it meets free space only where the
/// wall ends.
struct SeenWorld {
  std::unique_ptr<map::OccupancyMap> map;
  std::vector<map::Cluster> clusters;
  SeenWorld() {
    map::MapConfig mc;
    mc.resolution_m = 0.1;
    map = map::makeOccupancyMap(mc, kVolume);
    PointCloud cloud;
    cloud.origin_W = Vec3(0.3, 0.0, 0.7);
    for (double y = -0.5; y <= 0.5; y += 0.02)
      for (double z = 0.2; z <= 1.0; z += 0.02) cloud.points_W.emplace_back(1.25f, float(y), float(z));
    map->integrate(cloud);
    clusters = map::clusterUnknown(map->unknownVoxels(), map->explorationGrid());
  }
};

// look_at: frontier_voxel aims every candidate at an unknown voxel of its cluster that has a free
// 6-neighbour; reach is the centroid while the reach shell reaches the volume's top face and
// frontier_voxel's when it does not.
TEST(Sampling, LookAtFrontierVoxelAndTheReachRule) {
  const World& w = world();
  const SeenWorld s;
  ASSERT_FALSE(s.clusters.empty());
  const map::VoxelGrid& eg = s.map->explorationGrid();
  const auto& states = s.map->explorationStates();
  const auto isFrontier = [&](const map::VoxelIndex& v) {
    if (states[eg.linear(v)] != map::VoxelState::Unknown) return false;
    for (int a = 0; a < 3; ++a)
      for (int d : {-1, 1}) {
        map::VoxelIndex n = v;
        n[a] += d;
        if (eg.contains(n) && states[eg.linear(n)] == map::VoxelState::Free) return true;
      }
    return false;
  };
  const auto cam = sensor::CameraIntrinsics::defaults();
  const auto sample = [&](const std::string& look_at, std::optional<double> max_reach) {
    SamplingConfig cfg;
    cfg.n_candidates = 20;
    cfg.look_at = look_at;
    cfg.max_reach_m = max_reach;
    Rng rng(7);
    return sampleViews(*s.map, s.clusters, w.robot, cam, w.q0, cfg, rng);
  };
  const SamplingResult frontier = sample("frontier_voxel", std::nullopt);
  ASSERT_FALSE(frontier.candidates.empty());
  int through_frontier = 0;
  for (const Candidate& c : frontier.candidates) {
    const Vec3 p = c.T_W_C.translation(), z = c.T_W_C.linear().col(2);
    for (const map::VoxelIndex& v : s.clusters[static_cast<std::size_t>(c.cluster)].voxels) {
      const Vec3 d = eg.center(v) - p;
      if ((d - d.dot(z) * z).norm() < 1e-9 && isFrontier(v)) {
        ++through_frontier;
        break;
      }
    }
  }
  EXPECT_EQ(through_frontier, static_cast<int>(frontier.candidates.size()))
      << "every optical axis passes through a frontier voxel of its cluster";

  const auto samePoses = [](const SamplingResult& a, const SamplingResult& b) {
    if (a.candidates.size() != b.candidates.size()) return false;
    for (std::size_t i = 0; i < a.candidates.size(); ++i)
      if (!a.candidates[i].T_W_C.isApprox(b.candidates[i].T_W_C, 1e-12)) return false;
    return true;
  };
  // kVolume's top face is nearest the shoulder (the origin) at (0.5, 0, 1.345), 1.435 m away: a
  // shell reaching it keeps the paper's rule, a shell short of it aims at the frontier.
  EXPECT_TRUE(samePoses(sample("reach", 1.5), sample("centroid", 1.5)));
  EXPECT_TRUE(samePoses(sample("reach", 1.4), sample("frontier_voxel", 1.4)));
  EXPECT_FALSE(samePoses(sample("centroid", 1.4), sample("frontier_voxel", 1.4)));
}

// look_at: cluster_voxel aims each candidate at one of its cluster's unknown voxels, drawn at
// random: every optical axis passes through an unknown voxel centre, and they spread over the
// cluster instead of all meeting at its centroid.
TEST(Sampling, LookAtClusterVoxelAimsAtUnknownVoxelsOfTheCluster) {
  World& w = world();
  ASSERT_EQ(w.clusters.size(), 1u);
  SamplingConfig cfg;
  cfg.n_candidates = 20;
  cfg.look_at = "cluster_voxel";
  const auto cam = sensor::CameraIntrinsics::defaults();
  Rng rng(5);
  const SamplingResult r = sampleViews(*w.map, w.clusters, w.robot, cam, w.q0, cfg, rng);
  ASSERT_EQ(r.candidates.size(), 20u);
  const map::VoxelGrid& eg = w.map->explorationGrid();
  int off_centroid = 0;
  for (const Candidate& c : r.candidates) {
    const Vec3 p = c.T_W_C.translation(), z = c.T_W_C.linear().col(2);
    double nearest = std::numeric_limits<double>::infinity();
    for (const map::VoxelIndex& v : w.clusters[0].voxels) {
      const Vec3 d = eg.center(v) - p;
      nearest = std::min(nearest, (d - d.dot(z) * z).norm());
    }
    EXPECT_LT(nearest, 1e-9) << "the axis passes through an unknown voxel centre";
    const Vec3 dc = w.clusters[0].centroid_W - p;
    if ((dc - dc.dot(z) * z).norm() > 0.05) ++off_centroid;
  }
  EXPECT_GE(off_centroid, 10);
  EXPECT_THROW(
      [] {
        SamplingConfig bad;
        bad.look_at = "voxel";
        bad.validate("sampling");
      }(),
      InputError);
}
