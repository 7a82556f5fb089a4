#include "nbv/io/run_writer.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include <spdlog/spdlog.h>

#include "record_json.hpp"
#include "nbv/core/atomic_file.hpp"
#include "nbv/core/error.hpp"

namespace nbv::io {
namespace fs = std::filesystem;
using nlohmann::json;

std::vector<std::int64_t> runLengthEncode(const std::vector<std::int64_t>& values) {
  std::vector<std::int64_t> out;
  for (std::size_t i = 0; i < values.size();) {
    std::size_t j = i;
    while (j < values.size() && values[j] == values[i]) ++j;
    out.push_back(values[i]);
    out.push_back(static_cast<std::int64_t>(j - i));
    i = j;
  }
  return out;
}

std::vector<std::int64_t> runLengthDecode(const std::vector<std::int64_t>& rle) {
  if (rle.size() % 2) throw InputError("run-length array has an odd number of entries");
  std::vector<std::int64_t> out;
  for (std::size_t i = 0; i < rle.size(); i += 2) {
    if (rle[i + 1] < 0) throw InputError("run-length array has a negative count");
    out.insert(out.end(), static_cast<std::size_t>(rle[i + 1]), rle[i]);
  }
  return out;
}

void writeJsonFile(const std::string& path, const json& j) {
  // A string that is not UTF-8 (a message quoting a user's path) is written with U+FFFD in place
  // of its bad bytes rather than losing the whole file.
  writeFileAtomically(path, j.dump(1, ' ', false, json::error_handler_t::replace) + "\n");
}

namespace {

using detail::pose;
using detail::vec;
json box(const Aabb& b) { return {{"min", vec(b.min)}, {"max", vec(b.max)}}; }

json statesRle(const map::OccupancyMap& map) {
  const auto& s = map.explorationStates();
  std::vector<std::int64_t> v(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) v[i] = static_cast<std::int64_t>(s[i]);
  return runLengthEncode(v);
}

// Each voxel of the exploration grid labelled with the index of its cluster (-1: none).
json clusterLabelsRle(const map::VoxelGrid& grid, const std::vector<map::Cluster>& clusters) {
  std::vector<std::int64_t> labels(grid.count(), -1);
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (const auto& v : clusters[c].voxels)
      if (grid.contains(v)) labels[grid.linear(v)] = static_cast<std::int64_t>(c);
  return runLengthEncode(labels);
}


std::vector<std::size_t> sortedLinear(const map::VoxelGrid& grid, const std::vector<map::VoxelIndex>& voxels) {
  std::vector<std::size_t> idx;
  idx.reserve(voxels.size());
  for (const auto& v : voxels)
    if (grid.contains(v)) idx.push_back(grid.linear(v));
  std::sort(idx.begin(), idx.end());
  idx.erase(std::unique(idx.begin(), idx.end()), idx.end());
  return idx;
}

}  // namespace

PredictionStats predictionStats(const map::VoxelGrid& grid, const std::vector<map::VoxelIndex>& expected,
                                const std::vector<map::VoxelIndex>& realized) {
  const auto e = sortedLinear(grid, expected), r = sortedLinear(grid, realized);
  PredictionStats p;
  p.expected = e.size();
  p.realized = r.size();
  for (std::size_t a = 0, b = 0; a < e.size() && b < r.size();) {
    if (e[a] < r[b]) {
      ++a;
    } else if (r[b] < e[a]) {
      ++b;
    } else {
      ++p.hits, ++a, ++b;
    }
  }
  return p;
}

RunWriter::RunWriter(std::string out_dir, RunMetadata meta, RunJudges judges)
    : out_dir_(std::move(out_dir)), meta_(std::move(meta)), judges_(std::move(judges)) {
  std::error_code ec;
  fs::create_directories(fs::path(out_dir_) / "iterations", ec);
  if (ec) throw IoError(out_dir_, "cannot create the run directory", ec.value());
  summary_ = {{"format", "nbv-run/1"},       {"status", "running"},        {"error", nullptr},
              {"scene", meta_.scene},        {"scene_file", meta_.scene_file}, {"seed", meta_.seed},
              {"config", meta_.config},      {"iterations", 0},            {"views", 0},
              {"stop_reason", "none"},       {"final_best_score", nullptr},
              {"collisions", 0},             {"planning_failures", 0},     {"per_iteration", json::array()}};
  if (meta_.config.contains("stop")) summary_["threshold"] = meta_.config["stop"]["score_threshold"];
  if (meta_.config.contains("map")) summary_["resolution_m"] = meta_.config["map"]["resolution_m"];
  if (!meta_.world_digest.empty()) summary_["world_sha256"] = meta_.world_digest;
  writeTotals();
  if (!meta_.config_yaml.empty()) writeFileAtomically((fs::path(out_dir_) / "config.yaml").string(), meta_.config_yaml);
  writeSummary();
}

json RunWriter::state() const {
  json j = {{"summary", summary_}};
  detail::JsonWriter totals(j, exploration::kWriterCheckpoint);
  exploration::declare(totals, std::as_const(totals_));
  detail::JsonWriter own(j, kWriterState);
  declare(own, std::as_const(own_));
  return j;
}

RunWriter::RunWriter(std::string out_dir, RunMetadata meta, RunJudges judges, const json& st)
    : out_dir_(std::move(out_dir)), meta_(std::move(meta)), judges_(std::move(judges)) {
  try {
    summary_ = st.at("summary");
    const std::string where = out_dir_ + ": checkpoint/state.json writer";
    detail::JsonReader totals(st, exploration::kWriterCheckpoint, where);
    exploration::declare(totals, totals_);
    detail::JsonReader own(st, kWriterState, where);
    declare(own, own_);
    for (const json& row : summary_.at("per_iteration")) rows_.push_back(row);
  } catch (const json::exception& e) {
    throw InputError(out_dir_, "checkpoint/state.json writer", std::string("not a run writer state: ") + e.what());
  }
  // Iteration files of records after the checkpoint (a crash after they were written) go.
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(out_dir_) / "iterations", ec)) {
    int n = -1;
    if (std::sscanf(e.path().filename().string().c_str(), "iter_%d.json", &n) == 1 && n >= static_cast<int>(rows_.size()))
      fs::remove(e.path(), ec);
  }
  summary_["status"] = "running";
  summary_["stop_reason"] = "none";
  summary_["error"] = nullptr;
  writeSummary();
  writeCsv();
  writePoses();
}

