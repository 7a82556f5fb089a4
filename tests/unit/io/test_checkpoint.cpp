// Checkpoints: the loop state round-trips exactly, the map file it names is the one saved with
// it, and a damaged or missing checkpoint is refused by name.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "nbv/core/error.hpp"
#include "nbv/io/checkpoint.hpp"

namespace nbv::io {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

exploration::LoopState sampleState() {
  exploration::LoopState s;
  s.summary.iterations = 3;
  s.summary.views = 2;
  s.summary.final_best_score = 0.1 + 0.2;  // not representable exactly in a short decimal
  s.summary.pose_distance_m = 1.0 / 3.0;
  s.summary.camera_path_m = 2.718281828459045;
  s.summary.joint_distance_rad = 1e-17;
  s.summary.camera_rotation_rad = 123456.789;
  s.summary.planning_failures = 4;
  s.summary.total_time_s = 9.5;
  s.inner_outer = {10, 20, 0.5, 1.25};
  s.last_view_W = Vec3(0.1, -0.2, 1.0 / 7.0);
  s.revealed = {5, 0, 77};
  s.outcomes = {{100, 60}, {40, 1}};
  VectorX q(6);
  q << 0.1, -2.0, 1.05, -1.6, -1.5708, 1.0 / 3.0;
  s.last_path = {q, q * 0.5};
  s.misses[42] = {Vec3f(0.6f, 0.8f, 0.0f), Vec3f(1.0f / 3.0f, 0.0f, 0.9f)};
  s.misses[7] = {Vec3f(0, 0, 1)};
  s.consecutive_arm_faults = 1;
  return s;
}

fs::path tempRun(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("nbv_test_checkpoint_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(Checkpoint, LoopStateRoundTripsExactly) {
  const exploration::LoopState a = sampleState();
  // Through text, as on disk.
  const nlohmann::json j = nlohmann::json::parse(toJson(a).dump());
  const exploration::LoopState b = loopStateFromJson(j, "state.json");
  EXPECT_EQ(b.summary.final_best_score, a.summary.final_best_score);
  EXPECT_EQ(b.summary.pose_distance_m, a.summary.pose_distance_m);
  EXPECT_EQ(b.summary.joint_distance_rad, a.summary.joint_distance_rad);
  EXPECT_EQ(b.summary.iterations, 3);
  EXPECT_EQ(b.inner_outer.outer_m3, 1.25);
  EXPECT_EQ(b.last_view_W, a.last_view_W);
  EXPECT_EQ(b.revealed, a.revealed);
  EXPECT_EQ(b.outcomes, a.outcomes);
  ASSERT_EQ(b.last_path.size(), 2u);
  EXPECT_EQ(b.last_path[0], a.last_path[0]);
  EXPECT_EQ(b.last_path[1], a.last_path[1]);
  EXPECT_EQ(b.misses, a.misses);
  EXPECT_EQ(b.consecutive_arm_faults, 1);
  // The same state always gives the same text (misses sorted by voxel).
  EXPECT_EQ(toJson(b).dump(), toJson(a).dump());
}

TEST(Checkpoint, MissingOrMalformedFieldsAreNamed) {
  nlohmann::json j = toJson(sampleState());
  j["summary"].erase("views");
  try {
    loopStateFromJson(j, "cp/state.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cp/state.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("views"), std::string::npos) << e.what();
  }
  j = toJson(sampleState());
  j["last_view_W"] = {1, 2};
  EXPECT_THROW(loopStateFromJson(j, "x"), InputError);
  j = toJson(sampleState());
  j["revealed"] = "many";
  EXPECT_THROW(loopStateFromJson(j, "x"), InputError);
  j = toJson(sampleState());
  j["outcomes"] = {{1, 2, 3}};
  EXPECT_THROW(loopStateFromJson(j, "x"), InputError);
  // A checkpoint from before the calibrated stop has no outcomes: an empty memory.
  j = toJson(sampleState());
  j.erase("outcomes");
  EXPECT_TRUE(loopStateFromJson(j, "x").outcomes.empty());
}

map::MapConfig smallMapConfig() {
  map::MapConfig mc;
  mc.resolution_m = 0.1;
  mc.dense_budget_mb = 0;  // sparse blocks: the tiles are the blocks
  return mc;
}
const Aabb kVolume{Vec3::Zero(), Vec3::Constant(1.0)};

PointCloud rayTo(const Vec3& origin, const Vec3f& end) {
  PointCloud c;
  c.origin_W = origin;
  c.points_W.push_back(end);
  return c;
}

void expectSameVoxels(const map::OccupancyMap& a, const map::OccupancyMap& b) {
  ASSERT_EQ(a.filterGrid().count(), b.filterGrid().count());
  for (std::size_t i = 0; i < a.filterGrid().count(); ++i) {
    const auto idx = a.filterGrid().fromLinear(i);
    ASSERT_EQ(a.logOdds(idx), b.logOdds(idx)) << "voxel " << i;  // full log-odds, exactly
  }
  EXPECT_EQ(a.explorationStates(), b.explorationStates());
}

std::vector<std::string> chainNames(const fs::path& run) {
  std::ifstream in(run / "checkpoint" / "state.json");
  return nlohmann::json::parse(in).at("chain").get<std::vector<std::string>>();
}

TEST(Checkpoint, SavedMapAndStateReadBackAndOldFilesGo) {
  for (const char* backend : {"fast", "octomap"}) {
    SCOPED_TRACE(backend);
    const fs::path run = tempRun(std::string("save_") + backend);
    map::MapConfig mc = smallMapConfig();
    mc.backend = backend;
    auto m = map::makeOccupancyMap(mc, kVolume);
    const PointCloud c = rayTo(Vec3(0.5, 0.5, 0.05), Vec3f(0.5f, 0.5f, 0.85f));
    m->integrate(c);
    exploration::LoopState s = sampleState();
    s.summary.iterations = 2;
    fs::create_directories(run / "checkpoint");
    std::ofstream(run / "checkpoint" / "map_1.ot") << "a nbv-checkpoint/1 leftover";
    saveCheckpoint(run.string(), s, *m, {{"frames", 9}}, {{"w", 1}});
    s.summary.iterations = 3;
    m->integrate(c);
    saveCheckpoint(run.string(), s, *m, {{"frames", 12}}, {{"w", 2}});
    const Checkpoint cp = loadCheckpoint(run.string());
    EXPECT_EQ(cp.loop.summary.iterations, 3);
    EXPECT_EQ(cp.front_end["frames"], 12);
    EXPECT_EQ(cp.writer["w"], 2);
    EXPECT_EQ(cp.loop.misses, s.misses);  // from the binary file, not state.json
    EXPECT_EQ(chainNames(run), std::vector<std::string>{"full_3.nbvc"});
    EXPECT_FALSE(fs::exists(run / "checkpoint" / "full_2.nbvc"));  // the older snapshot went
    EXPECT_FALSE(fs::exists(run / "checkpoint" / "map_1.ot"));
    std::ifstream in(run / "checkpoint" / "state.json");
    EXPECT_FALSE(nlohmann::json::parse(in).at("loop").contains("misses"));
    expectSameVoxels(*loadCheckpointMap(cp, mc, kVolume), *m);
    fs::remove_all(run);
  }
}

// A run's checkpoints: a full snapshot, then deltas of what changed (a delta is much smaller than
// the whole), a new full one every full_every; each chain read back is the map and misses exactly.
TEST(Checkpoint, DeltaChainsReadBackExactly) {
  const fs::path run = tempRun("chain");
  const map::MapConfig mc = smallMapConfig();
  auto m = map::makeOccupancyMap(mc, kVolume);
  CheckpointWriter writer(run.string(), CheckpointConfig{3});
  exploration::LoopState s = sampleState();
  std::vector<std::vector<std::string>> chains;
  std::vector<std::size_t> bytes;
  for (int i = 0; i < 5; ++i) {
    // Each scan sees a new row of the volume; the misses grow by one direction and one voxel.
    PointCloud scan = rayTo(Vec3(0.45, 0.05 + 0.2 * i, 0.05), Vec3f(0.05f, 0.05f + 0.2f * i, 0.95f));
    for (int k = 1; k < 8; ++k) scan.points_W.push_back(Vec3f(0.05f + 0.1f * k, 0.05f + 0.2f * i, 0.95f));
    m->integrate(scan);
    s.summary.iterations = i;
    s.misses[42].push_back(Vec3f(0, 0, 1));
    s.misses[static_cast<std::uint32_t>(100 + i)] = {Vec3f(1, 0, 0)};
    s.no_return_misses[static_cast<std::uint32_t>(7 * i)] = {Vec3f(0, 1, 0)};
    // The no-return space grows on both sides of what was written.
    s.no_return_space.insert(std::upper_bound(s.no_return_space.begin(), s.no_return_space.end(), 50u - i), 50u - i);
    s.no_return_space.push_back(static_cast<std::uint32_t>(60 + i));
    writer.save(s, *m, json::object(), json::object());
    chains.push_back(chainNames(run));
    bytes.push_back(writer.lastBytes());
    const Checkpoint cp = loadCheckpoint(run.string());
    EXPECT_EQ(cp.loop.misses, s.misses) << "checkpoint " << i;
    EXPECT_EQ(cp.loop.no_return_misses, s.no_return_misses) << "checkpoint " << i;
    EXPECT_EQ(cp.loop.no_return_space, s.no_return_space) << "checkpoint " << i;
    EXPECT_EQ(cp.loop.revealed, s.revealed);
    expectSameVoxels(*loadCheckpointMap(cp, mc, kVolume), *m);
  }
  EXPECT_EQ(chains[2], (std::vector<std::string>{"full_0.nbvc", "delta_1.nbvc", "delta_2.nbvc"}));
  EXPECT_EQ(chains[4], (std::vector<std::string>{"full_3.nbvc", "delta_4.nbvc"}));
  EXPECT_FALSE(fs::exists(run / "checkpoint" / "delta_2.nbvc"));
  EXPECT_LT(bytes[4], bytes[3]) << "a delta writes what changed";
  // Nothing changed: the header, the sections' names and the checksum.
  s.summary.iterations = 5;
  writer.save(s, *m, json::object(), json::object());
  EXPECT_FALSE(writer.lastWasFull());
  EXPECT_LT(writer.lastBytes(), 160u);  // header 76 bytes, three empty sections, checksum
  expectSameVoxels(*loadCheckpointMap(loadCheckpoint(run.string()), mc, kVolume), *m);
  // The space is in the binary files, not in state.json; a state.json of an earlier build that
  // holds it as a list still resumes with it.
  const fs::path state = run / "checkpoint" / "state.json";
  json j = json::parse(std::ifstream(state));
  EXPECT_FALSE(j["loop"].contains("no_return_space"));
  s.no_return_space = {};
  s.summary.iterations = 6;
  CheckpointWriter fresh(run.string());
  fresh.save(s, *m, json::object(), json::object());
  j = json::parse(std::ifstream(state));
  j["loop"]["no_return_space"] = {3, 9, 11};
  std::ofstream(state) << j.dump();
  EXPECT_EQ(loadCheckpoint(run.string()).loop.no_return_space, (std::vector<std::uint32_t>{3, 9, 11}));
  fs::remove_all(run);
}

// Damage to any file of the chain is an InputError naming the file: truncated, a byte changed,
// missing, or read into a map of another resolution.
TEST(Checkpoint, DamagedChainFilesAreRefusedByName) {
  const fs::path run = tempRun("damaged");
  const map::MapConfig mc = smallMapConfig();
  auto m = map::makeOccupancyMap(mc, kVolume);
  CheckpointWriter writer(run.string(), CheckpointConfig{10});
  exploration::LoopState s = sampleState();
  for (int i = 0; i < 2; ++i) {
    m->integrate(rayTo(Vec3(0.5, 0.5, 0.05), Vec3f(0.2f + 0.3f * i, 0.5f, 0.85f)));
    s.summary.iterations = i;
    writer.save(s, *m, json::object(), json::object());
  }
  const fs::path delta = run / "checkpoint" / "delta_1.nbvc";
  std::string bytes;
  {
    std::ifstream in(delta, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const auto refused = [&](const std::string& content, const std::string& why) {
    SCOPED_TRACE(why);
    std::ofstream(delta, std::ios::binary | std::ios::trunc) << content;
    try {
      loadCheckpoint(run.string());
      FAIL() << "accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("delta_1.nbvc"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  refused(bytes.substr(0, bytes.size() / 2), "checksum");
  refused(bytes.substr(0, 5), "NBVCKPT");
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x10;
  refused(flipped, "checksum");
  std::ofstream(delta, std::ios::binary | std::ios::trunc) << bytes;
  map::MapConfig other = mc;
  other.resolution_m = 0.05;
  try {
    loadCheckpointMap(loadCheckpoint(run.string()), other, kVolume);
    FAIL() << "accepted another resolution";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("resolution"), std::string::npos) << e.what();
  }
  fs::remove(delta);
  try {
    loadCheckpoint(run.string());
    FAIL() << "accepted a missing file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("delta_1.nbvc"), std::string::npos) << e.what();
  }
  fs::remove_all(run);
}

TEST(Checkpoint, NoneOrADanglingMapIsRefused) {
  const fs::path run = tempRun("refuse");
  EXPECT_THROW(loadCheckpoint(run.string()), InputError);
  fs::create_directories(run / "checkpoint");
  std::ofstream(run / "checkpoint" / "state.json") << R"({"format": "nbv-checkpoint/1", "map": "map_5.ot",)"
                                                    << R"( "loop": )" << toJson(sampleState()).dump()
                                                    << R"(, "front_end": {}, "writer": {}})";
  try {
    loadCheckpoint(run.string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("map_5.ot"), std::string::npos) << e.what();
  }
  // A name the OS refuses to look up (over NAME_MAX; found by fuzz_checkpoint) is missing too,
  // not a filesystem_error escaping the loader.
  const std::string long_name = "map_" + std::string(300, '7') + ".ot";
  std::ofstream(run / "checkpoint" / "state.json") << R"({"format": "nbv-checkpoint/1", "map": ")" << long_name
                                                    << R"(", "loop": )" << toJson(sampleState()).dump()
                                                    << R"(, "front_end": {}, "writer": {}})";
  try {
    loadCheckpoint(run.string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
  std::ofstream(run / "checkpoint" / "state.json") << "{ not json";
  EXPECT_THROW(loadCheckpoint(run.string()), InputError);
  fs::remove_all(run);
}

}  // namespace
}  // namespace nbv::io
