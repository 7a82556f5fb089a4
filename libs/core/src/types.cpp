#include "nbv/core/types.hpp"

#include <cstdio>

namespace nbv {

Isometry3 makeIsometry(const Vec3& position, const Quat& orientation) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = orientation.normalized().toRotationMatrix();
  T.translation() = position;
  return T;
}

std::string formatPose(const Isometry3& T) {
  const Quat q(T.rotation());
  char buf[160];
  std::snprintf(buf, sizeof(buf), "%.6f %.6f %.6f %.6f %.6f %.6f %.6f", T.translation().x(),
                T.translation().y(), T.translation().z(), q.w(), q.x(), q.y(), q.z());
  return buf;
}

}  // namespace nbv
