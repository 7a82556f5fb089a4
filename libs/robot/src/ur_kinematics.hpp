#pragma once
// Closed-form kinematics of UR-type arms (UR3/5/10/16, e-series): 6R, standard DH with
// alpha = (pi/2, 0, 0, pi/2, -pi/2, 0), joints 2-4 parallel, shoulder offset d4. The inverse is
// the classical geometric solution (Hawkins, "Analytic Inverse Kinematics for the Universal Robots
// UR-5/UR-10 Arms", 2013): shoulder pan from the wrist-2 centre, wrist 2 and wrist 3 from the
// direction of joint axis 2, then a planar two-link problem for shoulder lift and elbow, wrist 1
// from the remaining planar angle. Frames here are the DH frames 0..6; the caller maps base_link and
// the tip link onto them. Private to nbv_robot.

#include <array>

#include "nbv/core/types.hpp"
#include "nbv/robot/robot_model.hpp"

namespace nbv::robot::detail {

using Joints6 = Eigen::Matrix<double, 6, 1>;

/// Up to 8 candidate solutions in a fixed buffer: IK runs thousands of times per iteration, so the
/// candidate search does not allocate.
struct UrCandidates {
  std::array<Joints6, 8> q;
  int count = 0;
};

/// DH frame 6 in DH frame 0.
Isometry3 urForward(const UrDhParameters& dh, const Joints6& q);

/// Every joint vector with urForward(dh, q) == T_0_6 (up to rounding), one per branch
/// (shoulder left/right x wrist up/down x elbow up/down). Angles are not normalised (the caller
/// moves them by multiples of 2*pi towards its seed anyway); q3 is in [-pi, pi].
/// Where a joint is free (wrist singularity sin(q5) = 0: q6; shoulder or elbow degeneracies) its
/// value is taken from `seed`, so the result is always finite. Not verified: the caller checks
/// every candidate by FK, which also discards branches made up at the edge of the workspace.
void urInverse(const UrDhParameters& dh, const Isometry3& T_0_6, const Joints6& seed, UrCandidates& out);

}  // namespace nbv::robot::detail
