#pragma once
#include <cmath>

#include "nbv/core/types.hpp"

namespace nbv {

/// Camera optical frame (z forward, x right, y down) at `eye_W` looking at `target_W`, with x
/// level (perpendicular to world z); for a view straight up or down, x is perpendicular to world y.
/// Deterministic, for fixed test and benchmark poses (the view sampler's random roll is
/// views::lookAtPose).
inline Isometry3 lookAt(const Vec3& eye_W, const Vec3& target_W) {
  const Vec3 z = (target_W - eye_W).normalized();
  Vec3 up(0, 0, 1);
  if (std::abs(z.dot(up)) > 0.99) up = Vec3(0, 1, 0);
  const Vec3 x = z.cross(up).normalized();
  Isometry3 T = Isometry3::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = z.cross(x);
  T.linear().col(2) = z;
  T.translation() = eye_W;
  return T;
}

}  // namespace nbv
