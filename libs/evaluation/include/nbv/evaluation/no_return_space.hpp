#pragma once
// Where rays return nothing (beyond the paper). Algorithm 1 counts an unknown voxel as revealed
// when a ray reaches it before an occupied voxel; a real sensor reveals it only when that ray also
// comes back, from a surface within range behind it (or a far point that carves, map.far_points).
// In front of open sky or of a background beyond the sensor's range nothing comes back, and under
// sensor.no_return: ignore the voxel stays unknown however often it is "expected".
//
// The evidence is the frames' no-return pixels: a ray that returned nothing crossed space with
// nothing in it within range. NoReturnSpace keeps the voxels of the filter volume that such a ray
// crossed while they were unknown: the sky above an open scene, the gap in front of a far
// background, and the unknown voxels of the exploration volume in front of them. A voxel of the
// space holds no surface, at least none the ray met.
//
// An evaluation given this space (EvaluationContext) predicts where each ray returns. A ray that
// meets an occupied voxel returns there. Otherwise the farthest place it can return from is the
// last unknown voxel on it that is not in the space (a surface may be there), and the voxels
// counted after that one are seen only if the ray returns from beyond the exploration volume. So
// the ray is followed on to the sensor's range or the filter volume's edge, and those voxels are
// not counted when
//   * it meets no occupied voxel within range, and
//   * it crosses a voxel of the space, or it reaches the sensor's range inside the filter volume
//     through known free space only.
// Any other ray is still predicted to return, as in the paper: unknown space the no-return rays
// never crossed may hold a surface.
// The prediction never touches the map or the planner: unknown space stays an obstacle.

#include <cstdint>
#include <vector>

#include "nbv/core/types.hpp"
#include "nbv/evaluation/detail/dda.hpp"
#include "nbv/map/occupancy_map.hpp"
#include "nbv/map/ray_walker.hpp"

namespace nbv::evaluation {

/// Walks a frame's no-return rays, from `origin_W` to each of `ends_W`, at most `max_rays` of them
/// evenly spaced in `ends_W`'s order, each only where it lies in `box`: calls visit(dir, voxel) for
/// every voxel (of resolution `res`) a ray passes there, dir the ray's unit direction. Shared by the
/// no-return space and the learnt visibility (scoring::VisibilityWeights::recordNoReturn).
template <typename Visit>
void walkNoReturnRays(const Vec3& origin_W, const std::vector<Vec3f>& ends_W, std::size_t max_rays, const Aabb& box,
                      double res, Visit&& visit) {
  if (ends_W.empty() || max_rays == 0) return;
  const std::size_t stride = (ends_W.size() + max_rays - 1) / max_rays;
  for (std::size_t i = 0; i < ends_W.size(); i += stride) {
    const Vec3 d = ends_W[i].cast<double>() - origin_W;
    const double length = d.norm();
    if (!(length > 0)) continue;
    const Vec3 dir = d / length;
    double t0 = 0, t1 = length;
    detail::clipToBox(origin_W, dir, box, t0, t1);
    if (!(t0 < t1)) continue;
    map::VoxelIndex key;
    map::ray::Ray r = map::ray::startAt(origin_W, dir, t0, res, key);
    map::ray::KeyCursor c(key, r);
    visit(dir, c.key);
    map::ray::walk<map::ray::Bound::Entry>(r, t1, c, [&](const map::ray::KeyCursor& k) {
      visit(dir, k.key);
      return true;
    });
  }
}

/// The filter-volume voxels crossed by no-return rays while they were unknown (rule above), one
/// bit per filter-grid voxel. Not thread-safe to update; contains()
/// is const and may be called concurrently.
class NoReturnSpace {
 public:
  explicit NoReturnSpace(const map::VoxelGrid& filter_grid);

  /// Records one frame's no-return rays, from `origin_W` to each of `ends_W` (the ray up to the
  /// sensor's range): every voxel of the filter grid that a ray crosses and that is unknown in
  /// `map` (the map after this frame) joins the space. At most
  /// kRaysPerFrame rays are walked, evenly spaced in `ends_W`'s order. Returns the voxels that
  /// joined.
  std::size_t record(const Vec3& origin_W, const std::vector<Vec3f>& ends_W, const map::OccupancyMap& map);
  /// A region of space is a field, not a line per pixel: a few thousand rays a frame fill it.
  static constexpr std::size_t kRaysPerFrame = 5000;

  /// True when `idx` (a filter-grid voxel) is in the space. It may have become known since.
  bool contains(const map::VoxelIndex& idx) const {
    return filter_.contains(idx) && test(filter_.linear(idx));
  }
  bool empty() const { return count_ == 0; }
  std::size_t size() const { return count_; }
  const map::VoxelGrid& filterGrid() const { return filter_; }

  /// The space as ascending filter-grid linear indices: the learnt state a resumed run restores.
  std::vector<std::uint32_t> indices() const;
  /// Replaces the space; InputError naming the index for one outside the filter grid, or for
  /// indices not strictly ascending.
  void restore(const std::vector<std::uint32_t>& indices);

 private:
  bool test(std::size_t li) const { return (bits_[li >> 6] >> (li & 63)) & 1u; }
  map::VoxelGrid filter_;
  std::vector<std::uint64_t> bits_;
  std::size_t count_ = 0;
};

}  // namespace nbv::evaluation
