#pragma once
// FCL's verdict for the checker's map test: the independent reference the fast engine is proven
// against (tests/unit/planning: FastEqualsFcl), selected once, at construction, by
// `planning.backend: fcl`. Never the default. FCL and OctoMap stay in the .cpp.

#include <cstdint>
#include <memory>
#include <vector>

#include "nbv/core/types.hpp"
#include "nbv/map/voxel_grid.hpp"
#include "nbv/robot/robot_model.hpp"

namespace nbv::planning {

/// The obstacle voxels as an fcl::OcTree (built through map::writeOctreeBinary) and one FCL
/// primitive per shape. Thread safety: collides() may be called concurrently.
class FclMapReference {
 public:
  /// `obstacle`: one flag per voxel of `grid`; `shapes`: already padded, in the caller's order.
  FclMapReference(const map::VoxelGrid& grid, const std::vector<std::uint8_t>& obstacle,
                  const std::vector<robot::CollisionShape>& shapes);
  ~FclMapReference();
  FclMapReference(const FclMapReference&) = delete;
  FclMapReference& operator=(const FclMapReference&) = delete;

  /// True when shapes[k], with its frame at T_W_S in the world, touches an obstacle voxel.
  bool collides(std::size_t k, const Isometry3& T_W_S) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nbv::planning
