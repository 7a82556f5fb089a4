// The information-gain metrics of Delmerico et al. 2018 and the frontier count on hand-built maps
// whose value is known in closed form: single voxel lines observed by single rays, so every
// voxel's state and probability along the evaluated ray is known.
#include <gtest/gtest.h>

#include <cmath>

#include "nbv/core/error.hpp"
#include "nbv/evaluation/metrics.hpp"
#include "synthetic_world.hpp"

using namespace nbv;
using namespace nbv::evaluation;
using nbv::evaltest::lookAt;
using map::VoxelIndex;

namespace {

constexpr double kRes = 0.05;
// The voxel row the tests observe: y index 0, z index 10 (centres y = 0.025, z = 0.525).
constexpr double kY = 0.025, kZ = 0.525;

/// A camera of `width` x 1 pixels whose rays are (almost) parallel to its optical axis.
sensor::CameraIntrinsics narrowCamera(int width = 1) {
  sensor::CameraIntrinsics c;
  c.width = width;
  c.height = 1;
  c.fx = c.fy = 1e4;
  c.cx = 0.5 * width;
  c.cy = 0.5;
  c.min_range_m = 0.01;
  c.max_range_m = 3.0;
  return c;
}

/// One scan of one ray from `from` to the point `to`: the voxels between are observed free once,
/// the voxel of `to` occupied once.
void observeRay(map::OccupancyMap& m, const Vec3& from, const Vec3& to) {
  PointCloud pc;
  pc.origin_W = from;
  pc.points_W.push_back(to.cast<float>());
  m.integrate(pc);
}

/// The map of most tests: row (y 0, z 10) seen from x = -0.3 to a surface at x index 10, so x
/// indices 0..9 of the row are free, 10 occupied, 11..19 (the rest of the exploration volume) unknown.
std::unique_ptr<map::OccupancyMap> rowMap() {
  auto m = evaltest::emptyMap(kRes);
  observeRay(*m, Vec3(-0.3, kY, kZ), Vec3(0.525, kY, kZ));
  return m;
}

double pOf(const map::OccupancyMap& m, const VoxelIndex& v) {
  const std::optional<float> l = m.logOdds(v);
  return l ? 1.0 / (1.0 + std::exp(-static_cast<double>(*l))) : 0.5;
}

double metricOf(Metric metric, const map::OccupancyMap& m, const Isometry3& T, int width = 1) {
  const MetricEvaluator ev(metric, narrowCamera(width));
  const EvaluationContext ctx(m, ev.needs());
  const ViewEvaluation e = ev.evaluate(ctx, T);
  EXPECT_TRUE(e.metric.has_value());
  return e.metric.value_or(-1);
}

const Isometry3 kFront = lookAt(Vec3(-0.3, kY, kZ), Vec3(1.0, kY, kZ));   // looks +x, sees the surface
const Isometry3 kBehind = lookAt(Vec3(1.3, kY, kZ), Vec3(0.0, kY, kZ));   // looks -x, sees its rear side

}  // namespace

TEST(Metrics, TheMapIsWhatTheTestsAssume) {
  auto m = rowMap();
  for (int x = 0; x < 10; ++x) EXPECT_EQ(m->state(VoxelIndex(x, 0, 10)), map::VoxelState::Free) << x;
  EXPECT_EQ(m->state(VoxelIndex(10, 0, 10)), map::VoxelState::Occupied);
  for (int x = 11; x < 20; ++x) EXPECT_EQ(m->state(VoxelIndex(x, 0, 10)), map::VoxelState::Unknown) << x;
  EXPECT_EQ(m->explorationGrid().dims.x(), 20);
  EXPECT_NEAR(pOf(*m, VoxelIndex(3, 0, 10)), 0.4, 1e-6);   // one miss
  EXPECT_NEAR(pOf(*m, VoxelIndex(10, 0, 10)), 0.7, 1e-6);  // one hit
}

TEST(Metrics, EntropyAndAreaFactor) {
  EXPECT_NEAR(entropy(0.5), std::log(2.0), 1e-12);
  EXPECT_EQ(entropy(0.0), 0.0);
  EXPECT_EQ(entropy(1.0), 0.0);
  EXPECT_NEAR(entropy(0.7), -0.7 * std::log(0.7) - 0.3 * std::log(0.3), 1e-12);
  for (double a : {0.2, 0.8}) {
    EXPECT_NEAR(areaFactor(0.0, a), 0.0, 1e-12);
    EXPECT_NEAR(areaFactor(a, a), 1.0, 1e-12);
    EXPECT_NEAR(areaFactor(1.0, a), 0.0, 1e-12);
    EXPECT_LT(areaFactor(a - 0.05, a), 1.0);
    EXPECT_LT(areaFactor(a + 0.05, a), 1.0);
  }
}

