// Checkpoints: the loop state round-trips exactly, the map file it names is the one saved with
// it, and a damaged or missing checkpoint is refused by name.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "nbv/core/error.hpp"
#include "nbv/io/checkpoint.hpp"

namespace nbv::io {
namespace {
namespace fs = std::filesystem;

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

TEST(Checkpoint, SavedMapAndStateReadBackAndOldMapsGo) {
  const fs::path run = tempRun("save");
  map::MapConfig mc;
  mc.resolution_m = 0.1;
  const Aabb volume{Vec3::Zero(), Vec3::Constant(1.0)};
  auto m = map::makeOccupancyMap(mc, volume);
  PointCloud c;
  c.origin_W = Vec3(0.5, 0.5, 0.05);
  c.points_W.push_back(Vec3f(0.5f, 0.5f, 0.85f));
  m->integrate(c);
  exploration::LoopState s = sampleState();
  s.summary.iterations = 2;
  saveCheckpoint(run.string(), s, *m, {{"frames", 9}}, {{"w", 1}});
  s.summary.iterations = 3;
  m->integrate(c);
  saveCheckpoint(run.string(), s, *m, {{"frames", 12}}, {{"w", 2}});
  const Checkpoint cp = loadCheckpoint(run.string());
  EXPECT_EQ(cp.loop.summary.iterations, 3);
  EXPECT_EQ(cp.front_end["frames"], 12);
  EXPECT_EQ(cp.writer["w"], 2);
  EXPECT_EQ(fs::path(cp.map_file).filename(), "map_3.ot");
  EXPECT_FALSE(fs::exists(run / "checkpoint" / "map_2.ot"));  // the older map went
  auto back = map::loadOccupancyMap(cp.map_file, mc, volume);
  for (std::size_t i = 0; i < m->filterGrid().count(); ++i) {
    const auto idx = m->filterGrid().fromLinear(i);
    ASSERT_EQ(back->logOdds(idx), m->logOdds(idx)) << "voxel " << i;  // full log-odds, exactly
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
  std::ofstream(run / "checkpoint" / "state.json") << "{ not json";
  EXPECT_THROW(loadCheckpoint(run.string()), InputError);
  fs::remove_all(run);
}

}  // namespace
}  // namespace nbv::io
