// Predicted vs realised: what Algorithm 1 expects a view to reveal against what rendering the
// scene from that view (noise off) and integrating it actually turns known.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <set>

#include "nbv/core/data_path.hpp"
#include "nbv/evaluation/view_evaluator.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/scene/ray_caster.hpp"
#include "nbv/scene/scene.hpp"
#include "nbv/sensor_sim/depth_renderer.hpp"
#include "synthetic_world.hpp"

using namespace nbv;

namespace {

struct Figures {
  std::size_t expected = 0, realised = 0, both = 0;
};

Figures predictAndObserve(map::OccupancyMap& m, const sensor_sim::DepthRenderer& renderer,
                          const evaluation::ViewEvaluator& ev, const Isometry3& T) {
  const evaluation::EvaluationContext ctx(m);
  const evaluation::ViewEvaluation e = ev.evaluate(ctx, T);
  const std::vector<map::VoxelState> before = m.explorationStates();
  Rng rng(1);
  m.integrate(renderer.render(T, rng).cloud);
  const std::vector<map::VoxelState>& after = m.explorationStates();
  const map::VoxelGrid& g = m.explorationGrid();
  std::vector<char> expected(before.size(), 0);
  for (const auto& v : e.expected_voxels) expected[g.linear(v)] = 1;
  Figures f;
  f.expected = e.expected_voxels.size();
  for (std::size_t i = 0; i < before.size(); ++i) {
    const bool turned = before[i] == map::VoxelState::Unknown && after[i] != map::VoxelState::Unknown;
    f.realised += turned;
    f.both += turned && expected[i];
  }
  return f;
}

}  // namespace

TEST(PredictedVsRealised, ShelfCabinetViews) {
  const scene::Scene sc = scene::loadScene("shelf_cabinet");
  const scene::RayCaster caster(sc);
  const auto cam = sensor::CameraIntrinsics::defaults();
  sensor_sim::DepthNoise noise;
  noise.enabled = false;
  const sensor_sim::DepthRenderer renderer(caster, cam, noise, 0);
  const robot::RobotModel robot(robot::loadRobotConfig(sc.robot.robot_file), sc.robot.T_W_B);
  VectorX q0(static_cast<Eigen::Index>(sc.robot.start_joints.size()));
  for (std::size_t i = 0; i < sc.robot.start_joints.size(); ++i) q0[static_cast<Eigen::Index>(i)] = sc.robot.start_joints[i];

  map::MapConfig mc;
  mc.resolution_m = 0.04;
  auto m = map::makeOccupancyMap(mc, sc.exploration_volume);
  const evaluation::VoxelSortingEvaluator vs(cam);
  const evaluation::PerPixelEvaluator pp(cam, 1);
  const Vec3 c = sc.exploration_volume.center();
  // The start view, then views from the left, right, low and high front (as an exploration run
  // would take them, each on the map the previous ones left).
  const std::vector<Isometry3> views{robot.cameraPose(q0), evaltest::lookAt(Vec3(0.35, -0.7, 1.2), c),
                                     evaltest::lookAt(Vec3(0.35, 0.7, 1.2), c), evaltest::lookAt(Vec3(0.3, 0.0, 0.5), c),
                                     evaltest::lookAt(Vec3(0.6, 0.3, 1.6), c + Vec3(0.2, 0, -0.3))};
  Figures total;
  for (std::size_t k = 0; k < views.size(); ++k) {
    const Figures f = predictAndObserve(*m, renderer, vs, views[k]);
    const double prec = f.expected ? double(f.both) / f.expected : 0, rec = f.realised ? double(f.both) / f.realised : 0;
    std::printf("[ realised ] view %zu: expected %zu, turned known %zu, both %zu: precision %.3f recall %.3f\n", k,
                f.expected, f.realised, f.both, prec, rec);
    total.expected += f.expected;
    total.realised += f.realised;
    total.both += f.both;
    // Precision is bounded by the scene: unknown voxels behind unseen surfaces are expected
    // (n_posterior) but stay unknown. Measured 0.47-0.86 per view, recall 0.64-0.97 (with the
    // scene's back wall; without them rays that hit nothing carve nothing and precision drops).
    EXPECT_GT(prec, 0.3) << "view " << k;
    EXPECT_GT(rec, 0.5) << "view " << k;
  }
  const double prec = double(total.both) / total.expected, rec = double(total.both) / total.realised;
  std::printf("[ realised ] all views: precision %.3f recall %.3f\n", prec, rec);
  EXPECT_GT(prec, 0.5);
  EXPECT_GT(rec, 0.8);

  // The per-pixel reference on one more view of the explored map, for comparison.
  auto m2 = map::makeOccupancyMap(mc, sc.exploration_volume);
  Rng rng(1);
  m2->integrate(renderer.render(views[0], rng).cloud);
  auto m3 = map::makeOccupancyMap(mc, sc.exploration_volume);
  Rng rng3(1);
  m3->integrate(renderer.render(views[0], rng3).cloud);
  const Figures fp = predictAndObserve(*m2, renderer, pp, views[1]);
  const Figures fv = predictAndObserve(*m3, renderer, vs, views[1]);
  const double pp_prec = double(fp.both) / fp.expected, pp_rec = double(fp.both) / fp.realised;
  const double vs_prec = double(fv.both) / fv.expected, vs_rec = double(fv.both) / fv.realised;
  std::printf("[ realised ] view 1 after view 0: per-pixel precision %.3f recall %.3f, voxel sorting %.3f / %.3f\n",
              pp_prec, pp_rec, vs_prec, vs_rec);
  // Algorithm 1 predicts about as well as one ray per pixel.
  EXPECT_NEAR(vs_prec, pp_prec, 0.1);
  EXPECT_NEAR(vs_rec, pp_rec, 0.1);
}

