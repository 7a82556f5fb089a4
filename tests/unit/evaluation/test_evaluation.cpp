#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <set>

#include "nbv/evaluation/view_evaluator.hpp"
#include "synthetic_world.hpp"

using namespace nbv;
using namespace nbv::evaluation;
using nbv::evaltest::lookAt;
using map::VoxelIndex;
using map::VoxelState;

namespace {

struct IdxLess {
  bool operator()(const VoxelIndex& a, const VoxelIndex& b) const {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  }
};
using IdxSet = std::set<VoxelIndex, IdxLess>;

IdxSet toSet(const std::vector<VoxelIndex>& v) { return IdxSet(v.begin(), v.end()); }

double depthOf(const map::OccupancyMap& m, const Isometry3& T_W_C, const VoxelIndex& v) {
  return (T_W_C.inverse() * m.explorationGrid().center(v)).z();
}

/// Brute force: every unknown exploration voxel whose centre is in the frustum and beyond the near
/// plane, visible iff the ray to its centre meets no occupied voxel before it.
IdxSet bruteForceVisible(const map::OccupancyMap& m, const sensor::CameraIntrinsics& cam, const Isometry3& T_W_C) {
  const sensor::Frustum fr(cam, T_W_C);
  IdxSet out;
  for (const VoxelIndex& v : m.unknownVoxels()) {
    const Vec3 c = m.explorationGrid().center(v);
    if (!fr.contains(c) || depthOf(m, T_W_C, v) <= cam.min_range_m) continue;
    if (!occludedOnSegment(m, T_W_C.translation(), v)) out.insert(v);
  }
  return out;
}

/// Every counted voxel is an unknown exploration voxel within the depth range, and the ray that
/// registered it (origin -> its target's centre, extended) reaches it before any occupied voxel.
void expectHonest(const map::OccupancyMap& m, const sensor::CameraIntrinsics& cam, const Isometry3& T_W_C,
                  const ViewEvaluation& e) {
  ASSERT_EQ(e.expected_voxels.size(), e.n_first + e.n_posterior);
  EXPECT_EQ(toSet(e.expected_voxels).size(), e.expected_voxels.size()) << "a voxel counted twice";
  const map::VoxelGrid& g = m.explorationGrid();
  const Vec3 o = T_W_C.translation();
  for (std::size_t i = 0; i < e.expected_voxels.size(); ++i) {
    const VoxelIndex& v = e.expected_voxels[i];
    ASSERT_TRUE(g.contains(v)) << "counted a voxel outside the exploration volume";
    ASSERT_EQ(m.state(v), VoxelState::Unknown);
    const double depth = depthOf(m, T_W_C, v);
    ASSERT_GT(depth, cam.min_range_m) << "counted a voxel before the near plane";
    ASSERT_LE(depth, cam.max_range_m);
    if (e.registered_by_target.empty()) continue;
    // Re-walk the registering ray (same direction computation as the evaluator, so rays through
    // exact cell corners take the same side) and look for an occupied voxel before v.
    const Vec3 dir = (g.center(e.registered_by_target[i]) - o).normalized();
    ASSERT_TRUE(m.filterVolume().contains(o));
    detail::Dda dda(o, dir, 0.0, cam.max_range_m / dir.dot(T_W_C.linear().col(2)), g.resolution_m);
    bool reached = false, occluded = false;
    do {
      if (dda.idx == v) {
        reached = true;
        break;
      }
      if (m.state(dda.idx) == VoxelState::Occupied) occluded = true;
    } while (!occluded && dda.next());
    ASSERT_TRUE(reached && !occluded) << "voxel " << v.transpose() << " counted behind an occupied voxel";
  }
}

}  // namespace

