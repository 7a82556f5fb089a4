#include "record_json.hpp"

#include <algorithm>
#include <fstream>
#include <functional>

#include "nbv/io/run_writer.hpp"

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

void JsonReader::decode(const char* key, const json& j, std::vector<Vec3>& v) const {
  if (!j.is_array()) throw InputError(file_, key, "expected a list of [x, y, z]");
  v.assign(j.size(), Vec3::Zero());
  for (std::size_t i = 0; i < j.size(); ++i) decode(key, j[i], v[i]);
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

void JsonReader::decode(const char* key, const json& j, std::vector<exploration::PlacedView>& v) const {
  if (!j.is_array()) throw InputError(file_, key, "malformed: expected a list of {iteration, position, quaternion}");
  v.assign(j.size(), exploration::PlacedView{});
  for (std::size_t i = 0; i < j.size(); ++i) {
    JsonReader entry(j[i], sink_, file_ + ": " + key + "[" + std::to_string(i) + "]");
    exploration::declare(entry, v[i]);
  }
}

const std::vector<std::string>& iterationRowKeys() {
  static const std::vector<std::string> keys = [] {
    KeyLister k(exploration::kIterationRow);
    const exploration::IterationRecord r;
    exploration::declare(k, r);
    return k.keys;
  }();
  return keys;
}

}  // namespace nbv::io::detail

namespace nbv::io {
namespace {

std::string table(const std::vector<detail::DocLister::Row>& rows, unsigned sink, const char* header,
                  const std::function<std::string(unsigned)>& extra = {}) {
  std::string out = std::string("| ") + header + (extra ? " | written | what |\n|---|---|---|\n" : " | what |\n|---|---|\n");
  for (const auto& r : rows) {
    if (!(r.sinks & sink)) continue;
    out += "| `" + r.key + "` | " + (extra ? extra(r.sinks) + " | " : "") + r.doc + " |\n";
  }
  return out;
}

std::string keyList(const std::vector<detail::DocLister::Row>& rows, unsigned sink) {
  std::string keys;
  for (const auto& r : rows)
    if (r.sinks & sink) keys += (keys.empty() ? "`" : ", `") + r.key + "`";
  return keys;
}

template <typename S>
std::vector<detail::DocLister::Row> docRows(const S& s) {
  detail::DocLister d;
  using exploration::declare;
  declare(d, s);
  return d.rows;
}

}  // namespace

std::string recordFieldReference() {
  using namespace exploration;
  const IterationRecord record_example;
  const CandidateRecord candidate_example;
  const RunSummary summary_example;
  const LoopState loop_example;
  const WriterTotals writer_example;
  const ChooserRecord chooser_example;
  const auto chooser = docRows(chooser_example);
  const auto record = docRows(record_example), candidate = docRows(candidate_example),
             summary = docRows(summary_example), loop = docRows(loop_example), writer = docRows(writer_example);
  return "### iterations.csv columns and summary.json per_iteration rows (IterationRecord), in order\n\n" +
         table(record, kIterationRow, "column") + "\n### iterations/iter_NNN.json (IterationRecord)\n\n" +
         table(record, kIterationFile, "key") +
         "| `cluster_labels_rle` | per exploration voxel: cluster id, or -1 (not unknown / no cluster) |\n"
         "| `map_after_rle` | exploration grid states after this iteration |\n"
         "\n### iter_NNN.json candidates (CandidateRecord)\n\n" +
         table(candidate, kIterationFile, "key") + "\n### summary.json totals (RunSummary)\n\n" +
         table(summary, kSummary | kSummaryEnd, "key",
               [](unsigned sinks) { return std::string(sinks & kSummary ? "after every iteration" : "at the end"); }) +
         "\n### summary.json, the run writer's own figures (io::WriterTotals)\n\n" + table(writer, kSummary, "key") +
         "\n### summary.json chooser (ChooserRecord): runs whose views a person chose (`nbv human`)\n\n" +
         table(chooser, kSummary, "key") +
         "\n### checkpoint/state.json loop (LoopState)\n\n" +
         table(loop, kLoopCheckpoint, "key", [](unsigned sinks) {
           return std::string(sinks & kCheckpointBinary ? "binary files (a section each)" : "state.json");
         }) +
         "\n`loop.summary` holds these RunSummary fields: " + keyList(summary, kLoopCheckpoint) +
         "; `writer` the writer's totals: " + keyList(summary, kWriterCheckpoint) + ", its own (WriterTotals): " +
         keyList(writer, kWriterState) + ", and `summary`, summary.json as written so far.\n";
}

exploration::ChooserRecord readChooser(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file, "", "cannot be read");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file, "", std::string("is not JSON: ") + e.what());
  }
  if (!j.is_object()) throw InputError(file, "", "must hold a JSON object");
  exploration::ChooserRecord c;
  detail::JsonReader r(j, exploration::kSummary, file);
  exploration::declare(r, c);
  return c;
}

}  // namespace nbv::io
