#pragma once
// URDF -> KDL chain conversion (the kdl_parser treeFromUrdfModel logic, restricted to the single
// chain base..tip) plus joint limits, <collision> primitives and meshes (covered by capsules, mesh_cover.hpp). Private to nbv_robot.

#include <kdl/chain.hpp>
#include <string>
#include <vector>

#include "nbv/core/types.hpp"
#include "nbv/robot/robot_model.hpp"

namespace nbv::robot::detail {

struct UrdfChain {
  KDL::Chain chain;                         ///< segments base..tip; segment i is named after its child link
  std::vector<std::string> joint_names;     ///< movable joints in chain order
  VectorX lower, upper;                     ///< limits per movable joint
  /// URDF <limit velocity> per movable joint (rad/s or m/s); +infinity where the URDF gives none
  /// (continuous joints without <limit>, or velocity 0, urdfdom's value for "not given").
  VectorX max_velocity;
  std::vector<bool> revolute;               ///< movable joint i is revolute/continuous (2*pi periodic)
  std::vector<CollisionShape> shapes;       ///< collision primitives and mesh covers of base_link and every chain link
  std::vector<CollisionMesh> meshes;        ///< the <mesh> collision geometry (CollisionShape::mesh)
};

/// InputError naming the file and the offending link/joint on any problem.
UrdfChain parseUrdfChain(const std::string& urdf_file, const std::string& base_link,
                         const std::string& tip_link);

/// The pose of `child_link` in `parent_link` when only fixed joints lie between them (a camera
/// frame the URDF mounts on the flange). InputError naming the file, `field` and the links when
/// either link is missing, the child is not below the parent, or a joint between them moves.
Isometry3 fixedTransformBelow(const std::string& urdf_file, const std::string& parent_link,
                              const std::string& child_link, const std::string& field);

}  // namespace nbv::robot::detail