void RunWriter::onStart(const map::OccupancyMap& map, const Isometry3& T_W_C) {
  const auto& g = map.explorationGrid();
  summary_["resolution_m"] = map.resolution();
  summary_["exploration_volume"] = box(map.explorationVolume());
  // Measured on the grid's box, so that it equals known + unknown (the declared box may cut voxels).
  summary_["exploration_volume_m3"] = map.explorationGridBox().volume();
  summary_["exploration_grid_box"] = box(map.explorationGridBox());
  // Info, not warn: with the voxel-centre rule a face on a voxel centre (most boxes) snaps too.
  if (const std::string w = map.gridSnapWarning(); !w.empty()) spdlog::info("{}", w);
  summary_["filter_volume"] = box(map.filterVolume());
  summary_["grid"] = {{"resolution_m", g.resolution_m},
                      {"min_index", {g.min_index.x(), g.min_index.y(), g.min_index.z()}},
                      {"dims", {g.dims.x(), g.dims.y(), g.dims.z()}},
                      {"count", g.count()}};
  summary_["initial_map_rle"] = statesRle(map);
  summary_["start_camera_pose"] = pose(T_W_C);
  summary_["observable_voxels"] = judges_.observable_voxels;
  const auto st = map.stats();
  summary_["known_fraction"] = st.knownFraction();
  if (judges_.observable_known_fraction) {
    own_.start_observable_known_fraction = own_.observable_known_fraction = judges_.observable_known_fraction(map);
    updateViewsTo(*own_.start_observable_known_fraction, 0);
  }
  writeTotals();
  writeSummary();
}

