// Built with NBV_TEST_EXTRA_RECORD_FIELD, which adds one line to IterationRecord's declaration
// (records.hpp: test_extra = 10 * iteration + 7, iteration file and iteration rows). The io sources
// are compiled into this test with it, so that line alone must reach every file a run writes and
// what a resumed run reads back: the iteration files, iterations.csv's header and rows,
// summary.json's per_iteration, the checkpoint's writer state, and the writer resumed from it; and
// nbv compare's reader of summary.json (libs/compare/src/results.cpp, compiled in as well).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "nbv/compare/results.hpp"
#include "nbv/exploration/explorer.hpp"
#include "nbv/io/checkpoint.hpp"
#include "nbv/io/run_writer.hpp"
#include "nbv/map/occupancy_map.hpp"
#include "nbv/scene/ray_caster.hpp"
#include "nbv/scene/scene.hpp"
#include "nbv/sensor_sim/depth_renderer.hpp"

#ifndef NBV_TEST_EXTRA_RECORD_FIELD
#error "test_record_field is built with NBV_TEST_EXTRA_RECORD_FIELD"
#endif

namespace nbv {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

// The simulator's arm and camera cut to what the loop needs (nbv::simulation links io itself).
struct Arm : exploration::ArmInterface {
  VectorX q;
  VectorX joints() const override { return q; }
  exploration::ExecutionResult followPath(const std::vector<VectorX>& path,
                                          const std::function<void(std::size_t)>& at_waypoint) override {
    exploration::ExecutionResult r;
    for (std::size_t i = 0; i < path.size(); ++i) {
      q = path[i];
      r.reached = i;
      if (at_waypoint) at_waypoint(i);
    }
    return r;
  }
};
struct Camera : exploration::CameraInterface {
  Camera(const sensor_sim::DepthRenderer& r, const robot::RobotModel& m, const Arm& a) : renderer(r), robot(m), arm(a) {}
  std::optional<PointCloud> capture() override {
    Rng rng = Rng(1).fork(frames++);
    return renderer.render(robot.cameraPose(arm.joints()), rng, nullptr).cloud;
  }
  const sensor_sim::DepthRenderer& renderer;
  const robot::RobotModel& robot;
  const Arm& arm;
  std::uint64_t frames = 0;
};

std::vector<std::string> lines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}
std::string lastCell(const std::string& line) { return line.substr(line.rfind(',') + 1); }
json readJson(const fs::path& file) {
  std::ifstream in(file);
  return json::parse(in);
}

TEST(RecordDeclaration, AnExtraFieldReachesEveryOutputAndTheResume) {
  exploration::ExplorationConfig c;
  c.seed = 7;
  c.map.resolution_m = 0.08;
  c.camera = sensor::CameraIntrinsics::fromFov(160, 120, 58.0, 45.0);
  c.sampling.n_candidates = 20;
  c.stop.score_threshold = 0.0;
  c.stop.stall_iterations = 0;
  c.planning.time_limit_s = 1.0;
  const scene::Scene sc = scene::loadScene("shelf_cabinet");
  const robot::RobotModel robot(robot::loadRobotConfig(sc.robot.robot_file), sc.robot.T_W_B);
  const scene::RayCaster caster(sc);
  const sensor_sim::DepthRenderer renderer(caster, c.camera, sensor_sim::DepthNoise{}, 1);
  Arm arm;
  arm.q = Eigen::Map<const VectorX>(sc.robot.start_joints.data(), static_cast<Eigen::Index>(sc.robot.start_joints.size()));
  Camera camera(renderer, robot, arm);
  const fs::path dir = fs::temp_directory_path() / "nbv_test_record_field";
  fs::remove_all(dir);

  {  // Two iterations, a checkpoint after each, as `nbv explore` does; then the run breaks off.
    exploration::Explorer ex(c, robot, sc.exploration_volume, camera, arm);
    io::RunWriter w(dir.string(), io::RunMetadata{}, io::RunJudges{});
    ASSERT_EQ(ex.start(&w), exploration::StopReason::None);
    for (int i = 0; i < 2; ++i) {
      ASSERT_EQ(ex.step(&w), exploration::StopReason::None);
      io::saveCheckpoint(dir.string(), ex.state(), ex.map(), json::object(), w.state());
    }
  }
  EXPECT_EQ(readJson(dir / "iterations" / "iter_001.json").at("test_extra"), 17);
  auto csv = lines(dir / "iterations.csv");
  ASSERT_EQ(csv.size(), 3u);
  EXPECT_EQ(lastCell(csv[0]), "test_extra");
  EXPECT_EQ(lastCell(csv[1]), "7");
  EXPECT_EQ(lastCell(csv[2]), "17");
  EXPECT_EQ(readJson(dir / "summary.json").at("per_iteration").at(1).at("test_extra"), 17);
  const json state = readJson(dir / "checkpoint" / "state.json");
  EXPECT_EQ(state.at("writer").at("summary").at("per_iteration").at(0).at("test_extra"), 7);
  // nbv compare reads the rows through the declaration too (a run with no status is not a result:
  // mark it finished as the writer would).
  json summary = readJson(dir / "summary.json");
  summary["status"] = "ok";
  io::writeJsonFile((dir / "summary.json").string(), summary);
  const compare::RunResult result = compare::readRunResult(dir.string(), "shelf_cabinet", "default", 7);
  ASSERT_EQ(result.rows.size(), 2u) << result.error;
  EXPECT_EQ(result.rows[1].value("test_extra", json()), 17);

  // --resume: the writer takes its rows back from the checkpoint (rewriting iterations.csv from
  // them) and the loop goes on from the saved state.
  fs::remove(dir / "iterations.csv");
  const io::Checkpoint cp = io::loadCheckpoint(dir.string());
  exploration::Explorer ex(c, robot, sc.exploration_volume, camera, arm);
  ex.resume(cp.loop, io::loadCheckpointMap(cp, c.map, sc.exploration_volume));
  io::RunWriter w(dir.string(), io::RunMetadata{}, io::RunJudges{}, cp.writer);
  csv = lines(dir / "iterations.csv");
  ASSERT_EQ(csv.size(), 3u);
  EXPECT_EQ(lastCell(csv[0]), "test_extra");
  EXPECT_EQ(lastCell(csv[2]), "17");
  ASSERT_EQ(ex.step(&w), exploration::StopReason::None);
  csv = lines(dir / "iterations.csv");
  ASSERT_EQ(csv.size(), 4u);
  EXPECT_EQ(lastCell(csv[3]), "27");
  EXPECT_EQ(readJson(dir / "iterations" / "iter_002.json").at("test_extra"), 27);
}

}  // namespace
}  // namespace nbv
