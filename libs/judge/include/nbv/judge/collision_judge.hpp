#pragma once
// Ground-truth collision check of arm states against the scene's true triangle meshes. Used only
// by the simulator and the tests, beside the exploration loop (which never sees the scene; see
// DESIGN.md). FCL stays in the .cpp.

#include <memory>
#include <optional>
#include <string>

#include "nbv/core/types.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/scene/scene.hpp"

namespace nbv::judge {

/// Checks arm states against the TRUE scene meshes (not the map) with FCL: one BVHModel<OBBRSS>
/// per scene mesh vs the robot's collision shapes (sphere, capsule, box), padded by padding_m
/// (robot::CollisionShape::padded; none by default). A link whose URDF gives a mesh is judged by
/// that mesh (robot.collisionMeshes(), a BVH), not by the capsule cover the planner uses; with a
/// padding > 0 by its padded cover, a superset, as a mesh cannot be grown exactly. Meshes are surfaces: a shape
/// lying entirely inside a closed mesh without touching a triangle is not reported (a real arm
/// cannot get there without crossing the surface, which every interpolated state is checked for).
/// Only robot.movingShapes() are tested: shapes whose placed geometry does not depend on the joints
/// (the base, a shoulder capsule coaxial with joint 1) are skipped, as in the planner's checker.
/// Thread safety: const members may be called concurrently. The robot must outlive it.
class CollisionJudge {
 public:
  CollisionJudge(const scene::Scene& scene, const robot::RobotModel& robot, double padding_m = 0.0);
  ~CollisionJudge();
  CollisionJudge(CollisionJudge&&) noexcept;
  CollisionJudge& operator=(CollisionJudge&&) noexcept;

  /// True when any moving link's shape touches a scene triangle at joint vector q (size dof()).
  bool collides(const VectorX& q) const;
  /// The first colliding link, nullopt when none.
  std::optional<std::string> collidingLink(const VectorX& q) const;
  /// The first colliding link and the name of the mesh it touches.
  std::optional<std::pair<std::string, std::string>> firstContact(const VectorX& q) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nbv::judge
