#include "mesh_io.hpp"

#include "nbv/core/error.hpp"
#include "nbv/robot_meshes/robot_meshes.hpp"

namespace nbv::scene::detail {

TriangleMesh readMeshFile(const std::string& mesh_file, const std::string& scene_file,
                          const std::string& field) {
  const robot::MeshTriangles read = robot_meshes::readMeshFile(mesh_file, scene_file, field);
  TriangleMesh out;
  out.vertices_W.reserve(read.vertices.size());
  for (const Vec3& v : read.vertices) out.vertices_W.push_back(v.cast<float>());  // assimp's floats, exact
  out.triangles.reserve(read.triangles.size());
  for (const auto& t : read.triangles) out.triangles.emplace_back(t[0], t[1], t[2]);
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