namespace {

/// shelf_cabinet with its room moved out: the back wall, the side walls and the ceiling stand
/// just beyond the point-cloud filter volume, as a real cell's background does (issue 21).
scene::Scene shelfCabinetWithFarWalls() {
  return scene::loadScene(dataPath("tests/unit/evaluation/data/shelf_cabinet_far_walls.yaml"));
}

}  // namespace

// Predicted vs realised with the background beyond the filter volume, in both far_points modes:
// under carve the map frees what Algorithm 1 expects a ray to cross (its update rule and the
// prediction rule are the same), under drop the rays to the walls free nothing and the
// predictions through open space do not come true (docs/NBV.md).
TEST(PredictedVsRealised, FarBackgroundInBothFarPointsModes) {
  const scene::Scene sc = shelfCabinetWithFarWalls();
  const scene::RayCaster caster(sc);
  const auto cam = sensor::CameraIntrinsics::defaults();
  sensor_sim::DepthNoise noise;
  noise.enabled = false;
  const sensor_sim::DepthRenderer renderer(caster, cam, noise, 0);
  const robot::RobotModel robot(robot::loadRobotConfig(sc.robot.robot_file), sc.robot.T_W_B);
  VectorX q0(static_cast<Eigen::Index>(sc.robot.start_joints.size()));
  for (std::size_t i = 0; i < sc.robot.start_joints.size(); ++i) q0[static_cast<Eigen::Index>(i)] = sc.robot.start_joints[i];
  const Vec3 c = sc.exploration_volume.center();
  const std::vector<Isometry3> views{robot.cameraPose(q0), evaltest::lookAt(Vec3(0.35, -0.7, 1.2), c),
                                     evaltest::lookAt(Vec3(0.35, 0.7, 1.2), c), evaltest::lookAt(Vec3(0.3, 0.0, 0.5), c),
                                     evaltest::lookAt(Vec3(0.6, 0.3, 1.6), c + Vec3(0.2, 0, -0.3))};
  const evaluation::VoxelSortingEvaluator vs(cam);
  double precision[2] = {0, 0}, recall[2] = {0, 0}, worst[2] = {1, 1};
  for (int mode = 0; mode < 2; ++mode) {
    map::MapConfig mc;
    mc.resolution_m = 0.04;
    mc.far_points = mode == 0 ? "carve" : "drop";
    auto m = map::makeOccupancyMap(mc, sc.exploration_volume);
    Figures total;
    for (std::size_t k = 0; k < views.size(); ++k) {
      const Figures f = predictAndObserve(*m, renderer, vs, views[k]);
      std::printf("[ realised ] far walls, %s, view %zu: expected %zu, turned known %zu, both %zu: precision %.3f recall %.3f\n",
                  mc.far_points.c_str(), k, f.expected, f.realised, f.both, f.expected ? double(f.both) / f.expected : 0.0,
                  f.realised ? double(f.both) / f.realised : 0.0);
      total.expected += f.expected;
      total.realised += f.realised;
      total.both += f.both;
      worst[mode] = std::min(worst[mode], f.expected ? double(f.both) / double(f.expected) : 1.0);
    }
    precision[mode] = double(total.both) / double(total.expected);
    recall[mode] = double(total.both) / double(total.realised);
    std::printf("[ realised ] far walls, %s, all views: precision %.3f recall %.3f\n", mc.far_points.c_str(),
                precision[mode], recall[mode]);
  }
  // carve: as good as the scene whose walls stand inside the filter volume (the test above;
  // measured 0.653 / 0.871, worst view 0.564).
  EXPECT_GT(precision[0], 0.6);
  EXPECT_GT(recall[0], 0.8);
  EXPECT_GT(worst[0], 0.5);
  // drop: the rays to the walls carve nothing, so much of what is predicted stays unknown
  // (measured 0.526 overall, 0.140 for the low front view, whose rays mostly go to the back wall).
  EXPECT_LT(precision[1], precision[0] - 0.08);
  EXPECT_LT(worst[1], 0.3);
}
