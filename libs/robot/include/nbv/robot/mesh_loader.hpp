#pragma once
// The seam through which the robot model reads URDF <collision><mesh> files. The engine reads no
// mesh format itself: that would make assimp a dependency of every engine user, including a front
// end whose arm has primitive collision shapes only. A front end that accepts mesh URDFs links
// nbv::robot_meshes (find_package(nbv COMPONENTS robot_meshes)) and calls
// nbv::robot_meshes::install() before it builds a RobotModel; the simulation does so in SimWorld.

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "nbv/core/types.hpp"

namespace nbv::robot {

/// A mesh file's triangles, node transforms applied, in the file's own frame and units.
struct MeshTriangles {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;  ///< indices into vertices
};

/// Reads `mesh_file`; throws InputError(owner_file, field, ...) naming the mesh when it cannot.
/// The robot model itself checks what it needs of the result (finite vertices, a triangle).
using MeshLoader =
    std::function<MeshTriangles(const std::string& mesh_file, const std::string& owner_file, const std::string& field)>;

/// Makes `loader` the reader of every later RobotModel's mesh files (an empty function removes
/// it); thread-safe. Without a loader, a URDF with a <collision><mesh> is an InputError naming the
/// URDF, the link and the mesh file. Meshes already read stay cached per process (by file, size,
/// time and scale), whichever loader read them.
void setMeshLoader(MeshLoader loader);

/// Whether a loader is registered.
bool hasMeshLoader();

}  // namespace nbv::robot
