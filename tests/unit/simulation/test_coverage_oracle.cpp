// The coverage oracle senses as the run does (issue 21): a voxel seen only along a no-return
// pixel's ray is observable when the run's sensor clears along such rays, and a voxel the arm
// hides from every oracle pose is not. A small oracle (80 mm voxels, a 64x48 camera) keeps each
// computation to a fraction of a second.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "nbv/simulation/coverage_oracle.hpp"
#include "nbv/simulation/sim_world.hpp"

namespace nbv::simulation {
namespace {

/// Voxels observable in `a` and not in `b`.
std::size_t onlyIn(const CoverageOracle& a, const CoverageOracle& b) {
  EXPECT_EQ(a.observable().size(), b.observable().size());
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.observable().size() && i < b.observable().size(); ++i)
    n += a.observable()[i] && !b.observable()[i];
  return n;
}

RunConfig smallRun(const std::string& no_return) {
  RunConfig c;
  // 1.2 m of range: the cabinet's far walls and the floor beyond give no return.
  c.exploration.camera = sensor::CameraIntrinsics::fromFov(64, 48, 58.0, 45.0, 0.3, 1.2);
  c.exploration.map.resolution_m = 0.08;
  c.exploration.sensor.no_return = no_return;
  c.oracle.n_poses = 24;
  c.oracle.max_attempts = 4000;
  return c;
}

// Through SimWorld, as every simulating front end gets the oracle: the run's sensor.no_return
// decides. Under clear_to_max_range the rays that return nothing free their voxels, which are
// then observable; under ignore they are not.
TEST(CoverageOracle, AVoxelSeenOnlyAlongANoReturnRayIsObservableOnlyWhereTheRunClearsAlongIt) {
  SimWorld ignore("shelf_cabinet", smallRun("ignore"));
  SimWorld clear("shelf_cabinet", smallRun("clear_to_max_range"));
  ignore.attachOracle({});
  clear.attachOracle({});
  const CoverageOracle& a = *ignore.oracle();
  const CoverageOracle& b = *clear.oracle();
  EXPECT_EQ(a.posesUsed(), b.posesUsed());  // the same poses: only the frames' rays differ
  const std::size_t gained = onlyIn(b, a);
  EXPECT_GT(gained, a.observableCount() / 10) << a.observableCount() << " observable under ignore";
  // Clearing only adds free updates: what ignore observes stays known.
  EXPECT_EQ(onlyIn(a, b), 0u);
}

// Directly, the arm rendered or not, the self-filter on (the default): the points on the arm are
// dropped, so a voxel behind a link in every pose that looks at it is left unknown. The oracle's
// poses look into the volume in front of the base, so the arm is seldom in view: of the built-in
// scenes' small oracles, occluded_chair's 12 poses (full range) are ones where it hides voxels.
TEST(CoverageOracle, AVoxelTheArmHidesIsNotObservable) {
  RunConfig c = smallRun("ignore");
  c.exploration.camera.max_range_m = 3.5;
  c.oracle.n_poses = 12;
  SimWorld w("occluded_chair", c);
  OracleSensing with_arm;
  OracleSensing without_arm;
  without_arm.render_arm = false;
  auto compute = [&](const OracleSensing& s) {
    return CoverageOracle::compute(w.caster(), w.robot(), w.judge(), c.exploration.camera, c.exploration.map,
                                   w.scene().exploration_volume, c.oracle, s);
  };
  const CoverageOracle seen = compute(with_arm);
  const CoverageOracle unseen = compute(without_arm);
  EXPECT_EQ(seen.posesUsed(), unseen.posesUsed());
  EXPECT_GT(onlyIn(unseen, seen), 0u) << "no voxel hidden by the arm";
}

}  // namespace
}  // namespace nbv::simulation
