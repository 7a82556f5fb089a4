#pragma once
// Writes a run directory as the loop goes (docs/RUN_OUTPUT.md): summary.json, iterations.csv and
// poses.csv rewritten after every iteration, iterations/iter_NNN.json, final.bt at the end. Every
// file is written to a temporary beside it and renamed, so a crash at any point leaves each file
// either the old complete one or the new complete one. A run that stops on an error still leaves
// a valid summary.json saying so.

#include <functional>
#include <optional>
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
  /// Digest of the world the run explores (the simulator's simulation::worldDigest), written to
  /// summary.json as world_sha256 so that a resume can refuse a changed world; empty: none.
  std::string world_digest;
};

/// Optional judges beside the loop (the simulator has them, a real robot does not).
struct RunJudges {
  std::function<int()> collisions;                                  ///< ground-truth collisions so far
  std::function<double(const map::OccupancyMap&)> observable_known_fraction;
  std::size_t observable_voxels = 0;
};

/// The observable known fractions views_to_90/95/99 refer to.
inline constexpr double kViewsToLevels[3] = {0.90, 0.95, 0.99};

/// Precision and recall of one prediction, on exploration-grid linear indices: precision =
/// |expected & realized| / |expected|, recall = |expected & realized| / |realized| (each nullopt
/// when its denominator is 0). Duplicates and voxels outside the grid are ignored.
struct PredictionStats {
  std::size_t expected = 0, realized = 0, hits = 0;
  std::optional<double> precision() const {
    return expected ? std::optional<double>(double(hits) / double(expected)) : std::nullopt;
  }
  std::optional<double> recall() const {
    return realized ? std::optional<double>(double(hits) / double(realized)) : std::nullopt;
  }
};

/// The kWriterState sink: the checkpoint's writer state alone (never summary.json).
inline constexpr unsigned kWriterState = 1u << 6;

/// The writer's own figures beside the loop's totals: what its judges said of the whole run,
/// declared once like the records (nbv/exploration/records.hpp). summary.json (kSummary) and the
/// checkpoint's writer state (kWriterState) are written from this list and read back from it: by
/// the resume, and by the readers of run directories (io::FieldReader: nbv compare, the report).
struct WriterTotals {
  /// Prediction of the visited iterations: sums of |expected & realized|, |expected|, |realized|.
  PredictionStats prediction;
  /// Observable known fraction the start frame reached (nullopt without the judge).
  std::optional<double> start_observable_known_fraction;
  /// After the last iteration, or of the final map once the run has finished (nullopt: no judge).
  std::optional<double> observable_known_fraction;
  /// Views visited until the observable known fraction first reached kViewsToLevels[i] (90, 95,
  /// 99 %); nullopt while not reached.
  std::optional<int> views_to[3];
  int collisions = 0;                   ///< the collision judge's count (0 without one)
  std::vector<std::string> pose_lines;  ///< poses.csv, header first once a view was visited
};

/// WriterTotals' fields. The checkpoint keys are those of the writer states saved before this
/// declaration, so that their runs still resume.
template <class V, class S>
exploration::DeclarationOf<S, WriterTotals> declare(V& v, S& w) {
  constexpr unsigned A = exploration::kSummary, K = kWriterState, O = exploration::kOmitEmpty;
  v("precision", w.prediction.precision(), A, "share of the expected voxels realised, over the visited views");
  v("recall", w.prediction.recall(), A, "share of the realised voxels expected, over the visited views");
  v("views_to_90", w.views_to[0], A, "views visited until the observable known fraction reached 90 % (simulator); null: never");
  v("views_to_95", w.views_to[1], A, "the same for 95 %");
  v("views_to_99", w.views_to[2], A, "the same for 99 %");
  v("observable_known_fraction", w.observable_known_fraction, A, "the coverage oracle's figure after the last iteration, at the end of the final map (simulator)");
  v("start_observable_known_fraction", w.start_observable_known_fraction, A | O, "the coverage oracle's figure of the start frame (simulator)");
  v("collisions", w.collisions, A, "collisions of the arm with the scene (simulator's judge); a run with any has status failed");
  v("hits", w.prediction.hits, K, "sum of |expected & realized| over the visited views");
  v("expected", w.prediction.expected, K, "sum of |expected|");
  v("realized", w.prediction.realized, K, "sum of |realized|");
  v("start_observable_known", w.start_observable_known_fraction, K, "start_observable_known_fraction");
  v("views_to", w.views_to, K, "views_to_90/95/99");
  v("pose_lines", w.pose_lines, K, "poses.csv's lines, header first");
}

