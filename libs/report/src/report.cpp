#include "nbv/report/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "encode.hpp"
#include "nbv/core/atomic_file.hpp"
#include "nbv/core/error.hpp"
#include "nbv/io/field_reader.hpp"
#include "nbv/exploration/records.hpp"
#include "nbv/scene/scene.hpp"
#include "report_assets.hpp"
#include "nbv/core/path_checks.hpp"

namespace nbv::report {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace detail;

namespace {

/// The scalar fields `file` has of a record's declaration in the iteration file (records.hpp), so
/// a field declared there reaches the report; lists and poses get the report's own encodings. A
/// run written before a field existed lacks it, and so does its report.
template <typename Record>
json declaredScalars(const json& file) {
  const Record declared{};
  io::FieldReader r(file, exploration::kIterationFile);
  exploration::declare(r, declared);
  json out = json::object();
  for (const auto& [key, value] : r.values().items())
    if (value.is_primitive()) out[key] = value;
  return out;
}

json readJsonFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string(), "", "cannot open (not a run directory? expected files of docs/RUN_OUTPUT.md)");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(file.string(), "", std::string("not valid JSON: ") + e.what());
  }
}

/// The field as an unsigned integer, or InputError naming it.
long long requireInt(const json& j, const std::string& key, const std::string& file, long long min_value) {
  if (!j.contains(key)) throw InputError(file, key, "missing");
  const auto& v = j.at(key);
  if (!v.is_number_integer() || v.get<long long>() < min_value)
    throw InputError(file, key, "expected an integer >= " + std::to_string(min_value) + ", got " + v.dump());
  return v.get<long long>();
}

json roundedVector(const json& v, int decimals) {
  if (!v.is_array()) return nullptr;
  json out = json::array();
  for (const auto& x : v) out.push_back(x.is_number() ? json(roundTo(x.get<double>(), decimals)) : json(nullptr));
  return out;
}

json roundedPose(const json& pose) {
  if (!pose.is_object()) return nullptr;
  return json{{"position", roundedVector(pose.value("position", json()), 4)},
              {"quaternion", roundedVector(pose.value("quaternion", json()), 5)}};
}

struct Grid {
  long long dims[3] = {0, 0, 0};
  long long min_index[3] = {0, 0, 0};
  double resolution_m = 0;
  std::size_t count = 0;
};

Grid readGrid(const json& summary, const std::string& file) {
  if (!summary.contains("grid") || !summary["grid"].is_object()) throw InputError(file, "grid", "missing (the exploration grid the voxel indices refer to)");
  const json& g = summary["grid"];
  Grid grid;
  const auto& dims = g.value("dims", json());
  const auto& mi = g.value("min_index", json());
  if (!dims.is_array() || dims.size() != 3) throw InputError(file, "grid.dims", "expected [nx, ny, nz], got " + dims.dump());
  if (!mi.is_array() || mi.size() != 3) throw InputError(file, "grid.min_index", "expected [i, j, k], got " + mi.dump());
  for (int a = 0; a < 3; ++a) {
    if (!dims[a].is_number_integer() || dims[a].get<long long>() <= 0)
      throw InputError(file, "grid.dims[" + std::to_string(a) + "]", "expected a positive integer, got " + dims[a].dump());
    if (!mi[a].is_number_integer()) throw InputError(file, "grid.min_index[" + std::to_string(a) + "]", "expected an integer, got " + mi[a].dump());
    grid.dims[a] = dims[a].get<long long>();
    grid.min_index[a] = mi[a].get<long long>();
  }
  const auto& res = g.value("resolution_m", summary.value("resolution_m", json()));
  if (!res.is_number() || !(res.get<double>() > 0)) throw InputError(file, "grid.resolution_m", "expected a positive number, got " + res.dump());
  grid.resolution_m = res.get<double>();
  // The map module's own limit (a filter volume of at most 2^31 voxels) bounds every grid a run can
  // write; checking it axis by axis keeps the product from overflowing (fuzz_report: UBSan) and a
  // claimed grid from allocating terabytes (fuzz_report: out-of-memory).
  const long long kMaxVoxels = 1LL << 31;
  for (int a = 0; a < 3; ++a)
    if (grid.dims[a] > kMaxVoxels)
      throw InputError(file, "grid.dims[" + std::to_string(a) + "]", std::to_string(grid.dims[a]) + " is over the 2^31 voxels a map can hold");
  const long long product = grid.dims[0] * grid.dims[1] > kMaxVoxels ? kMaxVoxels + 1 : grid.dims[0] * grid.dims[1] * grid.dims[2];
  if (product > kMaxVoxels)
    throw InputError(file, "grid.dims", dims.dump() + " is over the 2^31 voxels a map can hold");
  const long long count = requireInt(g, "count", file + ": grid", 1);
  if (count != product)
    throw InputError(file, "grid.count", std::to_string(count) + " is not dims[0]*dims[1]*dims[2] = " + std::to_string(product));
  grid.count = static_cast<std::size_t>(count);
  return grid;
}

