#include "mesh_io.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <filesystem>

#include "nbv/core/error.hpp"

namespace nbv::scene::detail {

TriangleMesh readMeshFile(const std::string& mesh_file, const std::string& scene_file,
                          const std::string& field) {
  if (!std::filesystem::is_regular_file(mesh_file))
    throw InputError(scene_file, field, "mesh file not found: '" + mesh_file + "'");
  Assimp::Importer importer;
  // PreTransformVertices bakes the node hierarchy (DAE, glTF) into the vertices, so every format
  // ends up as plain triangles in the file's frame.
  const aiScene* s = importer.ReadFile(
      mesh_file, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                     aiProcess_PreTransformVertices | aiProcess_SortByPType);
  if (!s || !s->mRootNode)
    throw InputError(scene_file, field,
                     "cannot read mesh '" + mesh_file + "': " + importer.GetErrorString());
  TriangleMesh out;
  for (unsigned mi = 0; mi < s->mNumMeshes; ++mi) {
    const aiMesh* m = s->mMeshes[mi];
    const int offset = static_cast<int>(out.vertices_W.size());
    for (unsigned v = 0; v < m->mNumVertices; ++v)
      out.vertices_W.emplace_back(m->mVertices[v].x, m->mVertices[v].y, m->mVertices[v].z);
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      const aiFace& face = m->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines carry no surface
      out.triangles.emplace_back(offset + static_cast<int>(face.mIndices[0]),
                                 offset + static_cast<int>(face.mIndices[1]),
                                 offset + static_cast<int>(face.mIndices[2]));
    }
  }
  if (out.triangles.empty())
    throw InputError(scene_file, field, "mesh '" + mesh_file + "' contains no triangles");
  // A NaN or infinite vertex would give the object a NaN judge box and NaN rays in the renderer:
  // the object would silently never be seen or judged.
  for (std::size_t v = 0; v < out.vertices_W.size(); ++v)
    if (!out.vertices_W[v].allFinite())
      throw InputError(scene_file, field,
                       "mesh '" + mesh_file + "' vertex " + std::to_string(v) + " is not finite (" +
                           std::to_string(out.vertices_W[v].x()) + ", " + std::to_string(out.vertices_W[v].y()) +
                           ", " + std::to_string(out.vertices_W[v].z()) + ")");
  return out;
}

}  // namespace nbv::scene::detail
