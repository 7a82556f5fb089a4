#include "record_json.hpp"

#include <algorithm>

namespace nbv::io::detail {
using nlohmann::json;

json JsonWriter::encode(const std::vector<map::VoxelIndex>& voxels) const {
  std::vector<std::size_t> idx;
  idx.reserve(voxels.size());
  for (const auto& v : voxels)
    if (grid_ && grid_->contains(v)) idx.push_back(grid_->linear(v));
  std::sort(idx.begin(), idx.end());
  return idx;
}

json JsonWriter::encode(const std::vector<map::Cluster>& clusters) const {
  json a = json::array();
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    const auto& cl = clusters[c];
    a.push_back({{"id", c}, {"size", cl.size()}, {"centroid", vec(cl.centroid_W)}, {"volume_m3", cl.volume_m3}});
  }
  return a;
}

json JsonWriter::encode(const scoring::VisibilityWeights::MissMap& misses) const {
  // Sorted by voxel so that the same state always gives the same file.
  std::map<std::uint32_t, json> sorted;
  for (const auto& [voxel, dirs] : misses) {
    json d = json::array();
    for (const Vec3f& v : dirs) d.push_back({v.x(), v.y(), v.z()});
    sorted[voxel] = d;
  }
  json a = json::array();
  for (const auto& [voxel, d] : sorted) a.push_back({{"voxel", voxel}, {"directions", d}});
  return a;
}

void JsonReader::decode(const char* key, const json& j, Vec3& v) const {
  std::vector<double> xyz;
  decode(key, j, xyz);
  if (xyz.size() != 3) throw InputError(file_, key, "expected [x, y, z]");
  v = Vec3(xyz[0], xyz[1], xyz[2]);
}

void JsonReader::decode(const char* key, const json& j, std::vector<VectorX>& v) const {
  std::vector<std::vector<double>> rows;
  decode(key, j, rows);
  v.clear();
  for (const auto& q : rows) v.push_back(Eigen::Map<const VectorX>(q.data(), static_cast<Eigen::Index>(q.size())));
}

void JsonReader::decode(const char* key, const json& j, std::vector<std::pair<std::size_t, std::size_t>>& v) const {
  std::vector<std::vector<std::size_t>> pairs;
  decode(key, j, pairs);
  v.clear();
  for (const auto& p : pairs) {
    if (p.size() != 2) throw InputError(file_, key, "expected [expected, realised]");
    v.emplace_back(p[0], p[1]);
  }
}

void JsonReader::decode(const char* key, const json& j, scoring::VisibilityWeights::MissMap& v) const {
  v.clear();
  if (!j.is_array()) throw InputError(file_, key, "malformed: expected an array");
  for (const json& m : j) {
    if (!m.is_object()) throw InputError(file_, key, "malformed: expected {voxel, directions}");
    JsonReader entry(m, sink_, file_);
    std::uint32_t voxel = 0;
    std::vector<std::vector<float>> dirs;
    entry("voxel", voxel, sink_, "");
    entry("directions", dirs, sink_, "");
    auto& out = v[voxel];
    for (const auto& d : dirs) {
      if (d.size() != 3) throw InputError(file_, "misses.directions", "expected [x, y, z]");
      out.emplace_back(d[0], d[1], d[2]);
    }
  }
}

const std::vector<std::string>& iterationRowKeys() {
  static const std::vector<std::string> keys = [] {
    KeyLister k(exploration::kIterationRow);
    exploration::declare(k, exploration::IterationRecord{});
    return k.keys;
  }();
  return keys;
}

}  // namespace nbv::io::detail
