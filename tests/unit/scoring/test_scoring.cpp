#include <set>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "../evaluation/synthetic_world.hpp"
#include "nbv/scoring/score.hpp"
#include "nbv/scoring/visibility.hpp"

using namespace nbv;
using namespace nbv::scoring;

TEST(Eq2, MatchesTheFormula) {
  evaluation::ViewEvaluation e;
  e.n_first = 100;
  e.n_posterior = 40;
  map::InnerOuterVolume v;
  v.outer_m3 = 0.2;
  v.inner_m3 = 0.6;
  const double res = 0.04, r3 = res * res * res;
  ScoringConfig c;
  c.w = 0.5;
  EXPECT_DOUBLE_EQ(score(e, v, res, c), (100 + 0.5 * 40) * r3 / (0.2 + 0.5 * 0.6));
  c.w = 0.0;  // posterior voxels ignored, inner volume ignored
  EXPECT_DOUBLE_EQ(score(e, v, res, c), 100 * r3 / 0.2);
  c.w = 1.0;
  EXPECT_DOUBLE_EQ(score(e, v, res, c), 140 * r3 / 0.8);
  c.type = "volume";
  EXPECT_DOUBLE_EQ(score(e, v, res, c), 140 * r3 / 0.8);
  EXPECT_EQ(score(e, map::InnerOuterVolume{}, res, c), 0.0);  // nothing unknown: no gain, no NaN
}

TEST(Eq2, FirstVoxelsWeighMoreThanPosteriorOnes) {
  map::InnerOuterVolume v;
  v.outer_m3 = 0.3;
  v.inner_m3 = 0.3;
  evaluation::ViewEvaluation a, b;
  a.n_first = 60;
  a.n_posterior = 10;
  b.n_first = 10;
  b.n_posterior = 60;  // same total, fewer certain
  ScoringConfig c;
  EXPECT_GT(score(a, v, 0.04, c), score(b, v, 0.04, c));
  c.type = "volume";
  EXPECT_DOUBLE_EQ(score(a, v, 0.04, c), score(b, v, 0.04, c));
}

TEST(Eq2, MoreUnknownInViewScoresHigher) {
  // One pose, three maps with progressively more of its view already known.
  const auto cam = sensor::CameraIntrinsics::defaults();
  const Isometry3 T = evaltest::lookAt(Vec3(-0.35, 0.02, 0.52), Vec3(0.6, 0.0, 0.5));
  auto m0 = evaltest::emptyMap(0.05);
  const map::InnerOuterVolume io = map::computeInnerOuter(*m0);  // fixed for the run, as in the loop
  // A wall beyond the volume: scanning it makes the volume in front of it free.
  const std::vector<Aabb> wall{Aabb{Vec3(1.25, -2, -1), Vec3(1.3, 2, 2)}};
  const PointCloud full = evaltest::renderBoxes(T, wall);
  PointCloud half = full;  // only the points right of the image centre line
  half.points_W.clear();
  for (const Vec3f& p : full.points_W)
    if (p.y() < 0.0f) half.points_W.push_back(p);
  auto m1 = evaltest::emptyMap(0.05);
  m1->integrate(half);
  auto m2 = evaltest::emptyMap(0.05);
  m2->integrate(full);
  const evaluation::VoxelSortingEvaluator ev(cam);
  double last = 1e9;
  for (const auto* m : {m0.get(), m1.get(), m2.get()}) {
    const evaluation::EvaluationContext ctx(*m);
    const evaluation::ViewEvaluation e = ev.evaluate(ctx, T);
    const double s = score(e, io, m->resolution(), ScoringConfig{});
    std::printf("[ score ] n_first %zu n_posterior %zu score %.5f (outer %.4f inner %.4f m^3)\n", e.n_first,
                e.n_posterior, s, io.outer_m3, io.inner_m3);
    EXPECT_LT(s, 0.8 * last);
    EXPECT_GE(s, 0.0);
    last = s;
  }
}

TEST(ScoringConfig, LoadsAndRejects) {
  const auto c = loadScoringConfig(YamlReader::fromString("type: volume\nw: 0.25\n", "s.yaml"));
  EXPECT_EQ(c.type, "volume");
  EXPECT_EQ(c.w, 0.25);
  EXPECT_THROW(loadScoringConfig(YamlReader::fromString("w: 1.5\n", "s.yaml")), InputError);
  EXPECT_THROW(loadScoringConfig(YamlReader::fromString("w: -0.1\n", "s.yaml")), InputError);
  EXPECT_THROW(loadScoringConfig(YamlReader::fromString("type: entropy\n", "s.yaml")), InputError);
  EXPECT_THROW(loadScoringConfig(YamlReader::fromString("weight: 0.5\n", "s.yaml")), InputError);
  ScoringConfig bad;
  bad.w = 2;
  EXPECT_THROW(makeScorer(bad), InputError);
  EXPECT_EQ(makeScorer(ScoringConfig{})->name(), "eq2");
}