std::string iterationFileName(int it) {
  char name[32];
  std::snprintf(name, sizeof(name), "iter_%03d.json", it);
  return name;
}

/// The ground-truth triangles as integers in units of 0.1 mm (compact JSON that compresses well).
json meshJson(const scene::Scene& s) {
  json meshes = json::array();
  for (const auto& m : s.meshes) {
    json pos = json::array();
    for (const auto& v : m.vertices_W)
      for (int a = 0; a < 3; ++a) pos.push_back(static_cast<long long>(std::lround(static_cast<double>(v[a]) * 1e4)));
    json idx = json::array();
    for (const auto& t : m.triangles)
      for (int a = 0; a < 3; ++a) idx.push_back(t[a]);
    meshes.push_back({{"name", m.name}, {"positions_e4", std::move(pos)}, {"indices", std::move(idx)}});
  }
  return json{{"name", s.name}, {"file", s.file}, {"triangles", s.triangleCount()}, {"meshes", std::move(meshes)}};
}

/// Maps before iteration f (f = 0..N; f = N is the final map) as diff-RLE frames relative to the
/// previous kept frame; frames not kept (stride) are null.
json encodeFrames(const std::vector<VoxelStates>& maps, int stride) {
  json frames = json::array();
  const VoxelStates* prev = nullptr;
  const int last = static_cast<int>(maps.size()) - 1;
  for (int f = 0; f <= last; ++f) {
    if (f % stride != 0 && f != last) {
      frames.push_back(nullptr);
      continue;
    }
    frames.push_back(prev ? encodeDiffRle(*prev, maps[f]) : encodeRle(maps[f]));
    prev = &maps[f];
  }
  return frames;
}

}  // namespace

ReportInfo writeReport(const std::string& run_dir, const std::string& out_html) {
  return writeReport(run_dir, out_html, ReportOptions{});
}

