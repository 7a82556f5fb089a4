#pragma once
// Vectors as JSON arrays, shared by the run files and the checkpoint (private to io).

#include <nlohmann/json.hpp>

#include "nbv/core/types.hpp"

namespace nbv::io::detail {

inline nlohmann::json vec(const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }
inline nlohmann::json vec(const VectorX& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

}  // namespace nbv::io::detail