TEST(ScoringConfig, MetricAndRandomRankButScoreWithEq2) {
  for (const char* type : {"metric", "random"}) {
    const auto c = loadScoringConfig(YamlReader::fromString(std::string("type: ") + type + "\n", "s.yaml"));
    EXPECT_EQ(makeScorer(c)->name(), "eq2") << type;  // the stop rule's score
    EXPECT_EQ(rankingOf(c), std::string(type) == "metric" ? Ranking::Metric : Ranking::Random);
  }
  EXPECT_EQ(rankingOf(ScoringConfig{}), Ranking::Score);
  ScoringConfig v;
  v.type = "volume";
  EXPECT_EQ(rankingOf(v), Ranking::Score);
}

TEST(ScoringConfig, TravelCostLoadsAndDiscounts) {
  const auto c = loadScoringConfig(YamlReader::fromString("travel_cost_per_m: 0.5\n", "s.yaml"));
  EXPECT_EQ(c.travel_cost_per_m, 0.5);
  EXPECT_THROW(loadScoringConfig(YamlReader::fromString("travel_cost_per_m: -1\n", "s.yaml")), InputError);
  EXPECT_THROW(loadScoringConfig(YamlReader::fromString("travel_cost_per_m: .nan\n", "s.yaml")), InputError);
  EXPECT_EQ(travelDiscount(3.0, 0.0), 1.0);  // off: rank by score alone
  EXPECT_DOUBLE_EQ(travelDiscount(2.0, 0.5), std::exp(-1.0));
  EXPECT_GT(travelDiscount(1.0, 0.5), travelDiscount(2.0, 0.5));
}

