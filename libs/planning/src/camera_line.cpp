#include "nbv/planning/camera_line.hpp"

#include <algorithm>
#include <cmath>

#include "nbv/core/error.hpp"
#include "nbv/core/rng.hpp"

namespace nbv::planning {

namespace {

/// Camera position at t in [0, 1] between a and b. Straight: the segment. Around the base: in
/// cylindrical coordinates about the base's z axis (radius, azimuth the short way round, height
/// each linear in t), the way an arm naturally swings, which keeps the camera away from the base
/// axis where the straight chord between two views on either side would pass the shoulder
/// singularity or the robot itself.
Vec3 positionAt(const Vec3& a_B, const Vec3& b_B, double t, bool around_base) {
  if (!around_base) return (1 - t) * a_B + t * b_B;
  const double ra = a_B.head<2>().norm(), rb = b_B.head<2>().norm();
  const double ta = std::atan2(a_B.y(), a_B.x());
  double dt = std::atan2(b_B.y(), b_B.x()) - ta;
  dt = std::remainder(dt, 2 * M_PI);
  const double r = (1 - t) * ra + t * rb, th = ta + t * dt;
  return Vec3(r * std::cos(th), r * std::sin(th), (1 - t) * a_B.z() + t * b_B.z());
}

/// Length of that curve, for the number of poses along it.
double curveLength(const Vec3& a_B, const Vec3& b_B, bool around_base) {
  if (!around_base) return (b_B - a_B).norm();
  double len = 0;
  Vec3 prev = a_B;
  for (int i = 1; i <= 64; ++i) {
    const Vec3 p = positionAt(a_B, b_B, i / 64.0, true);
    len += (p - prev).norm();
    prev = p;
  }
  return len;
}

std::optional<std::vector<VectorX>> followCurve(const robot::RobotModel& robot, const CollisionChecker& checker,
                                                const VectorX& start, const VectorX& goal,
                                                double interpolation_step_rad, const CameraLineConfig& cfg,
                                                bool around_base);

}  // namespace

std::optional<std::vector<VectorX>> cameraLinePath(const robot::RobotModel& robot, const CollisionChecker& checker,
                                                   const VectorX& start, const VectorX& goal,
                                                   double interpolation_step_rad, const CameraLineConfig& cfg) {
  if (auto p = followCurve(robot, checker, start, goal, interpolation_step_rad, cfg, false)) return p;
  if (cfg.around_base) return followCurve(robot, checker, start, goal, interpolation_step_rad, cfg, true);
  return std::nullopt;
}

namespace {

std::optional<std::vector<VectorX>> followCurve(const robot::RobotModel& robot, const CollisionChecker& checker,
                                                const VectorX& start, const VectorX& goal,
                                                double interpolation_step_rad, const CameraLineConfig& cfg,
                                                bool around_base) {
  const Isometry3 A = robot.cameraPose(start);
  const Isometry3 B = robot.cameraPose(goal);
  const Isometry3 T_B_W = robot.T_W_B().inverse();
  const Vec3 a_B = T_B_W * A.translation(), b_B = T_B_W * B.translation();
  const Quat qa(A.rotation()), qb(B.rotation());
  const double dist = curveLength(a_B, b_B, around_base);
  const double angle = qa.angularDistance(qb);
  const int n = std::max(1, static_cast<int>(std::ceil(std::max(dist / cfg.step_m, angle / cfg.step_rad))));

  // Poses on the line, each solved from the previous solution: the nearest branch keeps the
  // joints continuous. The solver is analytic for UR arms; the Rng only feeds KDL's restarts.
  std::vector<VectorX> line{start};
  line.reserve(static_cast<std::size_t>(n) + 1);
  Rng rng(0x6c696e65);
  robot::IkOptions ik;
  ik.max_restarts = 0;
  for (int k = 1; k <= n; ++k) {
    const double t = static_cast<double>(k) / n;
    // The last pose is the goal's own: solved like the others, so the line may end in the branch
    // it followed rather than in `goal`'s, with the camera at the same pose.
    const Isometry3 T = k == n ? B : makeIsometry(robot.T_W_B() * positionAt(a_B, b_B, t, around_base), qa.slerp(t, qb));
    std::optional<VectorX> s = robot.inverseKinematics(T, line.back(), rng, ik);
    if (!s) return std::nullopt;
    VectorX q = std::move(*s);
    if (k == n && (q - goal).cwiseAbs().maxCoeff() < 1e-6) q = goal;  // same branch: end exactly there
    if ((q - line.back()).cwiseAbs().maxCoeff() > cfg.max_joint_step_rad) return std::nullopt;
    line.push_back(std::move(q));
  }

  // Dense joint interpolation between the line's poses; every state is checked, as for every
  // other path the arm executes.
  std::vector<VectorX> dense{start};
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const VectorX d = line[i + 1] - line[i];
    const int m = std::max(1, static_cast<int>(std::ceil(d.cwiseAbs().maxCoeff() / interpolation_step_rad - 1e-9)));
    for (int k = 1; k <= m; ++k) {
      VectorX q = k == m ? line[i + 1] : VectorX(line[i] + (static_cast<double>(k) / m) * d);
      if (!checker.isValid(q)) return std::nullopt;
      dense.push_back(std::move(q));
    }
  }
  return dense;
}

}  // namespace

}  // namespace nbv::planning
