// nbv::compare: the strategy table and its overlays (against the real config loader), the seed
// and list parsers, the resume rule on run directories, the csv/summary writers and the curves
// on hand-made records whose means, sds and bands are known.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/expect_input_error.hpp"
#include "nbv/compare/grid.hpp"
#include "nbv/compare/results.hpp"
#include "nbv/compare/slurm.hpp"
#include "nbv/compare/strategies.hpp"
#include "nbv/core/data_path.hpp"
#include "nbv/simulation/run_config.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace nbv;
using namespace nbv::compare;
using nbv::test::expectInputError;

namespace {

std::string readText(const std::string& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("nbv_compare_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string l; std::getline(ss, l);) out.push_back(l);
  return out;
}

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::size_t at = 0;
  while (true) {
    const auto comma = line.find(',', at);
    out.push_back(line.substr(at, comma == std::string::npos ? std::string::npos : comma - at));
    if (comma == std::string::npos) return out;
    at = comma + 1;
  }
}

const Strategy& byName(const std::string& name) {
  for (const auto& s : strategies())
    if (s.name == name) return s;
  throw std::logic_error(name);
}

}  // namespace

// ------------------------------------------------------------------------------ the table

TEST(CompareStrategies, TheFifteenInOrder) {
  std::vector<std::string> names;
  for (const auto& s : strategies()) names.push_back(s.name);
  EXPECT_EQ(names, (std::vector<std::string>{"paper", "default", "per_pixel", "oa", "uv", "rsv", "rse", "pc", "vgaf",
                                             "ae", "oa_paper", "uv_paper", "rse_paper", "random", "frontier"}));
}

TEST(CompareStrategies, Overlays) {
  EXPECT_EQ(byName("paper").config_file, "configs/paper.yaml");
  EXPECT_TRUE(byName("paper").settings.empty());
  EXPECT_TRUE(byName("default").config_file.empty());
  EXPECT_TRUE(byName("default").settings.empty());
  ASSERT_EQ(byName("per_pixel").settings.size(), 2u);
  EXPECT_EQ(byName("per_pixel").settings[0].key, "evaluation.type");
  EXPECT_EQ(byName("per_pixel").settings[0].value, "per_pixel");
  EXPECT_EQ(byName("per_pixel").settings[1].key, "evaluation.pixel_stride");  // the metrics' ray grid
  EXPECT_EQ(byName("per_pixel").settings[1].value, "4");
  for (const char* m : {"oa", "uv", "rsv", "rse", "pc", "vgaf", "ae", "oa_paper", "uv_paper", "rse_paper", "frontier"}) {
    const Strategy& s = byName(m);
    EXPECT_TRUE(s.config_file.empty()) << m;
    ASSERT_EQ(s.settings.size(), 3u) << m;
    EXPECT_EQ(s.settings[0].key, "evaluation.type");
    EXPECT_EQ(s.settings[0].value, m);
    EXPECT_EQ(s.settings[1].key, "scoring.type");
    EXPECT_EQ(s.settings[1].value, "metric");
    EXPECT_EQ(s.settings[2].key, "evaluation.pixel_stride");  // the reference's subsampled rays
    EXPECT_EQ(s.settings[2].value, "4");
  }
  ASSERT_EQ(byName("random").settings.size(), 1u);
  EXPECT_EQ(byName("random").settings[0].key, "scoring.type");
  EXPECT_EQ(byName("random").settings[0].value, "random");
}

// Each strategy over configs/default.yaml, read by the simulator's loader: either its keys hold
// the overlay's values, or (an evaluator or scorer not built yet) the loader's error names the
// key and the value. Never a silent default.
TEST(CompareStrategies, EveryOverlayReachesTheLoader) {
  const std::string base = readText(dataPath("configs/default.yaml"));
  for (const Strategy& s : strategies()) {
    const std::string text = s.config_file.empty() ? base : readText(dataPath(s.config_file));
    const std::string yaml = applySettings(text, s.name, s.settings);
    try {
      const json cfg = simulation::toJson(simulation::parseRunConfig(yaml, s.name));
      for (const Setting& k : s.settings) {
        const auto dot = k.key.find('.');
        // The overlay's values are YAML scalars: compare numbers as the loader read them.
        const json& got = cfg.at(k.key.substr(0, dot)).at(k.key.substr(dot + 1));
        EXPECT_EQ(got.is_string() ? got.get<std::string>() : got.dump(), k.value) << s.name << ": " << k.key;
      }
    } catch (const InputError& e) {
      ASSERT_FALSE(s.settings.empty()) << s.name << ": " << e.what();
      const std::string msg = e.what();
      bool named = false;
      for (const Setting& k : s.settings)
        named |= msg.find(k.key.substr(k.key.find('.') + 1)) != std::string::npos && msg.find(k.value) != std::string::npos;
      EXPECT_TRUE(named) << s.name << ": " << msg;
    }
  }
  // The paper strategy is configs/paper.yaml itself.
  const auto paper = simulation::parseRunConfig(readText(dataPath("configs/paper.yaml")), "paper");
  EXPECT_EQ(simulation::toYaml(simulation::parseRunConfig(applySettings(readText(dataPath("configs/paper.yaml")), "p", {}), "p")),
            simulation::toYaml(paper));
}

