// Runs `nbv explore` end to end on a small scene and checks what it writes, that it is
// reproducible, and that bad input fails with exit code 2 and a message naming the key.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>

#include "nbv/io/run_writer.hpp"
#include "run_nbv.hpp"
#include "nbv/map/occupancy_map.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::string kSrc = NBV_SOURCE_DIR;

using nbv::test::Result;
Result run(const std::string& args) { return nbv::test::runNbv(args); }

json readJson(const fs::path& p) {
  std::ifstream in(p);
  EXPECT_TRUE(in.good()) << p;
  return json::parse(in);
}

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("nbv_it_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  return d;
}

std::string smallRun(const fs::path& out, const std::string& extra = "") {
  return "explore --scene " + kSrc + "/tests/data/scene_small.yaml --config " + kSrc +
         "/tests/data/config_fast.yaml --quiet --out " + out.string() + " " + extra;
}

class ExploreSmallScene : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    out_ = freshDir("small_a");
    result_ = run(smallRun(out_));
  }
  static fs::path out_;
  static Result result_;
};
fs::path ExploreSmallScene::out_;
Result ExploreSmallScene::result_;

}  // namespace

TEST_F(ExploreSmallScene, FinishesWithoutCollisionAndWritesEveryFile) {
  ASSERT_EQ(result_.code, 0) << result_.output;
  EXPECT_TRUE(result_.output.empty()) << "--quiet printed: " << result_.output;
  const json s = readJson(out_ / "summary.json");
  EXPECT_EQ(s["format"], "nbv-run/1");
  EXPECT_EQ(s["status"], "ok");
  EXPECT_EQ(s["collisions"], 0);
  for (const char* key : {"scene", "seed", "resolution_m", "exploration_volume_m3", "iterations", "views",
                          "stop_reason", "final_best_score", "known_fraction", "observable_known_fraction",
                          "pose_distance_m", "camera_path_m", "joint_distance_rad", "views_to_90", "views_to_95",
                          "views_to_99", "precision", "recall", "planning_failures", "collisions", "total_time_s",
                          "per_iteration", "grid", "initial_map_rle", "start_camera_pose", "config"})
    EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_FALSE(s.contains("camera_distance_m"));
  EXPECT_EQ(s["seed"], 7);
  // The declared box is 0.6 x 0.8 x 0.5 m; the grid keeps the voxels whose centres lie in it (faces
  // on voxel centres at 40 mm, so half a voxel beyond each face) and exploration_volume_m3 is theirs.
  const auto& box = s["exploration_volume"];
  double declared = 1;
  for (int a = 0; a < 3; ++a) declared *= box["max"][a].get<double>() - box["min"][a].get<double>();
  EXPECT_NEAR(declared, 0.24, 1e-9);
  EXPECT_NEAR(s["exploration_volume_m3"].get<double>(), s["grid"]["count"].get<double>() * 0.04 * 0.04 * 0.04, 1e-9);
  EXPECT_NEAR(s["exploration_volume_m3"].get<double>(),
              s["known_volume_m3"].get<double>() + s["unknown_volume_m3"].get<double>(), 1e-9);
  const int iterations = s["iterations"];
  ASSERT_GE(iterations, 1);
  ASSERT_EQ(s["per_iteration"].size(), static_cast<std::size_t>(iterations));
  for (const auto& row : s["per_iteration"])
    for (const char* key : {"visited", "best_score", "n_candidates", "n_reachable", "predicted_voxels",
                            "realized_voxels", "precision", "recall", "pose_distance_m", "camera_path_m",
                            "joint_distance_rad", "sample_ms", "eval_ms", "plan_ms", "integrate_ms", "capture_ms"})
      EXPECT_TRUE(row.contains(key)) << key;
  // A visited view took frames: rendering them is timed apart from the map update.
  EXPECT_GT(s["per_iteration"][0]["capture_ms"].get<double>(), 0.0);
  // The first view of a mostly unknown volume must reveal something, and the map must grow.
  EXPECT_GT(s["per_iteration"][0]["realized_voxels"].get<int>(), 0);
  EXPECT_GT(s["known_fraction"].get<double>(), 0.3);
  EXPECT_GT(s["observable_known_fraction"].get<double>(), 0.5);
  EXPECT_LE(s["observable_known_fraction"].get<double>(), 1.0);
  // Both distances: the straight lines between visited poses never exceed the path travelled.
  const double pose_m = s["pose_distance_m"], path_m = s["camera_path_m"];
  EXPECT_GT(pose_m, 0.0);
  EXPECT_LE(pose_m, path_m + 1e-9);
  const int views = s["views"];
  ASSERT_GE(views, 1);
  EXPECT_LE(views, iterations);
  EXPECT_GE(views, iterations - 1);  // at most a last iteration that decided to stop before moving
  int visited_rows = 0;
  for (const auto& row : s["per_iteration"]) visited_rows += row["visited"].get<bool>() ? 1 : 0;
  EXPECT_EQ(visited_rows, views);
  const json& last_row = s["per_iteration"].back();
  EXPECT_NEAR(last_row["pose_distance_m"].get<double>(), pose_m, 1e-9);
  EXPECT_NEAR(last_row["camera_path_m"].get<double>(), path_m, 1e-9);

  // views_to_X, recomputed from the per-iteration observable known fraction (visited rows only).
  for (const auto& [key, level] : {std::pair<const char*, double>{"views_to_90", 0.90}, {"views_to_95", 0.95},
                                   {"views_to_99", 0.99}}) {
    json expect = nullptr;
    int seen = 0;
    for (const auto& row : s["per_iteration"]) {
      if (!row["visited"].get<bool>()) continue;
      ++seen;
      if (row["observable_known_fraction"].get<double>() >= level) {
        expect = seen;
        break;
      }
    }
    // 0 when the start frame already got there (then the first visited row is there too).
    if (s[key] == 0) {
      EXPECT_FALSE(expect.is_null()) << key;
    } else {
      EXPECT_EQ(s[key], expect) << key;
    }
  }

  // iterations.csv: a header and one row per iteration, with the new columns.
  std::ifstream csv(out_ / "iterations.csv");
  std::string line, header;
  std::getline(csv, header);
  for (const char* col : {"visited", "pose_distance_m", "camera_path_m", "joint_distance_rad", "precision", "recall"})
    EXPECT_NE(("," + header + ",").find(std::string(",") + col + ","), std::string::npos) << col;
  EXPECT_EQ(header.find("camera_distance_m"), std::string::npos);
  int lines = 1;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, iterations + 1);
  // Prediction precision / recall of the run, recomputed from the iteration files' voxel sets.
  std::size_t hits = 0, n_expected = 0, n_realized = 0;
  for (int i = 0; i < iterations; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "iter_%03d.json", i);
    const json it = readJson(out_ / "iterations" / name);
    EXPECT_FALSE(it["candidates"].empty());
    // Valid candidates only: the sampler redraws poses whose goal fails the planner's collision
    // check, so no candidate is ruled out for its goal and none fails to plan for it.
    const json& sm = it["sampling"];
    EXPECT_EQ(sm["kept"].get<std::size_t>(), it["candidates"].size());
    EXPECT_EQ(sm["attempts"].get<std::size_t>(),
              sm["kept"].get<std::size_t>() + sm["unreachable"].get<std::size_t>() +
                  sm["implausible"].get<std::size_t>() + sm["out_of_hemisphere"].get<std::size_t>() +
                  sm["too_close"].get<std::size_t>() + sm["too_low"].get<std::size_t>() +
                  sm["goal_in_collision"].get<std::size_t>());
    EXPECT_EQ(sm["goal_in_collision"], s["per_iteration"][static_cast<std::size_t>(i)]["goals_in_collision"]);
    for (const json& c : it["candidates"]) {
      EXPECT_NE(c["plan_status"], "goal_in_collision");
      EXPECT_NE(c["plan_status"], "invalid_goal");
    }
    EXPECT_EQ(it["visited"], s["per_iteration"][static_cast<std::size_t>(i)]["visited"]);
    // A visited view was chosen; only a last iteration that stopped before moving may have none.
    if (it["visited"].get<bool>() || i + 1 < iterations) {
      EXPECT_FALSE(it["chosen"].is_null()) << i;
    }
    if (it["visited"].get<bool>()) {
      const auto e = it["expected_voxels"].get<std::vector<std::size_t>>();
      const auto r = it["realized_voxels"].get<std::vector<std::size_t>>();
      const std::set<std::size_t> es(e.begin(), e.end()), rs(r.begin(), r.end());
      for (std::size_t v : es) hits += rs.count(v);
      n_expected += es.size();
      n_realized += rs.size();
    }
    const std::size_t count = s["grid"]["count"];
    EXPECT_EQ(nbv::io::runLengthDecode(it["map_after_rle"].get<std::vector<std::int64_t>>()).size(), count);
  }
  ASSERT_GT(n_expected, 0u);
  ASSERT_GT(n_realized, 0u);
  EXPECT_NEAR(s["precision"].get<double>(), double(hits) / double(n_expected), 1e-12);
  EXPECT_NEAR(s["recall"].get<double>(), double(hits) / double(n_realized), 1e-12);
  // final.bt is a valid OctoMap file that our validating loader accepts.
  nbv::map::MapConfig mc;
  mc.resolution_m = s["resolution_m"];
  nbv::Aabb vol{nbv::Vec3(0.7, -0.4, 0.4), nbv::Vec3(1.3, 0.4, 0.9)};
  auto m = nbv::map::loadOccupancyMap((out_ / "final.bt").string(), mc, vol);
  // final.bt holds exactly the map the summary describes: the same known fraction, and voxel for
  // voxel the states of the last iteration's map (nothing changes the map after it).
  EXPECT_EQ(m->stats().knownFraction(), s["known_fraction"].get<double>());
  const json last = readJson(out_ / "iterations" / ("iter_" + std::string(iterations < 10 ? "00" : "0") +
                                                    std::to_string(iterations - 1) + ".json"));
  const auto states = nbv::io::runLengthDecode(last["map_after_rle"].get<std::vector<std::int64_t>>());
  ASSERT_EQ(states.size(), m->explorationStates().size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < states.size(); ++i)
    differ += states[i] != static_cast<std::int64_t>(m->explorationStates()[i]);
  EXPECT_EQ(differ, 0u) << "final.bt and the last map_after_rle differ";
  EXPECT_TRUE(fs::exists(out_ / "config.yaml"));
  // poses.csv: a header and every visited view. Table 1's distance is the sum of the straight
  // lines between them, from the start camera pose on.
  std::ifstream poses(out_ / "poses.csv");
  std::getline(poses, header);
  EXPECT_EQ(header.rfind("iteration,x,y,z,", 0), 0u) << header;
  const auto start = s["start_camera_pose"]["position"].get<std::vector<double>>();
  ASSERT_EQ(start.size(), 3u);
  double px = start[0], py = start[1], pz = start[2], sum = 0;
  int pose_lines = 0;
  while (std::getline(poses, line)) {
    ++pose_lines;
    std::stringstream ss(line);
    std::string cell;
    double xyz[3];
    std::getline(ss, cell, ',');  // iteration
    for (double& c : xyz) {
      std::getline(ss, cell, ',');
      c = std::stod(cell);
    }
    sum += std::sqrt((xyz[0] - px) * (xyz[0] - px) + (xyz[1] - py) * (xyz[1] - py) + (xyz[2] - pz) * (xyz[2] - pz));
    px = xyz[0], py = xyz[1], pz = xyz[2];
  }
  EXPECT_EQ(pose_lines, views);
  EXPECT_NEAR(pose_m, sum, 1e-9 * views) << "pose_distance_m is not the sum of the straight lines of poses.csv";
}

