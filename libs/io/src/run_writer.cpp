#include "nbv/io/run_writer.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <spdlog/spdlog.h>

#include "json_values.hpp"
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

void writeJsonFile(const std::string& path, const json& j) { writeFileAtomically(path, j.dump(1) + "\n"); }

namespace {

using detail::vec;
json pose(const Isometry3& T) {
  const Quat q(T.rotation());
  return {{"position", vec(Vec3(T.translation()))}, {"quaternion", json::array({q.w(), q.x(), q.y(), q.z()})}};
}
json box(const Aabb& b) { return {{"min", vec(b.min)}, {"max", vec(b.max)}}; }

json statesRle(const map::OccupancyMap& map) {
  const auto& s = map.explorationStates();
  std::vector<std::int64_t> v(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) v[i] = static_cast<std::int64_t>(s[i]);
  return runLengthEncode(v);
}

json linearIndices(const map::VoxelGrid& grid, const std::vector<map::VoxelIndex>& voxels) {
  std::vector<std::size_t> idx;
  idx.reserve(voxels.size());
  for (const auto& v : voxels)
    if (grid.contains(v)) idx.push_back(grid.linear(v));
  std::sort(idx.begin(), idx.end());
  return idx;
}

// iterations.csv and summary.json per_iteration: the same figures, in this order. Distances are
// cumulative from the start pose (the row's value is the total after that iteration).
const char* kCsvColumns[] = {"iteration", "visited", "best_score", "n_candidates", "n_reachable",
                             "predicted_voxels", "realized_voxels", "precision", "recall", "known_fraction",
                             "observable_known_fraction", "pose_distance_m", "camera_path_m",
                             "joint_distance_rad", "sample_ms", "eval_ms", "plan_ms", "move_ms",
                             "integrate_ms", "plan_attempts", "plan_failures", "goals_in_collision",
                             "frames_integrated", "capture_ms", "self_filtered_points"};

json optional(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }
json optional(const std::optional<int>& v) { return v ? json(*v) : json(nullptr); }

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
  if (ec) throw InputError(out_dir_, "--out", "cannot create directory: " + ec.message());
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
  json views_to = json::array();
  for (const auto& v : views_to_) views_to.push_back(optional(v));
  return {{"summary", summary_},
          {"pose_lines", pose_lines_},
          {"views", views_},
          {"pose_distance_m", pose_distance_m_},
          {"camera_path_m", camera_path_m_},
          {"joint_distance_rad", joint_distance_rad_},
          {"camera_rotation_rad", camera_rotation_rad_},
          {"hits", hits_},
          {"expected", expected_},
          {"realized", realized_},
          {"start_observable_known", start_observable_known_ ? json(*start_observable_known_) : json(nullptr)},
          {"views_to", views_to}};
}

RunWriter::RunWriter(std::string out_dir, RunMetadata meta, RunJudges judges, const json& st)
    : out_dir_(std::move(out_dir)), meta_(std::move(meta)), judges_(std::move(judges)) {
  try {
    summary_ = st.at("summary");
    pose_lines_ = st.at("pose_lines").get<std::vector<std::string>>();
    views_ = st.at("views").get<int>();
    pose_distance_m_ = st.at("pose_distance_m").get<double>();
    camera_path_m_ = st.at("camera_path_m").get<double>();
    joint_distance_rad_ = st.at("joint_distance_rad").get<double>();
    camera_rotation_rad_ = st.at("camera_rotation_rad").get<double>();
    hits_ = st.at("hits").get<std::size_t>();
    expected_ = st.at("expected").get<std::size_t>();
    realized_ = st.at("realized").get<std::size_t>();
    if (!st.at("start_observable_known").is_null()) start_observable_known_ = st.at("start_observable_known").get<double>();
    for (int l = 0; l < 3; ++l)
      if (!st.at("views_to").at(l).is_null()) views_to_[l] = st.at("views_to").at(l).get<int>();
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
    start_observable_known_ = judges_.observable_known_fraction(map);
    summary_["observable_known_fraction"] = *start_observable_known_;
    updateViewsTo(*start_observable_known_, 0);
  }
  writeTotals();
  writeSummary();
}

