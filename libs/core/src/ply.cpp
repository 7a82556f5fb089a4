#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

#include "nbv/core/error.hpp"
#include "nbv/core/point_cloud.hpp"

namespace nbv {

void writePlyPoints(const std::string& path, const std::vector<Vec3f>& points) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError(path, "", "cannot open for writing");
  out << "ply\nformat binary_little_endian 1.0\nelement vertex " << points.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  static_assert(sizeof(Vec3f) == 3 * sizeof(float), "Vec3f must be packed");
  out.write(reinterpret_cast<const char*>(points.data()),
            static_cast<std::streamsize>(points.size() * sizeof(Vec3f)));
  if (!out) throw InputError(path, "", "write failed");
}

std::vector<Vec3f> readPlyPoints(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open for reading");
  std::string line;
  std::getline(in, line);
  if (line != "ply") throw InputError(path, "header", "not a PLY file (first line '" + line + "')");
  bool binary = false;
  std::size_t count = 0;
  int properties = 0;
  bool in_vertex = false;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "format") {
      std::string f;
      ls >> f;
      if (f == "binary_little_endian") binary = true;
      else if (f != "ascii") throw InputError(path, "format", "unsupported PLY format '" + f + "'");
    } else if (word == "element") {
      std::string name;
      ls >> name;
      in_vertex = name == "vertex";
      if (in_vertex) ls >> count;
    } else if (word == "property" && in_vertex) {
      std::string type;
      ls >> type;
      if (type != "float" && type != "float32")
        throw InputError(path, "property", "only float vertex properties are supported");
      ++properties;
    } else if (word == "end_header") {
      break;
    }
  }
  if (properties < 3) throw InputError(path, "header", "vertex needs float x, y, z");
  if (count > (1u << 30)) throw InputError(path, "element vertex", "absurd vertex count");
  // The count is checked against the bytes that follow before anything is allocated: a short file
  // claiming a billion vertices must not cost gigabytes (fuzz_ply: out-of-memory). An ASCII
  // value takes at least one digit and one separator.
  if (count > 0) {
    const std::streamoff header_end = in ? static_cast<std::streamoff>(in.tellg()) : -1;
    std::streamoff remaining = 0;
    if (header_end >= 0) {
      in.seekg(0, std::ios::end);
      remaining = static_cast<std::streamoff>(in.tellg()) - header_end;
      in.seekg(header_end);
    }
    const std::size_t values = count * static_cast<std::size_t>(properties);
    const std::size_t needed = binary ? values * 4 : values * 2 - 1;
    if (static_cast<std::size_t>(remaining) < needed)
      throw InputError(path, "element vertex", std::to_string(count) + " vertices need at least " +
                                                   std::to_string(needed) + " bytes, the file has " +
                                                   std::to_string(remaining) + " after the header");
  }
  std::vector<Vec3f> points(count);
  std::vector<float> row(static_cast<std::size_t>(properties));
  for (std::size_t i = 0; i < count; ++i) {
    if (binary) {
      in.read(reinterpret_cast<char*>(row.data()), static_cast<std::streamsize>(row.size() * 4));
    } else {
      for (auto& v : row) in >> v;
    }
    if (!in) throw InputError(path, "vertex " + std::to_string(i), "file ends early");
    points[i] = Vec3f(row[0], row[1], row[2]);
  }
  return points;
}

}  // namespace nbv