TEST_F(ExploreSmallScene, SameSeedSameRun) {
  ASSERT_EQ(result_.code, 0) << result_.output;
  const fs::path again = freshDir("small_b");
  const Result r = run(smallRun(again));
  ASSERT_EQ(r.code, 0) << r.output;
  const json a = readJson(out_ / "summary.json"), b = readJson(again / "summary.json");
  ASSERT_EQ(a["iterations"], b["iterations"]);
  EXPECT_EQ(a["stop_reason"], b["stop_reason"]);
  EXPECT_EQ(a["known_fraction"], b["known_fraction"]);
  EXPECT_EQ(a["views"], b["views"]);
  EXPECT_EQ(a["pose_distance_m"], b["pose_distance_m"]);
  EXPECT_EQ(a["camera_path_m"], b["camera_path_m"]);
  for (std::size_t i = 0; i < a["per_iteration"].size(); ++i) {
    EXPECT_EQ(a["per_iteration"][i]["best_score"], b["per_iteration"][i]["best_score"]) << i;
    EXPECT_EQ(a["per_iteration"][i]["realized_voxels"], b["per_iteration"][i]["realized_voxels"]) << i;
  }
  const json ia = readJson(out_ / "iterations" / "iter_000.json"), ib = readJson(again / "iterations" / "iter_000.json");
  EXPECT_EQ(ia["candidates"], ib["candidates"]);
  EXPECT_EQ(ia["joint_path"], ib["joint_path"]);
}