void RunWriter::updateViewsTo(double observable_known_fraction, int views) {
  for (int l = 0; l < 3; ++l)
    if (!views_to_[l] && observable_known_fraction >= kViewsToLevels[l]) views_to_[l] = views;
}

void RunWriter::writeTotals() {
  summary_["views"] = views_;
  summary_["pose_distance_m"] = pose_distance_m_;
  summary_["camera_path_m"] = camera_path_m_;
  summary_["joint_distance_rad"] = joint_distance_rad_;
  summary_["camera_rotation_rad"] = camera_rotation_rad_;
  PredictionStats p;
  p.hits = hits_, p.expected = expected_, p.realized = realized_;
  summary_["precision"] = optional(p.precision());
  summary_["recall"] = optional(p.recall());
  for (int l = 0; l < 3; ++l) summary_[kViewsToKeys[l]] = optional(views_to_[l]);
}

void RunWriter::onIteration(const exploration::IterationRecord& rec, const map::OccupancyMap& map) {
  const auto& grid = map.explorationGrid();
  json it;
  it["iteration"] = rec.iteration;
  it["clusters"] = json::array();
  std::vector<std::int64_t> labels(grid.count(), -1);
  for (std::size_t c = 0; c < rec.clusters.size(); ++c) {
    const auto& cl = rec.clusters[c];
    it["clusters"].push_back({{"id", c}, {"size", cl.size()}, {"centroid", vec(cl.centroid_W)}, {"volume_m3", cl.volume_m3}});
    for (const auto& v : cl.voxels)
      if (grid.contains(v)) labels[grid.linear(v)] = static_cast<std::int64_t>(c);
  }
  it["cluster_labels_rle"] = runLengthEncode(labels);
  it["candidates"] = json::array();
  for (const auto& c : rec.candidates) {
    json cj = pose(c.candidate.T_W_C);
    cj["cluster"] = c.candidate.cluster;
    cj["score"] = c.score;
    cj["n_first"] = c.n_first;
    cj["n_posterior"] = c.n_posterior;
    cj["joints"] = vec(c.candidate.joints);
    if (c.metric) cj["metric"] = *c.metric;  // only for metric evaluations: older runs keep their form
    cj["utility"] = c.utility;
    cj["travel_m"] = c.travel_m;
    cj["plan_status"] = c.plan_status;
    it["candidates"].push_back(cj);
  }
  it["chosen"] = rec.chosen ? json(*rec.chosen) : json(nullptr);
  it["visited"] = rec.visited;
  it["best_score"] = rec.best_score;
  it["pose_distance_m"] = rec.pose_distance_m;
  it["camera_path_m"] = rec.camera_path_m;
  it["joint_distance_rad"] = rec.joint_distance_rad;
  it["sampling"] = {{"attempts", rec.sampling.attempts},
                    {"unreachable", rec.sampling.unreachable},
                    {"implausible", rec.sampling.implausible},
                    {"out_of_hemisphere", rec.sampling.out_of_hemisphere},
                    {"too_close", rec.sampling.too_close},
                    {"too_low", rec.sampling.too_low},
                    {"goal_in_collision", rec.sampling.goal_in_collision},
                    {"kept", rec.candidates.size()}};
  it["missed_voxels"] = rec.missed_voxels;
  it["retreat_states"] = rec.retreat_states;
  it["self_filtered_points"] = rec.self_filtered_points;
  it["fault"] = rec.fault.empty() ? json(nullptr) : json(rec.fault);
  it["arm_deviation_rad"] = rec.arm_deviation_rad;
  it["expected_voxels"] = linearIndices(grid, rec.expected_voxels);
  it["realized_voxels"] = linearIndices(grid, rec.realized_voxels);
  it["joint_path"] = json::array();
  for (const auto& q : rec.joint_path) it["joint_path"].push_back(vec(q));
  it["camera_path"] = json::array();
  for (const auto& p : rec.camera_path) it["camera_path"].push_back(vec(p));
  it["sensing_poses"] = json::array();
  for (const auto& T : rec.sensing_poses) it["sensing_poses"].push_back(pose(T));
  it["map_after_rle"] = statesRle(map);
  char name[64];
  std::snprintf(name, sizeof(name), "iter_%03d.json", rec.iteration);
  writeJsonFile((fs::path(out_dir_) / "iterations" / name).string(), it);

  if (rec.chosen && rec.visited) {
    // poses.csv: the visited views (Table 1's poses), one row each, header on the first: the
    // camera pose the arm reached (the last sensing frame, at the path's end) and its joints,
    // which are the chosen candidate's up to IK precision.
    const auto& c = rec.candidates[*rec.chosen];
    const Isometry3& T = rec.sensing_poses.empty() ? c.candidate.T_W_C : rec.sensing_poses.back();
    const VectorX& joints = rec.joint_path.empty() ? c.candidate.joints : rec.joint_path.back();
    if (pose_lines_.empty()) {
      std::string header = "iteration,x,y,z,qw,qx,qy,qz,score";
      for (Eigen::Index j = 0; j < joints.size(); ++j) header += ",q" + std::to_string(j + 1);
      pose_lines_.push_back(header);
    }
    const Quat q(T.rotation());
    const Vec3 t = T.translation();
    std::string line = std::to_string(rec.iteration);
    for (double v : {t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z(), c.score}) line += "," + json(v).dump();
    for (Eigen::Index j = 0; j < joints.size(); ++j) line += "," + json(joints[j]).dump();
    pose_lines_.push_back(line);
    writePoses();
  }
  // The judge once per iteration: the same value goes into the row and the summary.
  const bool judged = static_cast<bool>(judges_.observable_known_fraction);
  const double observable = judged ? judges_.observable_known_fraction(map) : 0.0;
  if (rec.visited) {
    ++views_;
    if (judged) updateViewsTo(observable, views_);
  }
  pose_distance_m_ += rec.pose_distance_m;
  camera_path_m_ += rec.camera_path_m;
  joint_distance_rad_ += rec.joint_distance_rad;
  camera_rotation_rad_ += rec.camera_rotation_rad;
  // The prediction is judged only where the view was visited (otherwise nothing was realised).
  const PredictionStats pred = predictionStats(grid, rec.expected_voxels, rec.realized_voxels);
  if (rec.visited) {
    hits_ += pred.hits;
    expected_ += pred.expected;
    realized_ += pred.realized;
  }
  const auto st = map.stats();
  json row = {{"iteration", rec.iteration},
              {"visited", rec.visited},
              {"best_score", rec.best_score},
              // Poses drawn, and those kept because IK reached them and they see unknown space.
              {"n_candidates", rec.sampling.attempts},
              {"n_reachable", rec.candidates.size()},
              {"predicted_voxels", rec.expected_voxels.size()},
              {"realized_voxels", rec.realized_voxels.size()},
              {"precision", rec.visited ? optional(pred.precision()) : json(nullptr)},
              {"recall", rec.visited ? optional(pred.recall()) : json(nullptr)},
              {"known_fraction", st.knownFraction()},
              {"observable_known_fraction", judged ? json(observable) : json(nullptr)},
              {"pose_distance_m", pose_distance_m_},
              {"camera_path_m", camera_path_m_},
              {"joint_distance_rad", joint_distance_rad_},
              {"sample_ms", rec.sample_ms},
              {"eval_ms", rec.eval_ms},
              {"plan_ms", rec.plan_ms},
              {"move_ms", rec.move_ms},
              {"integrate_ms", rec.integrate_ms},
              {"plan_attempts", rec.plan_attempts},
              {"plan_failures", rec.plan_failures},
              {"goals_in_collision", rec.sampling.goal_in_collision},
              {"frames_integrated", rec.sensing_poses.size()},
              // After the older columns, so readers that count columns keep working.
              {"capture_ms", rec.capture_ms},
              {"self_filtered_points", rec.self_filtered_points}};
  rows_.push_back(row);
  summary_["per_iteration"].push_back(row);
  summary_["iterations"] = rows_.size();
  summary_["final_best_score"] = rec.best_score;
  summary_["known_fraction"] = st.knownFraction();
  summary_["observable_known_fraction"] = row["observable_known_fraction"];
  summary_["planning_failures"] = summary_["planning_failures"].get<int>() + rec.plan_failures;
  if (judges_.collisions) summary_["collisions"] = judges_.collisions();
  writeTotals();
  writeSummary();
  writeCsv();
}

