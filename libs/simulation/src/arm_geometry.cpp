#include "nbv/simulation/arm_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace nbv::simulation {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

// Nearest positive entry of the ray into a sphere; +inf when missed.
double raySphere(const Vec3& c, double r, const Vec3& o, const Vec3& u) {
  const Vec3 m = o - c;
  const double b = m.dot(u), cc = m.squaredNorm() - r * r;
  const double disc = b * b - cc;
  if (disc < 0) return kInf;
  const double t = -b - std::sqrt(disc);
  return t > 0 ? t : kInf;
}

// Entry into the side of the cylinder of radius r around the segment a..b, within the segment.
double rayCylinderSide(const Vec3& a, const Vec3& b, double r, const Vec3& o, const Vec3& u) {
  const Vec3 d = b - a;
  const double len = d.norm();
  if (len <= 0) return kInf;
  const Vec3 ax = d / len;
  const Vec3 m = o - a;
  const Vec3 w = u - u.dot(ax) * ax, mp = m - m.dot(ax) * ax;
  const double A = w.squaredNorm();
  if (A < 1e-18) return kInf;  // parallel to the axis: only the caps can be hit
  const double B = mp.dot(w), C = mp.squaredNorm() - r * r;
  const double disc = B * B - A * C;
  if (disc < 0) return kInf;
  const double t = (-B - std::sqrt(disc)) / A;
  if (t <= 0) return kInf;
  const double s = (m + t * u).dot(ax);
  return s >= 0 && s <= len ? t : kInf;
}

// Slab test in the box's frame.
double rayBox(const robot::geom::WorldShape& s, const Vec3& o, const Vec3& u) {
  const Vec3 ol = s.R.transpose() * (o - s.a), ul = s.R.transpose() * u;
  double t0 = -kInf, t1 = kInf;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(ul[i]) < 1e-18) {
      if (std::abs(ol[i]) > s.half[i]) return kInf;
      continue;
    }
    double ta = (-s.half[i] - ol[i]) / ul[i], tb = (s.half[i] - ol[i]) / ul[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return kInf;
  }
  return t0 > 0 ? t0 : kInf;
}

// Does the ray meet the closed AABB at all (cheap rejection before the exact test)?
bool rayAabb(const Vec3& bmin, const Vec3& bmax, const Vec3& o, const Vec3& inv_u, double t_max) {
  double t0 = 0, t1 = t_max;
  for (int i = 0; i < 3; ++i) {
    double ta = (bmin[i] - o[i]) * inv_u[i], tb = (bmax[i] - o[i]) * inv_u[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;  // a NaN slab (0 * inf on a face) is ignored by max/min
  }
  return true;
}
// The largest (p - o) . axis over the points p of the shape (its support along a unit axis).
double farthestAlong(const robot::geom::WorldShape& s, const Vec3& o, const Vec3& axis) {
  using T = robot::geom::WorldShape::Type;
  switch (s.type) {
    case T::Sphere: return (s.a - o).dot(axis) + s.radius;
    case T::Capsule: return std::max((s.a - o).dot(axis), (s.b - o).dot(axis)) + s.radius;
    case T::Box: return (s.a - o).dot(axis) + (s.R.transpose() * axis).cwiseAbs().dot(s.half);
  }
  return std::numeric_limits<double>::infinity();
}
}  // namespace

ArmGeometry::ArmGeometry(const robot::RobotModel& robot, const VectorX& q) {
  const std::vector<Isometry3> poses = robot.linkPoses(q);
  const auto& shapes = robot.collisionShapes();
  const auto& links = robot.shapeLinks();
  shapes_.reserve(shapes.size());
  for (std::size_t i = 0; i < shapes.size(); ++i)
    shapes_.push_back(robot::geom::place(shapes[i], poses[static_cast<std::size_t>(links[i])]));
}

double ArmGeometry::rayShape(const robot::geom::WorldShape& s, const Vec3& o, const Vec3& u) {
  using T = robot::geom::WorldShape::Type;
  switch (s.type) {
    case T::Sphere: return raySphere(s.a, s.radius, o, u);
    case T::Capsule:
      // The first hit of a union, seen from outside, is the nearest first hit of its parts.
      return std::min({rayCylinderSide(s.a, s.b, s.radius, o, u), raySphere(s.a, s.radius, o, u),
                       raySphere(s.b, s.radius, o, u)});
    case T::Box: return rayBox(s, o, u);
  }
  return kInf;
}

void ArmGeometry::castRays(const Vec3f& origin_W, const Vec3f* dirs_W, std::size_t n, float* t_hit,
                           unsigned char* hit) const {
  if (n == 0) return;
  const Vec3 o = origin_W.cast<double>();
  // The cone around the rays (a row of pixels is a fan; its first and last rays give the axis,
  // the widest ray the half angle): a shape whose bounding sphere lies outside it is not cast at
  // all, so a frame that does not see the arm costs a few tests per row.
  Vec3f axis_f = dirs_W[0] + dirs_W[n - 1];
  if (axis_f.norm() < 1e-6f) axis_f = dirs_W[0];
  axis_f.normalize();
  float cos_half = 1.0f;  // the directions are unit (FrameGeometry's contract)
  for (std::size_t i = 0; i < n; ++i) cos_half = std::min(cos_half, axis_f.dot(dirs_W[i]));
  const Vec3 axis = axis_f.cast<double>();
  const double half = std::acos(std::clamp(static_cast<double>(cos_half), -1.0, 1.0)) + 1e-4;  // float slack
  std::vector<const robot::geom::WorldShape*> visible;
  for (const auto& s : shapes_) {
    // Shapes around the camera are left out (a camera cannot see the inside of its own link).
    if (robot::geom::shapeAabbOverlap(s, o, o)) continue;
    // Wholly behind the rays (the camera's own body on the flange): no ray of a cone narrower
    // than a half space reaches it.
    if (half < 1.5 && farthestAlong(s, o, axis) < 0) continue;
    const Vec3 c = 0.5 * (s.aabb_min + s.aabb_max) - o;
    const double r = 0.5 * (s.aabb_max - s.aabb_min).norm(), dist = c.norm();
    if (dist > r) {
      const double ang = std::acos(std::clamp(axis.dot(c / dist), -1.0, 1.0));
      if (ang > half + std::asin(r / dist) + 1e-6) continue;
    }
    visible.push_back(&s);
  }
  if (visible.empty()) return;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 u = dirs_W[i].cast<double>().normalized();
    const Vec3 inv_u = u.cwiseInverse();
    double best = std::isfinite(t_hit[i]) ? static_cast<double>(t_hit[i]) : kInf;
    bool got = false;
    for (const auto* s : visible) {
      if (!rayAabb(s->aabb_min, s->aabb_max, o, inv_u, best)) continue;
      const double t = rayShape(*s, o, u);
      if (t < best) {
        best = t;
        got = true;
      }
    }
    if (got) {
      t_hit[i] = static_cast<float>(best);
      hit[i] = 1;
    }
  }
}

}  // namespace nbv::simulation