// Every strategy of docs/STRATEGIES.md beyond Algorithm 1 and per_pixel runs the loop to a stop
// rule on a built-in scene, records its metric per candidate, and fails on nothing (two
// iterations, few candidates, a small camera: this checks the wiring, not the strategies' quality).
TEST(ExploreStrategies, EveryMetricAndRandomRunToAStopRule) {
  const fs::path dir = freshDir("strategies");
  fs::create_directories(dir);
  for (const std::string type : {"oa", "uv", "rsv", "rse", "pc", "vgaf", "ae", "frontier", "random"}) {
    const bool random = type == "random";
    const fs::path cfg = dir / (type + ".yaml");
    std::ofstream(cfg) << "seed: 3\ncamera: {width: 160, height: 120, hfov_deg: 58, vfov_deg: 45}\n"
                       << "sampling:\n  n_candidates: 8\nstop:\n  max_iterations: 2\nevaluation:\n  type: "
                       << (random ? "per_pixel" : type) << "\n  pixel_stride: 4\nscoring:\n  type: "
                       << (random ? "random" : "metric") << "\n";
    const fs::path out = dir / type;
    const Result r = run("explore --quiet --no-oracle --no-report --scene shelf_cabinet --config " + cfg.string() +
                         " --out " + out.string());
    ASSERT_EQ(r.code, 0) << type << ": " << r.output;
    const json s = readJson(out / "summary.json");
    EXPECT_EQ(s["status"], "ok") << type;
    const std::string stop = s["stop_reason"];
    EXPECT_TRUE(stop == "max_iterations" || stop == "score_below_threshold" || stop == "no_progress") << type << ": " << stop;
    EXPECT_GE(s["views"].get<int>(), 1) << type;
    EXPECT_EQ(s["collisions"], 0) << type;
    const json it = readJson(out / "iterations" / "iter_000.json");
    ASSERT_FALSE(it["candidates"].empty()) << type;
    for (const json& c : it["candidates"]) {
      EXPECT_EQ(c.contains("metric"), !random) << type;  // only metric evaluations carry one
      if (!random) {
        EXPECT_GE(c["metric"].get<double>(), 0.0) << type;
      }
    }
  }
}

