#include "nbv/compare/results.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "nbv/core/error.hpp"
#include "nbv/io/field_reader.hpp"
#include "nbv/io/run_writer.hpp"

namespace nbv::compare {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

template <typename T>
std::optional<T> field(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return std::nullopt;
  if constexpr (std::is_integral_v<T>) {
    if (!it->is_number_integer()) return std::nullopt;
  } else {
    if (!it->is_number()) return std::nullopt;
  }
  return it->get<T>();
}

}  // namespace

RunResult readRunResult(const std::string& run_dir, const std::string& scene, const std::string& strategy,
                        std::uint64_t seed) {
  RunResult r;
  r.scene = scene;
  r.strategy = strategy;
  r.seed = seed;
  r.status = "error";
  const fs::path file = fs::path(run_dir) / "summary.json";
  json s;
  try {
    std::ifstream in(file);
    if (!in) {
      r.error = file.string() + ": missing";
      return r;
    }
    s = json::parse(in);
  } catch (const std::exception& e) {
    r.error = file.string() + ": not valid JSON: " + e.what();
    return r;
  }
  const std::string status = s.value("status", "");
  if (status != "ok" && status != "failed") {
    r.error = file.string() + ": status '" + status + "' (the run did not finish)";
    return r;
  }
  r.status = status;
  // The fields are the run writer's declarations (records.hpp, io::WriterTotals): a run written
  // before a field existed lacks it, and the figure stays empty.
  exploration::RunSummary totals;
  io::WriterTotals judged;
  io::FieldReader totals_read(s, exploration::kSummary | exploration::kSummaryEnd);
  exploration::declare(totals_read, totals);
  io::declare(totals_read, judged);
  if (!totals.error.empty()) r.error = totals.error;
  r.iterations = totals_read.ifRead(totals.iterations);
  r.views = totals_read.ifRead(totals.views);
  r.pose_distance_m = totals_read.ifRead(totals.pose_distance_m);
  r.camera_path_m = totals_read.ifRead(totals.camera_path_m);
  r.views_to_90 = judged.views_to[0];
  r.views_to_95 = judged.views_to[1];
  r.views_to_99 = judged.views_to[2];
  r.observable_known_fraction = judged.observable_known_fraction;
  r.collisions = totals_read.ifRead(judged.collisions);
  r.stop_reason = totals_read.text(totals.stop_reason);
  exploration::ChooserRecord chooser;
  exploration::declare(totals_read, chooser);
  r.wall_s = totals_read.ifRead(totals.total_time_s);
  r.think_s = totals_read.ifRead(chooser.think_time_total_s);
  // The start frame at distance 0, so every run's curve is a step function from x = 0 (runs written
  // before summary.json had the key start at their first iteration).
  if (judged.start_observable_known_fraction) r.curve.push_back({0, 0, 0, *judged.start_observable_known_fraction});
  double compute_s = 0;
  int timed = 0, views = 0;
  const json rows = s.value("per_iteration", json::array());
  // A person's think time (nbv human: iteration n's is think_time_s[n]) is spent in the ranking,
  // inside eval_ms: it is the person's, not the engine's compute.
  const json think = s.value("think_time_s", json::array());
  std::size_t n = 0;
  for (const json& row : rows) {
    exploration::IterationRecord rec;
    exploration::IterationJudgement j;
    io::FieldReader row_read(row, exploration::kIterationRow);
    exploration::declare(row_read, rec, j);
    r.rows.push_back(row_read.values());
    const auto sample = row_read.ifRead(rec.sample_ms), eval = row_read.ifRead(rec.eval_ms),
               plan = row_read.ifRead(rec.plan_ms);
    const double thought = n < think.size() && think[n].is_number() ? think[n].get<double>() : 0.0;
    ++n;
    if (sample && eval && plan) {
      compute_s += (*sample + *eval + *plan) / 1000.0 - thought;
      ++timed;
    }
    if (rec.visited) ++views;
    if (!j.observable_known_fraction) continue;
    r.curve.push_back({views, rec.totals.pose_distance_m, rec.totals.camera_path_m, *j.observable_known_fraction});
  }
  if (timed > 0) r.compute_s_per_iteration = compute_s / timed;
  return r;
}

