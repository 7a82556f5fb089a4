#include "nbv/exploration/self_filter.hpp"

#include <algorithm>

namespace nbv::exploration {

SelfFilter::SelfFilter(const robot::RobotModel& robot, double padding_m) : robot_(robot) {
  for (const auto& s : robot.collisionShapes()) padded_.push_back(s.padded(padding_m));
}

std::vector<robot::geom::WorldShape> SelfFilter::placed(const VectorX& q) const {
  const std::vector<Isometry3> poses = robot_.linkPoses(q);
  const auto& links = robot_.shapeLinks();
  std::vector<robot::geom::WorldShape> out;
  out.reserve(padded_.size());
  for (std::size_t i = 0; i < padded_.size(); ++i)
    out.push_back(robot::geom::place(padded_[i], poses[static_cast<std::size_t>(links[i])]));
  return out;
}

std::size_t SelfFilter::apply(PointCloud& cloud, const VectorX& q) const {
  const std::vector<robot::geom::WorldShape> shapes = placed(q);
  if (shapes.empty()) return 0;
  Vec3 lo = shapes.front().aabb_min, hi = shapes.front().aabb_max;
  for (const auto& s : shapes) {
    lo = lo.cwiseMin(s.aabb_min);
    hi = hi.cwiseMax(s.aabb_max);
  }
  const Vec3f lo_f = lo.cast<float>(), hi_f = hi.cast<float>();
  // A point is inside a shape when the degenerate box [p, p] overlaps it: the same exact test the
  // planner's map check uses, so "filtered" and "in collision" are one geometry.
  auto inside = [&](const Vec3f& pf) {
    if ((pf.array() < lo_f.array()).any() || (pf.array() > hi_f.array()).any()) return false;
    const Vec3 p = pf.cast<double>();
    for (const auto& s : shapes) {
      if ((p.array() < s.aabb_min.array()).any() || (p.array() > s.aabb_max.array()).any()) continue;
      if (robot::geom::shapeAabbOverlap(s, p, p)) return true;
    }
    return false;
  };
  const std::size_t before = cloud.points_W.size();
  cloud.points_W.erase(std::remove_if(cloud.points_W.begin(), cloud.points_W.end(), inside), cloud.points_W.end());
  return before - cloud.points_W.size();
}

}  // namespace nbv::exploration