/// Observer that persists everything; also usable after a failure via writeFailure().
class RunWriter : public exploration::ExplorationObserver {
 public:
  /// Creates out_dir (and iterations/); IoError naming it when it cannot be created. The front end
  /// claims the directory first (io::claimNewRunDirectory, run_directory.hpp).
  RunWriter(std::string out_dir, RunMetadata meta, RunJudges judges);
  /// Continues the run directory of an interrupted run from `state` (a state() of the writer that
  /// wrote it, saved in its checkpoint): the records after that state are dropped and the files
  /// are rewritten as the run goes on. InputError when `state` is not a writer state.
  RunWriter(std::string out_dir, RunMetadata meta, RunJudges judges, const nlohmann::json& state);

  /// Everything the writer has accumulated, for a checkpoint (see the resuming constructor).
  nlohmann::json state() const;

  void onStart(const map::OccupancyMap& map, const Isometry3& T_W_C) override;
  void onIteration(const exploration::IterationRecord& record, const map::OccupancyMap& map) override;
  void onFinish(const exploration::RunSummary& summary, const map::OccupancyMap& map) override;
  /// Records a failure that happened outside the loop (set-up, bad input) in summary.json.
  void writeFailure(const std::string& message);
  /// Records status io_error and the message (a file the run could not write, nbv::IoError):
  /// everything else stays as the last complete write left it, so the run resumes from its
  /// checkpoint. Throws IoError itself when summary.json cannot be written either.
  void writeIoError(const std::string& message);
  /// Records status and stop_reason interrupted for a run stopped during its set-up (before the
  /// loop began, so there is no checkpoint to resume from).
  void writeInterrupted(const std::string& message);
  /// Records in summary.json that report.html could not be written (report_error), after the
  /// run finished; the run's own status stays what it was.
  void writeReportFailure(const std::string& message);

  /// Records who chose the views (`nbv human`) in summary.json, now and in every later write (it
  /// is part of state(), so a resumed run keeps it).
  void setChooser(const exploration::ChooserRecord& chooser);

  const nlohmann::json& summary() const { return summary_; }
  const std::string& outDir() const { return out_dir_; }

 private:
  void writeSummary() const;
  void writeCsv() const;
  void writePoses() const;
  void writeIterationFile(const exploration::IterationRecord& rec, const map::OccupancyMap& map) const;
  void appendPose(const exploration::IterationRecord& rec);
  /// The judges' figures of an iteration; adds the prediction and the views_to levels up.
  exploration::IterationJudgement judge(const exploration::IterationRecord& rec, const map::OccupancyMap& map);
  std::string out_dir_;
  RunMetadata meta_;
  RunJudges judges_;
  nlohmann::json summary_;
  std::vector<nlohmann::json> rows_;
  /// The loop's totals as of the last record (IterationRecord::totals) or the finished run.
  exploration::RunSummary totals_;
  WriterTotals own_;  ///< the writer's own figures
  void updateViewsTo(double observable_known_fraction, int views);
  void writeTotals();
};

PredictionStats predictionStats(const map::VoxelGrid& grid, const std::vector<map::VoxelIndex>& expected,
                                const std::vector<map::VoxelIndex>& realized);

/// Run-length encoding used by the run files: [value0, count0, value1, count1, ...].
std::vector<std::int64_t> runLengthEncode(const std::vector<std::int64_t>& values);
std::vector<std::int64_t> runLengthDecode(const std::vector<std::int64_t>& rle);

/// docs/RUN_OUTPUT.md's field tables, generated from the record declarations (records.hpp,
/// LoopState in explorer.hpp): the key, the file and the doc string of every field.
std::string recordFieldReference();

/// The chooser's record (ChooserRecord) that a JSON file holds: a human run's summary.json, or a
/// file with only some of its keys (`{"placed_views": [...]}`). Absent keys stay empty; InputError
/// naming the file and the key when the file cannot be read or a value is malformed.
exploration::ChooserRecord readChooser(const std::string& file);

/// Writes JSON to path atomically (nbv::writeFileAtomically), so a reader never sees half a file.
void writeJsonFile(const std::string& path, const nlohmann::json& j);

}  // namespace nbv::io