TEST(Dda, WalksContiguousVoxelsToTheEnd) {
  Rng rng(3);
  for (int k = 0; k < 200; ++k) {
    const Vec3 a(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const Vec3 b(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    std::vector<VoxelIndex> cells;
    walkSegment(a, b, 0.05, [&](const VoxelIndex& i) {
      cells.push_back(i);
      return true;
    });
    ASSERT_FALSE(cells.empty());
    EXPECT_EQ(cells.front(), map::VoxelGrid{0.05}.indexOf(a));
    EXPECT_EQ(cells.back(), map::VoxelGrid{0.05}.indexOf(b));
    for (std::size_t i = 1; i < cells.size(); ++i) EXPECT_EQ((cells[i] - cells[i - 1]).cwiseAbs().sum(), 1);
    // Every sample on the segment lies in a walked cell.
    const IdxSet s = toSet(cells);
    for (int j = 0; j <= 50; ++j) {
      const Vec3 p = a + (b - a) * (j / 50.0);
      EXPECT_TRUE(s.count(map::VoxelGrid{0.05}.indexOf(p)) || (p - a).norm() < 1e-9 || (p - b).norm() < 1e-9);
    }
  }
}

TEST(VoxelSorting, EmptyMapCountsEveryFrustumVoxelAndNothingElse) {
  auto m = evaltest::emptyMap(0.05);
  const EvaluationContext ctx(*m);
  const auto cam = sensor::CameraIntrinsics::defaults();
  VoxelSortingEvaluator ev(cam);
  ev.setRecordRayTargets(true);
  // Camera inside the exploration volume: the near plane cuts the frustum.
  const Isometry3 T = lookAt(Vec3(0.113, 0.004, 0.487), Vec3(1.0, 0.1, 0.45));
  const ViewEvaluation e = ev.evaluate(ctx, T);
  expectHonest(*m, cam, T, e);
  const IdxSet bf = bruteForceVisible(*m, cam, T);
  EXPECT_GT(e.frustum_voxels, 500u);
  // Nothing occludes, so everything in the frustum is expected; rays through cell corners add a
  // thin shell of voxels whose centres are just outside the frustum (never before the near plane).
  const IdxSet es = toSet(e.expected_voxels);
  for (const VoxelIndex& v : bf) EXPECT_TRUE(es.count(v)) << v.transpose();
  EXPECT_GE(es.size(), bf.size());
  EXPECT_LT(es.size(), bf.size() * 13 / 10);
  EXPECT_GT(e.n_first, 0u);
  EXPECT_GT(e.n_posterior, e.n_first);  // in an all-unknown map most voxels lie behind others
  EXPECT_LT(e.rays_cast, e.frustum_voxels / 3) << "sorting furthest first should save most rays";
}

TEST(VoxelSorting, CameraOutsideExplorationVolumeCountsOnlyInside) {
  auto m = evaltest::emptyMap(0.05);
  const EvaluationContext ctx(*m);
  const auto cam = sensor::CameraIntrinsics::defaults();
  VoxelSortingEvaluator ev(cam);
  // Looking diagonally so that most of the frustum lies outside the exploration volume.
  const Isometry3 T = lookAt(Vec3(-0.45, -0.9, 1.4), Vec3(0.5, 0.0, 0.5));
  const ViewEvaluation e = ev.evaluate(ctx, T);
  expectHonest(*m, cam, T, e);
  EXPECT_GT(e.expected(), 0u);
}

TEST(VoxelSorting, WallOccludesEverythingBehindIt) {
  auto m = evaltest::emptyMap(0.05);
  // A wall filling the view at x in [0.4, 0.45], seen from the camera pose itself.
  const std::vector<Aabb> wall{Aabb{Vec3(0.4, -1.0, -0.5), Vec3(0.45, 1.0, 1.5)}};
  const Isometry3 T = lookAt(Vec3(-0.4, 0.0, 0.5), Vec3(1.0, 0.0, 0.5));
  m->integrate(evaltest::renderBoxes(T, wall, 320, 240));
  const EvaluationContext ctx(*m);
  const auto cam = sensor::CameraIntrinsics::defaults();
  VoxelSortingEvaluator ev(cam);
  ev.setRecordRayTargets(true);
  const Isometry3 T2 = lookAt(Vec3(-0.3, 0.05, 0.45), Vec3(1.0, 0.0, 0.5));
  const ViewEvaluation e = ev.evaluate(ctx, T2);
  expectHonest(*m, cam, T2, e);
  const double res = m->resolution();
  for (const VoxelIndex& v : e.expected_voxels)
    EXPECT_LT(m->explorationGrid().center(v).x(), 0.4 + res) << "voxel behind the wall counted";
  // Before the wall is observed the same pose sees far more.
  auto m0 = evaltest::emptyMap(0.05);
  const EvaluationContext ctx0(*m0);
  EXPECT_GT(ev.evaluate(ctx0, T2).expected(), 3 * e.expected());
}

TEST(VoxelSorting, AgreesWithBruteForceOnRandomMaps) {
  const auto cam = sensor::CameraIntrinsics::defaults();
  std::size_t total_bf = 0, total_es = 0, only_es = 0, only_bf = 0, only_es_outside = 0;
  for (int w = 0; w < 6; ++w) {
    Rng rng(100 + w);
    auto m = evaltest::randomMap(rng, 8, 2);
    const EvaluationContext ctx(*m);
    VoxelSortingEvaluator ev(cam);
    ev.setRecordRayTargets(true);
    for (int p = 0; p < 5; ++p) {
      const Isometry3 T = evaltest::randomFrontPose(rng);
      const ViewEvaluation e = ev.evaluate(ctx, T);
      expectHonest(*m, cam, T, e);
      const IdxSet bf = bruteForceVisible(*m, cam, T), es = toSet(e.expected_voxels);
      total_bf += bf.size();
      total_es += es.size();
      const sensor::Frustum fr(cam, T);
      for (const auto& v : es) {
        only_es += !bf.count(v);
        only_es_outside += !bf.count(v) && !fr.contains(m->explorationGrid().center(v));
      }
      for (const auto& v : bf) only_bf += !es.count(v);
    }
  }
  const double sym = double(only_es + only_bf) / double(total_bf);
  std::printf("[ brute force ] visible %zu, voxel sorting %zu, only voxel sorting %zu (%.1f%%; %zu of them centre "
              "outside the frustum), only brute force %zu (%.1f%%)\n",
              total_bf, total_es, only_es, 100.0 * only_es / total_bf, only_es_outside, only_bf,
              100.0 * only_bf / total_bf);
  ASSERT_GT(total_bf, 5000u);
  // Legitimate differences: a voxel reached through a cell corner by a ray aimed elsewhere (only
  // voxel sorting; includes the frustum's outer shell), or one whose centre ray is clear but that
  // an occluded ray marked visited first (only brute force). Measured: see the printed figures.
  EXPECT_LT(sym, 0.15);
  EXPECT_LT(double(only_bf) / total_bf, 0.05);
}

TEST(VoxelSorting, StateQueryPathAndOctomapBackendGiveTheSameResult) {
  const auto cam = sensor::CameraIntrinsics::defaults();
  Rng rng_a(7), rng_b(7), rng_c(7);
  auto fast = evaltest::randomMap(rng_a, 8, 3, 0.05, "fast");
  auto oct = evaltest::randomMap(rng_b, 8, 3, 0.05, "octomap");
  auto sparse = evaltest::randomMap(rng_c, 8, 3, 0.05, "fast_sparse");
  ASSERT_EQ(fast->explorationStates(), oct->explorationStates());
  ASSERT_EQ(fast->explorationStates(), sparse->explorationStates());
  ASSERT_NE(fast->denseFilterStates(), nullptr);
  ASSERT_EQ(oct->denseFilterStates(), nullptr);
  ASSERT_EQ(sparse->denseFilterStates(), nullptr);
  const EvaluationContext cf(*fast), co(*oct), cs(*sparse);
  VoxelSortingEvaluator dense(cam), queries(cam);
  queries.setForceStateQueries(true);
  Rng rng(8);
  for (int p = 0; p < 8; ++p) {
    const Isometry3 T = evaltest::randomFrontPose(rng);
    const ViewEvaluation a = dense.evaluate(cf, T), b = queries.evaluate(cf, T), c = dense.evaluate(co, T),
                         d = dense.evaluate(cs, T);
    EXPECT_EQ(a.expected_voxels, b.expected_voxels);
    EXPECT_EQ(a.expected_voxels, c.expected_voxels);
    EXPECT_EQ(a.expected_voxels, d.expected_voxels);
    EXPECT_EQ(a.ray_steps, d.ray_steps);
    EXPECT_EQ(a.n_first, c.n_first);
    EXPECT_EQ(a.n_posterior, c.n_posterior);
    EXPECT_EQ(a.ray_steps, c.ray_steps);
  }
}

TEST(VoxelSorting, ResultsIndependentOfThreadCount) {
  const auto cam = sensor::CameraIntrinsics::defaults();
  Rng rng(11);
  auto m = evaltest::randomMap(rng, 8, 2);
  const EvaluationContext ctx(*m);
  std::vector<Isometry3> poses;
  for (int i = 0; i < 24; ++i) poses.push_back(evaltest::randomFrontPose(rng));
  for (const char* type : {"voxel_sorting", "per_pixel"}) {
    EvaluationConfig cfg;
    cfg.type = type;
    cfg.pixel_stride = 4;
    auto ev = makeEvaluator(cfg, cam);
    const auto one = evaluateAll(*ev, ctx, poses, 1);
    for (unsigned t : {2u, 3u, 8u}) {
      const auto many = evaluateAll(*ev, ctx, poses, t);
      ASSERT_EQ(one.size(), many.size());
      for (std::size_t i = 0; i < one.size(); ++i) {
        EXPECT_EQ(one[i].expected_voxels, many[i].expected_voxels) << type << " threads " << t;
        EXPECT_EQ(one[i].n_first, many[i].n_first);
        EXPECT_EQ(one[i].ray_steps, many[i].ray_steps);
      }
    }
  }
}

// The evaluators' working memory is the context's (issue 29: thread-local scratch held 155 MB at
// 10 mm through every move): it grows with the first evaluation and goes with the context, and a
// context's results do not depend on what another context's evaluations left behind.
TEST(EvaluationContext, TheEvaluatorsScratchIsTheContextsAndGoesWithIt) {
  const auto cam = sensor::CameraIntrinsics::defaults();
  Rng rng(12);
  auto a = evaltest::randomMap(rng, 8, 2), b = evaltest::randomMap(rng, 6, 2);
  std::vector<Isometry3> poses;
  for (int i = 0; i < 6; ++i) poses.push_back(evaltest::randomFrontPose(rng));
  for (const char* type : {"voxel_sorting", "per_pixel"}) {
    EvaluationConfig cfg;
    cfg.type = type;
    cfg.pixel_stride = 4;
    auto ev = makeEvaluator(cfg, cam);
    std::vector<ViewEvaluation> alone;
    {
      const EvaluationContext ca(*a);
      alone = evaluateAll(*ev, ca, poses, 1);
    }
    const EvaluationContext ca(*a);
    EXPECT_EQ(ca.scratchBytes(), 0u) << type << ": a new context holds no working memory";
    std::optional<EvaluationContext> cb(std::in_place, *b);
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const ViewEvaluation e = ev->evaluate(ca, poses[i]);
      ev->evaluate(*cb, poses[i]);  // another grid's stamps and keys in between
      EXPECT_EQ(e.expected_voxels, alone[i].expected_voxels) << type << " pose " << i;
      EXPECT_EQ(e.ray_steps, alone[i].ray_steps);
    }
    EXPECT_GE(ca.scratchBytes(), a->explorationGrid().count() * sizeof(std::uint32_t)) << type << ": its stamps";
    const EvaluationContext copy = *cb;
    EXPECT_GT(copy.scratchBytes(), 0u) << type << ": a copy shares its context's memory";
  }
}

TEST(PerPixel, HonestAndCloseToVoxelSorting) {
  const auto cam = sensor::CameraIntrinsics::defaults();
  Rng rng(21);
  auto m = evaltest::randomMap(rng, 8, 2);
  const EvaluationContext ctx(*m);
  PerPixelEvaluator pp(cam, 1);
  VoxelSortingEvaluator vs(cam);
  double inter = 0, uni = 0;
  for (int p = 0; p < 4; ++p) {
    const Isometry3 T = evaltest::randomFrontPose(rng);
    const ViewEvaluation a = pp.evaluate(ctx, T), b = vs.evaluate(ctx, T);
    expectHonest(*m, cam, T, a);
    EXPECT_EQ(a.rays_cast, 640u * 480u);
    const IdxSet sa = toSet(a.expected_voxels), sb = toSet(b.expected_voxels);
    for (const auto& v : sa) inter += sb.count(v);
    uni += sa.size() + sb.size();
  }
  uni -= inter;
  std::printf("[ per pixel  ] Jaccard(per-pixel, voxel sorting) = %.3f\n", inter / uni);
  EXPECT_GT(inter / uni, 0.8);
}

TEST(PerPixel, StrideSubsamplesRays) {
  const auto cam = sensor::CameraIntrinsics::defaults();
  auto m = evaltest::emptyMap(0.05);
  const EvaluationContext ctx(*m);
  const Isometry3 T = lookAt(Vec3(-0.4, 0, 0.5), Vec3(0.5, 0, 0.5));
  const auto full = PerPixelEvaluator(cam, 1).evaluate(ctx, T);
  const auto sub = PerPixelEvaluator(cam, 8).evaluate(ctx, T);
  EXPECT_EQ(sub.rays_cast, 80u * 60u);
  EXPECT_LE(sub.expected(), full.expected());
  EXPECT_GT(sub.expected(), full.expected() / 2);
}

TEST(TouchBound, CountsFrustumCentres) {
  const auto cam = sensor::CameraIntrinsics::defaults();
  auto m = evaltest::emptyMap(0.05);
  const Isometry3 T = lookAt(Vec3(-0.4, 0, 0.5), Vec3(0.5, 0, 0.5));
  const EvaluationContext ctx(*m);
  const std::size_t bound = frustumTouchBound(m->explorationGrid(), cam, T);
  EXPECT_EQ(bound, VoxelSortingEvaluator(cam).evaluate(ctx, T).frustum_voxels);
  // Independently of FrustumBounds: project every centre with the camera model in double. Centres
  // within float rounding of the frustum's faces may fall either way, so a few may differ.
  const map::VoxelGrid& g = m->explorationGrid();
  const Isometry3 T_C_W = T.inverse();
  std::size_t projected = 0;
  for (std::size_t i = 0; i < g.count(); ++i) {
    const Vec3 p_C = T_C_W * g.center(g.fromLinear(i));
    if (p_C.z() < cam.min_range_m || p_C.z() > cam.max_range_m) continue;
    const auto uv = cam.project(p_C);
    projected += uv && uv->x() >= 0 && uv->x() <= cam.width && uv->y() >= 0 && uv->y() <= cam.height;
  }
  ASSERT_GT(projected, 1000u);
  EXPECT_NEAR(double(bound), double(projected), 0.002 * double(projected));
}

TEST(EvaluationConfig, LoadsAndRejects) {
  auto c = loadEvaluationConfig(YamlReader::fromString("type: per_pixel\npixel_stride: 4\nthreads: 2\n", "t.yaml"));
  EXPECT_EQ(c.type, "per_pixel");
  EXPECT_EQ(c.pixel_stride, 4);
  EXPECT_EQ(c.threads, 2u);
  EXPECT_THROW(loadEvaluationConfig(YamlReader::fromString("type: magic\n", "t.yaml")), InputError);
  EXPECT_THROW(loadEvaluationConfig(YamlReader::fromString("pixel_stride: 0\n", "t.yaml")), InputError);
  EXPECT_THROW(loadEvaluationConfig(YamlReader::fromString("typo: 1\n", "t.yaml")), InputError);
  EvaluationConfig bad;
  bad.type = "nope";
  EXPECT_THROW(makeEvaluator(bad, sensor::CameraIntrinsics::defaults()), InputError);
  EXPECT_EQ(makeEvaluator(EvaluationConfig{}, sensor::CameraIntrinsics::defaults())->name(), "voxel_sorting");
}

// Issue 23: the iteration's one unknown-set snapshot is what the context reads, so clustering,
// sampling and evaluation see the same set; the context built from it equals one that takes its
// own snapshot of the same map.
TEST(EvaluationContext, ReadsTheIterationsUnknownSnapshot) {
  Rng rng(5);
  auto m = evaltest::randomMap(rng, 4, 2);
  const map::UnknownSet unknown = map::UnknownSet::of(*m);
  ASSERT_GT(unknown.size(), 0u);
  EXPECT_EQ(unknown.voxels, m->unknownVoxels());
  const EvaluationContext shared(*m, unknown), own(*m);
  EXPECT_EQ(shared.unknownLinear(), own.unknownLinear());
  EXPECT_EQ(shared.cx(), own.cx());
  EXPECT_EQ(shared.cz(), own.cz());
  EXPECT_EQ(shared.walkCodes(), own.walkCodes());
  // A snapshot with one voxel: the context holds exactly that one, whatever the map says.
  map::UnknownSet one;
  one.voxels = {unknown.voxels[0]};
  one.linear = {unknown.linear[0]};
  one.centres = {unknown.centres[0]};
  const EvaluationContext single(*m, one);
  ASSERT_EQ(single.unknownCount(), 1u);
  EXPECT_EQ(single.unknownLinear()[0], static_cast<std::uint32_t>(m->explorationGrid().linear(unknown.voxels[0])));
  const auto& codes = single.walkCodes();
  EXPECT_EQ(std::count(codes.begin(), codes.end(), EvaluationContext::kWalkUnknown), 1);
}

namespace {

/// The no-return rays of a camera at T_W_C that sees nothing: one per `step`-th pixel of `cam`,
/// each to the sensor's range (depth max_range_m), as the renderer reports them.
std::vector<Vec3f> skyRays(const sensor::CameraIntrinsics& cam, const Isometry3& T_W_C, int step = 4) {
  std::vector<Vec3f> ends;
  for (int v = 0; v < cam.height; v += step)
    for (int u = 0; u < cam.width; u += step)
      ends.push_back((T_W_C * (cam.pixelRay(u + 0.5, v + 0.5) * cam.max_range_m)).cast<float>());
  return ends;
}

}  // namespace

TEST(NoReturnSpace, RecordsTheUnknownFilterVoxelsTheRaysCrossAndRestores) {
  auto m = evaltest::emptyMap(0.05);
  NoReturnSpace space(m->filterGrid());
  const Vec3 o(0.5, 0.0, 0.3);
  // One ray straight up through the exploration volume's top (z = 1) to the filter volume's (1.5).
  const std::size_t added = space.record(o, {Vec3f(0.525f, 0.025f, 3.8f)}, *m);
  EXPECT_EQ(added, space.size());
  for (double z = 0.325; z < 1.5; z += 0.05) {
    const VoxelIndex v = m->filterGrid().indexOf(Vec3(0.525, 0.025, z));
    EXPECT_TRUE(space.contains(v)) << z;
  }
  EXPECT_FALSE(space.contains(m->filterGrid().indexOf(Vec3(0.575, 0.025, 1.2))));
  EXPECT_EQ(space.size(), 24u);  // z 0.3 .. 1.5 in 5 cm voxels
  // The same ray again adds nothing; a known voxel never joins.
  EXPECT_EQ(space.record(o, {Vec3f(0.525f, 0.025f, 3.8f)}, *m), 0u);
  NoReturnSpace copy(m->filterGrid());
  copy.restore(space.indices());
  EXPECT_EQ(copy.indices(), space.indices());
  EXPECT_THROW(copy.restore({5, 3}), InputError);
  EXPECT_THROW(copy.restore({static_cast<std::uint32_t>(m->filterGrid().count())}), InputError);
}

TEST(NoReturnSpace, ARayThatEndsInItRevealsNothingUnlessASurfaceIsWithinRange) {
  const auto cam = sensor::CameraIntrinsics::defaults();
  VoxelSortingEvaluator ev(cam);
  // A camera in the exploration volume looking up at open sky: above the volume's top (z = 1)
  // the filter volume reaches z = 1.5, then nothing within the 3.5 m range.
  const Isometry3 T = lookAt(Vec3(0.5, 0.0, 0.3), Vec3(0.52, 0.01, 1.3));
  auto m = evaltest::emptyMap(0.05);
  NoReturnSpace space(m->filterGrid());
  const map::UnknownSet unknown = map::UnknownSet::of(*m);
  const ViewEvaluation paper = ev.evaluate(EvaluationContext(*m, unknown), T);
  ASSERT_GT(paper.expected(), 500u);
  // An empty space: the rays leave through unknown space nothing crossed, so they may return.
  const ViewEvaluation none = ev.evaluate(EvaluationContext(*m, unknown, {}, &space), T);
  EXPECT_EQ(none.expected_voxels, paper.expected_voxels);
  EXPECT_EQ(none.no_return_voxels, 0u);
  // The frame from there returned nothing: the same view now expects (almost) nothing.
  space.record(T.translation(), skyRays(cam, T), *m);
  const ViewEvaluation sky = ev.evaluate(EvaluationContext(*m, unknown, {}, &space), T);
  EXPECT_LT(sky.expected(), paper.expected() / 50);
  EXPECT_GT(sky.no_return_voxels, paper.expected() / 2);
  // A ceiling within range, seen from above the volume (its rays stay outside the volume): the
  // rays that meet it return, whatever space they cross first.
  const std::vector<Aabb> ceiling{Aabb{Vec3(-0.5, -1.0, 1.40), Vec3(1.5, 1.0, 1.45)}};
  for (double x = 0.1; x < 1.0; x += 0.2)
    for (double y = -0.4; y < 0.5; y += 0.2)
      m->integrate(evaltest::renderBoxes(lookAt(Vec3(x, y, 1.02), Vec3(x + 0.01, y + 0.01, 2.0)), ceiling));
  const map::UnknownSet unknown2 = map::UnknownSet::of(*m);
  const ViewEvaluation paper2 = ev.evaluate(EvaluationContext(*m, unknown2), T);
  const ViewEvaluation roof = ev.evaluate(EvaluationContext(*m, unknown2, {}, &space), T);
  EXPECT_GT(roof.expected(), paper2.expected() / 2);
  const IdxSet all = toSet(paper2.expected_voxels);
  for (const VoxelIndex& v : roof.expected_voxels) EXPECT_TRUE(all.count(v)) << v.transpose();
}

TEST(NoReturnSpace, ARayThatReachesItsRangeThroughKnownFreeSpaceRevealsNothing) {
  auto cam = sensor::CameraIntrinsics::defaults();
  cam.max_range_m = 0.9;  // from z = 0.3 up to z ~ 1.2: past the volume's top, inside the filter volume
  VoxelSortingEvaluator ev(cam);
  const Isometry3 T = lookAt(Vec3(0.5, 0.0, 0.3), Vec3(0.52, 0.01, 1.3));
  auto m = evaltest::emptyMap(0.05);
  // No-return rays crossed the volume above the camera (they are cut at its top, z = 1, so that
  // nothing outside it joins the space): no surface there.
  NoReturnSpace space(m->filterGrid());
  std::vector<Vec3f> inside = skyRays(cam, T);
  for (Vec3f& e : inside) {
    const Vec3 d = e.cast<double>() - T.translation();
    e = (T.translation() + d * ((0.99 - T.translation().z()) / d.z())).cast<float>();
  }
  space.record(T.translation(), inside, *m);
  ASSERT_GT(space.size(), 500u);
  // Above the top the space is unknown and no no-return ray crossed it: a surface may be there.
  const ViewEvaluation paper = ev.evaluate(EvaluationContext(*m, map::UnknownSet::of(*m)), T);
  ASSERT_GT(paper.expected(), 500u);
  EXPECT_EQ(ev.evaluate(EvaluationContext(*m, map::UnknownSet::of(*m), {}, &space), T).expected_voxels,
            paper.expected_voxels);
  // Frames from beside the volume, tilted up so that no ray dips into it, carve the space above
  // its top free (far points carve up to the filter volume's edge): a wall beyond the filter
  // volume, and beyond the upward camera's range, returns them.
  const std::vector<Aabb> wall{Aabb{Vec3(2.0, -3.0, -0.5), Vec3(2.1, 3.0, 4.0)}};
  for (double y = -0.9; y < 1.0; y += 0.3)
    m->integrate(evaltest::renderBoxes(lookAt(Vec3(-0.45, y, 1.02), Vec3(0.55, y + 0.01, 1.02 + std::tan(0.41))), wall,
                                       320, 240));
  const map::UnknownSet unknown = map::UnknownSet::of(*m);
  const ViewEvaluation paper2 = ev.evaluate(EvaluationContext(*m, unknown), T);
  const ViewEvaluation ends = ev.evaluate(EvaluationContext(*m, unknown, {}, &space), T);
  ASSERT_GT(paper2.expected(), 500u);
  // Now the rays end in free space within the filter volume: nothing returns them.
  EXPECT_LT(ends.expected(), paper2.expected() / 5);
  EXPECT_GE(ends.expected() + ends.no_return_voxels, paper2.expected());
}
