// The information-gain metrics of Delmerico et al. 2018 and the frontier count on hand-built maps
// whose value is known in closed form: single voxel lines observed by single rays, so every
// voxel's state and probability along the evaluated ray is known. The preference tests
// (MetricPreference) state which of two views each metric must prefer, with the values worked out
// by hand from the reference code's rules (uzh-rpg/rpg_ig_active_reconstruction, ig/*.inl): the
// literals below were computed from the formulas in their comments, not by this implementation.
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

/// rowMap seen by four identical scans: the free voxels at P_o 0.16495 (four misses, below the
/// unknown band), the surface at 0.96737 (four hits, above it).
std::unique_ptr<map::OccupancyMap> wellObservedRowMap() {
  auto m = evaltest::emptyMap(kRes);
  for (int i = 0; i < 4; ++i) observeRay(*m, Vec3(-0.3, kY, kZ), Vec3(0.525, kY, kZ));
  return m;
}

double pOf(const map::OccupancyMap& m, const VoxelIndex& v) {
  const std::optional<float> l = m.logOdds(v);
  return l ? 1.0 / (1.0 + std::exp(-static_cast<double>(*l))) : 0.5;
}

double metricOf(Metric metric, const map::OccupancyMap& m, const Isometry3& T, int width = 1,
                MetricThresholds thresholds = {}) {
  const MetricEvaluator ev(metric, narrowCamera(width), 1, thresholds);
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

TEST(Metrics, TheWellObservedMapIsWhatTheTestsAssume) {
  auto m = wellObservedRowMap();
  EXPECT_NEAR(pOf(*m, VoxelIndex(3, 0, 10)), 0.164948, 1e-5);   // 1 / (1 + exp(4 ln 1.5))
  EXPECT_NEAR(pOf(*m, VoxelIndex(10, 0, 10)), 0.967365, 1e-5);  // 1 / (1 + exp(-4 ln(7/3)))
  EXPECT_EQ(m->state(VoxelIndex(11, 0, 10)), map::VoxelState::Unknown);
}

// Issue 27's example. Front: ten voxels seen free once (P_o 0.4, H 0.67301), then the surface
// seen once (0.7, H 0.61086). Rear: nine never-observed voxels (0.5, H ln 2), then the surface.
//   reference P_v = prod P_o:     front sum_{k<10} 0.4^k H(0.4) + 0.4^10 H(0.7) = 1.12163
//   paper     P_v = prod (1-P_o): front sum_{k<10} 0.6^k H(0.4) + 0.6^10 H(0.7) = 1.67605
//   both: rear sum_{k<9} 0.5^k ln 2 + 0.5^9 H(0.7) = 1.38478
// The reference prefers the view into the unknown; the paper's form the view through known free
// space (the sum tends to H(p)/p through space of P_o = p).
TEST(MetricPreference, OcclusionAwareReferencePrefersTheUnknownThePaperFormTheFreeSpace) {
  auto m = rowMap();
  const double front = metricOf(Metric::OcclusionAware, *m, kFront), rear = metricOf(Metric::OcclusionAware, *m, kBehind);
  EXPECT_NEAR(front, 1.12163, 1e-4);
  EXPECT_NEAR(rear, 1.38478, 1e-4);
  EXPECT_GT(rear, front);
  const double pfront = metricOf(Metric::OcclusionAwarePaper, *m, kFront);
  EXPECT_NEAR(pfront, 1.67605, 1e-4);
  EXPECT_NEAR(metricOf(Metric::OcclusionAwarePaper, *m, kBehind), 1.38478, 1e-4);
  EXPECT_GT(pfront, rear);
}

// UV counts only voxels in the unknown band [0.2, 0.8], the end point included. Seen once, every
// voxel of the row is in the band, so UV equals OA above: reference 1.12163 < 1.38478, paper
// 1.67605 > 1.38478. Seen four times, the free voxels (0.16495) and the surface (0.96737) are
// known: front 0; rear sum_{k<9} 0.5^k ln 2 = 1.38359.
TEST(MetricPreference, UnobservedVoxelCountsTheUnknownBand) {
  auto once = rowMap();
  EXPECT_NEAR(metricOf(Metric::UnobservedVoxel, *once, kFront), 1.12163, 1e-4);
  EXPECT_NEAR(metricOf(Metric::UnobservedVoxel, *once, kBehind), 1.38478, 1e-4);
  EXPECT_NEAR(metricOf(Metric::UnobservedVoxelPaper, *once, kFront), 1.67605, 1e-4);
  auto four = wellObservedRowMap();
  EXPECT_NEAR(metricOf(Metric::UnobservedVoxel, *four, kFront), 0.0, 1e-12);
  EXPECT_NEAR(metricOf(Metric::UnobservedVoxel, *four, kBehind), 1.38359, 1e-4);
  // The band is configurable: from 0.1 up, the free voxels (0.16495, H 0.44657) are unknown again:
  //   reference sum_{k<10} 0.16495^k H(0.16495) = 0.53624, paper sum 0.83505^k H = 2.26713.
  const MetricThresholds wide{0.1, 0.8};
  EXPECT_NEAR(metricOf(Metric::UnobservedVoxel, *four, kFront, 1, wide), 0.53624, 1e-4);
  EXPECT_NEAR(metricOf(Metric::UnobservedVoxelPaper, *four, kFront, 1, wide), 2.26713, 1e-4);
}

// RSE and RSV count an end point only when it is a surface, P_o > 0.8 (the reference's
// isOccupied): seen once (0.7) nothing. Seen four times, rear: the unknown run
// sum_{k<9} 0.5^k ln 2 plus 0.5^9 H(0.96737) (H 0.14365) = 1.38387; front: no unknown run, the
// end point behind ten free voxels, reference 0.16495^10 H = 2.1e-9, paper 0.83505^10 H = 0.02371.
TEST(MetricPreference, RearSideMetricsNeedASurfaceAboveTheBand) {
  auto once = rowMap();
  EXPECT_EQ(metricOf(Metric::RearSideEntropy, *once, kBehind), 0.0);
  EXPECT_EQ(metricOf(Metric::RearSideVoxel, *once, kBehind), 0.0);
  auto four = wellObservedRowMap();
  const double rear = metricOf(Metric::RearSideEntropy, *four, kBehind);
  EXPECT_NEAR(rear, 1.38387, 1e-4);
  EXPECT_NEAR(metricOf(Metric::RearSideEntropy, *four, kFront), 2.1e-9, 1e-9);
  EXPECT_NEAR(metricOf(Metric::RearSideEntropyPaper, *four, kFront), 0.02371, 1e-4);
  EXPECT_NEAR(metricOf(Metric::RearSideEntropyPaper, *four, kBehind), 1.38387, 1e-4);
  EXPECT_EQ(metricOf(Metric::RearSideVoxel, *four, kBehind), 1.0);
  EXPECT_EQ(metricOf(Metric::RearSideVoxel, *four, kFront), 0.0);
}

// AE: mean entropy of the rays' voxels, end point included. Front (10 H(0.4) + H(0.7)) / 11 =
// 0.66736; rear (9 ln 2 + H(0.7)) / 10 = 0.68492. PC: the unknown voxels x 11..16 behind the
// surface at 1..6 steps, maxDist 2 x 0.3 / 0.05 = 12: 11 + 10 + 9 + 8 + 7 + 6 = 51 from the rear,
// 0 from the front.
TEST(MetricPreference, AverageEntropyAndProximityCountPreferTheRear) {
  auto m = rowMap();
  EXPECT_NEAR(metricOf(Metric::AverageEntropy, *m, kFront), 0.66736, 1e-4);
  EXPECT_NEAR(metricOf(Metric::AverageEntropy, *m, kBehind), 0.68492, 1e-4);
  EXPECT_NEAR(metricOf(Metric::ProximityCount, *m, kBehind), 51.0, 1e-9);
  EXPECT_EQ(metricOf(Metric::ProximityCount, *m, kFront), 0.0);
}

// VGAF's denominator counts every ray: a two-pixel camera outside the filter volume at
// (-0.7, 0.025, 0.525), one ray along the well-observed row (free, then the surface: "occupied"),
// one at atan 8 to the side that misses both volumes (the reference's void ray: "unobserved").
// occupied 1/2: f(0.5; 0.2) = -2/m^3 x^3 + (3a+3)/m^3 x^2 - 6a/m^3 x + (3a-1)/m^3 with a 0.2,
// m -0.8, x 0.5 = 0.48828 - 1.75781 + 1.17188 + 0.78125 = 0.68359; f(0; 0.8) = 0. Dropping the
// missing ray would give occupied 1/1, f(1; 0.2) = 0.
TEST(MetricPreference, VasquezGomezCountsRaysThatMissTheVolume) {
  auto m = wellObservedRowMap();
  sensor::CameraIntrinsics cam = narrowCamera(2);
  // Rays through the pixel centres, x_C = (u + 0.5 - cx) / fx: pixel 0 on the optical axis, pixel 1
  // at x_C = 1 / 0.125 = 8.
  cam.fx = cam.fy = 0.125;
  cam.cx = cam.cy = 0.5;
  const Isometry3 T = lookAt(Vec3(-0.7, kY, kZ), Vec3(1.0, kY, kZ));
  const MetricEvaluator ev(Metric::VasquezGomezAreaFactor, cam);
  const EvaluationContext ctx(*m, ev.needs());
  EXPECT_NEAR(ev.evaluate(ctx, T).metric.value_or(-1), 0.68359, 1e-4);
}

TEST(Metrics, RearSideVoxelCountsEveryRayThatMeetsTheWallFromBehind) {
  // A wall: the 7 x 7 voxels x = 10, y -3..3, z 7..13, each observed by a ray from the front; the
  // space behind it stays unknown. A 4 x 3 pixel camera behind it sees only the wall.
  auto m = evaltest::emptyMap(kRes);
  PointCloud pc;
  pc.origin_W = Vec3(-0.4, 0.0, 0.5);
  for (int y = -3; y <= 3; ++y)
    for (int z = 7; z <= 13; ++z) pc.points_W.push_back(m->explorationGrid().center(VoxelIndex(10, y, z)).cast<float>());
  // Four times: the wall at P_o 0.967 (a surface above the unknown band), the space in front of it
  // at 0.165 (free; seen free twice, 0.31, it would still be unknown, and the front view would be a
  // rear side view under the reference's rules).
  for (int i = 0; i < 4; ++i) m->integrate(pc);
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
  // Two rays from the boundary between rows y 0 and y 1: one along the well-observed row (free,
  // then the surface: "occupied"), one along the unknown row y 1, whose voxels x 5..15 lie within
  // 6 steps of the surface (occplane from x 5 on).
  auto m = wellObservedRowMap();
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
  for (const char* type : {"oa", "oa_paper", "uv", "uv_paper", "rsv", "rse", "rse_paper", "pc", "vgaf", "ae", "frontier"}) {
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

// A ray's walk ends once its visibility is too small to change the sum by a bit (metrics.cpp,
// done()); the value must be the full walk's to the last bit. A row of 30 voxels seen free ten
// times (P_o clamped at 0.1192) before a surface: the reference visibility 0.1192^k falls below
// 2^-54 of the sum from voxel 18 on, while voxels 12-17 still change its last bits. The sum below
// is the metric's formula in the walk's order, on the layers' float P_o and H (of the double P_o).
TEST(Metrics, AnEarlyEndOfTheWalkLeavesTheSumBitIdentical) {
  constexpr double res = 0.02, y = 0.01, z = 0.51;  // the row: y index 0, z index 25
  auto m = evaltest::emptyMap(res);
  for (int i = 0; i < 10; ++i) observeRay(*m, Vec3(-0.3, y, z), Vec3(0.61, y, z));
  ASSERT_EQ(m->state(VoxelIndex(30, 0, 25)), map::VoxelState::Occupied);
  double oa = 0, pv = 1, oa_paper = 0, pv_paper = 1;
  for (int x = 0; x <= 30; ++x) {
    const double p_exact = pOf(*m, VoxelIndex(x, 0, 25));
    const auto p = static_cast<float>(p_exact);
    const auto h = static_cast<float>(entropy(p_exact));
    oa += pv * h;
    pv *= p;
    oa_paper += pv_paper * h;
    pv_paper *= 1.0 - p;
  }
  EXPECT_NEAR(pOf(*m, VoxelIndex(5, 0, 25)), 0.1192, 1e-4);
  const Isometry3 front = lookAt(Vec3(-0.3, y, z), Vec3(1.0, y, z));
  const MetricEvaluator ev(Metric::OcclusionAware, narrowCamera(), 1), paper(Metric::OcclusionAwarePaper, narrowCamera(), 1);
  const EvaluationContext ctx(*m, ev.needs());
  std::size_t steps = 0, paper_steps = 0;
  EXPECT_EQ(ev.metricValue(ctx, front, &steps), oa);
  EXPECT_EQ(paper.metricValue(ctx, front, &paper_steps), oa_paper);
  EXPECT_LT(steps, paper_steps);  // the reference visibility's walk did end early
}

TEST(Metrics, TypeNames) {
  for (const char* type : {"oa", "oa_paper", "uv", "uv_paper", "rsv", "rse", "rse_paper", "pc", "vgaf", "ae", "frontier"}) {
    ASSERT_TRUE(metricFromType(type)) << type;
    EXPECT_STREQ(typeName(*metricFromType(type)), type);
  }
  EXPECT_FALSE(hasMetric("voxel_sorting"));
  EXPECT_FALSE(hasMetric("per_pixel"));
  EvaluationConfig c;
  c.type = "oaa";
  EXPECT_THROW(c.validate("cfg"), InputError);
}

TEST(Metrics, EachRayPassesThroughItsPixelCentre) {
  // The renderer's pixel (u, v) is the ray through (u + 0.5, v + 0.5) of CameraIntrinsics::project;
  // the per-pixel evaluators must walk the same rays, on every stride.
  sensor::CameraIntrinsics cam;
  cam.width = 7;
  cam.height = 5;
  cam.fx = 6.0;
  cam.fy = 5.0;
  cam.cx = 3.1;  // off-centre, so that a ray shifted by half a pixel cannot land on another centre
  cam.cy = 2.3;
  for (const int stride : {1, 2, 3}) {
    const MetricEvaluator metric(Metric::OcclusionAware, cam, stride);
    const PerPixelEvaluator per_pixel(cam, stride);
    for (const std::vector<Vec3>* rays : {&metric.pixelRays(), &per_pixel.pixelRays()}) {
      const int cols = (cam.width + stride - 1) / stride, rows = (cam.height + stride - 1) / stride;
      ASSERT_EQ(rays->size(), static_cast<std::size_t>(cols * rows));
      for (int k = 0; k < cols * rows; ++k) {
        const auto px = cam.project((*rays)[k]);
        ASSERT_TRUE(px.has_value());
        EXPECT_NEAR(px->x(), stride * (k % cols) + 0.5, 1e-12) << "stride " << stride << " ray " << k;
        EXPECT_NEAR(px->y(), stride * (k / cols) + 0.5, 1e-12) << "stride " << stride << " ray " << k;
      }
    }
  }
}