// Issue 14: the coverage oracle is cached per input; a second run reads it and is the same run.
TEST_F(ExploreSmallScene, ACachedOracleGivesTheSameRunAndNoCacheWritesNothing) {
  ASSERT_EQ(result_.code, 0) << result_.output;
  const fs::path cache = freshDir("oracle_cache"), first = freshDir("cache_1"), second = freshDir("cache_2");
  const std::string small = "explore --scene " + kSrc + "/tests/data/scene_small.yaml --config " + kSrc +
                            "/tests/data/config_fast.yaml --no-report --cache-dir " + cache.string();
  const Result a = run(small + " --out " + first.string());
  ASSERT_EQ(a.code, 0) << a.output;
  EXPECT_EQ(a.output.find("cached)"), std::string::npos) << a.output;
  // The oracle and its lock file (loadOrComputeOracle), nothing else.
  ASSERT_EQ(std::distance(fs::directory_iterator(cache), fs::directory_iterator()), 2);
  const Result b = run(small + " --out " + second.string());
  ASSERT_EQ(b.code, 0) << b.output;
  EXPECT_NE(b.output.find("cached)"), std::string::npos) << b.output;
  const json ref = readJson(out_ / "summary.json"), sa = readJson(first / "summary.json"), sb = readJson(second / "summary.json");
  for (const json* s : {&sa, &sb}) {
    EXPECT_EQ((*s)["observable_voxels"], ref["observable_voxels"]);
    EXPECT_EQ((*s)["observable_known_fraction"], ref["observable_known_fraction"]);
    EXPECT_EQ((*s)["views_to_90"], ref["views_to_90"]);
    ASSERT_EQ((*s)["per_iteration"].size(), ref["per_iteration"].size());
    for (std::size_t i = 0; i < ref["per_iteration"].size(); ++i)
      EXPECT_EQ((*s)["per_iteration"][i]["observable_known_fraction"], ref["per_iteration"][i]["observable_known_fraction"]);
  }
  const fs::path off = freshDir("oracle_cache_off"), third = freshDir("cache_3");
  const Result c = run("explore --scene " + kSrc + "/tests/data/scene_small.yaml --config " + kSrc +
                       "/tests/data/config_fast.yaml --no-report --quiet --no-oracle-cache --cache-dir " + off.string() +
                       " --out " + third.string());
  ASSERT_EQ(c.code, 0) << c.output;
  EXPECT_FALSE(fs::exists(off));
  EXPECT_EQ(readJson(third / "summary.json")["observable_voxels"], ref["observable_voxels"]);
}