RunResult readIncludedRun(const std::string& run_dir) {
  const fs::path file = fs::path(run_dir) / "summary.json";
  json s;
  try {
    std::ifstream in(file);
    if (!in) throw InputError(file.string(), "", "missing: --include-runs takes run directories");
    s = json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(file.string(), "", std::string("not valid JSON: ") + e.what());
  }
  const auto text = [&](const char* key) { return s.contains(key) && s[key].is_string() ? s[key].get<std::string>() : std::string(); };
  const std::string explorer = text("explorer");
  const std::string strategy = explorer.empty() ? "explore" : explorer + (text("condition").empty() ? "" : ":" + text("condition"));
  RunResult r = readRunResult(run_dir, text("scene"), strategy, s.value("seed", std::uint64_t{0}));
  if (r.status == "error") throw InputError(file.string(), "status", r.error);
  return r;
}

namespace {

/// The names of declareColumns' columns, all or only the timing ones.
struct ColumnNames {
  bool timing_only = false;
  std::vector<std::string> names;
  template <class T>
  void operator()(const char* name, const T&, const char*, bool timing) {
    if (timing || !timing_only) names.emplace_back(name);
  }
};

std::vector<std::string> columnNames(bool timing_only) {
  ColumnNames v{timing_only, {}};
  const RunResult r;
  declareColumns(v, r);
  return v.names;
}

/// RFC 4180: quote a cell holding a comma, quote or line break.
std::string csvText(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

/// One row of results.csv: each declared column's text, empty for a figure the run lacks.
struct CsvCells {
  std::vector<std::string> cells;
  void operator()(const char*, const std::string& v, const char*, bool) { cells.push_back(csvText(v)); }
  void operator()(const char*, std::uint64_t v, const char*, bool) { cells.push_back(std::to_string(v)); }
  void operator()(const char*, const std::optional<int>& v, const char*, bool) {
    cells.push_back(v ? std::to_string(*v) : "");
  }
  /// Enough digits by default that the same run gives the same text and a reader gets the double back.
  void operator()(const char*, const std::optional<double>& v, const char* format, bool) {
    if (!v) {
      cells.emplace_back();
      return;
    }
    char buf[64];
    std::snprintf(buf, sizeof buf, *format ? format : "%.10g", *v);
    cells.emplace_back(buf);
  }
};

}  // namespace

const std::vector<std::string>& csvColumns() {
  static const std::vector<std::string> columns = columnNames(false);
  return columns;
}

const std::vector<std::string>& csvTimingColumns() {
  static const std::vector<std::string> columns = columnNames(true);
  return columns;
}

std::string resultsCsv(const std::vector<RunResult>& results) {
  std::string out;
  for (const auto& c : csvColumns()) out += (out.empty() ? "" : ",") + c;
  out += "\n";
  for (const RunResult& r : results) {
    CsvCells row;
    declareColumns(row, r);
    std::string line;
    for (std::size_t n = 0; n < row.cells.size(); ++n) line += (n ? "," : "") + row.cells[n];
    out += line + "\n";
  }
  return out;
}

std::optional<MeanSd> meanSd(const std::vector<double>& values) {
  if (values.empty()) return std::nullopt;
  MeanSd m;
  m.n = values.size();
  for (double v : values) m.mean += v;
  m.mean /= static_cast<double>(m.n);
  if (m.n > 1) {
    double ss = 0;
    for (double v : values) ss += (v - m.mean) * (v - m.mean);
    m.sd = std::sqrt(ss / static_cast<double>(m.n - 1));
  }
  return m;
}

namespace {

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

template <typename T>
std::vector<double> collect(const std::vector<const RunResult*>& runs, std::optional<T> RunResult::*f, double scale = 1) {
  std::vector<double> v;
  for (const RunResult* r : runs)
    if ((r->*f).has_value()) v.push_back(static_cast<double>(*(r->*f)) * scale);
  return v;
}

std::string meanSdText(const std::vector<double>& v, int digits) {
  const auto m = meanSd(v);
  return m ? fixed(m->mean, digits) + " ± " + fixed(m->sd, digits) : "–";
}

/// "mean ± sd (k/n)" over the runs that reached the level; "never (0/n)" when none did.
std::string viewsToText(const std::vector<const RunResult*>& runs, std::optional<int> RunResult::*f) {
  const auto judged = collect(runs, &RunResult::observable_known_fraction);
  if (judged.empty()) return "no oracle";
  const auto v = collect(runs, f);
  const std::string counts = " (" + std::to_string(v.size()) + "/" + std::to_string(runs.size()) + ")";
  return (v.empty() ? std::string("never") : meanSdText(v, 1)) + counts;
}

std::string stopReasons(const std::vector<const RunResult*>& runs) {
  std::map<std::string, int> counts;
  for (const RunResult* r : runs) ++counts[r->stop_reason.empty() ? "?" : r->stop_reason];
  std::vector<std::pair<std::string, int>> sorted(counts.begin(), counts.end());
  std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  std::string out;
  for (const auto& [k, n] : sorted) out += (out.empty() ? "" : ", ") + k + " ×" + std::to_string(n);
  return out.empty() ? "–" : out;
}

std::vector<const RunResult*> select(const std::vector<RunResult>& results, const std::string& scene,
                                     const std::string& strategy, bool finished_only) {
  std::vector<const RunResult*> out;
  for (const RunResult& r : results)
    if (r.scene == scene && r.strategy == strategy && (!finished_only || r.status != "error")) out.push_back(&r);
  return out;
}

}  // namespace

SummaryTable summaryTable(const std::vector<RunResult>& results, const std::string& scene,
                          const std::vector<std::string>& strategies) {
  SummaryTable t;
  t.columns = {"strategy",      "runs",          "iterations",         "pose distance m", "camera path m",
               "views to 90 %", "views to 95 %", "views to 99 %",      "observable known %", "collisions",
               "compute s / iteration", "stop reasons", "views", "wall s", "think s"};
  for (const std::string& strategy : strategies) {
    const auto runs = select(results, scene, strategy, true);
    if (runs.empty() && select(results, scene, strategy, false).empty()) continue;
    t.rows.push_back({strategy, std::to_string(runs.size()), meanSdText(collect(runs, &RunResult::iterations), 2),
                      meanSdText(collect(runs, &RunResult::pose_distance_m), 2),
                      meanSdText(collect(runs, &RunResult::camera_path_m), 2), viewsToText(runs, &RunResult::views_to_90),
                      viewsToText(runs, &RunResult::views_to_95), viewsToText(runs, &RunResult::views_to_99),
                      meanSdText(collect(runs, &RunResult::observable_known_fraction, 100), 2),
                      meanSdText(collect(runs, &RunResult::collisions), 2),
                      meanSdText(collect(runs, &RunResult::compute_s_per_iteration), 3), stopReasons(runs),
                      meanSdText(collect(runs, &RunResult::views), 2), meanSdText(collect(runs, &RunResult::wall_s), 1),
                      collect(runs, &RunResult::think_s).empty() ? "–" : meanSdText(collect(runs, &RunResult::think_s), 1)});
  }
  return t;
}

std::string summaryMarkdown(const std::vector<RunResult>& results, const std::vector<std::string>& scenes,
                            const std::vector<std::string>& strategies, const std::string& title) {
  std::ostringstream o;
  o << "# " << title << "\n\n";
  o << "Mean ± sample sd over the seeds of each strategy; views to 90/95/99 % observable known over the "
       "runs that reached the level (k/n: how many did). Compute: sample + evaluate + plan per iteration.\n";
  const auto row = [&o](const std::vector<std::string>& cells) {
    o << "|";
    for (const std::string& c : cells) o << " " << c << " |";
    o << "\n";
  };
  for (const std::string& scene : scenes) {
    o << "\n## " << scene << "\n\n";
    const SummaryTable t = summaryTable(results, scene, strategies);
    row(t.columns);
    o << "|";
    for (std::size_t i = 0; i < t.columns.size(); ++i) o << "---|";
    o << "\n";
    for (const auto& r : t.rows) row(r);
  }
  std::vector<std::string> missing;
  for (const RunResult& r : results)
    if (r.status == "error")
      missing.push_back(r.scene + "/" + r.strategy + "/seed " + std::to_string(r.seed) + ": " + r.error);
  if (!missing.empty()) {
    o << "\n## Runs without results (" << missing.size() << ")\n\n";
    for (const auto& m : missing) o << "- " << m << "\n";
  }
  return o.str();
}

namespace {

/// The run's coverage at x: its last point with key <= x; none before its first point.
std::optional<double> valueAt(const RunResult& r, double x, const std::function<double(const CoveragePoint&)>& key) {
  std::optional<double> v;
  for (const CoveragePoint& p : r.curve) {
    if (key(p) > x + 1e-9) break;
    v = p.observable_known;
  }
  return v;
}

BandCurve band(const std::vector<const RunResult*>& runs, const std::vector<double>& xs,
               const std::function<double(const CoveragePoint&)>& key) {
  BandCurve c;
  c.x = xs;
  for (double x : xs) {
    std::vector<double> v;
    for (const RunResult* r : runs)
      if (const auto y = valueAt(*r, x, key)) v.push_back(*y);
    c.n.push_back(static_cast<int>(v.size()));
    if (v.empty()) {
      c.mean.push_back(NAN);
      c.lo.push_back(NAN);
      c.hi.push_back(NAN);
      continue;
    }
    c.mean.push_back(meanSd(v)->mean);
    c.lo.push_back(*std::min_element(v.begin(), v.end()));
    c.hi.push_back(*std::max_element(v.begin(), v.end()));
  }
  return c;
}

}  // namespace

BandCurve coverageByViews(const std::vector<const RunResult*>& runs) {
  int most = 0;
  for (const RunResult* r : runs)
    for (const CoveragePoint& p : r->curve) most = std::max(most, p.views);
  std::vector<double> xs;
  for (int k = 0; k <= most; ++k) xs.push_back(k);
  return band(runs, xs, [](const CoveragePoint& p) { return static_cast<double>(p.views); });
}

BandCurve coverageByDistance(const std::vector<const RunResult*>& runs, double CoveragePoint::*distance, int samples) {
  double longest = 0;
  for (const RunResult* r : runs)
    for (const CoveragePoint& p : r->curve) longest = std::max(longest, p.*distance);
  std::vector<double> xs;
  for (int k = 0; k < samples; ++k) xs.push_back(longest * k / std::max(1, samples - 1));
  return band(runs, xs, [distance](const CoveragePoint& p) { return p.*distance; });
}

namespace {

json numbers(const std::vector<double>& v, int decimals) {
  json a = json::array();
  const double f = std::pow(10.0, decimals);
  for (double x : v) a.push_back(std::isfinite(x) ? json(std::round(x * f) / f) : json(nullptr));
  return a;
}

json curveJson(const BandCurve& c) {
  return {{"x", numbers(c.x, 4)}, {"mean", numbers(c.mean, 5)}, {"lo", numbers(c.lo, 5)}, {"hi", numbers(c.hi, 5)},
          {"n", c.n}};
}

}  // namespace

json comparePageData(const std::vector<RunResult>& results, const std::vector<std::string>& scenes,
                     const std::vector<std::string>& strategies, const std::string& title) {
  json data = {{"format", "nbv-compare/1"}, {"title", title}, {"strategies", strategies}, {"scenes", json::array()}};
  for (const std::string& scene : scenes) {
    const SummaryTable table = summaryTable(results, scene, strategies);
    json s = {{"name", scene}, {"table", {{"columns", table.columns}, {"rows", table.rows}}}, {"strategies", json::array()}};
    for (const std::string& strategy : strategies) {
      const auto runs = select(results, scene, strategy, true);
      if (runs.empty()) continue;
      json seeds = json::array();
      for (const RunResult* r : runs) seeds.push_back(r->seed);
      s["strategies"].push_back({{"name", strategy},
                                 {"seeds", seeds},
                                 {"views", curveJson(coverageByViews(runs))},
                                 {"camera_path_m", curveJson(coverageByDistance(runs, &CoveragePoint::camera_path_m))},
                                 {"pose_distance_m", curveJson(coverageByDistance(runs, &CoveragePoint::pose_distance_m))}});
    }
    data["scenes"].push_back(std::move(s));
  }
  return data;
}

}  // namespace nbv::compare
