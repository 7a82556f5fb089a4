// The coverage oracle's cache: a hit returns the computed oracle without computing, any input
// change gives another key, a corrupt or foreign file is detected and recomputed. A tiny oracle
// (80 mm voxels, a 64x48 camera, 12 poses) keeps each computation short.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <thread>
#include <unistd.h>

#include "nbv/core/error.hpp"
#include "nbv/judge/collision_judge.hpp"
#include "nbv/scene/ray_caster.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/robot_meshes/robot_meshes.hpp"
#include "nbv/simulation/oracle_cache.hpp"

namespace nbv::simulation {
namespace {

namespace fs = std::filesystem;

struct World {
  scene::Scene sc = scene::loadScene("shelf_cabinet");
  robot::RobotConfig robot_config = robot::loadRobotConfig(sc.robot.robot_file);
  robot::RobotModel robot{robot_config, sc.robot.T_W_B};
  scene::RayCaster caster{sc};
  judge::CollisionJudge judge{sc, robot};
  OracleInputs in;
  int computed = 0;

  World() {
    in.scene = &sc;
    in.robot = &robot_config;
    in.camera = sensor::CameraIntrinsics::fromFov(64, 48, 58.0, 45.0);
    in.map.resolution_m = 0.08;
    in.volume = sc.exploration_volume;
    in.oracle.n_poses = 12;
    in.oracle.max_attempts = 2000;
    in.code_version = "test";
  }
  CoverageOracle compute() {
    ++computed;
    return CoverageOracle::compute(caster, robot, judge, in.camera, in.map, in.volume, in.oracle, in.sensing);
  }
  CachedOracle get(const std::string& dir) {
    return loadOrComputeOracle(oracleCacheKey(in), dir, [this] { return compute(); });
  }
};

World& world() {
  static World w;
  return w;
}

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("nbv_oracle_cache_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                                        "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

void expectSame(const CoverageOracle& a, const CoverageOracle& b) {
  EXPECT_EQ(a.observable(), b.observable());
  EXPECT_EQ(a.observableCount(), b.observableCount());
  EXPECT_EQ(a.posesUsed(), b.posesUsed());
  EXPECT_EQ(a.grid().dims, b.grid().dims);
  EXPECT_EQ(a.grid().min_index, b.grid().min_index);
  EXPECT_EQ(a.grid().resolution_m, b.grid().resolution_m);
}

TEST(OracleCache, AMissComputesAndStoresAHitReadsTheSameOracleWithoutComputing) {
  World& w = world();
  const TempDir dir;
  w.computed = 0;
  const CachedOracle first = w.get(dir.path.string());
  EXPECT_EQ(w.computed, 1);
  EXPECT_FALSE(first.from_cache);
  ASSERT_FALSE(first.file.empty());
  EXPECT_TRUE(fs::exists(first.file));
  EXPECT_GT(first.oracle.observableCount(), 0u);
  // Only the file and its lock are left: the temporary file was renamed into place.
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir.path)) names.insert(e.path().string());
  EXPECT_EQ(names, (std::set<std::string>{first.file, first.file + ".lock"}));