TEST(Metrics, SeenFromTheObservedSide) {
  auto m = rowMap();
  const double pf = pOf(*m, VoxelIndex(0, 0, 10)), po = pOf(*m, VoxelIndex(10, 0, 10));
  // Ten free voxels (P_v = (1 - pf)^k), then the occupied end point.
  double oa = 0;
  for (int k = 0; k < 10; ++k) oa += std::pow(1 - pf, k) * entropy(pf);
  oa += std::pow(1 - pf, 10) * entropy(po);
  EXPECT_NEAR(metricOf(Metric::OcclusionAware, *m, kFront), oa, 1e-5);
  EXPECT_NEAR(metricOf(Metric::UnobservedVoxel, *m, kFront), 0.0, 1e-12);  // nothing unknown on the ray
  EXPECT_EQ(metricOf(Metric::RearSideVoxel, *m, kFront), 0.0);             // free before the surface
  // The run of unknown voxels is empty: only the end point's P_v H.
  EXPECT_NEAR(metricOf(Metric::RearSideEntropy, *m, kFront), std::pow(1 - pf, 10) * entropy(po), 1e-6);
  EXPECT_NEAR(metricOf(Metric::AverageEntropy, *m, kFront), (10 * entropy(pf) + entropy(po)) / 11, 1e-6);
  EXPECT_EQ(metricOf(Metric::ProximityCount, *m, kFront), 0.0);
}

TEST(Metrics, SeenFromTheRearSide) {
  auto m = rowMap();
  const double po = pOf(*m, VoxelIndex(10, 0, 10)), ln2 = std::log(2.0);
  // Nine unknown voxels (x 19..11, p = 0.5, P_v = 0.5^k), then the occupied voxel from behind.
  double uv = 0;
  for (int k = 0; k < 9; ++k) uv += std::pow(0.5, k) * ln2;
  EXPECT_NEAR(metricOf(Metric::UnobservedVoxel, *m, kBehind), uv, 1e-6);
  EXPECT_NEAR(metricOf(Metric::OcclusionAware, *m, kBehind), uv + std::pow(0.5, 9) * entropy(po), 1e-6);
  EXPECT_EQ(metricOf(Metric::RearSideVoxel, *m, kBehind), 1.0);
  EXPECT_NEAR(metricOf(Metric::RearSideEntropy, *m, kBehind), uv + std::pow(0.5, 9) * entropy(po), 1e-6);
  EXPECT_NEAR(metricOf(Metric::AverageEntropy, *m, kBehind), (9 * ln2 + entropy(po)) / 10, 1e-6);
  // Occluded: the unknown voxels within 0.3 m (6 steps) of the surface, x 11..16 at distance
  // 1..6; maxDist = 2 x 0.3 / 0.05 = 12 cells.
  EXPECT_NEAR(metricOf(Metric::ProximityCount, *m, kBehind), 11 + 10 + 9 + 8 + 7 + 6, 1e-9);
  // The ray is registered at its first occplane voxel (x 16): one occplane ray out of one.
  EXPECT_NEAR(metricOf(Metric::VasquezGomezAreaFactor, *m, kBehind), areaFactor(1.0, 0.8), 1e-12);
}

TEST(Metrics, RearSideVoxelCountsEveryRayThatMeetsTheWallFromBehind) {
  // A wall: the 7 x 7 voxels x = 10, y -3..3, z 7..13, each observed by a ray from the front; the
  // space behind it stays unknown. A 4 x 3 pixel camera behind it sees only the wall.
  auto m = evaltest::emptyMap(kRes);
  PointCloud pc;
  pc.origin_W = Vec3(-0.4, 0.0, 0.5);
  for (int y = -3; y <= 3; ++y)
    for (int z = 7; z <= 13; ++z) pc.points_W.push_back(m->explorationGrid().center(VoxelIndex(10, y, z)).cast<float>());
  m->integrate(pc);
  for (int y = -3; y <= 3; ++y)
    for (int z = 7; z <= 13; ++z) ASSERT_EQ(m->state(VoxelIndex(10, y, z)), map::VoxelState::Occupied);
  sensor::CameraIntrinsics cam = sensor::CameraIntrinsics::fromFov(4, 3, 10.0, 8.0, 0.01, 3.0);
  const MetricEvaluator rsv(Metric::RearSideVoxel, cam);
  const EvaluationContext ctx(*m, rsv.needs());
  const Isometry3 behind = lookAt(Vec3(1.3, 0.0, 0.5), Vec3(0.5, 0.0, 0.5));
  const ViewEvaluation e = rsv.evaluate(ctx, behind);
  EXPECT_EQ(e.metric.value_or(-1), 12.0);  // every one of the 12 rays
  EXPECT_EQ(e.rays_cast, 12u + VoxelSortingEvaluator(cam).evaluate(ctx, behind).rays_cast);  // the metric's and Algorithm 1's
  EXPECT_GT(e.n_first, 0u);  // Algorithm 1's counts are filled too
  const Isometry3 front = lookAt(Vec3(-0.3, 0.0, 0.5), Vec3(0.5, 0.0, 0.5));
  EXPECT_EQ(rsv.evaluate(ctx, front).metric.value_or(-1), 0.0);
}