TEST(Visibility, MissedVoxelsAreDiscountedPerMiss) {
  // A view through the middle of an empty volume: every voxel it expects stays unknown (nothing
  // was integrated), so each visit is one miss for all of them.
  const auto cam = sensor::CameraIntrinsics::defaults();
  const Isometry3 T = evaltest::lookAt(Vec3(-0.35, 0.02, 0.52), Vec3(0.6, 0.0, 0.5));
  auto m = evaltest::emptyMap(0.05);
  const evaluation::VoxelSortingEvaluator ev(cam);
  const evaluation::EvaluationContext ctx(*m);
  const evaluation::ViewEvaluation e = ev.evaluate(ctx, T);
  ASSERT_GT(e.n_first, 0u);
  ASSERT_GT(e.n_posterior, 0u);
  ASSERT_EQ(e.expected_posterior.size(), e.expected_voxels.size());
  // The flags say the same as the counts.
  std::size_t posterior = 0;
  for (auto f : e.expected_posterior) posterior += f;
  EXPECT_EQ(posterior, e.n_posterior);

  VisibilityLearningConfig lc;
  lc.miss_discount = 0.5;
  VisibilityWeights w(m->explorationGrid(), lc);
  const Vec3 cam_W = T.translation();
  Gain g = w.gain(e, cam_W);
  EXPECT_EQ(g.first, double(e.n_first));  // nothing learnt yet: the plain counts
  EXPECT_EQ(g.posterior, double(e.n_posterior));
  // Half of the expected voxels were "expected by a visited view": one miss each.
  std::vector<map::VoxelIndex> half(e.expected_voxels.begin(),
                                    e.expected_voxels.begin() + static_cast<std::ptrdiff_t>(e.expected_voxels.size() / 2));
  EXPECT_EQ(w.recordVisit(half, *m, cam_W), half.size());
  EXPECT_EQ(w.discountedVoxels(), half.size());
  double first = 0, post = 0;
  for (std::size_t i = 0; i < e.expected_voxels.size(); ++i) {
    const double wi = i < half.size() ? 0.5 : 1.0;
    (e.expected_posterior[i] ? post : first) += wi;
  }
  g = w.gain(e, cam_W);
  EXPECT_DOUBLE_EQ(g.first, first);
  EXPECT_DOUBLE_EQ(g.posterior, post);
  w.recordVisit(half, *m, cam_W);  // a second miss: a quarter
  EXPECT_EQ(w.misses(half.front()), 2);
  EXPECT_DOUBLE_EQ(w.weight(half.front(), cam_W), 0.25);
  EXPECT_DOUBLE_EQ(w.weight(e.expected_voxels.back(), cam_W), 1.0);
  EXPECT_EQ(w.discountedVoxels(), half.size());
  // "Cannot be seen that way": from a camera whose direction to the voxel is outside the
  // 30-degree cone of the misses the voxel weighs 1 again; just inside it, it is discounted.
  const Vec3 v = m->explorationGrid().center(half.front());
  const Vec3 d = (v - cam_W).normalized();
  const Vec3 side = d.unitOrthogonal();
  const double r = (v - cam_W).norm();
  const auto from = [&](double deg) {
    const double a = deg * M_PI / 180.0;
    return Vec3(v - r * (std::cos(a) * d + std::sin(a) * side));
  };
  EXPECT_DOUBLE_EQ(w.weight(half.front(), from(25)), 0.25);
  EXPECT_DOUBLE_EQ(w.weight(half.front(), from(35)), 1.0);
  EXPECT_DOUBLE_EQ(w.weight(half.front(), from(90)), 1.0);
  lc.miss_cone_deg = 180;  // every direction
  VisibilityWeights all(m->explorationGrid(), lc);
  all.recordVisit(half, *m, cam_W);
  EXPECT_DOUBLE_EQ(all.weight(half.front(), from(90)), 0.5);

  // Voxels that became known are not misses: after scanning a wall behind the volume, the voxels
  // in front of it are free.
  auto m2 = evaltest::emptyMap(0.05);
  m2->integrate(evaltest::renderBoxes(T, {Aabb{Vec3(1.25, -2, -1), Vec3(1.3, 2, 2)}}));
  VisibilityWeights w2(m2->explorationGrid(), lc);
  std::size_t still_unknown = 0;
  for (const auto& idx : e.expected_voxels) still_unknown += m2->state(idx) == map::VoxelState::Unknown;
  EXPECT_LT(still_unknown, e.expected_voxels.size());
  EXPECT_EQ(w2.recordVisit(e.expected_voxels, *m2, cam_W), still_unknown);

  // Disabled: weights stay 1 whatever was recorded (paper mode).
  lc.enabled = false;
  VisibilityWeights off(m->explorationGrid(), lc);
  EXPECT_EQ(off.recordVisit(e.expected_voxels, *m, cam_W), 0u);
  EXPECT_EQ(off.gain(e, cam_W).first, double(e.n_first));
}