void RunWriter::onFinish(const exploration::RunSummary& s, const map::OccupancyMap& map) {
  summary_["status"] = exploration::isFailure(s.stop_reason)                   ? "failed"
                       : s.stop_reason == exploration::StopReason::Interrupted ? "interrupted"
                                                                               : "ok";
  summary_["error"] = s.error.empty() ? json(nullptr) : json(s.error);
  summary_["iterations"] = s.iterations;
  summary_["stop_reason"] = exploration::toString(s.stop_reason);
  summary_["known_fraction"] = s.final_stats.knownFraction();
  // The loop's totals (they equal the sums of the records' figures).
  views_ = s.views;
  pose_distance_m_ = s.pose_distance_m;
  camera_path_m_ = s.camera_path_m;
  joint_distance_rad_ = s.joint_distance_rad;
  camera_rotation_rad_ = s.camera_rotation_rad;
  writeTotals();
  summary_["final_best_score"] = s.final_best_score;
  summary_["planning_failures"] = s.planning_failures;
  summary_["total_time_s"] = s.total_time_s;
  summary_["known_volume_m3"] = s.final_stats.knownVolume();
  summary_["unknown_volume_m3"] = s.final_stats.unknownVolume();
  if (judges_.observable_known_fraction) summary_["observable_known_fraction"] = judges_.observable_known_fraction(map);
  if (judges_.collisions) summary_["collisions"] = judges_.collisions();
  if (summary_["collisions"].get<int>() > 0) {
    summary_["status"] = "failed";
    if (summary_["error"].is_null()) summary_["error"] = "the arm collided with the scene";
  }
  try {
    // Through a temporary that keeps the .bt extension (save picks the format by it).
    const fs::path tmp = fs::path(out_dir_) / "final.tmp.bt", bt = fs::path(out_dir_) / "final.bt";
    map.save(tmp.string());
    fs::rename(tmp, bt);
  } catch (const std::exception& e) {
    summary_["status"] = "failed";
    summary_["error"] = std::string("could not write final.bt: ") + e.what();
  }
  writeSummary();
  writeCsv();
}

void RunWriter::writeFailure(const std::string& message) {
  summary_["status"] = "failed";
  summary_["error"] = message;
  summary_["stop_reason"] = "error";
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
  for (const char* c : kCsvColumns) {
    out << (first ? "" : ",") << c;
    first = false;
  }
  out << "\n";
  for (const auto& row : rows_) {
    first = true;
    for (const char* c : kCsvColumns) {
      out << (first ? "" : ",");
      first = false;
      const json& v = row[c];
      if (v.is_null()) continue;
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
  if (pose_lines_.empty()) return;
  std::string text;
  for (const auto& l : pose_lines_) text += l + "\n";
  writeFileAtomically((fs::path(out_dir_) / "poses.csv").string(), text);
}

}  // namespace nbv::io
