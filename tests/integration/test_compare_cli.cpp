// `nbv compare` end to end on a tiny grid (the small scene, the fast config, 2 strategies x 2
// seeds): the files it writes, that a second invocation redoes nothing and gives the same table,
// that a half-written run is redone, and that bad input is exit code 2 naming what is wrong.
#include "nbv/compare/results.hpp"
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "run_nbv.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using nbv::test::runNbv;

namespace {

const std::string kSrc = NBV_SOURCE_DIR;

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("nbv_cmp_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  return d;
}

std::string tinyGrid(const fs::path& out, const std::string& jobs = "2") {
  return "compare --scenes " + kSrc + "/tests/data/scene_small.yaml --strategies per_pixel,default --seeds 1-2 --config " +
         kSrc + "/tests/data/config_fast.yaml --jobs " + jobs + " --out " + out.string();
}

/// results.csv without its timing columns (compare::csvTimingColumns): what must be the same from
/// one invocation to the next.
std::string withoutTimings(const std::string& csv) {
  std::stringstream in(csv), out;
  std::vector<bool> timing;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    if (timing.empty())
      for (const std::string& c : cells) {
        const auto& t = nbv::compare::csvTimingColumns();
        timing.push_back(std::find(t.begin(), t.end(), c) != t.end());
      }
    for (std::size_t n = 0; n < cells.size(); ++n)
      if (n >= timing.size() || !timing[n]) out << cells[n] << ",";
    out << "\n";
  }
  return out.str();
}

int finishedLines(const std::string& output) {
  static const std::regex line(R"(\[\d+/\d+\] scene_small/[a-z_]+/seed \d: )");
  return static_cast<int>(std::distance(std::sregex_iterator(output.begin(), output.end(), line), std::sregex_iterator()));
}

}  // namespace