namespace {

/// writeReport's work; `reading` is kept at the file being read, for the error message of a JSON
/// value of the wrong type (nlohmann's value() and get() throw their own exceptions).
ReportInfo buildReport(const std::string& run_dir, const std::string& out_html, const ReportOptions& options,
                       std::string& reading) {
  const fs::path dir = fs::absolute(run_dir);
  if (!isDirectory(dir)) throw InputError(run_dir, "", "run directory not found");
  const fs::path summary_file = dir / "summary.json";
  const std::string sfile = summary_file.string();
  reading = sfile;
  json summary = readJsonFile(summary_file);
  if (!summary.is_object()) throw InputError(sfile, "", "expected a JSON object");
  const std::string format = summary.value("format", std::string());
  if (format.rfind("nbv-run/", 0) != 0)
    throw InputError(sfile, "format", "expected \"nbv-run/1\", got " + summary.value("format", json()).dump());

  ReportInfo info;
  const Grid grid = readGrid(summary, sfile);
  const long long n_claimed = summary.contains("iterations") ? requireInt(summary, "iterations", sfile, 0) : 0;

  // Maps: frame 0 before iteration 0, frame f+1 after iteration f.
  std::vector<VoxelStates> maps;
  if (summary.contains("initial_map_rle")) {
    maps.push_back(expandStates(summary["initial_map_rle"], grid.count, sfile, "initial_map_rle"));
  } else {
    maps.emplace_back(grid.count, 0);
    info.notes.push_back("summary.json has no initial_map_rle: the map before iteration 0 is shown as all unknown");
  }

  json iterations = json::array();
  for (int it = 0; it < n_claimed; ++it) {
    const fs::path file = dir / "iterations" / iterationFileName(it);
    if (!pathExists(file)) {
      info.notes.push_back("iterations/" + iterationFileName(it) + " is missing: the report shows iterations 0.." +
                           std::to_string(it - 1) + " of " + std::to_string(n_claimed));
      break;
    }
    const std::string f = file.string();
    reading = f;
    const json j = readJsonFile(file);
    if (!j.is_object()) throw InputError(f, "", "expected a JSON object");
    json out = declaredScalars<exploration::IterationRecord>(j);
    out["iteration"] = it;
    out["clusters"] = json::array();
    for (const auto& c : j.value("clusters", json::array()))
      out["clusters"].push_back({{"id", c.value("id", -1)}, {"size", c.value("size", 0)},
                                 {"centroid", roundedVector(c.value("centroid", json()), 4)},
                                 {"volume_m3", c.value("volume_m3", json())}});
    if (j.contains("cluster_labels_rle")) {
      // Validated here so the browser can trust the length; the run's own RLE is compact already.
      walkRle(j["cluster_labels_rle"], grid.count, -1, 1 << 30, f, "cluster_labels_rle", [](int, std::size_t) {});
      out["labels_rle"] = j["cluster_labels_rle"];
    } else {
      out["labels_rle"] = nullptr;
    }
    out["candidates"] = json::array();
    const json& cands = j.value("candidates", json::array());
    for (const auto& c : cands) {
      json candidate = declaredScalars<exploration::CandidateRecord>(c);
      candidate["position"] = roundedVector(c.value("position", json()), 4);
      candidate["quaternion"] = roundedVector(c.value("quaternion", json()), 5);
      out["candidates"].push_back(std::move(candidate));
    }
    const json chosen = j.value("chosen", json());
    if (!chosen.is_null() && (!chosen.is_number_integer() || chosen.get<long long>() < 0 ||
                              chosen.get<long long>() >= static_cast<long long>(cands.size())))
      throw InputError(f, "chosen", "index " + chosen.dump() + " outside the " + std::to_string(cands.size()) + " candidates");
    out["chosen"] = chosen;
    out["expected_d"] = deltaEncodeIndices(j.value("expected_voxels", json::array()), grid.count, f, "expected_voxels");
    out["realized_d"] = deltaEncodeIndices(j.value("realized_voxels", json::array()), grid.count, f, "realized_voxels");
    json path = json::array();
    for (const auto& p : j.value("camera_path", json::array())) path.push_back(roundedVector(p, 4));
    out["camera_path"] = std::move(path);
    json sensing = json::array();
    for (const auto& p : j.value("sensing_poses", json::array())) sensing.push_back(roundedPose(p));
    out["sensing_poses"] = std::move(sensing);
    if (j.contains("map_after_rle")) {
      maps.push_back(expandStates(j["map_after_rle"], grid.count, f, "map_after_rle"));
    } else {
      maps.push_back(maps.back());
      info.notes.push_back(f + " has no map_after_rle: the map is shown unchanged after iteration " + std::to_string(it));
    }
    iterations.push_back(std::move(out));
  }
  info.iterations = static_cast<int>(iterations.size());

  // Keep the maps within budget: every map, else every 2nd, 4th, ... (the final map always).
  int stride = 1;
  json frames = encodeFrames(maps, stride);
  while (gzip(frames.dump()).size() > options.max_map_bytes && stride < static_cast<int>(maps.size())) {
    stride *= 2;
    frames = encodeFrames(maps, stride);
  }

  // The ground-truth mesh: scene_file (relative paths against the run directory), else the name.
  json mesh = nullptr;
  if (options.include_mesh) {
    std::string scene_ref = summary.value("scene_file", std::string());
    if (!scene_ref.empty() && fs::path(scene_ref).is_relative()) scene_ref = (dir / scene_ref).string();
    if (scene_ref.empty()) scene_ref = summary.value("scene", std::string());
    if (scene_ref.empty()) {
      info.notes.push_back("summary.json names no scene_file: the ground-truth mesh is omitted");
    } else {
      try {
        mesh = meshJson(scene::loadScene(scene_ref));
        info.mesh_included = true;
      } catch (const std::exception& e) {
        info.notes.push_back(std::string("ground-truth mesh omitted: cannot load the scene: ") + e.what());
      }
    }
  }

  json data;
  data["format"] = "nbv-report/1";
  data["run_dir"] = dir.string();
  json summary_out = summary;
  summary_out.erase("initial_map_rle");
  data["summary"] = std::move(summary_out);
  data["grid"] = {{"resolution_m", grid.resolution_m},
                  {"min_index", {grid.min_index[0], grid.min_index[1], grid.min_index[2]}},
                  {"dims", {grid.dims[0], grid.dims[1], grid.dims[2]}},
                  {"count", grid.count}};
  data["frames"] = std::move(frames);
  data["iterations"] = std::move(iterations);
  data["mesh"] = std::move(mesh);

  // The whole file within max_html_bytes: thin the maps further, then leave out the cluster
  // labels (the viewer colours unknown voxels by state without them). The notes saying so are
  // part of what is measured.
  const std::string title = "nbv report: " + summary.value("scene", std::string("run")) + " (seed " +
                            (summary.contains("seed") ? summary["seed"].dump() : std::string("?")) + ")";
  // The template with its two placeholders replaced by the title and the base64 of the data.
  const std::size_t fixed_bytes = reportTemplate().size() - std::strlen("@@NBV_TITLE@@") - std::strlen("@@NBV_DATA@@") +
                                  htmlEscape(title).size();
  const auto htmlBytes = [&](std::size_t packed_bytes) { return fixed_bytes + 4 * ((packed_bytes + 2) / 3); };
  const std::vector<std::string> notes_before = info.notes;
  bool labels_dropped = false;
  const auto pack = [&] {
    info.notes = notes_before;
    if (stride > 1)
      info.notes.push_back("voxel maps reduced to every " + std::to_string(stride) +
                           "th iteration (and the final map) to keep the file small; other iterations show the nearest earlier map");
    if (labels_dropped)
      info.notes.push_back("cluster labels left out to keep the file small: unknown voxels are coloured by state only");
    data["map_stride"] = stride;
    data["notes"] = info.notes;
    return gzip(data.dump());
  };
  std::string packed = pack();
  while (htmlBytes(packed.size()) > options.max_html_bytes) {
    if (stride < static_cast<int>(maps.size())) {
      stride *= 2;
      data["frames"] = encodeFrames(maps, stride);
    } else if (!labels_dropped) {
      labels_dropped = true;
      for (auto& it : data["iterations"]) it["labels_rle"] = nullptr;
    } else {
      break;
    }
    packed = pack();
  }
  info.map_stride = stride;
  if (htmlBytes(packed.size()) > options.max_html_bytes) {
    info.notes.push_back("the report is larger than its " + std::to_string(options.max_html_bytes / (1024 * 1024)) +
                         " MB budget even with the maps and labels reduced");
    data["notes"] = info.notes;
    packed = gzip(data.dump());
  }
  info.data_bytes = packed.size();

  const std::string html = fillTemplate(reportTemplate(), title, packed);
  const fs::path out = out_html.empty() ? dir / "report.html" : fs::absolute(out_html);
  writeFileAtomically(out.string(), html);  // a browser never opens a half-written page
  info.html_file = out.string();
  info.html_bytes = html.size();
  return info;
}

}  // namespace

ReportInfo writeReport(const std::string& run_dir, const std::string& out_html, const ReportOptions& options) {
  std::string reading = run_dir;
  try {
    return buildReport(run_dir, out_html, options, reading);
  } catch (const json::exception& e) {
    // e.g. "format": 1 or a cluster that is not an object (fuzz_report: uncaught type_error).
    throw InputError(reading, "", std::string("a value has the wrong JSON type: ") + e.what());
  }
}

}  // namespace nbv::report