TEST(Metrics, VasquezGomezSharesOfTwoRays) {
  // Two rays from the boundary between rows y 0 and y 1: one along the observed row (free, then
  // the surface: "occupied"), one along the unknown row y 1, whose voxels x 5..15 lie within 6
  // steps of the surface (occplane from x 5 on).
  auto m = rowMap();
  const Isometry3 T = lookAt(Vec3(-0.3, 0.05, kZ), Vec3(1.0, 0.05, kZ));
  const double expected = areaFactor(0.5, 0.2) + areaFactor(0.5, 0.8);
  // The reference's cubics at x = 0.5 (alpha 0.2: the mirror branch; alpha 0.8: the first one).
  EXPECT_NEAR(areaFactor(0.5, 0.8), -2.0 / 0.512 * 0.125 + 3.0 / 0.64 * 0.25, 1e-12);
  EXPECT_NEAR(metricOf(Metric::VasquezGomezAreaFactor, *m, T, 2), expected, 1e-12);
}

TEST(Metrics, FrontierCountsDistinctFrontierVoxels) {
  // The ten free voxels of the row all border unknown rows; three parallel rays see each once.
  auto m = rowMap();
  EXPECT_EQ(metricOf(Metric::Frontier, *m, kFront, 3), 10.0);
  // From behind, the rays stop at the surface before any free voxel.
  EXPECT_EQ(metricOf(Metric::Frontier, *m, kBehind, 3), 0.0);
  // A free voxel with no unknown neighbour is no frontier: observe the four rows around the row
  // too, so that its voxels x 0..9 have only known (or outside) neighbours.
  auto m2 = evaltest::emptyMap(kRes);
  for (const VoxelIndex& d : {VoxelIndex(0, 0, 0), VoxelIndex(0, 1, 0), VoxelIndex(0, -1, 0), VoxelIndex(0, 0, 1),
                              VoxelIndex(0, 0, -1)}) {
    const Vec3 c = m2->explorationGrid().center(VoxelIndex(0, 0, 10) + d);
    observeRay(*m2, Vec3(-0.3, c.y(), c.z()), Vec3(0.525, c.y(), c.z()));
  }
  EXPECT_EQ(metricOf(Metric::Frontier, *m2, kFront, 1), 0.0);
}

// The stop rule's counts are Algorithm 1's (the paper's and default's), whatever the stride of
// the metric's rays.
TEST(Metrics, CountsAreAlgorithm1sAndThreadCountIndependent) {
  Rng rng(3);
  auto m = evaltest::randomMap(rng, 4, 3);
  const auto cam = sensor::CameraIntrinsics::fromFov(64, 48, 58.0, 45.0);
  const VoxelSortingEvaluator pp(cam);
  std::vector<Isometry3> poses;
  for (int i = 0; i < 6; ++i) poses.push_back(evaltest::randomFrontPose(rng));
  for (const char* type : {"oa", "uv", "rsv", "rse", "pc", "vgaf", "ae", "frontier"}) {
    EvaluationConfig c;
    c.type = type;
    c.pixel_stride = 2;
    const auto ev = makeEvaluator(c, cam);
    EXPECT_EQ(ev->name(), type);
    const EvaluationContext ctx(*m, ev->needs());
    const auto one = evaluateAll(*ev, ctx, poses, 1), two = evaluateAll(*ev, ctx, poses, 2);
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const ViewEvaluation ref = pp.evaluate(ctx, poses[i]);
      ASSERT_GT(ref.n_first, 0u) << type;
      EXPECT_EQ(one[i].n_first, ref.n_first) << type;
      EXPECT_EQ(one[i].n_posterior, ref.n_posterior) << type;
      EXPECT_EQ(one[i].expected_voxels, ref.expected_voxels) << type;
      ASSERT_TRUE(one[i].metric && two[i].metric) << type;
      EXPECT_EQ(*one[i].metric, *two[i].metric) << type;
      EXPECT_GE(*one[i].metric, 0.0) << type;
    }
  }
  // voxel_sorting and per_pixel have no metric; a context without the layers is refused.
  EXPECT_FALSE(pp.evaluate(EvaluationContext(*m), poses[0]).metric);
  const MetricEvaluator oa(Metric::OcclusionAware, cam);
  EXPECT_THROW(oa.evaluate(EvaluationContext(*m), poses[0]), std::logic_error);
}

TEST(Metrics, TypeNames) {
  for (const char* type : {"oa", "uv", "rsv", "rse", "pc", "vgaf", "ae", "frontier"}) {
    ASSERT_TRUE(metricFromType(type)) << type;
    EXPECT_STREQ(typeName(*metricFromType(type)), type);
  }
  EXPECT_FALSE(hasMetric("voxel_sorting"));
  EXPECT_FALSE(hasMetric("per_pixel"));
  EvaluationConfig c;
  c.type = "oaa";
  EXPECT_THROW(c.validate("cfg"), InputError);
}