TEST(CompareStrategies, ApplySettingsSetsCreatesAndKeeps) {
  const std::string base = "seed: 3\nevaluation:\n  type: voxel_sorting\n  threads: 0\n";
  const auto cfg = simulation::parseRunConfig(
      applySettings(base, "b.yaml", {{"evaluation.type", "per_pixel"}, {"map.threads", "1"}, {"scoring.w", "0.25"}}), "x");
  EXPECT_EQ(cfg.exploration.seed, 3u);                                     // kept
  EXPECT_EQ(simulation::toJson(cfg)["evaluation"]["type"], "per_pixel");   // replaced
  EXPECT_EQ(simulation::toJson(cfg)["map"]["threads"], 1);                 // section created
  EXPECT_DOUBLE_EQ(simulation::toJson(cfg)["scoring"]["w"].get<double>(), 0.25);
  // An empty base is an empty map.
  EXPECT_EQ(simulation::toJson(simulation::parseRunConfig(applySettings("", "e", {{"seed", "5"}}), "e"))["seed"], 5);
}

TEST(CompareStrategies, ApplySettingsBadBase) {
  expectInputError([] { applySettings("map: [1, 2\n", "broken.yaml", {{"map.threads", "1"}}); }, {"broken.yaml", "YAML"});
  expectInputError([] { applySettings("- 1\n- 2\n", "list.yaml", {}); }, {"list.yaml", "map"});
  expectInputError([] { applySettings("map: 3\n", "scalar.yaml", {{"map.threads", "1"}}); }, {"scalar.yaml", "map", "map.threads"});
}

TEST(CompareStrategies, Select) {
  EXPECT_EQ(selectStrategies("all").size(), 15u);
  const auto two = selectStrategies("random,paper,random");
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0].name, "paper");  // the table's order
  EXPECT_EQ(two[1].name, "random");
  expectInputError([] { selectStrategies("default,bogus"); }, {"--strategies", "unknown strategy 'bogus'", "frontier"});
  expectInputError([] { selectStrategies("default,,oa"); }, {"--strategies", "empty item"});
  expectInputError([] { selectStrategies(""); }, {"--strategies"});
}

TEST(CompareStrategies, PythonStrategiesTakeTheirBaseStrategysConfig) {
  const auto s = selectStrategies("py:my.metrics:gain@uv,uv,py:m:f,py:m:f");
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].name, "uv");  // built-ins first, in the table's order, then Python ones as given
  EXPECT_TRUE(s[0].python_ranking.empty());
  EXPECT_EQ(s[1].name, "py:my.metrics:gain@uv");
  EXPECT_EQ(s[1].python_ranking, "my.metrics:gain");
  EXPECT_EQ(s[1].config_file, byName("uv").config_file);
  ASSERT_EQ(s[1].settings.size(), byName("uv").settings.size());
  for (std::size_t i = 0; i < s[1].settings.size(); ++i) EXPECT_EQ(s[1].settings[i].value, byName("uv").settings[i].value);
  EXPECT_EQ(s[2].name, "py:m:f");
  EXPECT_EQ(s[2].python_ranking, "m:f");
  EXPECT_TRUE(s[2].settings.empty());  // `default`'s config
  expectInputError([] { selectStrategies("py:nomodule"); }, {"--strategies", "'py:nomodule'", "package.module:function"});
  expectInputError([] { selectStrategies("py::f"); }, {"--strategies", "py:package.module:function"});
  expectInputError([] { selectStrategies("py:m:"); }, {"--strategies", "py:package.module:function"});
  expectInputError([] { selectStrategies("py:m:f@bogus"); }, {"--strategies", "unknown strategy 'bogus'"});
}

TEST(CompareProtocols, BudgetTurnsTheStopRulesOffAndExcludesVisitedViews) {
  EXPECT_TRUE(protocolSettings("stop", 0.1).empty());
  const auto b = protocolSettings("budget:20", 0.1);
  ASSERT_EQ(b.size(), 4u);
  EXPECT_EQ(b[0].key, "stop.max_iterations");
  EXPECT_EQ(b[0].value, "20");
  EXPECT_EQ(b[1].key, "stop.score_threshold");
  EXPECT_EQ(b[1].value, "0");
  EXPECT_EQ(b[2].key, "stop.stall_iterations");
  EXPECT_EQ(b[2].value, "0");
  EXPECT_EQ(b[3].key, "sampling.exclude_visited_m");
  // The real loader takes them.
  const auto c = simulation::parseRunConfig(applySettings(readText(dataPath("configs/default.yaml")), "default.yaml", b), "t");
  EXPECT_EQ(c.exploration.stop.max_iterations, 20);
  EXPECT_EQ(c.exploration.stop.score_threshold, 0.0);
  EXPECT_EQ(c.exploration.stop.stall_iterations, 0);
  EXPECT_DOUBLE_EQ(c.exploration.sampling.exclude_visited_m, 0.1);
  for (const char* bad : {"budget", "budget:", "budget:0", "budget:x", "budget:100000", "fixed"})
    expectInputError([&] { protocolSettings(bad, 0.1); }, {"--protocol", bad});
  expectInputError([] { protocolSettings("budget:5", -1); }, {"--exclude-visited-m"});
}

