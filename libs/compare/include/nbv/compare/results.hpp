#pragma once
// What `nbv compare` writes from the grid's run directories: results.csv (one row per run),
// summary.md (one table per scene, strategy x figures, mean +- sd) and the curves of
// compare.html (coverage vs views and vs metres, mean and band over seeds). Everything is read
// from the runs' summary.json alone (docs/RUN_OUTPUT.md), so it is reproducible from disk.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace nbv::compare {

/// Coverage after one iteration of a run (a row of summary.json per_iteration).
struct CoveragePoint {
  int views = 0;                 ///< views visited so far
  double pose_distance_m = 0;    ///< cumulative
  double camera_path_m = 0;      ///< cumulative
  double observable_known = 0;   ///< observable known fraction after the iteration
};

/// One run's figures.
struct RunResult {
  std::string scene, strategy;
  std::uint64_t seed = 0;
  /// summary.json status (ok, failed), or "error" when the run left no finished summary.
  std::string status;
  std::string error;  ///< the run's error, or why there is no result
  std::optional<int> iterations, views;
  std::optional<double> pose_distance_m, camera_path_m;
  std::optional<int> views_to_90, views_to_95, views_to_99;  ///< empty: never reached (or no oracle)
  std::optional<double> observable_known_fraction;
  std::optional<int> collisions;
  std::optional<double> compute_s_per_iteration;  ///< mean of sample + evaluate + plan
  std::string stop_reason;
  std::optional<double> wall_s;   ///< summary total_time_s: the run's wall time, think time included
  std::optional<double> think_s;  ///< summary think_time_total_s: a person's part of it (nbv human)
  std::vector<CoveragePoint> curve;  ///< the start frame, then iterations with an observable known fraction
  /// summary.json's per_iteration rows: the declared row fields each has (io::FieldReader::values).
  std::vector<nlohmann::json> rows;
};

/// The figures of run_dir/summary.json, read through the run writer's declarations (records.hpp,
/// io::WriterTotals), so runs written before a field existed leave it empty. A missing or unreadable file gives status "error" with
/// the reason in `error` (the grid reports it; the tables leave the run out).
RunResult readRunResult(const std::string& run_dir, const std::string& scene, const std::string& strategy,
                        std::uint64_t seed);

/// A run directory outside the grid (`nbv compare --include-runs`): its scene and seed from its
/// summary.json, its strategy the summary's `explorer` and `condition` ("human:blind"), else
/// "explore". InputError naming the file when it has no finished summary.json.
RunResult readIncludedRun(const std::string& run_dir);

/// results.csv's columns, in order, declared once: each RunResult figure with its column name,
/// its printf format ("" for the default: every digit of a double) and whether it depends on the
/// machine rather than on the run (`timing`). csvColumns, csvTimingColumns and resultsCsv visit it.
template <class V, class R>
void declareColumns(V& v, R& r) {
  v("scene", r.scene, "", false);
  v("strategy", r.strategy, "", false);
  v("seed", r.seed, "", false);
  v("status", r.status, "", false);
  v("iterations", r.iterations, "", false);
  v("views", r.views, "", false);
  v("pose_distance_m", r.pose_distance_m, "", false);
  v("camera_path_m", r.camera_path_m, "", false);
  v("views_to_90", r.views_to_90, "", false);
  v("views_to_95", r.views_to_95, "", false);
  v("views_to_99", r.views_to_99, "", false);
  v("observable_known_fraction", r.observable_known_fraction, "", false);
  v("collisions", r.collisions, "", false);
  v("compute_s_per_iteration", r.compute_s_per_iteration, "%.4f", true);
  v("stop_reason", r.stop_reason, "", false);
  v("wall_s", r.wall_s, "%.3f", true);
  v("think_s", r.think_s, "%.3f", true);
}

/// The column names of results.csv, in order.
const std::vector<std::string>& csvColumns();
/// The columns of csvColumns() that depend on the machine, not on the run: a grid run twice, or
/// on a cluster, has the same results.csv but for them.
const std::vector<std::string>& csvTimingColumns();

/// results.csv: a header and one row per result in the given order; absent figures are empty.
std::string resultsCsv(const std::vector<RunResult>& results);

/// Mean and sample standard deviation (0 for one value); nullopt for no values.
struct MeanSd {
  double mean = 0, sd = 0;
  std::size_t n = 0;
};
std::optional<MeanSd> meanSd(const std::vector<double>& values);

/// One scene's table of summary.md, also shown above the curves of compare.html: the column
/// names and one row of cells per strategy with runs (in `strategies` order).
struct SummaryTable {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
};
SummaryTable summaryTable(const std::vector<RunResult>& results, const std::string& scene,
                          const std::vector<std::string>& strategies);

/// summary.md: one table per scene (in `scenes` order), one row per strategy (in `strategies`
/// order) with mean +- sd over its seeds; views to 90/95/99 % over the runs that reached the level
/// with how many did. Runs with status "error" are left out and listed.
std::string summaryMarkdown(const std::vector<RunResult>& results, const std::vector<std::string>& scenes,
                            const std::vector<std::string>& strategies, const std::string& title);

/// A strategy's curve over seeds on a common x grid: mean and band (min..max over the seeds).
/// A seed contributes from its first point on (its start frame at x = 0 when summary.json has
/// start_observable_known_fraction, so each seed is a step function over every x and the mean of
/// non-decreasing runs is non-decreasing) and keeps its final value after it stopped.
struct BandCurve {
  std::vector<double> x, mean, lo, hi;
  std::vector<int> n;  ///< seeds contributing at each x
};

/// Coverage vs views visited (x = 0, 1, ..., the most views of any run).
BandCurve coverageByViews(const std::vector<const RunResult*>& runs);
/// Coverage vs a cumulative distance (CoveragePoint::camera_path_m or pose_distance_m) on
/// `samples` evenly spaced x from 0 to the longest run's.
BandCurve coverageByDistance(const std::vector<const RunResult*>& runs, double CoveragePoint::*distance,
                             int samples = 60);

/// The data compare.html embeds (docs/COMPARE.md): per scene its summary table, and per strategy
/// the three band curves.
nlohmann::json comparePageData(const std::vector<RunResult>& results, const std::vector<std::string>& scenes,
                               const std::vector<std::string>& strategies, const std::string& title);

}  // namespace nbv::compare

namespace nbv::compare {

}  // namespace nbv::compare
