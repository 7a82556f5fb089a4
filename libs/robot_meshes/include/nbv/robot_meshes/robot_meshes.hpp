#pragma once
// The one seam to assimp: any mesh format it knows, as plain triangles. install() makes it the
// robot model's URDF mesh loader (nbv/robot/mesh_loader.hpp); the scene reads its mesh objects
// with readMeshFile.

#include <string>

#include "nbv/robot/mesh_loader.hpp"

namespace nbv::robot_meshes {

/// All triangles of the file with node transforms applied, in the file's own units and frame
/// (points and lines are skipped). Throws InputError(owner_file, field, ...) naming the mesh when
/// the file is missing or assimp cannot read it; the caller checks what it needs of the triangles.
robot::MeshTriangles readMeshFile(const std::string& mesh_file, const std::string& owner_file,
                                  const std::string& field);

/// Registers readMeshFile as the robot model's mesh loader (robot::setMeshLoader). Call it once
/// before building a RobotModel from a URDF with mesh collision geometry; calling it again is harmless.
void install();

}  // namespace nbv::robot_meshes
