// The coarse-to-fine evaluation's summary (nbv/evaluation/coarse_summary.hpp) and coarse context.
#include <gtest/gtest.h>

#include <cstdio>

#include "nbv/evaluation/coarse_summary.hpp"
#include "nbv/evaluation/view_evaluator.hpp"
#include "synthetic_world.hpp"

using namespace nbv;
using namespace nbv::evaluation;
using map::VoxelIndex;
using map::VoxelState;

namespace {

/// How many cells of `s` differ from a recount of `m`'s voxels by map.state().
std::size_t staleCells(const CoarseSummary& s, const map::OccupancyMap& m) {
  std::vector<CoarseSummary::Cell> want(s.filterGrid().count());
  const map::VoxelGrid& f = m.filterGrid();
  for (std::size_t i = 0; i < f.count(); ++i) {
    const VoxelIndex v = f.fromLinear(i);
    CoarseSummary::Cell& c = want[s.filterGrid().linear(coarseCell(v, s.factor()))];
    const VoxelState st = m.state(v);
    if (st == VoxelState::Occupied) ++c.occupied;
    if (st == VoxelState::Unknown) ++(m.explorationGrid().contains(v) ? c.unknown_inside : c.unknown_outside);
  }
  std::size_t stale = 0;
  for (std::size_t i = 0; i < want.size(); ++i) {
    const CoarseSummary::Cell& a = want[i];
    const CoarseSummary::Cell& b = s.cells()[i];
    stale += a.occupied != b.occupied || a.unknown_inside != b.unknown_inside || a.unknown_outside != b.unknown_outside;
  }
  return stale;
}

}  // namespace

TEST(CoarseSummary, CountsEqualARecountAfterEveryScanAndGoStaleWithoutUpdate) {
  for (const char* backend : {"fast", "fast_sparse", "octomap"}) {
    SCOPED_TRACE(backend);
    Rng rng(3);
    const std::vector<Aabb> boxes = evaltest::randomBoxes(rng, 6);
    for (int factor : {2, 3}) {
      Rng poses(11);
      auto map = evaltest::emptyMap(0.05, backend);
      CoarseSummary s(*map, factor);
      s.update(*map);
      EXPECT_EQ(staleCells(s, *map), 0u);
      for (int scan = 0; scan < 3; ++scan) {
        map->integrate(evaltest::renderBoxes(evaltest::randomFrontPose(poses), boxes));
        EXPECT_GT(staleCells(s, *map), 0u) << "the scan changed nothing the summary counts";
        s.update(*map);
        EXPECT_EQ(staleCells(s, *map), 0u) << "scan " << scan << ", factor " << factor;
      }
      // Another map object (a resumed run's) is read whole.
      auto other = evaltest::emptyMap(0.05, backend);
      other->integrate(evaltest::renderBoxes(evaltest::randomFrontPose(poses), boxes));
      s.update(*other);
      EXPECT_EQ(staleCells(s, *other), 0u);
    }
  }
}

TEST(CoarseSummary, RefusesABadFactorAndAnotherMapsGrids) {
  auto m = evaltest::emptyMap(0.05);
  EXPECT_THROW(CoarseSummary(*m, 1), InputError);
  EXPECT_THROW(CoarseSummary(*m, 17), InputError);
  CoarseSummary s(*m, 2);
  auto finer = evaltest::emptyMap(0.04);
  EXPECT_THROW(s.update(*finer), std::logic_error);
}

// The coarse context counts every unknown voxel of a coarse cell it registers: on an empty map
// (nothing occludes) its estimate is the exact count up to the frustum's edge cells; once a wall
// is seen, it drops as the exact count does (a stale summary would not).
TEST(CoarseContext, EstimatesTheExactCountsAndSeesNothingBehindAWall) {
  const auto cam = sensor::CameraIntrinsics::defaults();
  VoxelSortingEvaluator ev(cam);
  auto estimate = [&](const EvaluationContext& coarse, const Isometry3& T) {
    const ViewEvaluation e = ev.evaluate(coarse, T);
    std::size_t n = 0;
    for (const VoxelIndex& v : e.expected_voxels) n += coarse.fineUnknown(v);
    return n;
  };
  auto m = evaltest::emptyMap(0.025);
  const EvaluationContext ctx(*m);
  CoarseSummary s(*m, 2);
  s.update(*m);
  const EvaluationContext coarse = ctx.coarsened(s);
  EXPECT_EQ(coarse.factor(), 2);
  EXPECT_EQ(coarse.unknownCount() * 8, ctx.unknownCount());
  const Isometry3 T = evaltest::lookAt(Vec3(-0.3, 0.0, 0.5), Vec3(1.0, 0.1, 0.45));
  const double exact = static_cast<double>(ev.evaluate(ctx, T).expected());
  EXPECT_NEAR(static_cast<double>(estimate(coarse, T)), exact, 0.15 * exact);
  const std::vector<Aabb> wall{Aabb{Vec3(0.4, -1.0, -0.5), Vec3(0.45, 1.0, 1.5)}};
  m->integrate(evaltest::renderBoxes(T, wall, 320, 240));
  const EvaluationContext ctx2(*m);
  s.update(*m);
  const EvaluationContext coarse2 = ctx2.coarsened(s);
  const double exact2 = static_cast<double>(ev.evaluate(ctx2, T).expected());
  EXPECT_LT(exact2, 0.5 * exact);
  const double estimate2 = static_cast<double>(estimate(coarse2, T));
  std::printf("[ coarse ] exact %.0f -> %.0f after the wall, estimate %zu -> %.0f\n", exact, exact2, estimate(coarse, T), estimate2);
  // Measured: exact 37,401 -> 139, estimate 31,055 -> 705 (cells on the wall's edge of the view).
  EXPECT_LT(estimate2, 0.05 * static_cast<double>(estimate(coarse, T)));
}
