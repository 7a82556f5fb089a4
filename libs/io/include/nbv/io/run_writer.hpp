#pragma once
// Writes a run directory as the loop goes (docs/RUN_OUTPUT.md): summary.json and iterations.csv
// rewritten after every iteration, iterations/iter_NNN.json, final.bt at the end. A run that stops
// on an error still leaves a valid summary.json saying so.

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "nbv/exploration/explorer.hpp"

namespace nbv::io {

/// What the writer knows of the run besides the loop's records.
struct RunMetadata {
  std::string scene, scene_file;
  std::uint64_t seed = 0;
  nlohmann::json config;                 ///< toJson(RunConfig)
  std::string config_yaml;               ///< toYaml(RunConfig), written to config.yaml
};

/// Optional judges beside the loop (the simulator has them, a real robot does not).
struct RunJudges {
  std::function<int()> collisions;                                  ///< ground-truth collisions so far
  std::function<double(const map::OccupancyMap&)> observable_known_fraction;
  std::size_t observable_voxels = 0;
};

/// Observer that persists everything; also usable after a failure via writeFailure().
class RunWriter : public exploration::ExplorationObserver {
 public:
  /// Creates out_dir (and iterations/); InputError naming it when it cannot be created.
  RunWriter(std::string out_dir, RunMetadata meta, RunJudges judges);

  void onStart(const map::OccupancyMap& map, const Isometry3& T_W_C) override;
  void onIteration(const exploration::IterationRecord& record, const map::OccupancyMap& map) override;
  void onFinish(const exploration::RunSummary& summary, const map::OccupancyMap& map) override;
  /// Records a failure that happened outside the loop (set-up, bad input) in summary.json.
  void writeFailure(const std::string& message);

  const nlohmann::json& summary() const { return summary_; }
  const std::string& outDir() const { return out_dir_; }

 private:
  void writeSummary() const;
  void writeCsv() const;
  std::string out_dir_;
  RunMetadata meta_;
  RunJudges judges_;
  nlohmann::json summary_;
  std::vector<nlohmann::json> rows_;
  double camera_distance_m_ = 0;
};

/// Run-length encoding used by the run files: [value0, count0, value1, count1, ...].
std::vector<std::int64_t> runLengthEncode(const std::vector<std::int64_t>& values);
std::vector<std::int64_t> runLengthDecode(const std::vector<std::int64_t>& rle);

/// Writes JSON to path atomically (temp file + rename), so a reader never sees half a file.
void writeJsonFile(const std::string& path, const nlohmann::json& j);

}  // namespace nbv::io