  const CachedOracle second = w.get(dir.path.string());
  EXPECT_EQ(w.computed, 1);
  EXPECT_TRUE(second.from_cache);
  EXPECT_EQ(second.file, first.file);
  expectSame(first.oracle, second.oracle);
}

// Two askers at once (as nbv compare's children are): the second waits on the lock and reads
// what the first stored instead of computing it again.
TEST(OracleCache, ConcurrentMissesComputeOnce) {
  World& w = world();
  const TempDir dir;
  const std::string key = oracleCacheKey(w.in);
  std::atomic<int> computed{0};
  std::atomic<bool> first_inside{false};
  auto slow = [&] {
    ++computed;
    first_inside = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the other asker arrives meanwhile
    return CoverageOracle::compute(w.caster, w.robot, w.judge, w.in.camera, w.in.map, w.in.volume, w.in.oracle,
                                   w.in.sensing);
  };
  CachedOracle a, b;
  std::thread t([&] { a = loadOrComputeOracle(key, dir.path.string(), slow); });
  while (!first_inside) std::this_thread::yield();
  b = loadOrComputeOracle(key, dir.path.string(), slow);
  t.join();
  EXPECT_EQ(computed.load(), 1);
  EXPECT_FALSE(a.from_cache);
  EXPECT_TRUE(b.from_cache);
  expectSame(a.oracle, b.oracle);
}

TEST(OracleCache, AnEmptyDirectoryTurnsTheCacheOff) {
  World& w = world();
  w.computed = 0;
  const CachedOracle a = w.get("");
  const CachedOracle b = w.get("");
  EXPECT_EQ(w.computed, 2);
  EXPECT_FALSE(b.from_cache);
  EXPECT_TRUE(b.file.empty());
  expectSame(a.oracle, b.oracle);
}

TEST(OracleCache, EveryInputChangesTheKey) {
  World& w = world();
  const OracleInputs base = w.in;
  const std::string base_key = oracleCacheKey(base);
  EXPECT_EQ(base_key.size(), 64u);
  EXPECT_EQ(oracleCacheKey(base), base_key);  // deterministic

  scene::Scene moved_vertex = *base.scene;
  moved_vertex.meshes.back().vertices_W.back().x() += 1e-6f;
  scene::Scene moved_base = *base.scene;
  moved_base.robot.T_W_B.translation().x() += 1e-9;
  robot::RobotConfig other_tcp = *base.robot;
  other_tcp.T_F_C.translation().z() += 1e-9;
  robot::RobotConfig other_tip = *base.robot;
  other_tip.tip_link = "flange";

  std::vector<std::pair<std::string, OracleInputs>> variants;
  auto add = [&](const std::string& what, auto change) {
    OracleInputs v = base;
    change(v);
    variants.emplace_back(what, v);
  };
  add("scene triangles", [&](OracleInputs& v) { v.scene = &moved_vertex; });
  add("robot base", [&](OracleInputs& v) { v.scene = &moved_base; });
  add("camera in flange", [&](OracleInputs& v) { v.robot = &other_tcp; });
  add("tip link", [&](OracleInputs& v) { v.robot = &other_tip; });
  add("judge padding", [](OracleInputs& v) { v.judge_padding_m = 0.01; });
  add("camera width", [](OracleInputs& v) { v.camera.width += 1; });
  add("camera range", [](OracleInputs& v) { v.camera.max_range_m += 0.1; });
  add("resolution", [](OracleInputs& v) { v.map.resolution_m = 0.04; });
  add("map clamp", [](OracleInputs& v) { v.map.clamp_max -= 0.1; });
  add("volume", [](OracleInputs& v) { v.volume.max.z() += 0.01; });
  add("oracle poses", [](OracleInputs& v) { v.oracle.n_poses += 1; });
  add("oracle seed", [](OracleInputs& v) { v.oracle.seed += 1; });
  add("oracle hemisphere", [](OracleInputs& v) { v.oracle.front_hemisphere = !v.oracle.front_hemisphere; });
  add("sensor no_return", [](OracleInputs& v) { v.sensing.sensor.no_return = "clear_to_max_range"; });
  add("self-filter off", [](OracleInputs& v) { v.sensing.sensor.self_filter = false; });
  add("self-filter padding", [](OracleInputs& v) { v.sensing.sensor.self_filter_padding_m += 0.01; });
  add("arm not rendered", [](OracleInputs& v) { v.sensing.render_arm = false; });
  add("code version", [](OracleInputs& v) { v.code_version += "x"; });

  std::set<std::string> keys{base_key};
  for (const auto& [what, v] : variants) EXPECT_TRUE(keys.insert(oracleCacheKey(v)).second) << what;
}

// A URDF's collision meshes are inputs of the robot like the URDF itself: the world digest (and so
// the oracle key, which hashes the same fields) changes when one of them changes.
TEST(OracleCache, ACollisionMeshOfTheRobotIsAnInput) {
  robot_meshes::install();
  const fs::path dir = fs::temp_directory_path() / ("nbv_mesh_key_" + std::to_string(::getpid()));
  fs::create_directories(dir / "meshes");
  const fs::path robots = fs::path(NBV_SOURCE_DIR) / "robots";
  fs::copy_file(robots / "fr3.yaml", dir / "fr3.yaml", fs::copy_options::overwrite_existing);
  fs::copy_file(robots / "fr3.urdf", dir / "fr3.urdf", fs::copy_options::overwrite_existing);
  fs::copy(robots / "meshes" / "fr3", dir / "meshes" / "fr3", fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  const scene::Scene sc = scene::loadScene(std::string(NBV_SOURCE_DIR) + "/scenes/fr3/shelf_cabinet.yaml");
  const robot::RobotConfig cfg = robot::loadRobotConfig((dir / "fr3.yaml").string());
  const std::string before = worldDigest(sc, cfg);
  EXPECT_EQ(worldDigest(sc, cfg), before);
  std::ofstream(dir / "meshes" / "fr3" / "link5.obj", std::ios::app) << "v 0 0 0.5\n";
  EXPECT_NE(worldDigest(sc, cfg), before);
  fs::remove_all(dir);
}

// The run's integration mode, backend and thread count do not change what the oracle senses
// into (CoverageOracle::mapConfig), so paper, default and every compare strategy share one oracle.
TEST(OracleCache, InputsTheOracleDoesNotUseKeepTheKey) {
  const OracleInputs base = world().in;
  const std::string base_key = oracleCacheKey(base);
  for (const auto& change : std::vector<std::function<void(OracleInputs&)>>{
           [](OracleInputs& v) { v.map.discretize = !v.map.discretize; },
           [](OracleInputs& v) { v.map.backend = "octomap"; },
           [](OracleInputs& v) { v.map.threads = 1; }}) {
    OracleInputs v = base;
    change(v);
    EXPECT_EQ(oracleCacheKey(v), base_key);
  }
  // The padding of a self-filter that is off.
  OracleInputs filter_off = base;
  filter_off.sensing.sensor.self_filter = false;
  OracleInputs other_padding = filter_off;
  other_padding.sensing.sensor.self_filter_padding_m += 0.1;
  EXPECT_EQ(oracleCacheKey(other_padding), oracleCacheKey(filter_off));
  EXPECT_FALSE(CoverageOracle::mapConfig(base.map).discretize);
  EXPECT_EQ(CoverageOracle::mapConfig(base.map).backend, "fast");
}

TEST(OracleCache, AChangedInputIsAMissNotTheOldOracle) {
  World& w = world();
  const TempDir dir;
  w.computed = 0;
  const CachedOracle a = w.get(dir.path.string());
  const OracleInputs saved = w.in;
  w.in.oracle.seed += 1;
  const CachedOracle b = w.get(dir.path.string());
  w.in = saved;
  EXPECT_EQ(w.computed, 2);
  EXPECT_FALSE(b.from_cache);
  EXPECT_NE(a.file, b.file);
}

/// Overwrites the cache file with `change(bytes)`.
template <typename F>
void corrupt(const std::string& file, F change) {
  std::string bytes;
  {
    std::ifstream in(file, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  change(bytes);
  std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
}

TEST(OracleCache, ACorruptFileIsDetectedRecomputedAndReplaced) {
  World& w = world();
  const TempDir dir;
  w.computed = 0;
  const CachedOracle good = w.get(dir.path.string());
  const std::string key = oracleCacheKey(w.in);
  struct Case {
    const char* what;
    std::function<void(std::string&)> change;
    const char* why;
  };
  const std::vector<Case> cases = {
      {"a flipped flag bit", [](std::string& b) { b[b.size() - 40] = static_cast<char>(b[b.size() - 40] ^ 1); }, "checksum mismatch"},
      {"truncated", [](std::string& b) { b.resize(b.size() / 2); }, "checksum mismatch"},
      {"empty", [](std::string& b) { b.clear(); }, "not an oracle cache file (bad magic or too short)"},
      {"bad magic", [](std::string& b) { b[0] = 'X'; }, "not an oracle cache file (bad magic or too short)"},
  };
  int expected_computations = 1;
  for (const Case& c : cases) {
    corrupt(good.file, c.change);
    std::string why;
    EXPECT_FALSE(CoverageOracle::load(good.file, key, why).has_value()) << c.what;
    EXPECT_EQ(why, c.why) << c.what;
    const CachedOracle again = w.get(dir.path.string());
    EXPECT_EQ(w.computed, ++expected_computations) << c.what;
    EXPECT_FALSE(again.from_cache) << c.what;
    expectSame(good.oracle, again.oracle);
    // Replaced by a good file: the next run hits.
    EXPECT_TRUE(w.get(dir.path.string()).from_cache) << c.what;
    EXPECT_EQ(w.computed, expected_computations) << c.what;
  }
}

TEST(OracleCache, AFileOfAnotherKeyUnderThisKeysNameIsNotUsed) {
  World& w = world();
  const TempDir dir;
  const CachedOracle good = w.get(dir.path.string());
  const std::string other(64, 'a');
  std::string why;
  EXPECT_FALSE(CoverageOracle::load(good.file, other, why).has_value());
  EXPECT_EQ(why, "written for another key");
  EXPECT_FALSE(CoverageOracle::load((dir.path / "absent.bin").string(), other, why).has_value());
  EXPECT_EQ(why, "missing");
}

TEST(OracleCache, AnUnwritableDirectoryStillGivesTheOracle) {
  World& w = world();
  const TempDir dir;
  fs::create_directories(dir.path);
  const fs::path blocker = dir.path / "file";
  std::ofstream(blocker) << "not a directory";
  w.computed = 0;
  const CachedOracle r = w.get((blocker / "cache").string());
  EXPECT_EQ(w.computed, 1);
  EXPECT_FALSE(r.from_cache);
  EXPECT_TRUE(r.file.empty());
  EXPECT_GT(r.oracle.observableCount(), 0u);
}

TEST(OracleCache, DefaultDirectoryFollowsTheEnvironment) {
  const char* keep[] = {"NBV_CACHE_DIR", "XDG_CACHE_HOME", "HOME"};
  std::vector<std::optional<std::string>> saved;
  for (const char* k : keep) saved.push_back(std::getenv(k) ? std::optional<std::string>(std::getenv(k)) : std::nullopt);
  setenv("HOME", "/home/u", 1);
  unsetenv("NBV_CACHE_DIR");
  unsetenv("XDG_CACHE_HOME");
  EXPECT_EQ(defaultCacheDir(), "/home/u/.cache/nbv-explorer");
  setenv("XDG_CACHE_HOME", "/xdg", 1);
  EXPECT_EQ(defaultCacheDir(), "/xdg/nbv-explorer");
  setenv("NBV_CACHE_DIR", "/mine", 1);
  EXPECT_EQ(defaultCacheDir(), "/mine");
  for (std::size_t i = 0; i < saved.size(); ++i) {
    if (saved[i])
      setenv(keep[i], saved[i]->c_str(), 1);
    else
      unsetenv(keep[i]);
  }
}

// The oracle checks the config it is given in code before sensing anything, naming the key.
TEST(CoverageOracle, ChecksItsOwnConfig) {
  World w;
  w.in.oracle.n_poses = 0;
  try {
    w.compute();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("n_poses"), std::string::npos) << e.what();
  }
  w.in.oracle.n_poses = 100001;  // over the documented cap
  w.in.oracle.max_attempts = 200000;
  try {
    w.compute();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("in [1, 100000]"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace nbv::simulation
