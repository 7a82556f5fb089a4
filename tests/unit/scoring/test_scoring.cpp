#include <gtest/gtest.h>

#include <cstdio>

#include "../evaluation/synthetic_world.hpp"
#include "nbv/scoring/score.hpp"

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