// `nbv bench scale` on one tiny case: the JSON has the case's figures and stage times (no timing
// is asserted beyond being measured).
TEST(BenchScale, OneSmallCaseWritesItsFigures) {
  const fs::path dir = freshDir("bench_scale");
  fs::create_directories(dir);
  const fs::path out = dir / "scale.json";
  const Result r = run("bench scale --case " + kSrc + "/tests/data/scene_small.yaml@0.04 --config " + kSrc +
                       "/tests/data/config_fast.yaml --json " + out.string() + " --work-dir " + (dir / "work").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const json doc = readJson(out);
  EXPECT_EQ(doc["format"], "nbv-bench-scale/1");
  ASSERT_EQ(doc["cases"].size(), 1u);
  const json& c = doc["cases"][0];
  EXPECT_EQ(c["scene"], "scene_small");
  EXPECT_EQ(c["status"], "ok");
  EXPECT_EQ(c["exit_code"], 0);
  EXPECT_EQ(c["resolution_m"], 0.04);
  EXPECT_GT(c["wall_s"].get<double>(), 0.0);
  EXPECT_GT(c["peak_rss_mb"].get<double>(), 1.0);
  EXPECT_GT(c["exploration_voxels"].get<int>(), 0);
  EXPECT_GE(c["views"].get<int>(), 1);
  for (const char* stage : {"sample", "evaluate", "plan", "move", "capture", "integrate"})
    EXPECT_TRUE(c["stages_s"].contains(stage)) << stage;
  EXPECT_GT(c["stages_s"]["capture"].get<double>(), 0.0);
  EXPECT_GT(c["stages_s"]["integrate"].get<double>(), 0.0);
  EXPECT_TRUE(doc["fits"].is_array());  // one case: no slope to fit
  EXPECT_TRUE(fs::exists(dir / "work" / "scene_small_40mm" / "summary.json"));
  const Result bad = run("bench scale --case shelf_cabinet");
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("SCENE@RESOLUTION_M"), std::string::npos) << bad.output;
}