void RunWriter::updateViewsTo(double observable_known_fraction, int views) {
  for (int l = 0; l < 3; ++l)
    if (!own_.views_to[l] && observable_known_fraction >= kViewsToLevels[l]) own_.views_to[l] = views;
}

void RunWriter::writeTotals() {
  detail::JsonWriter w(summary_, exploration::kWriterCheckpoint);
  exploration::declare(w, std::as_const(totals_));
  detail::JsonWriter own(summary_, exploration::kSummary);
  declare(own, std::as_const(own_));
}

void RunWriter::onIteration(const exploration::IterationRecord& rec, const map::OccupancyMap& map) {
  writeIterationFile(rec, map);
  if (rec.chosen && rec.visited) appendPose(rec);
  json row;
  detail::JsonWriter w(row, exploration::kIterationRow);
  const exploration::IterationJudgement judgement = judge(rec, map);
  exploration::declare(w, rec, judgement);
  rows_.push_back(row);
  summary_["per_iteration"].push_back(row);
  // The loop's totals; the writer sums only what it judges (prediction, views_to).
  totals_ = rec.totals;
  detail::JsonWriter totals(summary_, exploration::kSummary);
  exploration::declare(totals, std::as_const(totals_));
  summary_["known_fraction"] = row["known_fraction"];
  own_.observable_known_fraction = judgement.observable_known_fraction;
  if (judges_.collisions) own_.collisions = judges_.collisions();
  writeTotals();
  writeSummary();
  writeCsv();
}

void RunWriter::writeIterationFile(const exploration::IterationRecord& rec, const map::OccupancyMap& map) const {
  const auto& grid = map.explorationGrid();
  json it;
  detail::JsonWriter w(it, exploration::kIterationFile, &grid);
  exploration::declare(w, rec);
  it["cluster_labels_rle"] = clusterLabelsRle(grid, rec.clusters);
  it["map_after_rle"] = statesRle(map);
  char name[64];
  std::snprintf(name, sizeof(name), "iter_%03d.json", rec.iteration);
  writeJsonFile((fs::path(out_dir_) / "iterations" / name).string(), it);
}

void RunWriter::appendPose(const exploration::IterationRecord& rec) {
  // poses.csv: the visited views (Table 1's poses), one row each, header on the first: the
  // camera pose the arm reached (the last sensing frame, at the path's end) and its joints,
  // which are the chosen candidate's up to IK precision.
  const auto& c = rec.candidates[*rec.chosen];
  const Isometry3& T = rec.sensing_poses.empty() ? c.candidate.T_W_C : rec.sensing_poses.back();
  const VectorX& joints = rec.joint_path.empty() ? c.candidate.joints : rec.joint_path.back();
  auto& pose_lines = own_.pose_lines;
  if (pose_lines.empty()) {
    std::string header = "iteration,x,y,z,qw,qx,qy,qz,score";
    for (Eigen::Index j = 0; j < joints.size(); ++j) header += ",q" + std::to_string(j + 1);
    pose_lines.push_back(header);
  }
  const Quat q(T.rotation());
  const Vec3 t = T.translation();
  std::string line = std::to_string(rec.iteration);
  for (double v : {t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z(), c.score}) line += "," + json(v).dump();
  for (Eigen::Index j = 0; j < joints.size(); ++j) line += "," + json(joints[j]).dump();
  pose_lines.push_back(line);
  writePoses();
}

