#pragma once
// Integer voxel coordinates on the world-aligned grid OctoMap uses: voxel k covers
// [k * res, (k + 1) * res) on each axis, so index = floor(coord * (1 / res)) (computed exactly like
// OctoMap's coordToKey, whose resolution_factor is 1.0 / res) and an OctoMap key is index + 32768. Both backends share this grid, which is what makes their states comparable.

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "nbv/core/types.hpp"

namespace nbv::map {

using VoxelIndex = Eigen::Vector3i;

/// State of a voxel. Unknown means "never observed" (OctoMap: no node).
enum class VoxelState : std::uint8_t { Unknown = 0, Free = 1, Occupied = 2 };

const char* toString(VoxelState s);

/// A box of voxels [min_index, min_index + dims) at one resolution, with a linear order
/// x fastest, then y, then z.
struct VoxelGrid {
  double resolution_m = 0.04;
  VoxelIndex min_index = VoxelIndex::Zero();
  VoxelIndex dims = VoxelIndex::Zero();

  /// Smallest grid holding every voxel whose centre lies inside `box` (closed).
  static VoxelGrid covering(const Aabb& box, double resolution_m);

  std::size_t count() const {
    return static_cast<std::size_t>(dims.x()) * static_cast<std::size_t>(dims.y()) *
           static_cast<std::size_t>(dims.z());
  }
  /// Voxel holding p_W. Multiplies by 1 / res like OctoMap's coordToKey so that both backends put
  /// a point on a voxel border into the same voxel as octomap::OcTree does.
  VoxelIndex indexOf(const Vec3& p_W) const {
    const double f = 1.0 / resolution_m;
    return VoxelIndex(static_cast<int>(std::floor(f * p_W.x())), static_cast<int>(std::floor(f * p_W.y())),
                      static_cast<int>(std::floor(f * p_W.z())));
  }
  Vec3 center(const VoxelIndex& idx) const { return (idx.cast<double>().array() + 0.5).matrix() * resolution_m; }
  bool contains(const VoxelIndex& idx) const {
    const VoxelIndex r = idx - min_index;
    return r.x() >= 0 && r.y() >= 0 && r.z() >= 0 && r.x() < dims.x() && r.y() < dims.y() &&
           r.z() < dims.z();
  }
  std::size_t linear(const VoxelIndex& idx) const {
    const VoxelIndex r = idx - min_index;
    return static_cast<std::size_t>(r.x()) +
           static_cast<std::size_t>(dims.x()) *
               (static_cast<std::size_t>(r.y()) + static_cast<std::size_t>(dims.y()) * static_cast<std::size_t>(r.z()));
  }
  VoxelIndex fromLinear(std::size_t i) const {
    const std::size_t dx = static_cast<std::size_t>(dims.x()), dy = static_cast<std::size_t>(dims.y());
    return min_index + VoxelIndex(static_cast<int>(i % dx), static_cast<int>((i / dx) % dy),
                                  static_cast<int>(i / (dx * dy)));
  }
  /// World box covered by the grid's voxels.
  Aabb bounds() const {
    return Aabb{min_index.cast<double>() * resolution_m, (min_index + dims).cast<double>() * resolution_m};
  }
  double voxelVolume() const { return resolution_m * resolution_m * resolution_m; }
};

}  // namespace nbv::map