TEST(ExploreBadInput, UnknownConfigKeyIsExitTwoNamingTheKey) {
  const fs::path dir = freshDir("badcfg");
  fs::create_directories(dir);
  const fs::path cfg = dir / "bad.yaml";
  std::ofstream(cfg) << "sampling:\n  n_candidatez: 5\n";
  const Result r = run("explore --quiet --no-oracle --scene " + kSrc + "/tests/data/scene_small.yaml --config " +
                       cfg.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("sampling.n_candidatez"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(cfg.string()), std::string::npos) << r.output;
  // The run directory still says what went wrong.
  const json s = readJson(dir / "out" / "summary.json");
  EXPECT_EQ(s["status"], "failed");
  EXPECT_NE(s["error"].get<std::string>().find("n_candidatez"), std::string::npos);
}

TEST(ExploreBadInput, BadValueAndMissingSceneAreExitTwo) {
  const fs::path dir = freshDir("badval");
  fs::create_directories(dir);
  const fs::path cfg = dir / "bad.yaml";
  std::ofstream(cfg) << "map:\n  resolution_m: -0.04\n";
  Result r = run("explore --quiet --no-oracle --config " + cfg.string() + " --out " + (dir / "o1").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("map: resolution_m"), std::string::npos) << r.output;
  r = run("explore --quiet --scene /nonexistent/scene.yaml --out " + (dir / "o2").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/scene.yaml"), std::string::npos) << r.output;
}

// A start configuration that collides with the scene is refused before anything moves: exit 2
// naming the scene file, robot.start_joints and the link, and summary.json says so.
TEST(ExploreBadInput, AStartConfigurationInCollisionIsExitTwoNamingTheLink) {
  const fs::path dir = freshDir("startcol");
  fs::create_directories(dir);
  const fs::path scene = dir / "scene.yaml";
  std::ifstream in(kSrc + "/tests/data/scene_small.yaml");
  std::stringstream text;
  text << in.rdbuf();
  // A pillar around the arm's shoulder (the base stands at the origin).
  std::ofstream(scene) << text.str()
                       << "  - {name: pillar, type: box, size_m: [0.4, 0.4, 0.3], position: [0.0, 0.0, 0.3]}\n";
  const Result r = run("explore --quiet --no-oracle --scene " + scene.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(scene.string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("robot.start_joints"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("collides with the scene"), std::string::npos) << r.output;
  const json s = readJson(dir / "out" / "summary.json");
  EXPECT_EQ(s["status"], "failed");
  EXPECT_NE(s["error"].get<std::string>().find("robot.start_joints"), std::string::npos);
}

// A resolution that does not fit the scene's exploration volume (too coarse: no voxel centre in
// it; too fine: the filter volume over 2^31 voxels) is exit 2 naming the config file, the key,
// the volume and the scene file, and summary.json says so.
TEST(ExploreBadInput, AResolutionThatDoesNotFitTheVolumeNamesTheConfigFileTheKeyAndTheScene) {
  const fs::path dir = freshDir("badres");
  fs::create_directories(dir);
  const std::string scene = kSrc + "/tests/data/scene_small.yaml";
  // The volume named: the exploration volume (too coarse), the filter volume it spans (too fine).
  for (const auto& [name, yaml, what, volume] :
       {std::tuple<std::string, std::string, std::string, std::string>{"coarse", "map: {resolution_m: 5}\n",
                                                                       "5 m is too coarse", "0.6 x 0.8 x 0.5 m"},
        {"fine", "map: {resolution_m: 0.001, filter_scale: 3}\n", "0.001 m is too fine", "1.8 x 2.4 x 1.5 m"}}) {
    const fs::path cfg = dir / (name + ".yaml"), out = dir / name;
    std::ofstream(cfg) << yaml;
    const Result r = run("explore --quiet --no-oracle --scene " + scene + " --config " + cfg.string() + " --out " + out.string());
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(cfg.string() + ": map.resolution_m: " + what), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(volume), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("scene_small.yaml's"), std::string::npos) << r.output;
    const json s = readJson(out / "summary.json");
    EXPECT_EQ(s["status"], "failed");
    EXPECT_NE(s["error"].get<std::string>().find("map.resolution_m"), std::string::npos);
  }
}

// A scene path that is not UTF-8 cannot be recorded in summary.json (JSON is UTF-8): exit 2 with
// a message saying so, and the given --out still gets a valid summary.json saying what failed.
TEST(ExploreBadInput, ASceneFileNameThatIsNotUtf8IsExitTwoWithASummary) {
  const fs::path dir = freshDir("utf8");
  fs::create_directories(dir);
  const std::string scene = (dir / "scene_\xff\xfe.yaml").string();
  fs::copy_file(kSrc + "/tests/data/scene_small.yaml", scene);
  const Result r = run("explore --quiet --no-oracle --scene '" + scene + "' --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("is not valid UTF-8"), std::string::npos) << r.output;
  const json s = readJson(dir / "out" / "summary.json");
  EXPECT_EQ(s["status"], "failed");
  EXPECT_NE(s["error"].get<std::string>().find("is not valid UTF-8"), std::string::npos) << s["error"];
}

// Issue 12: `nbv evaluate` reads its config through the same loader as explore, so a misspelt
// top-level key or an empty value is exit 2 naming the key (it used to read four sections on its
// own and ignore the rest). The config is read before the map, so no map is needed here.
TEST(EvaluateBadInput, ConfigIsReadLikeExplore) {
  const fs::path dir = freshDir("evalcfg");
  fs::create_directories(dir);
  const fs::path cfg = dir / "bad.yaml";
  const std::string args = "evaluate --scene " + kSrc + "/tests/data/scene_small.yaml --map " +
                           (dir / "none.bt").string() + " --pose 0 0 1 1 0 0 0 --config " + cfg.string();
  std::ofstream(cfg) << "mapp:\n  resolution_m: 0.02\n";
  Result r = run(args);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("mapp: unknown key"), std::string::npos) << r.output;
  std::ofstream(cfg) << "map:\n  resolution_m:\n";
  r = run(args);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("map.resolution_m: no value given"), std::string::npos) << r.output;
  std::ofstream(cfg) << "noise: {a_m: 0}\noracle: {enabled: false}\n";  // explore's sections are fine
  r = run(args);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("none.bt"), std::string::npos) << r.output;
}