// A pixel with no return teaches a miss to every unknown voxel its ray crossed, from the ray's
// direction: exactly the voxels the ray passes through inside the exploration grid, once per
// frame however many pixels cross one voxel, not again from (nearly) the same direction, and
// never to a known voxel.
TEST(Visibility, NoReturnRaysTeachMissesAlongTheirWholePath) {
  auto m = evaltest::emptyMap(0.05);
  const map::VoxelGrid& g = m->explorationGrid();
  VisibilityLearningConfig lc;
  lc.miss_discount = 0.5;
  VisibilityWeights w(g, lc);
  const Aabb box = g.bounds();
  const Vec3 o(box.min.x() - 0.4, box.center().y() + 0.013, box.center().z() - 0.021);
  const Vec3 dir = Vec3(1.0, 0.11, 0.07).normalized();
  const Vec3f end = (o + 5.0 * dir).cast<float>();  // far beyond the grid: the ray leaves it
  // The voxels the segment crosses, by dense sampling (a DDA visits exactly these, plus at most
  // a corner-grazed one the sampling may miss).
  std::set<std::size_t> crossed;
  for (double t = 0; t < 5.0; t += 0.0005) {
    const map::VoxelIndex v = g.indexOf(o + t * dir);
    if (g.contains(v)) crossed.insert(g.linear(v));
  }
  ASSERT_GT(crossed.size(), 10u);
  // Two pixels 1 mm apart cross the same voxels: one miss each.
  const Vec3f end2 = end + Vec3f(0, 0.001f, 0);
  const std::size_t n = w.recordNoReturn(o, {end, end2}, *m);
  EXPECT_GE(n, crossed.size());
  EXPECT_LE(n, crossed.size() + 2);
  for (const std::size_t li : crossed) EXPECT_EQ(w.misses(g.fromLinear(li)), 1) << li;
  const map::VoxelIndex mid = g.fromLinear(*std::next(crossed.begin(), static_cast<std::ptrdiff_t>(crossed.size() / 2)));
  EXPECT_DOUBLE_EQ(w.weight(mid, o), 0.5) << "seen along the ray: discounted";
  EXPECT_DOUBLE_EQ(w.weight(mid, g.center(mid) + 0.8 * Vec3(0, 0, 1)), 1.0) << "from above: a new direction";
  // The no-return cone (10 degrees) is narrower than a visited view's (30): 15 degrees off the
  // ray, the voxel weighs 1 again; 5 degrees off, it is discounted.
  const auto off_ray = [&](double deg) {
    const double a = deg * M_PI / 180.0;
    return Vec3(g.center(mid) - 0.6 * (std::cos(a) * dir + std::sin(a) * dir.unitOrthogonal()));
  };
  EXPECT_DOUBLE_EQ(w.weight(mid, off_ray(5)), 0.5);
  EXPECT_DOUBLE_EQ(w.weight(mid, off_ray(15)), 1.0);
  EXPECT_EQ(w.noReturnMisses(mid), 1);
  // The same ray in a later frame is the same evidence again: nothing new.
  EXPECT_EQ(w.recordNoReturn(o, {end}, *m), 0u);
  EXPECT_EQ(w.misses(mid), 1);
  // A ray from another direction through the same voxel is new evidence.
  const Vec3 above = g.center(mid) + Vec3(0.02, 0.03, 1.0);
  EXPECT_GT(w.recordNoReturn(above, {(g.center(mid) + 0.2 * (g.center(mid) - above)).cast<float>()}, *m), 0u);
  EXPECT_EQ(w.misses(mid), 2);
  // A ray that never enters the grid teaches nothing.
  EXPECT_EQ(w.recordNoReturn(o, {(o + Vec3(-1, 0, 0)).cast<float>()}, *m), 0u);

  // Known voxels are not missed: a frame that returned from a wall behind the volume made the
  // voxels in front of it free.
  auto m2 = evaltest::emptyMap(0.05);
  const Isometry3 T = evaltest::lookAt(o, o + dir);
  m2->integrate(evaltest::renderBoxes(T, {Aabb{Vec3(box.max.x() + 0.1, -3, -3), Vec3(box.max.x() + 0.2, 3, 3)}}));
  VisibilityWeights w2(g, lc);
  std::size_t unknown_crossed = 0;
  for (const std::size_t li : crossed) unknown_crossed += m2->state(g.fromLinear(li)) == map::VoxelState::Unknown;
  ASSERT_LT(unknown_crossed, crossed.size());
  EXPECT_LE(w2.recordNoReturn(o, {end}, *m2), unknown_crossed + 2);
  for (const std::size_t li : crossed)
    if (m2->state(g.fromLinear(li)) != map::VoxelState::Unknown) EXPECT_EQ(w2.misses(g.fromLinear(li)), 0);

  // learning.no_return off, or learning off: nothing.
  lc.no_return = false;
  VisibilityWeights off(g, lc);
  EXPECT_EQ(off.recordNoReturn(o, {end}, *m), 0u);
  lc.no_return = true;
  lc.enabled = false;
  VisibilityWeights disabled(g, lc);
  EXPECT_EQ(disabled.recordNoReturn(o, {end}, *m), 0u);
}

TEST(Visibility, ConfigLoadsAndRejects) {
  const auto c = loadVisibilityLearningConfig(YamlReader::fromString("enabled: false\nmiss_discount: 0\n", "l.yaml"));
  EXPECT_FALSE(c.enabled);
  EXPECT_EQ(c.miss_discount, 0.0);
  EXPECT_THROW(loadVisibilityLearningConfig(YamlReader::fromString("miss_discount: 1\n", "l.yaml")), InputError);
  EXPECT_THROW(loadVisibilityLearningConfig(YamlReader::fromString("miss_discount: -0.1\n", "l.yaml")), InputError);
  EXPECT_THROW(loadVisibilityLearningConfig(YamlReader::fromString("discount: 0.1\n", "l.yaml")), InputError);
  EXPECT_THROW(loadVisibilityLearningConfig(YamlReader::fromString("miss_cone_deg: 0\n", "l.yaml")), InputError);
  EXPECT_THROW(loadVisibilityLearningConfig(YamlReader::fromString("miss_cone_deg: 181\n", "l.yaml")), InputError);
}
