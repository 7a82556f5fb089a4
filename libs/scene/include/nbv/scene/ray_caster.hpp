#pragma once
// Exact ray/triangle intersection against a Scene, backed by Embree 3. Embree types stay in the
// .cpp (DESIGN.md example 8).

#include <memory>
#include <optional>

#include "nbv/scene/scene.hpp"

namespace nbv::scene {

/// Embree BVH over all triangles of a scene. Thread safety: castRay and castRays are const and
/// may be called concurrently from any number of threads once the object is constructed.
class RayCaster {
 public:
  explicit RayCaster(const Scene& scene);
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  /// Distance along the unit direction `dir_W` from `origin_W` to the first triangle hit within
  /// [t_min, t_max], or nullopt when nothing is hit.
  std::optional<double> castRay(const Vec3& origin_W, const Vec3& dir_W, double t_min,
                                double t_max) const;

  /// Batched form (Embree's packet/stream path): t_hit[i] is the hit distance or +infinity.
  /// dirs_W are unit vectors. Parallel over `threads` (0 = all cores).
  void castRays(const Vec3& origin_W, const std::vector<Vec3f>& dirs_W, double t_min, double t_max,
                std::vector<float>& t_hit, unsigned threads = 0) const;

  /// True when any triangle intersects the segment from a to b (for collision judging).
  bool segmentHits(const Vec3& a_W, const Vec3& b_W) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nbv::scene
