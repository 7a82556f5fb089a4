// SnapshotArm: the simulator nodes' camera-thread arm holds the configuration it was last given.
#include <gtest/gtest.h>

#include <stdexcept>

#include "nbv/simulation/snapshot_arm.hpp"

namespace nbv::simulation {
namespace {

TEST(SnapshotArm, HoldsTheLastConfigurationItWasGivenAndNeverMoves) {
  const VectorX q0 = VectorX::LinSpaced(6, 0.0, 0.5), q1 = VectorX::LinSpaced(6, -1.0, 1.0);
  SnapshotArm arm(q0);
  EXPECT_EQ(arm.joints(), q0);
  arm.set(q1);
  EXPECT_EQ(arm.joints(), q1);
  const exploration::ArmInterface& as_arm = arm;  // what the camera reads
  EXPECT_EQ(as_arm.joints(), q1);
  EXPECT_THROW(arm.followPath({q0}, {}), std::logic_error);
  EXPECT_EQ(arm.joints(), q1);
}

}  // namespace
}  // namespace nbv::simulation