TEST(CompareCli, TinyGridFilesResumeAndRedo) {
  const fs::path out = freshDir("grid");
  const auto first = runNbv(tinyGrid(out));
  ASSERT_EQ(first.code, 0) << first.output;
  EXPECT_NE(first.output.find("4 runs (1 scenes x 2 strategies x 2 seeds), 0 finished before, 4 to run, 2 at a time"),
            std::string::npos)
      << first.output;
  EXPECT_EQ(finishedLines(first.output), 4) << first.output;
  EXPECT_NE(first.output.find("ETA"), std::string::npos);

  // Every run is a normal run directory, with the strategy's config and the seed.
  for (const char* strategy : {"default", "per_pixel"})
    for (int seed : {1, 2}) {
      const fs::path dir = out / "runs" / "scene_small" / strategy / ("seed_" + std::to_string(seed));
      std::ifstream in(dir / "summary.json");
      ASSERT_TRUE(in.good()) << dir;
      const json s = json::parse(in);
      EXPECT_EQ(s["status"], "ok") << dir;
      EXPECT_EQ(s["seed"], seed);
      EXPECT_EQ(s["config"]["evaluation"]["type"], std::string(strategy) == "default" ? "voxel_sorting" : "per_pixel");
      EXPECT_EQ(s["config"]["evaluation"]["threads"], 1);  // one core per run
      EXPECT_EQ(s["config"]["sampling"]["n_candidates"], 40);  // the base config's
      EXPECT_TRUE(fs::exists(dir / "iterations" / "iter_000.json"));
    }
  EXPECT_TRUE(fs::exists(out / "configs" / "per_pixel.yaml"));

  const std::string csv = readText(out / "results.csv");
  std::stringstream cs(csv);
  std::vector<std::string> rows;
  for (std::string l; std::getline(cs, l);) rows.push_back(l);
  ASSERT_EQ(rows.size(), 5u) << csv;
  EXPECT_EQ(rows[0].rfind("scene,strategy,seed,status,iterations,views,pose_distance_m,camera_path_m,views_to_90,"
                          "views_to_95,views_to_99,observable_known_fraction,collisions,compute_s_per_iteration,stop_reason",
                          0),
            0u);
  // The table's order: default before per_pixel, seeds ascending.
  EXPECT_EQ(rows[1].rfind("scene_small,default,1,ok,", 0), 0u) << rows[1];
  EXPECT_EQ(rows[4].rfind("scene_small,per_pixel,2,ok,", 0), 0u) << rows[4];
  const std::string md = readText(out / "summary.md");
  EXPECT_NE(md.find("## scene_small"), std::string::npos);
  EXPECT_NE(md.find("| default | 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| per_pixel | 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find(" ± "), std::string::npos);
  const std::string html = readText(out / "compare.html");
  EXPECT_NE(html.find("id=\"nbv-data\""), std::string::npos);
  // Self-contained: nothing loaded from elsewhere (the SVG namespace URI is a name, not a load;
  // the browser test checks that no request leaves the file).
  for (const char* ref : {"src=\"http", "href=\"http", "url(http", "@import"})
    EXPECT_EQ(html.find(ref), std::string::npos) << ref;

  // Again: nothing is redone and the table is the same.
  const auto mtime = fs::last_write_time(out / "runs" / "scene_small" / "default" / "seed_1" / "summary.json");
  const auto second = runNbv(tinyGrid(out, "1"));
  ASSERT_EQ(second.code, 0) << second.output;
  EXPECT_NE(second.output.find("4 finished before, 0 to run"), std::string::npos) << second.output;
  EXPECT_EQ(finishedLines(second.output), 0);
  EXPECT_EQ(fs::last_write_time(out / "runs" / "scene_small" / "default" / "seed_1" / "summary.json"), mtime);
  EXPECT_EQ(readText(out / "results.csv"), csv);

  // A run left half-written by a crash (status still "running") is redone, on one job this time,
  // and gives the same figures: runs are reproducible and independent of the parallelism.
  const fs::path torn = out / "runs" / "scene_small" / "per_pixel" / "seed_2";
  json s = json::parse(readText(torn / "summary.json"));
  s["status"] = "running";
  std::ofstream(torn / "summary.json") << s.dump();
  fs::remove_all(torn / "iterations");
  const auto third = runNbv(tinyGrid(out, "1"));
  ASSERT_EQ(third.code, 0) << third.output;
  EXPECT_NE(third.output.find("3 finished before, 1 to run"), std::string::npos) << third.output;
  EXPECT_EQ(finishedLines(third.output), 1);
  EXPECT_NE(third.output.find("scene_small/per_pixel/seed 2: ok"), std::string::npos) << third.output;
  EXPECT_TRUE(fs::exists(torn / "iterations" / "iter_000.json"));
  EXPECT_EQ(withoutTimings(readText(out / "results.csv")), withoutTimings(csv));
  fs::remove_all(out);
}

// The three ways through one grid: the local run, `--cell K` (what a Slurm array task runs) and
// `--collect`, with `--emit slurm` naming only the unfinished cells. The Slurm cluster itself is
// the slurm_grid test (test_slurm_grid.sh).
TEST(CompareCli, CellEmitAndCollectShareTheGrid) {
  const fs::path out = freshDir("cells");
  const std::string grid = "compare --scenes " + kSrc + "/tests/data/scene_small.yaml --strategies default --seeds 1-2 "
                           "--config " + kSrc + "/tests/data/config_fast.yaml --out " + out.string();
  const auto local = runNbv(grid + " --jobs 2");
  ASSERT_EQ(local.code, 0) << local.output;
  const std::string csv = readText(out / "results.csv");
  EXPECT_TRUE(fs::exists(out / "grid.json"));

  const auto all = runNbv("compare --collect " + out.string());
  ASSERT_EQ(all.code, 0) << all.output;
  EXPECT_NE(all.output.find("2 cells (1 scenes x 1 strategies x 2 seeds), 2 finished, 0 missing"), std::string::npos)
      << all.output;
  EXPECT_EQ(readText(out / "results.csv"), csv);
  const auto nothing = runNbv(grid + " --emit slurm");
  ASSERT_EQ(nothing.code, 0) << nothing.output;
  EXPECT_NE(nothing.output.find("2 finished before, 0 in the job array"), std::string::npos) << nothing.output;
  EXPECT_FALSE(fs::exists(out / "slurm" / "compare.sbatch"));

  // Cell 1 (seed 2) gone: collect lists it and fails, the job array holds it alone.
  fs::remove_all(out / "runs" / "scene_small" / "default" / "seed_2");
  const auto partial = runNbv("compare --collect " + out.string());
  EXPECT_EQ(partial.code, 1) << partial.output;
  EXPECT_NE(partial.output.find("missing: cell 1, scene_small/default/seed 2: no summary.json"), std::string::npos)
      << partial.output;
  EXPECT_NE(partial.output.find("sbatch --array=1 "), std::string::npos) << partial.output;
  EXPECT_NE(readText(out / "results.csv").find("scene_small,default,2,error,"), std::string::npos);
  const auto emit = runNbv(grid + " --emit slurm");
  ASSERT_EQ(emit.code, 0) << emit.output;
  const std::string script = readText(out / "slurm" / "compare.sbatch");
  EXPECT_NE(script.find("\n#SBATCH --array=1\n"), std::string::npos) << script;
  EXPECT_NE(script.find(" compare --cell \"${SLURM_ARRAY_TASK_ID"), std::string::npos) << script;

  // The cell runs what the local run ran; a finished cell is kept.
  const auto kept_mtime = fs::last_write_time(out / "runs" / "scene_small" / "default" / "seed_1" / "summary.json");
  const auto kept = runNbv("compare --cell 0 --out " + out.string());
  ASSERT_EQ(kept.code, 0) << kept.output;
  EXPECT_NE(kept.output.find("cell 0 of 2, scene_small/default/seed 1: finished before, kept"), std::string::npos)
      << kept.output;
  EXPECT_EQ(fs::last_write_time(out / "runs" / "scene_small" / "default" / "seed_1" / "summary.json"), kept_mtime);
  const auto redo = runNbv("compare --cell 1 --out " + out.string());
  ASSERT_EQ(redo.code, 0) << redo.output;
  EXPECT_NE(redo.output.find("cell 1 of 2, scene_small/default/seed 2: ok"), std::string::npos) << redo.output;
  const auto again = runNbv("compare --collect " + out.string());
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_EQ(withoutTimings(readText(out / "results.csv")), withoutTimings(csv));

  // Bad input names what is wrong, exit code 2.
  for (const auto& [args, says] : std::vector<std::pair<std::string, std::string>>{
           {"compare --cell 2 --out " + out.string(), "--cell: 2 is not a cell of"},
           {"compare --cell -1 --out " + out.string(), "(0 to 1)"},
           {"compare --cell 0", "--out: required with --cell"},
           {"compare --cell 0 --seeds 1 --out " + out.string(), "excludes"},
           {"compare --collect " + out.string() + "/nowhere", "nowhere/grid.json: cannot open"},
           {grid + " --emit pbs", "--emit"},
       }) {
    const auto r = runNbv(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(says), std::string::npos) << args << "\n" << r.output;
  }
  fs::remove_all(out);
}

TEST(CompareCli, ListStrategies) {
  const auto r = runNbv("compare --list-strategies");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output, "paper\ndefault\nper_pixel\noa\nuv\nrsv\nrse\npc\nvgaf\nae\noa_paper\nuv_paper\nrse_paper\nrandom\nfrontier\n");
}

TEST(CompareCli, BadInputIsExitTwoNamingIt) {
  const fs::path out = freshDir("bad");
  const std::string scene = " --scenes " + kSrc + "/tests/data/scene_small.yaml --out " + out.string();
  struct Case {
    std::string args, says;
  };
  for (const Case& c : std::vector<Case>{
           {scene + " --strategies default,bogus", "unknown strategy 'bogus'"},
           {scene + " --seeds 3-1", "'3-1' is an empty range"},
           {scene + " --seeds x", "'x' is not a seed"},
           {" --scenes no_such_scene --out " + out.string(), "no_such_scene"},
           {" --out " + out.string(), "--scenes: required"},
           {scene + " --config " + out.string() + "/missing.yaml", "missing.yaml"},
       }) {
    const auto r = runNbv("compare" + c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out / "runs")) << "bad input started runs: " << c.args;
  }
  fs::remove_all(out);
}