exploration::IterationJudgement RunWriter::judge(const exploration::IterationRecord& rec, const map::OccupancyMap& map) {
  exploration::IterationJudgement j;
  // The judge once per iteration: the same value goes into the row and the summary.
  if (judges_.observable_known_fraction) {
    j.observable_known_fraction = judges_.observable_known_fraction(map);
    if (rec.visited) updateViewsTo(*j.observable_known_fraction, rec.totals.views);
  }
  // The prediction is judged only where the view was visited (otherwise nothing was realised).
  if (rec.visited) {
    const PredictionStats pred = predictionStats(map.explorationGrid(), rec.expected_voxels, rec.realized_voxels);
    own_.prediction.hits += pred.hits;
    own_.prediction.expected += pred.expected;
    own_.prediction.realized += pred.realized;
    j.precision = pred.precision();
    j.recall = pred.recall();
  }
  return j;
}

void RunWriter::setChooser(const exploration::ChooserRecord& chooser) {
  detail::JsonWriter w(summary_, exploration::kSummary);
  exploration::declare(w, chooser);
  writeSummary();
}

void RunWriter::onFinish(const exploration::RunSummary& s, const map::OccupancyMap& map) {
  summary_["status"] = exploration::isFailure(s.stop_reason)                   ? "failed"
                       : s.stop_reason == exploration::StopReason::Interrupted ? "interrupted"
                                                                               : "ok";
  totals_ = s;
  detail::JsonWriter totals(summary_, exploration::kSummary | exploration::kSummaryEnd);
  exploration::declare(totals, std::as_const(totals_));
  if (judges_.observable_known_fraction) own_.observable_known_fraction = judges_.observable_known_fraction(map);
  if (judges_.collisions) own_.collisions = judges_.collisions();
  writeTotals();
  if (own_.collisions > 0) {
    summary_["status"] = "failed";
    if (summary_["error"].is_null()) summary_["error"] = "the arm collided with the scene";
  }
  // An IoError (a full disk) propagates: the front end records io_error, and the run resumes
  // from its checkpoint once the cause is gone.
  map.save((fs::path(out_dir_) / "final.bt").string());
  writeSummary();
  writeCsv();
}

void RunWriter::writeFailure(const std::string& message) {
  summary_["status"] = "failed";
  summary_["error"] = message;
  summary_["stop_reason"] = "error";
  writeSummary();
}

void RunWriter::writeIoError(const std::string& message) {
  summary_["status"] = "io_error";
  summary_["error"] = message;
  writeSummary();
}

void RunWriter::writeInterrupted(const std::string& message) {
  summary_["status"] = "interrupted";
  summary_["stop_reason"] = "interrupted";
  summary_["error"] = message;
  writeSummary();
}

void RunWriter::writeReportFailure(const std::string& message) {
  summary_["report_error"] = message;
  writeSummary();
}

void RunWriter::writeSummary() const { writeJsonFile((fs::path(out_dir_) / "summary.json").string(), summary_); }

void RunWriter::writeCsv() const {
  std::ostringstream out;
  bool first = true;
  const auto& columns = detail::iterationRowKeys();
  for (const auto& c : columns) {
    out << (first ? "" : ",") << c;
    first = false;
  }
  out << "\n";
  for (const auto& row : rows_) {
    first = true;
    for (const auto& c : columns) {
      out << (first ? "" : ",");
      first = false;
      // find, not operator[]: a const json's operator[] on a missing key (an omitted empty
      // field, kOmitEmpty) is undefined behaviour, and it crashed now and then.
      const auto it = row.find(c);
      if (it == row.end() || it->is_null()) continue;
      const json& v = *it;
      if (v.is_boolean())
        out << (v.get<bool>() ? 1 : 0);
      else
        out << v.dump();
    }
    out << "\n";
  }
  writeFileAtomically((fs::path(out_dir_) / "iterations.csv").string(), out.str());
}

void RunWriter::writePoses() const {
  if (own_.pose_lines.empty()) return;
  std::string text;
  for (const auto& l : own_.pose_lines) text += l + "\n";
  writeFileAtomically((fs::path(out_dir_) / "poses.csv").string(), text);
}

}  // namespace nbv::io
