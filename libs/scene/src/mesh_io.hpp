#pragma once
// A scene's mesh object: any format nbv::robot_meshes (assimp) reads, as our TriangleMesh.

#include <string>

#include "nbv/scene/scene.hpp"

namespace nbv::scene::detail {

/// All triangles of the file with node transforms applied, in the file's own units and frame.
/// Throws InputError(scene_file, field, ...) when the file is missing, unreadable or has no
/// triangles.
TriangleMesh readMeshFile(const std::string& mesh_file, const std::string& scene_file,
                          const std::string& field);

}  // namespace nbv::scene::detail
