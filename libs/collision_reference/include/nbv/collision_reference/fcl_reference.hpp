#pragma once
// FCL as the independent reference the engine's exact collision tests are proven equal to. Not
// part of the engine: only tests and benchmarks link this target (the ground-truth judge uses FCL
// on its own, against the true meshes); core, map, robot, planning, exploration, io and the CLI do
// not, which ctest io_links_engine_only checks on the link line and with ldd. FCL and OctoMap stay
// in the .cpp.

#include <memory>
#include <vector>

#include "nbv/core/types.hpp"
#include "nbv/planning/collision_checker.hpp"
#include "nbv/robot/robot_model.hpp"

namespace nbv::collision_reference {

/// FCL's shape-vs-OcTree collision as a CollisionChecker's map test: the obstacle voxels as an
/// fcl::OcTree (built through map::writeOctreeBinary and read back by OctoMap) and one FCL
/// primitive per shape. Pass it to CollisionChecker's reference constructor.
planning::MapReferenceFactory fclMapReference();

/// FCL's verdicts on the arm's own shapes, unpadded, as the robot defines them: the reference for
/// the planner's self-collision test and for the robot's self-collision pair rule (its q = 0
/// overlap test). Thread safety: const members may be called concurrently. The robot must
/// outlive it.
class FclSelfCollision {
 public:
  explicit FclSelfCollision(const robot::RobotModel& robot);
  ~FclSelfCollision();
  FclSelfCollision(FclSelfCollision&&) noexcept;
  FclSelfCollision& operator=(FclSelfCollision&&) noexcept;

  /// True when a shape of link a touches a shape of link b (robot.linkNames() indices) with the
  /// links at the given world poses (robot.linkPoses()).
  bool linksCollide(const std::vector<Isometry3>& link_poses_W, int a, int b) const;
  /// True when the links of any pair in robot.selfCollisionPairs() touch at configuration q.
  bool collides(const VectorX& q) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// FCL on the arm's original collision geometry: each URDF <mesh> as a BVH of its triangles
/// (robot.collisionMeshes()), each URDF primitive as itself, unpadded. The reference the capsule
/// covers are tested against: whatever touches the original geometry must touch the cover.
/// Thread safety: const members may be called concurrently. The robot must outlive it.
class FclOriginalGeometry {
 public:
  explicit FclOriginalGeometry(const robot::RobotModel& robot);
  ~FclOriginalGeometry();
  FclOriginalGeometry(FclOriginalGeometry&&) noexcept;
  FclOriginalGeometry& operator=(FclOriginalGeometry&&) noexcept;

  /// True when links a and b (robot.linkNames() indices) touch at the given world poses.
  bool linksCollide(const std::vector<Isometry3>& link_poses_W, int a, int b) const;
  /// True when the links of any pair in robot.selfCollisionPairs() touch at configuration q.
  bool selfCollides(const VectorX& q) const;
  /// True when link l's geometry touches the axis-aligned box [box_min, box_max].
  bool linkTouchesBox(const std::vector<Isometry3>& link_poses_W, int l, const Vec3& box_min,
                      const Vec3& box_max) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nbv::collision_reference
