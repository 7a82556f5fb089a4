#pragma once
// URDF collision meshes: read through the registered MeshLoader (mesh_loader.hpp) and covered by
// capsules the engine's exact tests handle.
// Private to nbv_robot.

#include <array>
#include <string>
#include <vector>

#include "nbv/core/types.hpp"
#include "nbv/robot/robot_model.hpp"

namespace nbv::robot::detail {

/// Most capsules one mesh's cover may use: each costs one more shape test per state, and the
/// planner's check time is what the cover must keep close to the primitives'.
constexpr int kMaxCoverCapsules = 3;

/// A mesh file's triangles (the registered loader's, node transforms baked in) scaled by `scale`, and their capsule
/// cover (coverCapsules), in the file's frame. Read and covered once per (file, size, mtime, scale)
/// in a process: every RobotModel built from the same URDF shares the result.
struct CoveredMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
  std::vector<CollisionShape> cover;  ///< capsules; T_L_S in the mesh file's frame
};
/// InputError naming `urdf_file` and `field` when the file is missing, unreadable, has no
/// triangles or a non-finite vertex.
const CoveredMesh& readCoveredMesh(const std::string& mesh_file, const Vec3& scale, const std::string& urdf_file,
                                   const std::string& field);

/// At most kMaxCoverCapsules capsules whose union contains every triangle: triangles are split
/// into groups (slabs along a principal axis), each group gets the capsule along its own principal
/// axis that contains all its vertices, so, capsules being convex, each whole triangle. More
/// capsules only when they shrink the total volume by at least a fifth.
std::vector<CollisionShape> coverCapsules(const std::vector<Vec3>& vertices,
                                          const std::vector<std::array<int, 3>>& triangles);

}  // namespace nbv::robot::detail
