// Closed-form UR kinematics; see ur_kinematics.hpp for the method.
#include "ur_kinematics.hpp"

#include <cmath>

namespace nbv::robot::detail {

namespace {

/// Below this, |sin(q5)| or a planar radius counts as zero and the joint it determines is free.
/// Far above rounding noise (~1e-16) so atan2 never sees two noise values, far below anything a
/// 1e-6 pose tolerance could notice.
constexpr double kSingular = 1e-10;
/// asin/acos arguments this far beyond +-1 are rounding at the workspace boundary, not unreachable.
constexpr double kBoundarySlack = 1e-9;

/// Rz(theta) Tz(d) Tx(a) Rx(alpha) from cos/sin of theta and of alpha (alpha is 0 or +-pi/2, so
/// its cosine and sine are given exactly).
Isometry3 dhLink(double ct, double st, double d, double a, double ca, double sa) {
  Isometry3 T;
  T.linear() << ct, -st * ca, st * sa,  //
      st, ct * ca, -ct * sa,            //
      0, sa, ca;
  T.translation() << a * ct, a * st, d;
  return T;
}

/// Inverse of dhLink(ct, st, d, a, ca, sa): a rigid transform, so transpose and back-rotate.
Isometry3 dhLinkInverse(double ct, double st, double d, double a, double ca, double sa) {
  return dhLink(ct, st, d, a, ca, sa).inverse(Eigen::Isometry);
}

double clampUnit(double x) { return x > 1 ? 1 : (x < -1 ? -1 : x); }

/// sqrt(x^2 + y^2) without std::hypot's overflow care, which costs ~10x and is moot for lengths
/// in metres and sines.
double norm2(double x, double y) { return std::sqrt(x * x + y * y); }

}  // namespace

Isometry3 urForward(const UrDhParameters& dh, const Joints6& q) {
  return dhLink(std::cos(q(0)), std::sin(q(0)), dh.d1, 0, 0, 1) *
         dhLink(std::cos(q(1)), std::sin(q(1)), 0, dh.a2, 1, 0) *
         dhLink(std::cos(q(2)), std::sin(q(2)), 0, dh.a3, 1, 0) *
         dhLink(std::cos(q(3)), std::sin(q(3)), dh.d4, 0, 0, 1) *
         dhLink(std::cos(q(4)), std::sin(q(4)), dh.d5, 0, 0, -1) *
         dhLink(std::cos(q(5)), std::sin(q(5)), dh.d6, 0, 1, 0);
}

// Cost matters here (thousands of calls per exploration iteration): every sine and cosine that
// the geometry already provides is used directly instead of calling sin/cos on an angle, and
// the two elbow branches share all work but one sign.
void urInverse(const UrDhParameters& dh, const Isometry3& T_0_6, const Joints6& seed, UrCandidates& out) {
  out.count = 0;
  const Vec3 n = T_0_6.linear().col(0), o = T_0_6.linear().col(1), a = T_0_6.linear().col(2);
  const Vec3 p = T_0_6.translation();

  // Shoulder pan. The wrist-2 centre p5 = p - d6 z6 lies at height d4 along joint axis 2
  // z1 = (sin q1, -cos q1, 0) above the arm plane: p5x sin q1 - p5y cos q1 = d4.
  const Vec3 p5 = p - dh.d6 * a;
  const double r5 = norm2(p5.x(), p5.y());
  double q1s[2];
  int n1 = 0;
  if (r5 < kSingular) {
    // p5 on the base axis (possible only when d4 ~ 0): every pan angle works.
    if (std::abs(dh.d4) > kSingular) return;
    q1s[n1++] = seed(0);
  } else {
    const double ratio = dh.d4 / r5;
    if (std::abs(ratio) > 1 + kBoundarySlack) return;  // p5 inside the cylinder of radius d4
    const double phi = std::atan2(p5.y(), p5.x());
    const double alpha = std::asin(clampUnit(ratio));
    q1s[n1++] = phi + alpha;
    q1s[n1++] = phi + M_PI - alpha;  // the shoulder-flipped twin (coincides at r5 = d4)
  }

  for (int i1 = 0; i1 < n1; ++i1) {
    const double q1 = q1s[i1];
    const double s1 = std::sin(q1), c1 = std::cos(q1);
    const Isometry3 T_1_0 = dhLinkInverse(c1, s1, dh.d1, 0, 0, 1);
    // Axis z1 seen from frame 6 is (sin q5 cos q6, -sin q5 sin q6, cos q5).
    const double c5 = a.x() * s1 - a.y() * c1;
    const double n_z1 = n.x() * s1 - n.y() * c1;
    const double o_z1 = o.x() * s1 - o.y() * c1;
    // |sin q5| from the other two components keeps full precision near q5 = 0 (acos would not).
    const double s5_abs = norm2(n_z1, o_z1);
    const bool wrist_singular = s5_abs < kSingular;
    // The wrist-down branch negates sin q5, which negates q5 and turns q6 by pi.
    const double q5_up = std::atan2(s5_abs, c5);
    const double q6_up = wrist_singular ? 0.0 : std::atan2(-o_z1 / s5_abs, n_z1 / s5_abs);
    for (const double sign5 : {1.0, -1.0}) {
      const double s5 = sign5 * s5_abs;
      const double q5 = sign5 * q5_up;
      // Wrist singularity: axes 6 and 2-4 are parallel, only q6 + q2 + q3 + q4 is determined.
      double q6, s6, c6;
      if (wrist_singular) {
        q6 = seed(5);
        s6 = std::sin(q6);
        c6 = std::cos(q6);
      } else {
        s6 = -o_z1 / s5;
        c6 = n_z1 / s5;
        q6 = sign5 > 0 ? q6_up : q6_up + M_PI;
      }
      const double r56 = norm2(s5, c5);  // 1 up to rounding; keeps the link exactly rigid

      // Strip links 1, 5, 6: the rest is the planar chain Rz(q2) Tx(a2) Rz(q3) Tx(a3) Rz(q4) Tz(d4) Rx(pi/2).
      const Isometry3 T_1_4 = T_1_0 * T_0_6 * dhLinkInverse(c6, s6, dh.d6, 0, 1, 0) *
                              dhLinkInverse(c5 / r56, s5 / r56, dh.d5, 0, 0, -1);
      const double x = T_1_4.translation().x(), y = T_1_4.translation().y();
      const double q234 = std::atan2(T_1_4.linear()(1, 0), T_1_4.linear()(0, 0));
      const double c3 = (x * x + y * y - dh.a2 * dh.a2 - dh.a3 * dh.a3) / (2 * dh.a2 * dh.a3);
      if (std::abs(c3) > 1 + kBoundarySlack) continue;  // wrist centre out of the arm's annulus
      const double c3c = clampUnit(c3);
      const double s3_abs = std::sqrt(1 - c3c * c3c);
      const double q3_abs = std::atan2(s3_abs, c3c);
      // Planar radius zero (only when |a2| = |a3| and the elbow is folded): q2 is free.
      const bool planar_singular = norm2(x, y) < kSingular;
      const double to_wrist = std::atan2(y, x);
      const double elbow_offset = std::atan2(dh.a3 * s3_abs, dh.a2 + dh.a3 * c3c);  // flips sign with q3
      for (const double sign3 : {1.0, -1.0}) {
        const double q3 = sign3 * q3_abs;
        const double q2 = planar_singular ? seed(1) : to_wrist - sign3 * elbow_offset;
        Joints6& q = out.q[static_cast<std::size_t>(out.count++)];
        q << q1, q2, q3, q234 - q2 - q3, q5, q6;
      }
    }
  }
}

}  // namespace nbv::robot::detail