TEST(CompareSeeds, Parse) {
  EXPECT_EQ(parseSeeds("1-6"), (std::vector<std::uint64_t>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(parseSeeds("7"), (std::vector<std::uint64_t>{7}));
  EXPECT_EQ(parseSeeds("4,1-2,2"), (std::vector<std::uint64_t>{4, 1, 2}));
  EXPECT_EQ(parseSeeds("0-0"), (std::vector<std::uint64_t>{0}));
  expectInputError([] { parseSeeds("3-1"); }, {"--seeds", "'3-1'", "empty range"});
  expectInputError([] { parseSeeds("x"); }, {"--seeds", "'x' is not a seed"});
  expectInputError([] { parseSeeds("1-x"); }, {"--seeds", "'x' is not a seed"});
  expectInputError([] { parseSeeds("-3"); }, {"--seeds", "not a seed"});
  expectInputError([] { parseSeeds("1.5"); }, {"--seeds", "'1.5'"});
  expectInputError([] { parseSeeds(""); }, {"--seeds"});
  expectInputError([] { parseSeeds("1-1000000"); }, {"--seeds", "100000"});
}

// ------------------------------------------------------------------------------ the grid

TEST(CompareGrid, PlanAndLabels) {
  const auto g = planGrid("/o", {"a", "b"}, {"paper", "oa"}, {1, 2, 3});
  ASSERT_EQ(g.size(), 12u);
  EXPECT_EQ(g[0].dir, "/o/runs/a/paper/seed_1");
  EXPECT_EQ(g[4].dir, "/o/runs/a/oa/seed_2");
  EXPECT_EQ(g[11].dir, "/o/runs/b/oa/seed_3");
  EXPECT_EQ(g[4].label(), "a/oa/seed 2");
}

TEST(CompareGrid, GridFileRoundTripAndCellOrder) {
  GridSpec spec;
  spec.title = "t";
  spec.scenes = {{"a", "/s/a.yaml"}, {"bin_picking", "bin_picking"}};
  spec.strategies = {"paper", "oa"};
  spec.seeds = {3, 1};
  spec.run_reports = true;
  const fs::path d = freshDir("gridfile");
  const std::string file = gridFile(d.string());
  EXPECT_EQ(file, (d / "grid.json").string());
  std::ofstream(file) << gridSpecJson(spec);
  const GridSpec back = readGridSpec(file);
  EXPECT_EQ(back.title, "t");
  ASSERT_EQ(back.scenes.size(), 2u);
  EXPECT_EQ(back.scenes[0].label, "a");
  EXPECT_EQ(back.scenes[0].arg, "/s/a.yaml");
  EXPECT_EQ(back.scenes[1].arg, "bin_picking");
  EXPECT_EQ(back.strategies, spec.strategies);
  EXPECT_EQ(back.seeds, (std::vector<std::uint64_t>{3, 1}));  // the given order: it is the cells' order
  EXPECT_TRUE(back.run_reports);
  // A cell number is the run's index in planGrid's order, from the file as from the command line.
  const auto g = planGrid("/o", back);
  ASSERT_EQ(g.size(), 8u);
  EXPECT_EQ(g[1].dir, "/o/runs/a/paper/seed_1");
  EXPECT_EQ(g[6].dir, "/o/runs/bin_picking/oa/seed_3");
  fs::remove_all(d);
}

TEST(CompareGrid, BadGridFileNamesFileAndField) {
  const fs::path d = freshDir("badgrid");
  const std::string file = (d / "grid.json").string();
  expectInputError([&] { readGridSpec(file); }, {file, "cannot open"});
  const auto withText = [&](const std::string& text) {
    std::ofstream(file) << text;
    return [&] { readGridSpec(file); };
  };
  GridSpec spec;
  spec.scenes = {{"a", "a"}};
  spec.strategies = {"oa"};
  spec.seeds = {1};
  json good = json::parse(gridSpecJson(spec));
  const auto edited = [&](const std::function<void(json&)>& edit) {
    json j = good;
    edit(j);
    return withText(j.dump());
  };
  expectInputError(withText("{\"format\": "), {file, "not valid JSON"});
  expectInputError(edited([](json& j) { j["format"] = "nbv-compare-grid/0"; }), {file, "format", "nbv-compare-grid/0"});
  expectInputError(edited([](json& j) { j.erase("seeds"); }), {file, "seeds: missing"});
  expectInputError(edited([](json& j) { j["seeds"] = {1, -2}; }), {file, "seeds[1]", "-2"});
  expectInputError(edited([](json& j) { j["scenes"][0].erase("scene"); }), {file, "scenes[0].scene: missing"});
  expectInputError(edited([](json& j) { j["scenes"][0]["label"] = "../x"; }), {file, "scenes[0].label", "'../x'"});
  expectInputError(edited([](json& j) { j["strategies"] = {"oa", 3}; }), {file, "strategies[1]", "a string"});
  expectInputError(edited([](json& j) { j["run_reports"] = "yes"; }), {file, "run_reports", "true or false"});
  fs::remove_all(d);
}

TEST(CompareSlurm, ArraySpecRanges) {
  EXPECT_EQ(arraySpec({0, 1, 2, 3}), "0-3");
  EXPECT_EQ(arraySpec({7, 0, 1, 2, 5, 8, 5}), "0-2,5,7-8");
  EXPECT_EQ(arraySpec({4}), "4");
  EXPECT_EQ(arraySpec({1, 3}), "1,3");
  EXPECT_THROW(arraySpec({}), std::logic_error);
}

TEST(CompareSlurm, ScriptRunsEachCellOnOneCore) {
  SlurmJob job{"/opt/nbv bin/nbv", "/shared/grid", {0, 1, 3}, 8, {{"NBV_DATA_DIR", "/shared/it's"}}};
  const std::string text = slurmScript(job);
  EXPECT_EQ(text.rfind("#!/bin/bash\n", 0), 0u);
  EXPECT_NE(text.find("\n#SBATCH --array=0-1,3%8\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\n#SBATCH --cpus-per-task=1\n"), std::string::npos);
  EXPECT_NE(text.find("\n#SBATCH --output=/shared/grid/slurm/cell_%a.out\n"), std::string::npos);
  EXPECT_EQ(slurmScriptFile("/shared/grid"), "/shared/grid/slurm/compare.sbatch");
  // The environment and the binary are single shell words, whatever they hold.
  EXPECT_NE(text.find("\nexport NBV_DATA_DIR='/shared/it'\\''s'\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nexec '/opt/nbv bin/nbv' compare --cell \"${SLURM_ARRAY_TASK_ID:?"), std::string::npos) << text;
  EXPECT_NE(text.find("--out '/shared/grid'\n"), std::string::npos);
  // No throttle: no %; every #SBATCH line comes before the first command (sbatch stops reading there).
  job.max_running = 0;
  const std::string free = slurmScript(job);
  EXPECT_NE(free.find("#SBATCH --array=0-1,3\n"), std::string::npos);
  EXPECT_LT(free.rfind("#SBATCH"), free.find("\nset -eu"));
  job.out_dir = "/shared/my grid";
  expectInputError([&] { slurmScript(job); }, {"--out", "/shared/my grid", "whitespace"});
  job.out_dir = "/shared/100%";
  expectInputError([&] { slurmScript(job); }, {"--out", "'%'"});
}

namespace {

void writeRun(const fs::path& dir, const std::string& status, const std::string& config) {
  fs::create_directories(dir);
  std::ofstream(dir / "summary.json") << json{{"status", status}}.dump();
  std::ofstream(dir / "config.yaml") << config;
}

}  // namespace

TEST(CompareGrid, RunStateTrustsOnlyFinishedRunsOfTheSameConfig) {
  const fs::path d = freshDir("state");
  EXPECT_EQ(runState((d / "none").string(), "c"), RunState::Missing);
  writeRun(d / "ok", "ok", "seed: 1\n");
  EXPECT_EQ(runState((d / "ok").string(), "seed: 1\n"), RunState::Finished);
  EXPECT_EQ(runState((d / "ok").string(), "seed: 2\n"), RunState::Stale);  // another config
  writeRun(d / "failed", "failed", "c");
  EXPECT_EQ(runState((d / "failed").string(), "c"), RunState::Finished);  // a result, e.g. a collision
  writeRun(d / "running", "running", "c");
  EXPECT_EQ(runState((d / "running").string(), "c"), RunState::Stale);  // killed part way
  writeRun(d / "interrupted", "interrupted", "c");
  EXPECT_EQ(runState((d / "interrupted").string(), "c"), RunState::Stale);
  fs::create_directories(d / "torn");
  std::ofstream(d / "torn" / "summary.json") << "{\"status\": \"o";
  std::ofstream(d / "torn" / "config.yaml") << "c";
  EXPECT_EQ(runState((d / "torn").string(), "c"), RunState::Stale);
  fs::remove_all(d);
}

TEST(CompareGrid, ChildExitCodesAndLog) {
  const fs::path d = freshDir("child");
  const std::string log = (d / "x.log").string();
  EXPECT_EQ(runChild({"/bin/sh", "-c", "echo out; echo err >&2; exit 3"}, log).code, 3);
  EXPECT_EQ(readText(log), "out\nerr\n");
  EXPECT_EQ(runChild({"/bin/sh", "-c", "kill -9 $$"}, log).code, 128 + 9);
  // A busy loop's CPU time is counted (the child's own rusage).
  const ChildResult busy = runChild({"/bin/sh", "-c", "i=0; while [ $i -lt 30000 ]; do i=$((i+1)); done"}, log);
  EXPECT_EQ(busy.code, 0);
  EXPECT_GT(busy.cpu_s, 0.0);
  EXPECT_THROW(runChild({(d / "no_such_program").string()}, log), std::runtime_error);
  fs::remove_all(d);
}

TEST(CompareGrid, PoolRunsEveryTaskOnceAndReportsErrors) {
  std::vector<int> ran(7, 0);
  std::vector<std::size_t> order;
  std::string failed;
  std::size_t last_done = 0;
  runPool(
      7, 3,
      [&](std::size_t i) {
        ++ran[i];
        if (i == 4) throw std::runtime_error("boom");
      },
      [&](std::size_t i, const Progress& p, const std::string& error) {
        order.push_back(i);
        EXPECT_EQ(p.total, 7u);
        EXPECT_EQ(p.done, last_done + 1);
        last_done = p.done;
        if (!error.empty()) failed = std::to_string(i) + ":" + error;
      });
  EXPECT_EQ(ran, std::vector<int>(7, 1));
  EXPECT_EQ(order.size(), 7u);
  EXPECT_EQ(failed, "4:boom");
  EXPECT_EQ(formatDuration(12.4), "12 s");
  EXPECT_EQ(formatDuration(245), "4 min 05 s");
  EXPECT_EQ(formatDuration(3720), "1 h 02 min");
}

// ------------------------------------------------------------------------------ the tables

namespace {

RunResult result(const std::string& scene, const std::string& strategy, std::uint64_t seed, int iterations,
                 std::optional<int> to99, std::vector<CoveragePoint> curve = {}) {
  RunResult r;
  r.scene = scene;
  r.strategy = strategy;
  r.seed = seed;
  r.status = "ok";
  r.iterations = iterations;
  r.views = iterations;
  r.pose_distance_m = 1.5 * iterations;
  r.camera_path_m = 2.0 * iterations;
  r.views_to_90 = 1;
  r.views_to_95 = 2;
  r.views_to_99 = to99;
  r.observable_known_fraction = 0.98;
  r.collisions = 0;
  r.compute_s_per_iteration = 0.25;
  r.stop_reason = "score_below_threshold";
  r.curve = std::move(curve);
  return r;
}

}  // namespace

TEST(CompareTables, MeanSd) {
  EXPECT_FALSE(meanSd({}).has_value());
  EXPECT_DOUBLE_EQ(meanSd({3}).value().sd, 0.0);
  const auto m = meanSd({2, 4, 4, 4, 5, 5, 7, 9}).value();
  EXPECT_DOUBLE_EQ(m.mean, 5.0);
  EXPECT_NEAR(m.sd, std::sqrt(32.0 / 7.0), 1e-12);  // sample sd, n - 1
  EXPECT_EQ(m.n, 8u);
}

// results.csv's columns come from one declaration (declareColumns): names, formats, timing flags.
TEST(CompareTables, CsvColumnsFormatsAndTimingColumnsComeFromTheDeclaration) {
  EXPECT_EQ(csvTimingColumns(), (std::vector<std::string>{"compute_s_per_iteration", "wall_s", "think_s"}));
  EXPECT_EQ(csvColumns().front(), "scene");
  EXPECT_EQ(csvColumns().size(), 17u);
  RunResult r;
  r.scene = "a,b";
  r.strategy = "s";
  r.seed = 18446744073709551615ull;
  r.status = "ok";
  r.pose_distance_m = 1.0 / 3.0;
  r.compute_s_per_iteration = 0.123456;
  r.wall_s = 2.5;
  r.stop_reason = "max_iterations";
  const auto ls = lines(resultsCsv({r}));
  ASSERT_EQ(ls.size(), 2u);
  EXPECT_EQ(ls[1], "\"a,b\",s,18446744073709551615,ok,,,0.3333333333,,,,,,,0.1235,max_iterations,2.500,");
}

TEST(CompareTables, CsvOneRowPerRunNeverReachedEmpty) {
  std::vector<RunResult> rs = {result("s", "default", 1, 4, 3), result("s", "default", 2, 6, std::nullopt)};
  RunResult crashed;
  crashed.scene = "s";
  crashed.strategy = "oa";
  crashed.seed = 1;
  crashed.status = "error";
  rs.push_back(crashed);
  const auto ls = lines(resultsCsv(rs));
  ASSERT_EQ(ls.size(), 4u);
  const auto header = cells(ls[0]);
  EXPECT_EQ(header, csvColumns());
  for (const char* c : {"scene", "strategy", "seed", "iterations", "pose_distance_m", "camera_path_m", "views_to_90",
                        "views_to_95", "views_to_99", "observable_known_fraction", "collisions",
                        "compute_s_per_iteration", "stop_reason"})
    EXPECT_NE(std::find(header.begin(), header.end(), c), header.end()) << c;
  const auto col = [&](const char* name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const auto a = cells(ls[1]), b = cells(ls[2]), c = cells(ls[3]);
  ASSERT_EQ(a.size(), header.size());
  EXPECT_EQ(a[col("seed")], "1");
  EXPECT_EQ(a[col("iterations")], "4");
  EXPECT_EQ(a[col("pose_distance_m")], "6");
  EXPECT_EQ(a[col("views_to_99")], "3");
  EXPECT_EQ(b[col("views_to_99")], "");  // never reached: empty, not 0
  EXPECT_EQ(b[col("observable_known_fraction")], "0.98");
  EXPECT_EQ(b[col("compute_s_per_iteration")], "0.2500");
  EXPECT_EQ(b[col("stop_reason")], "score_below_threshold");
  EXPECT_EQ(c[col("status")], "error");
  EXPECT_EQ(c[col("iterations")], "");
}

TEST(CompareTables, SummaryMeanSdPerSceneAndStrategy) {
  const std::vector<RunResult> rs = {result("s1", "default", 1, 4, 3), result("s1", "default", 2, 6, std::nullopt),
                                     result("s1", "default", 3, 8, 5), result("s1", "oa", 1, 5, std::nullopt),
                                     result("s2", "oa", 1, 7, 7)};
  const std::string md = summaryMarkdown(rs, {"s1", "s2"}, {"default", "oa"}, "title");
  const auto ls = lines(md);
  const auto row = [&](const std::string& scene, const std::string& strategy) {
    bool in = false;
    for (const auto& l : ls) {
      if (l.rfind("## ", 0) == 0) in = l == "## " + scene;
      if (in && l.rfind("| " + strategy + " |", 0) == 0) return l;
    }
    return std::string();
  };
  const std::string d = row("s1", "default");
  // iterations 4, 6, 8: mean 6, sd 2; pose distance 1.5x: 9 ± 3; camera path 2x: 12 ± 4.
  EXPECT_NE(d.find("| 3 | 6.00 ± 2.00 | 9.00 ± 3.00 | 12.00 ± 4.00 |"), std::string::npos) << d;
  // views to 99: 3 and 5 reached (mean 4, sd 1.41), one never.
  EXPECT_NE(d.find("4.0 ± 1.4 (2/3)"), std::string::npos) << d;
  EXPECT_NE(d.find("98.00 ± 0.00"), std::string::npos) << d;
  EXPECT_NE(d.find("score_below_threshold ×3"), std::string::npos) << d;
  EXPECT_NE(row("s1", "oa").find("never (0/1)"), std::string::npos) << row("s1", "oa");
  EXPECT_NE(row("s2", "oa").find("| 1 | 7.00 ± 0.00 |"), std::string::npos) << row("s2", "oa");
  EXPECT_EQ(row("s2", "default"), "");  // no runs of it there: no row
  EXPECT_NE(md.find("## s1"), std::string::npos);
  EXPECT_LT(md.find("## s1"), md.find("## s2"));
}

TEST(CompareTables, ReadRunResultFromSummary) {
  const fs::path d = freshDir("read");
  json s = {{"status", "ok"}, {"iterations", 3}, {"views", 2}, {"pose_distance_m", 1.25}, {"camera_path_m", 2.5},
            {"views_to_90", 1}, {"views_to_95", 2}, {"views_to_99", nullptr}, {"observable_known_fraction", 0.96},
            {"collisions", 0}, {"stop_reason", "score_below_threshold"}, {"error", nullptr}};
  s["per_iteration"] = json::array(
      {{{"visited", true}, {"sample_ms", 100}, {"eval_ms", 200}, {"plan_ms", 100}, {"observable_known_fraction", 0.8},
        {"pose_distance_m", 0.5}, {"camera_path_m", 1.0}},
       {{"visited", true}, {"sample_ms", 50}, {"eval_ms", 50}, {"plan_ms", 100}, {"observable_known_fraction", 0.96},
        {"pose_distance_m", 1.25}, {"camera_path_m", 2.5}},
       {{"visited", false}, {"sample_ms", 0}, {"eval_ms", 0}, {"plan_ms", 0}, {"observable_known_fraction", 0.96},
        {"pose_distance_m", 1.25}, {"camera_path_m", 2.5}}});
  std::ofstream(d / "summary.json") << s.dump();
  const RunResult r = readRunResult(d.string(), "sc", "st", 4);
  EXPECT_EQ(r.status, "ok");
  EXPECT_EQ(r.iterations, 3);
  EXPECT_FALSE(r.views_to_99.has_value());
  EXPECT_NEAR(r.compute_s_per_iteration.value(), (0.4 + 0.2 + 0.0) / 3, 1e-12);
  ASSERT_EQ(r.curve.size(), 3u);
  EXPECT_EQ(r.curve[0].views, 1);
  EXPECT_EQ(r.curve[2].views, 2);  // not visited: the count stays
  std::ofstream(d / "summary.json") << json{{"status", "running"}}.dump();
  const RunResult half = readRunResult(d.string(), "sc", "st", 4);
  EXPECT_EQ(half.status, "error");
  EXPECT_NE(half.error.find("running"), std::string::npos);
  EXPECT_EQ(readRunResult((d / "none").string(), "sc", "st", 4).status, "error");
  fs::remove_all(d);
}

TEST(CompareTables, IncludedHumanRunIsAStrategyWithThinkTimeApart) {
  const fs::path d = freshDir("included");
  json s = {{"status", "ok"}, {"scene", "shelf"}, {"seed", 3}, {"iterations", 2}, {"views", 2}, {"pose_distance_m", 1.0},
            {"camera_path_m", 2.0}, {"observable_known_fraction", 0.9}, {"collisions", 0}, {"stop_reason", "stopped_by_chooser"},
            {"error", nullptr}, {"total_time_s", 40.0}, {"explorer", "human"}, {"condition", "blind"},
            {"think_time_s", {10.0, 20.0}}, {"think_time_total_s", 30.0}};
  // The think time is inside eval_ms (the ranking): the engine's compute leaves it out.
  s["per_iteration"] = json::array({{{"visited", true}, {"sample_ms", 100}, {"eval_ms", 10200}, {"plan_ms", 100}},
                                    {{"visited", true}, {"sample_ms", 100}, {"eval_ms", 20200}, {"plan_ms", 100}}});
  std::ofstream(d / "summary.json") << s.dump();
  const RunResult r = readIncludedRun(d.string());
  EXPECT_EQ(r.strategy, "human:blind");
  EXPECT_EQ(r.scene, "shelf");
  EXPECT_EQ(r.seed, 3u);
  EXPECT_EQ(r.wall_s, 40.0);
  EXPECT_EQ(r.think_s, 30.0);
  EXPECT_NEAR(r.compute_s_per_iteration.value(), 0.4, 1e-9);
  RunResult engine = result("shelf", "default", 1, 4, 3);
  engine.wall_s = 5.0;
  const std::string md = summaryMarkdown({engine, r}, {"shelf"}, {"default", "human:blind"}, "t");
  EXPECT_NE(md.find("| human:blind | 1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 40.0 ± 0.0 | 30.0 ± 0.0 |"), std::string::npos) << md;  // wall, then think apart
  EXPECT_NE(md.find("| 5.0 ± 0.0 | – |"), std::string::npos) << md;           // the engine thinks no time
  const std::string csv = resultsCsv({r});
  EXPECT_NE(csv.find(",40.000,30.000\n"), std::string::npos) << csv;
  // An unfinished or missing run is refused by name, not left out silently.
  std::ofstream(d / "summary.json") << json{{"status", "interrupted"}}.dump();
  EXPECT_THROW(readIncludedRun(d.string()), InputError);
  EXPECT_THROW(readIncludedRun((d / "none").string()), InputError);
  fs::remove_all(d);
}

TEST(CompareCurves, BandOverSeeds) {
  // Seed 1: 0.5 after view 1, 0.9 after view 2 (then stops). Seed 2: 0.7, 0.8, 1.0 after 3 views.
  RunResult a = result("s", "x", 1, 2, std::nullopt, {{1, 1.0, 2.0, 0.5}, {2, 2.0, 4.0, 0.9}});
  RunResult b = result("s", "x", 2, 3, std::nullopt, {{1, 0.5, 1.0, 0.7}, {2, 1.5, 3.0, 0.8}, {3, 3.0, 6.0, 1.0}});
  const BandCurve v = coverageByViews({&a, &b});
  ASSERT_EQ(v.x, (std::vector<double>{0, 1, 2, 3}));
  EXPECT_EQ(v.n, (std::vector<int>{0, 2, 2, 2}));
  EXPECT_TRUE(std::isnan(v.mean[0]));
  EXPECT_DOUBLE_EQ(v.mean[1], 0.6);
  EXPECT_DOUBLE_EQ(v.lo[1], 0.5);
  EXPECT_DOUBLE_EQ(v.hi[1], 0.7);
  EXPECT_DOUBLE_EQ(v.mean[2], 0.85);
  EXPECT_DOUBLE_EQ(v.mean[3], 0.95);  // seed 1 keeps its final 0.9
  EXPECT_DOUBLE_EQ(v.lo[3], 0.9);
  EXPECT_DOUBLE_EQ(v.hi[3], 1.0);
  // Camera path on x = 0, 2, 4, 6: at 2 m seed 1 has 0.5 (its first point), seed 2 0.7 (1 m).
  const BandCurve d = coverageByDistance({&a, &b}, &CoveragePoint::camera_path_m, 4);
  ASSERT_EQ(d.x, (std::vector<double>{0, 2, 4, 6}));
  EXPECT_EQ(d.n[0], 0);
  EXPECT_DOUBLE_EQ(d.mean[1], 0.6);
  EXPECT_DOUBLE_EQ(d.mean[2], 0.85);  // 0.9 (4 m) and 0.8 (3 m)
  EXPECT_DOUBLE_EQ(d.mean[3], 0.95);

  const json page = comparePageData({a, b}, {"s"}, {"x", "y"}, "t");
  EXPECT_EQ(page["format"], "nbv-compare/1");
  ASSERT_EQ(page["scenes"].size(), 1u);
  ASSERT_EQ(page["scenes"][0]["strategies"].size(), 1u);  // y has no runs
  EXPECT_EQ(page["scenes"][0]["strategies"][0]["seeds"], json::array({1, 2}));
  EXPECT_TRUE(page["scenes"][0]["strategies"][0]["views"]["mean"][0].is_null());
  EXPECT_DOUBLE_EQ(page["scenes"][0]["strategies"][0]["views"]["mean"][3].get<double>(), 0.95);
}

// Issue 27: a run's curve starts at its start frame (distance 0, 0 views), so the mean over seeds
// is taken over every seed at every x. Two seeds: A 0.90 at the start, 0.95 after view 1 (0.2 m);
// B 0.80 at the start, 0.99 after view 1 (1.0 m). Without the start points the mean at 0.2..1.0 m
// is A alone (0.95), then (0.95 + 0.99) / 2 = 0.97; at 0 nothing. With them: 0.85 at 0, 0.875 at
// 0.2 m (0.95 + 0.80), 0.97 from 1.0 m: non-decreasing.
TEST(CompareCurves, EachRunIsAStepFunctionFromItsStartFrame) {
  const fs::path d = freshDir("start");
  const auto write = [&](const std::string& name, double start, double after, double dist) {
    json s = {{"status", "ok"}, {"views", 1}, {"start_observable_known_fraction", start}};
    s["per_iteration"] = json::array({{{"visited", true}, {"observable_known_fraction", after},
                                       {"pose_distance_m", dist}, {"camera_path_m", dist}}});
    fs::create_directories(d / name);
    std::ofstream(d / name / "summary.json") << s.dump();
    return readRunResult((d / name).string(), "sc", "st", 1);
  };
  const RunResult a = write("a", 0.90, 0.95, 0.2), b = write("b", 0.80, 0.99, 1.0);
  ASSERT_EQ(a.curve.size(), 2u);
  EXPECT_EQ(a.curve[0].views, 0);
  EXPECT_EQ(a.curve[0].pose_distance_m, 0.0);
  EXPECT_EQ(a.curve[0].observable_known, 0.90);
  const BandCurve c = coverageByDistance({&a, &b}, &CoveragePoint::pose_distance_m, 6);  // x 0, 0.2, ... 1.0
  EXPECT_EQ(c.n, (std::vector<int>{2, 2, 2, 2, 2, 2}));
  EXPECT_DOUBLE_EQ(c.mean[0], 0.85);
  EXPECT_DOUBLE_EQ(c.mean[1], 0.875);
  EXPECT_DOUBLE_EQ(c.mean[5], 0.97);
  for (std::size_t i = 1; i < c.mean.size(); ++i) EXPECT_GE(c.mean[i], c.mean[i - 1]) << i;
  const BandCurve v = coverageByViews({&a, &b});
  EXPECT_DOUBLE_EQ(v.mean[0], 0.85);
  EXPECT_DOUBLE_EQ(v.mean[1], 0.97);
  fs::remove_all(d);
}

TEST(CompareTables, ThePageShowsSummaryMdsTable) {
  RunResult a = result("s", "x", 1, 2, std::nullopt, {{1, 1.0, 2.0, 0.5}});
  RunResult b = result("s", "x", 2, 3, std::nullopt, {{1, 0.5, 1.0, 0.7}});
  const std::string md = summaryMarkdown({a, b}, {"s"}, {"x"}, "t");
  const json page = comparePageData({a, b}, {"s"}, {"x"}, "t");
  const json& table = page["scenes"][0]["table"];
  ASSERT_EQ(table["rows"].size(), 1u);
  std::string line = "|";
  for (const auto& cell : table["rows"][0]) line += " " + cell.get<std::string>() + " |";
  EXPECT_NE(md.find(line + "\n"), std::string::npos) << line << "\n" << md;
  std::string header = "|";
  for (const auto& cell : table["columns"]) header += " " + cell.get<std::string>() + " |";
  EXPECT_NE(md.find(header + "\n"), std::string::npos) << header;
}
