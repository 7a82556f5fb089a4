#include "nbv/robot_meshes/robot_meshes.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <filesystem>

#include "nbv/core/error.hpp"
#include "nbv/core/path_checks.hpp"

namespace nbv::robot_meshes {

robot::MeshTriangles readMeshFile(const std::string& mesh_file, const std::string& owner_file,
                                  const std::string& field) {
  if (!isRegularFile(mesh_file))
    throw InputError(owner_file, field, "mesh file not found: '" + mesh_file + "'");
  Assimp::Importer importer;
  // PreTransformVertices bakes the node hierarchy (DAE, glTF) into the vertices, so every format
  // ends up as plain triangles in the file's frame.
  const aiScene* s = importer.ReadFile(mesh_file, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                                      aiProcess_PreTransformVertices | aiProcess_SortByPType);
  if (!s || !s->mRootNode)
    throw InputError(owner_file, field, "cannot read mesh '" + mesh_file + "': " + importer.GetErrorString());
  robot::MeshTriangles out;
  for (unsigned mi = 0; mi < s->mNumMeshes; ++mi) {
    const aiMesh* m = s->mMeshes[mi];
    const int offset = static_cast<int>(out.vertices.size());
    for (unsigned v = 0; v < m->mNumVertices; ++v)
      out.vertices.emplace_back(m->mVertices[v].x, m->mVertices[v].y, m->mVertices[v].z);
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      const aiFace& face = m->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines carry no surface
      out.triangles.push_back({offset + static_cast<int>(face.mIndices[0]), offset + static_cast<int>(face.mIndices[1]),
                               offset + static_cast<int>(face.mIndices[2])});
    }
  }
  return out;
}

void install() { robot::setMeshLoader(&readMeshFile); }

}  // namespace nbv::robot_meshes
