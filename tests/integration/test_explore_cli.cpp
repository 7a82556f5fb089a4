// Runs `nbv explore` end to end on a small scene and checks what it writes, that it is
// reproducible, and that bad input fails with exit code 2 and a message naming the key.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "nbv/io/run_writer.hpp"
#include "nbv/map/occupancy_map.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::string kSrc = NBV_SOURCE_DIR;
const std::string kNbv = NBV_BINARY;

struct Result {
  int code;
  std::string output;
};

Result run(const std::string& args) {
  // ctest runs each case as its own process, in parallel: every path carries the pid.
  const std::string log =
      (fs::temp_directory_path() / ("nbv_integration_cmd_" + std::to_string(::getpid()) + ".log")).string();
  const std::string cmd = kNbv + " " + args + " > " + log + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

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
  for (const char* key : {"scene", "seed", "resolution_m", "exploration_volume_m3", "iterations", "stop_reason",
                          "known_fraction", "observable_known_fraction", "camera_distance_m", "planning_failures",
                          "collisions", "total_time_s", "per_iteration", "grid", "initial_map_rle", "config"})
    EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_EQ(s["seed"], 7);
  EXPECT_NEAR(s["exploration_volume_m3"].get<double>(), 0.24, 1e-9);
  const int iterations = s["iterations"];
  ASSERT_GE(iterations, 1);
  ASSERT_EQ(s["per_iteration"].size(), static_cast<std::size_t>(iterations));
  for (const auto& row : s["per_iteration"])
    for (const char* key : {"best_score", "n_candidates", "n_reachable", "predicted_voxels", "realized_voxels",
                            "sample_ms", "eval_ms", "plan_ms", "integrate_ms"})
      EXPECT_TRUE(row.contains(key)) << key;
  // The first view of a mostly unknown volume must reveal something, and the map must grow.
  EXPECT_GT(s["per_iteration"][0]["realized_voxels"].get<int>(), 0);
  EXPECT_GT(s["known_fraction"].get<double>(), 0.3);
  EXPECT_GT(s["observable_known_fraction"].get<double>(), 0.5);
  EXPECT_LE(s["observable_known_fraction"].get<double>(), 1.0);
  EXPECT_GT(s["camera_distance_m"].get<double>(), 0.0);

  // iterations.csv: a header and one row per iteration.
  std::ifstream csv(out_ / "iterations.csv");
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, iterations + 1);
  for (int i = 0; i < iterations; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "iter_%03d.json", i);
    const json it = readJson(out_ / "iterations" / name);
    EXPECT_FALSE(it["candidates"].empty());
    EXPECT_FALSE(it["chosen"].is_null());
    const std::size_t count = s["grid"]["count"];
    EXPECT_EQ(nbv::io::runLengthDecode(it["map_after_rle"].get<std::vector<std::int64_t>>()).size(), count);
  }
  // final.bt is a valid OctoMap file that our validating loader accepts.
  nbv::map::MapConfig mc;
  mc.resolution_m = s["resolution_m"];
  nbv::Aabb vol{nbv::Vec3(0.7, -0.4, 0.4), nbv::Vec3(1.3, 0.4, 0.9)};
  auto m = nbv::map::loadOccupancyMap((out_ / "final.bt").string(), mc, vol);
  EXPECT_NEAR(m->stats().knownFraction(), s["known_fraction"].get<double>(), 0.02);
  EXPECT_TRUE(fs::exists(out_ / "config.yaml"));
  // poses.csv: a header and the visited view of every iteration.
  std::ifstream poses(out_ / "poses.csv");
  int pose_lines = 0;
  while (std::getline(poses, line)) ++pose_lines;
  EXPECT_EQ(pose_lines, iterations + 1);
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
  EXPECT_EQ(a["camera_distance_m"], b["camera_distance_m"]);
  for (std::size_t i = 0; i < a["per_iteration"].size(); ++i) {
    EXPECT_EQ(a["per_iteration"][i]["best_score"], b["per_iteration"][i]["best_score"]) << i;
    EXPECT_EQ(a["per_iteration"][i]["realized_voxels"], b["per_iteration"][i]["realized_voxels"]) << i;
  }
  const json ia = readJson(out_ / "iterations" / "iter_000.json"), ib = readJson(again / "iterations" / "iter_000.json");
  EXPECT_EQ(ia["candidates"], ib["candidates"]);
  EXPECT_EQ(ia["joint_path"], ib["joint_path"]);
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
