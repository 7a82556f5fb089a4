// The whole loop on the real map, sampler, evaluator and planner, with the simulator's camera and
// arm behind wrappers that inject faults. A small camera and 80 mm voxels keep each run to a
// fraction of a second; every stop reason is reached by a test that asserts it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <set>
#include <string>

#include "nbv/core/error.hpp"
#include "nbv/exploration/explorer.hpp"
#include "nbv/exploration/stages.hpp"
#include "nbv/judge/collision_judge.hpp"
#include "nbv/scene/ray_caster.hpp"
#include "nbv/scene/scene.hpp"
#include "nbv/sensor_sim/depth_renderer.hpp"
#include "nbv/simulation/simulated_robot.hpp"

namespace nbv::exploration {
namespace {

ExplorationConfig smallConfig() {
  ExplorationConfig c;
  c.seed = 7;
  c.map.resolution_m = 0.08;
  c.camera = sensor::CameraIntrinsics::fromFov(160, 120, 58.0, 45.0);
  c.sampling.n_candidates = 30;
  c.stop.max_iterations = 4;
  c.stop.score_threshold = 0.0;  // never below: the other rules decide
  c.stop.stall_iterations = 0;
  c.planning.time_limit_s = 1.0;
  return c;
}

// The built-in shelf scene with the simulator's arm and camera (threads as configured).
struct World {
  explicit World(const ExplorationConfig& c, unsigned render_threads = 0, const std::string& scene = "shelf_cabinet")
      : sc(scene::loadScene(scene)),
        robot(robot::loadRobotConfig(sc.robot.robot_file), sc.robot.T_W_B),
        caster(sc),
        renderer(caster, c.camera, sensor_sim::DepthNoise{}, render_threads, c.reportsNoReturn()),
        judge(sc, robot),
        q0(Eigen::Map<const VectorX>(sc.robot.start_joints.data(), static_cast<Eigen::Index>(sc.robot.start_joints.size()))) {}
  scene::Scene sc;
  robot::RobotModel robot;
  scene::RayCaster caster;
  sensor_sim::DepthRenderer renderer;
  judge::CollisionJudge judge;
  VectorX q0;
};

// Camera faults by frame number (0 = the first frame at the start pose).
class FaultyCamera : public CameraInterface {
 public:
  enum class Fault { None, NoFrame, Empty, AllNaN, OriginOutside };
  explicit FaultyCamera(CameraInterface& inner) : inner_(inner) {}
  std::function<Fault(int)> fault = [](int) { return Fault::None; };
  std::function<void(PointCloud&)> edit;  // applied to every frame after the fault
  int calls = 0;
  std::optional<PointCloud> capture() override {
    const Fault f = fault(calls++);
    if (f == Fault::NoFrame) return std::nullopt;  // the inner camera is not asked: no frame taken
    std::optional<PointCloud> cloud = inner_.capture();
    if (f == Fault::Empty) cloud->points_W.clear();
    if (f == Fault::AllNaN)
      for (auto& p : cloud->points_W) p = Vec3f::Constant(std::numeric_limits<float>::quiet_NaN());
    if (f == Fault::OriginOutside) cloud->origin_W = Vec3(100, 100, 100);
    if (edit && cloud) edit(*cloud);
    return cloud;
  }

 private:
  CameraInterface& inner_;
};

// Arm faults by move number: stop at a waypoint, or report a configuration off the one reached.
class FaultyArm : public ArmInterface {
 public:
  explicit FaultyArm(simulation::SimulatedArm& inner) : inner_(inner) {}
  std::function<std::optional<std::size_t>(int)> stop_at = [](int) { return std::nullopt; };
  double report_offset_rad = 0;
  int moves = 0;
  std::vector<std::vector<VectorX>> paths;  // as commanded
  VectorX joints() const override {
    VectorX q = inner_.joints();
    q[0] += report_offset_rad;
    return q;
  }
  ExecutionResult followPath(const std::vector<VectorX>& path, const std::function<void(std::size_t)>& at) override {
    paths.push_back(path);
    const std::optional<std::size_t> k = stop_at(moves++);
    if (!k || *k + 1 >= path.size()) return inner_.followPath(path, at);
    const std::vector<VectorX> part(path.begin(), path.begin() + static_cast<std::ptrdiff_t>(*k + 1));
    inner_.followPath(part, at);
    return {false, *k, "controller aborted"};
  }

 private:
  simulation::SimulatedArm& inner_;
};

// Records what the loop reports.
struct Recorder : ExplorationObserver {
  std::vector<IterationRecord> records;
  std::vector<std::string> stages;
  std::function<void(const std::string&)> on_stage;
  std::function<void(const IterationRecord&)> on_iteration;
  void onStage(int, const char* s) override {
    stages.push_back(s);
    if (on_stage) on_stage(s);
  }
  void onIteration(const IterationRecord& r, const map::OccupancyMap&) override {
    records.push_back(r);
    if (on_iteration) on_iteration(r);
  }
};

// One run of the loop on a World, with hooks for the faults.
struct LoopRun {
  explicit LoopRun(ExplorationConfig c, unsigned render_threads = 0, const std::string& scene = "shelf_cabinet")
      : cfg(std::move(c)),
        world(cfg, render_threads, scene),
        sim_arm(world.robot, world.q0, &world.judge),
        sim_camera(world.renderer, world.robot, sim_arm, 99),
        camera(sim_camera),
        arm(sim_arm),
        explorer(cfg, world.robot, world.sc.exploration_volume, camera, arm) {}
  RunSummary go() { return explorer.run(&rec); }
  ExplorationConfig cfg;
  World world;
  simulation::SimulatedArm sim_arm;
  simulation::SimulatedCamera sim_camera;
  FaultyCamera camera;
  FaultyArm arm;
  Explorer explorer;
  Recorder rec;
};

// Every filter-volume voxel's log-odds (nullopt: unknown): two maps agree exactly or not at all.
std::vector<std::optional<float>> logOdds(const map::OccupancyMap& m) {
  std::vector<std::optional<float>> v(m.filterGrid().count());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = m.logOdds(m.filterGrid().fromLinear(i));
  return v;
}

void expectSameRecords(const std::vector<IterationRecord>& a, const std::vector<IterationRecord>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].chosen, b[i].chosen) << "iteration " << i;
    EXPECT_EQ(a[i].best_score, b[i].best_score) << "iteration " << i;
    ASSERT_EQ(a[i].candidates.size(), b[i].candidates.size()) << "iteration " << i;
    for (std::size_t k = 0; k < a[i].candidates.size(); ++k) {
      EXPECT_EQ(a[i].candidates[k].score, b[i].candidates[k].score);
      EXPECT_TRUE(a[i].candidates[k].candidate.joints == b[i].candidates[k].candidate.joints);
    }
    EXPECT_EQ(a[i].joint_path, b[i].joint_path) << "iteration " << i;
    EXPECT_EQ(a[i].realized_voxels, b[i].realized_voxels) << "iteration " << i;
  }
}

TEST(Explorer, ReachesTheIterationBudgetWithFramesAtTheSensingSteps) {
  LoopRun r(smallConfig());
  const RunSummary s = r.go();
  EXPECT_EQ(s.stop_reason, StopReason::MaxIterations) << s.error;
  ASSERT_EQ(r.rec.records.size(), 4u);
  EXPECT_EQ(s.views, 4);
  EXPECT_TRUE(r.sim_arm.collisions().empty());
  std::size_t frames = 1;  // the start frame
  for (const IterationRecord& it : r.rec.records) {
    ASSERT_TRUE(it.visited);
    ASSERT_FALSE(it.joint_path.empty());
    // Independent of SensingSchedule: walk the executed path and take a frame whenever the camera
    // moved 0.1 m or turned 10 degrees since the last one, and at the goal.
    std::vector<Isometry3> expected;
    Isometry3 last = r.world.robot.cameraPose(it.joint_path.front());
    for (std::size_t i = 1; i < it.joint_path.size(); ++i) {
      const Isometry3 T = r.world.robot.cameraPose(it.joint_path[i]);
      const double turned = Eigen::AngleAxisd(last.rotation().transpose() * T.rotation()).angle();
      if (i + 1 == it.joint_path.size() || (T.translation() - last.translation()).norm() >= 0.1 ||
          turned >= 10.0 * M_PI / 180.0) {
        expected.push_back(T);
        last = T;
      }
    }
    ASSERT_EQ(it.sensing_poses.size(), expected.size()) << "iteration " << it.iteration;
    for (std::size_t k = 0; k < expected.size(); ++k)
      EXPECT_TRUE(it.sensing_poses[k].isApprox(expected[k], 1e-12));
    frames += it.sensing_poses.size();
    // The counted path matches the executed one.
    double path_m = 0;
    for (std::size_t i = 1; i < it.camera_path.size(); ++i) path_m += (it.camera_path[i] - it.camera_path[i - 1]).norm();
    EXPECT_NEAR(it.camera_path_m, path_m, 1e-9);
  }
  EXPECT_EQ(r.sim_camera.framesCaptured(), frames);
  const map::VolumeStats last = r.rec.records.back().stats_after;
  EXPECT_EQ(last.known(), s.final_stats.known());  // the record carries the map's state after it
  EXPECT_GT(last.known(), r.rec.records.front().stats_after.known() / 2);
  EXPECT_GT(r.rec.records.front().stats_after.known(), 0u);
  EXPECT_EQ(r.rec.stages.front(), "sample");
}

// Under every scoring type (the ranking mode and the random stream included), a proposal ranks
// exactly as the next step() does.
class ProposedViews : public ::testing::TestWithParam<std::string> {};
INSTANTIATE_TEST_SUITE_P(EveryScoringType, ProposedViews, ::testing::Values("eq2", "volume", "metric", "random"));

TEST_P(ProposedViews, AreTheNextStepsRankingAndChangeNothing) {
  ExplorationConfig c = smallConfig();
  c.scoring.type = GetParam();
  if (c.scoring.type == "metric") c.evaluation.type = "uv";  // ranks by the evaluator's metric
  LoopRun r(c);
  ASSERT_EQ(r.explorer.start(&r.rec), StopReason::None);
  const ViewProposal p = r.explorer.proposeViews();
  const ViewProposal again = r.explorer.proposeViews();
  ASSERT_FALSE(p.record.candidates.empty());
  ASSERT_EQ(p.order.size(), p.record.candidates.size());
  EXPECT_FALSE(p.record.chosen);
  EXPECT_EQ(again.order, p.order);
  for (std::size_t k = 1; k < p.order.size(); ++k)
    EXPECT_GE(p.record.candidates[p.order[k - 1]].utility, p.record.candidates[p.order[k]].utility);
  ASSERT_EQ(r.explorer.step(&r.rec), StopReason::None);
  ASSERT_EQ(r.rec.records.size(), 1u);
  const IterationRecord& stepped = r.rec.records.front();
  // The same candidates with the same scores: sampling and evaluation saw the same state.
  ASSERT_EQ(stepped.candidates.size(), p.record.candidates.size());
  for (std::size_t k = 0; k < stepped.candidates.size(); ++k) {
    EXPECT_EQ(stepped.candidates[k].score, p.record.candidates[k].score) << k;
    EXPECT_EQ(stepped.candidates[k].utility, p.record.candidates[k].utility) << k;
    EXPECT_TRUE(stepped.candidates[k].candidate.joints == p.record.candidates[k].candidate.joints) << k;
  }
  EXPECT_EQ(stepped.best_score, p.record.best_score);
  // A run with no proposal in between makes exactly the same iteration.
  LoopRun plain(c);
  ASSERT_EQ(plain.explorer.start(&plain.rec), StopReason::None);
  ASSERT_EQ(plain.explorer.step(&plain.rec), StopReason::None);
  expectSameRecords(r.rec.records, plain.rec.records);
  // A chosen view was planned in score order: the first successfully planned in the proposal's order.
  ASSERT_TRUE(stepped.chosen);
  EXPECT_EQ(*stepped.chosen, p.order[static_cast<std::size_t>(stepped.plan_attempts - 1)]);
}

// A proposal that plans (a ROS ~next_best_view asked for the path) gives exactly the path the next
// step() commands the arm, for every iteration of a run, and leaves that step unchanged.
TEST(ProposedViews, WithAPathPlanTheNextStepsPathAndChangeNothing) {
  LoopRun r(smallConfig()), plain(smallConfig());
  ASSERT_EQ(r.explorer.start(&r.rec), StopReason::None);
  ASSERT_EQ(plain.explorer.start(&plain.rec), StopReason::None);
  EXPECT_TRUE(r.explorer.proposeViews().path.empty());  // no path unless asked
  for (int it = 0; it < 3; ++it) {
    const ViewProposal p = r.explorer.proposeViews(ProposalPath::Plan);
    ASSERT_TRUE(p.record.chosen) << "iteration " << it;
    ASSERT_GE(p.path.size(), 2u);
    EXPECT_TRUE(p.path.front().isApprox(r.arm.joints(), 1e-12));
    // At the chosen view (the camera line may end in another IK branch of the same pose).
    EXPECT_TRUE(r.world.robot.cameraPose(p.path.back()).isApprox(p.record.candidates[*p.record.chosen].candidate.T_W_C, 1e-6));
    ASSERT_EQ(r.explorer.step(&r.rec), StopReason::None);
    ASSERT_EQ(plain.explorer.step(&plain.rec), StopReason::None);
    ASSERT_EQ(r.arm.paths.size(), static_cast<std::size_t>(it + 1));
    EXPECT_EQ(r.arm.paths.back(), p.path) << "iteration " << it;
    EXPECT_EQ(r.rec.records.back().chosen, p.record.chosen);
  }
  expectSameRecords(r.rec.records, plain.rec.records);
}

// A caller's ranking (Explorer::setRankingHook, the Python door's metric) replaces the order and
// the utilities only: the Eq. 2 scores and so best_score, the stop rule's value, stay the engine's.
TEST(RankingHook, ReordersCandidatesAndKeepsEq2Scores) {
  const ExplorationConfig c = smallConfig();
  LoopRun plain(c), hooked(c);
  ASSERT_EQ(plain.explorer.start(&plain.rec), StopReason::None);
  ASSERT_EQ(hooked.explorer.start(&hooked.rec), StopReason::None);
  std::size_t calls = 0;
  hooked.explorer.setRankingHook([&calls](const map::OccupancyMap& m, const std::vector<CandidateRecord>& cs,
                                          const std::vector<evaluation::ViewEvaluation>& evals) {
    ++calls;
    EXPECT_EQ(cs.size(), evals.size());
    EXPECT_GT(m.stats().known(), 0u);
    std::vector<double> u;
    for (const CandidateRecord& r : cs) u.push_back(-r.score);  // the worst first
    return u;
  });
  const ViewProposal p = plain.explorer.proposeViews(), h = hooked.explorer.proposeViews();
  ASSERT_EQ(calls, 1u);
  ASSERT_GT(p.record.candidates.size(), 2u);
  ASSERT_EQ(h.record.candidates.size(), p.record.candidates.size());
  EXPECT_EQ(h.record.best_score, p.record.best_score);
  for (std::size_t k = 0; k < p.record.candidates.size(); ++k) {
    EXPECT_EQ(h.record.candidates[k].score, p.record.candidates[k].score) << k;
    EXPECT_EQ(h.record.candidates[k].utility, -p.record.candidates[k].score) << k;
  }
  for (std::size_t k = 1; k < h.order.size(); ++k)
    EXPECT_LE(h.record.candidates[h.order[k - 1]].score, h.record.candidates[h.order[k]].score) << k;
  EXPECT_NE(h.order, p.order);

  // Bad utilities are InputErrors naming the ranking; an empty hook restores the engine's order.
  hooked.explorer.setRankingHook([](const map::OccupancyMap&, const std::vector<CandidateRecord>&,
                                    const std::vector<evaluation::ViewEvaluation>&) { return std::vector<double>{1.0}; });
  EXPECT_THROW(
      {
        try {
          hooked.explorer.proposeViews();
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find("ranking"), std::string::npos) << e.what();
          throw;
        }
      },
      InputError);
  hooked.explorer.setRankingHook([](const map::OccupancyMap&, const std::vector<CandidateRecord>& cs,
                                    const std::vector<evaluation::ViewEvaluation>&) {
    std::vector<double> u(cs.size(), 0.0);
    u.back() = std::numeric_limits<double>::quiet_NaN();
    return u;
  });
  EXPECT_THROW(hooked.explorer.proposeViews(), InputError);
  hooked.explorer.setRankingHook({});
  EXPECT_EQ(hooked.explorer.proposeViews().order, p.order);
}

// A chooser that judges the scene explored (a person's Stop at `nbv human`) throws StopExploring
// from the hook: the run ends there with its own reason, not a failure, and the iteration in
// progress is dropped (the records end with the last visited view).
TEST(RankingHook, StopExploringEndsTheRunAsTheChoosersDecision) {
  LoopRun run(smallConfig());
  int calls = 0;
  run.explorer.setRankingHook([&calls](const map::OccupancyMap&, const std::vector<CandidateRecord>& cs,
                                       const std::vector<evaluation::ViewEvaluation>&) {
    if (++calls == 2) throw StopExploring{};
    std::vector<double> u;
    for (const CandidateRecord& r : cs) u.push_back(r.utility);
    return u;
  });
  const RunSummary s = run.go();
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(s.stop_reason, StopReason::ChooserStopped);
  EXPECT_STREQ(toString(s.stop_reason), "stopped_by_chooser");
  EXPECT_FALSE(isFailure(s.stop_reason));
  EXPECT_EQ(s.iterations, 1);
  EXPECT_EQ(run.rec.records.size(), 1u);
}

// A chooser's own view (ChoiceHook's Choice::placed: `nbv human`'s place mode): the live check
// refuses what the loop cannot go to with its reason (outside the workspace, the camera in
// unknown or occupied space), accepts a reachable free pose with its IK solution, and the loop
// evaluates and scores the accepted view, appends it (cluster -1), tries it first and visits it.
TEST(ChoiceHook, APlacedViewIsCheckedThenScoredAndVisitedFirst) {
  ExplorationConfig c = smallConfig();
  c.stop.max_iterations = 2;
  LoopRun run(c);
  std::optional<Isometry3> placed;
  std::size_t sampled = 0;
  std::vector<std::string> reasons;
  run.explorer.setChoiceHook([&](const ChoiceContext& ctx) {
    Choice choice;
    if (ctx.iteration != 0) return choice;  // the engine's ranking after the placed view
    sampled = ctx.candidates.size();
    Isometry3 far = ctx.candidates.front().candidate.T_W_C;
    far.translation() += Vec3(0, 0, 5);
    // The camera in the unknown voxel nearest a candidate's camera (within the workspace).
    Isometry3 inside = ctx.candidates.front().candidate.T_W_C;
    const map::VoxelGrid& g = ctx.map.explorationGrid();
    double nearest = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < g.count(); ++i) {
      const Vec3 p = g.center(g.fromLinear(i));
      const double d = (p - ctx.candidates.front().candidate.T_W_C.translation()).norm();
      if (ctx.map.explorationStates()[i] == map::VoxelState::Unknown && d < nearest) {
        nearest = d;
        inside.translation() = p;
      }
    }
    reasons = {ctx.check(far).reason, ctx.check(inside).reason};
    // A reachable free pose: a sampled candidate's, moved 1 cm (the others at its side for
    // a candidate the arm cannot reach moved).
    for (const CandidateRecord& r : ctx.candidates) {
      Isometry3 T = r.candidate.T_W_C;
      T.translation() += Vec3(0, 0, 0.01);
      const PlacementCheck pc = ctx.check(T);
      if (!pc.ok()) continue;
      EXPECT_EQ(pc.joints.size(), run.world.robot.dof());
      EXPECT_TRUE(run.world.robot.cameraPose(pc.joints).isApprox(T, 1e-6));
      EXPECT_EQ(ctx.check(T).joints, pc.joints) << "the check is deterministic";
      placed = T;
      break;
    }
    choice.placed = placed;
    return choice;
  });
  ASSERT_EQ(run.explorer.start(&run.rec), StopReason::None);
  ASSERT_EQ(run.explorer.step(&run.rec), StopReason::None);
  ASSERT_EQ(reasons.size(), 2u);
  EXPECT_EQ(reasons[0].rfind("outside the exploration workspace", 0), 0u) << reasons[0];
  EXPECT_EQ(reasons[1], "camera in collision with unknown space");
  ASSERT_TRUE(placed);
  const IterationRecord& r = run.rec.records.at(0);
  ASSERT_EQ(r.candidates.size(), sampled + 1);
  EXPECT_EQ(r.sampledCandidates(), sampled);
  const CandidateRecord& p = r.candidates.back();
  EXPECT_EQ(p.candidate.cluster, -1);
  EXPECT_TRUE(p.candidate.T_W_C.isApprox(*placed, 1e-12));
  EXPECT_GT(p.n_first + p.n_posterior, 0u) << "evaluated like the sampled ones";
  ASSERT_EQ(r.chosen, r.candidates.size() - 1) << "tried first";
  EXPECT_TRUE(r.visited);
  EXPECT_LT((run.world.robot.cameraPose(run.sim_arm.joints()).translation() - placed->translation()).norm(), 1e-3);
  double best = 0;
  for (std::size_t k = 0; k < sampled; ++k) best = std::max(best, r.candidates[k].score);
  EXPECT_EQ(r.best_score, best) << "the stop rule reads the sampled candidates only";

  // A placed view the check refuses is an InputError naming it and the reason.
  LoopRun bad(c);
  bad.explorer.setChoiceHook([](const ChoiceContext& ctx) {
    Choice choice;
    choice.placed = ctx.candidates.front().candidate.T_W_C;
    choice.placed->translation() += Vec3(0, 0, 5);
    return choice;
  });
  ASSERT_EQ(bad.explorer.start(&bad.rec), StopReason::None);
  try {
    bad.explorer.step(&bad.rec);
    ADD_FAILURE() << "a refused placed view was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("placed view"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("outside the exploration workspace"), std::string::npos) << e.what();
  }
}

// The no-return rays of a frame reach the learning and, under sensor.no_return: ignore, never the
// map: the map after the start frame is the same with the learning reading them or not, and
// differs when the map clears along them. Every frame gets a fan of no-return rays through the
// exploration volume (a background beyond the sensor's range behind it).
TEST(Explorer, NoReturnRaysTeachTheLearningAndReachTheMapOnlyWhenItClears) {
  ExplorationConfig c = smallConfig();
  c.stop.max_iterations = 1;
  ExplorationConfig off = c;
  off.learning.no_return = false;
  off.learning.no_return_space = false;
  ExplorationConfig clear = off;
  clear.sensor.no_return = "clear_to_max_range";
  ASSERT_TRUE(c.reportsNoReturn());
  ASSERT_FALSE(off.reportsNoReturn());
  ASSERT_TRUE(clear.reportsNoReturn());
  LoopRun learning(c), plain(off), clearing(clear);
  const Vec3 centre = learning.world.sc.exploration_volume.center();
  const auto fan = [&](PointCloud& pc) {
    const Vec3 d0 = (centre - pc.origin_W).normalized();
    const Vec3 u = d0.unitOrthogonal(), v = d0.cross(u);
    for (int i = -5; i <= 5; ++i)
      for (int j = -5; j <= 5; ++j)
        pc.no_return_W.push_back((pc.origin_W + 3.5 * (d0 + 0.03 * i * u + 0.03 * j * v).normalized()).cast<float>());
  };
  for (LoopRun* r : {&learning, &plain, &clearing}) {
    r->camera.edit = fan;
    ASSERT_EQ(r->explorer.start(&r->rec), StopReason::None);
  }
  EXPECT_TRUE(logOdds(learning.explorer.map()) == logOdds(plain.explorer.map()));
  EXPECT_FALSE(logOdds(clearing.explorer.map()) == logOdds(plain.explorer.map()));
  EXPECT_GT(learning.explorer.state().no_return_misses.size(), 0u) << "the start frame's rays were learnt";
  EXPECT_EQ(plain.explorer.state().no_return_misses.size(), 0u);
  ASSERT_EQ(learning.explorer.step(&learning.rec), StopReason::None);
  ASSERT_EQ(plain.explorer.step(&plain.rec), StopReason::None);
  ASSERT_EQ(learning.rec.records.size(), 1u);
  EXPECT_GT(learning.rec.records[0].no_return_missed_voxels, 0u);
  EXPECT_EQ(plain.rec.records[0].no_return_missed_voxels, 0u);
  // The rays also make the no-return space the evaluations predict returns from, which a
  // resumed run gets back.
  const LoopState s = learning.explorer.state();
  EXPECT_GT(s.no_return_space.size(), 0u);
  EXPECT_EQ(plain.explorer.state().no_return_space.size(), 0u);
  EXPECT_TRUE(clearing.explorer.state().no_return_space.empty()) << "where the map clears, every ray returns";
  const std::string ot = (std::filesystem::temp_directory_path() / "nbv_test_no_return_space.ot").string();
  learning.explorer.map().save(ot);
  LoopRun again(c);
  again.explorer.resume(s, map::loadOccupancyMap(ot, c.map, again.world.sc.exploration_volume));
  std::remove(ot.c_str());
  EXPECT_EQ(again.explorer.state().no_return_space, s.no_return_space);
}

// Coarse-to-fine (evaluation.coarse_factor): the top k of the coarse ranking are evaluated on the
// map itself, and the chosen view is one of them, so its counts are the exact evaluation's (the
// expected voxels the loop takes of it again); evaluation.coarse_check records the agreement.
TEST(Explorer, CoarseToFineChoosesAnExactlyEvaluatedView) {
  ExplorationConfig c = smallConfig();
  c.evaluation.coarse_factor = 2;
  c.evaluation.coarse_top_k = 3;
  c.evaluation.coarse_check = true;
  LoopRun run(c);
  run.go();
  ASSERT_FALSE(run.rec.records.empty());
  for (const IterationRecord& r : run.rec.records) {
    ASSERT_TRUE(r.chosen);
    ASSERT_GT(r.candidates.size(), 3u);
    EXPECT_EQ(r.exact_candidates, 3u) << "iteration " << r.iteration;
    const CandidateRecord& chosen = r.candidates[*r.chosen];
    EXPECT_EQ(chosen.n_first + chosen.n_posterior, r.expected_voxels.size()) << "iteration " << r.iteration;
    EXPECT_TRUE(r.coarse_agreed.has_value());
  }
  // Off (the default): every candidate exact, nothing recorded of the check.
  LoopRun exact(smallConfig());
  exact.go();
  for (const IterationRecord& r : exact.rec.records) {
    EXPECT_EQ(r.exact_candidates, r.candidates.size());
    EXPECT_FALSE(r.coarse_agreed.has_value());
  }
}

TEST(Explorer, SameRunForAnyThreadCount) {
  ExplorationConfig one = smallConfig();
  one.stop.max_iterations = 3;
  one.map.threads = one.sampling.threads = one.evaluation.threads = 1;
  ExplorationConfig two = one;
  two.map.threads = two.sampling.threads = two.evaluation.threads = 2;
  LoopRun a(one, 1), b(two, 2);
  const RunSummary sa = a.go(), sb = b.go();
  EXPECT_EQ(sa.stop_reason, sb.stop_reason);
  EXPECT_EQ(sa.pose_distance_m, sb.pose_distance_m);
  expectSameRecords(a.rec.records, b.rec.records);
  EXPECT_EQ(logOdds(a.explorer.map()), logOdds(b.explorer.map()));
}

TEST(Explorer, ResumedRunReachesTheSameMapAsAnUninterruptedOne) {
  ExplorationConfig c = smallConfig();
  c.learning.miss_cone_deg = 180;  // misses matter from every direction: the learnt state is used
  LoopRun whole(c);
  const RunSummary sw = whole.go();
  ASSERT_EQ(sw.stop_reason, StopReason::MaxIterations) << sw.error;

  // First part: stop after two iterations, keep the state and the map as a file (exact log-odds).
  LoopRun first(c);
  first.rec.on_iteration = [&](const IterationRecord& it) {
    if (it.iteration == 1) first.explorer.requestStop();
  };
  const RunSummary s1 = first.go();
  ASSERT_EQ(s1.stop_reason, StopReason::Interrupted);
  ASSERT_EQ(s1.iterations, 2);
  const LoopState state = first.explorer.state();
  const std::string ot = (std::filesystem::temp_directory_path() / "nbv_test_resume.ot").string();
  first.explorer.map().save(ot);

  // Second part: a fresh process's objects, the arm and camera where the first part left them.
  World w(c);
  simulation::SimulatedArm arm(w.robot, first.sim_arm.joints(), &w.judge);
  simulation::SimulatedCamera cam(w.renderer, w.robot, arm, 99);
  cam.resumeAfter(first.sim_camera.framesCaptured());
  Explorer resumed(c, w.robot, w.sc.exploration_volume, cam, arm);
  Recorder rec;
  resumed.resume(state, map::loadOccupancyMap(ot, c.map, w.sc.exploration_volume));
  const RunSummary s2 = resumed.run(&rec);  // continues: no second start frame
  std::remove(ot.c_str());

  EXPECT_EQ(s2.stop_reason, StopReason::MaxIterations);
  EXPECT_EQ(s2.iterations, sw.iterations);
  EXPECT_EQ(s2.views, sw.views);
  EXPECT_DOUBLE_EQ(s2.pose_distance_m, sw.pose_distance_m);
  std::vector<IterationRecord> joined = first.rec.records;
  joined.insert(joined.end(), rec.records.begin(), rec.records.end());
  expectSameRecords(joined, whole.rec.records);
  EXPECT_EQ(logOdds(resumed.map()), logOdds(whole.explorer.map()));
  // And the loop's own state ends the same: nothing of it was lost across the break.
  const LoopState a = resumed.state(), b = whole.explorer.state();
  EXPECT_EQ(a.revealed, b.revealed);
  EXPECT_EQ(a.misses, b.misses);
  EXPECT_EQ(a.no_return_space, b.no_return_space);
  EXPECT_EQ(a.last_path, b.last_path);
  EXPECT_EQ(a.last_view_W, b.last_view_W);
  EXPECT_EQ(a.inner_outer.inner, b.inner_outer.inner);
  EXPECT_EQ(a.inner_outer.outer_m3, b.inner_outer.outer_m3);
  EXPECT_EQ(a.summary.camera_path_m, b.summary.camera_path_m);
}

// Explorer::run is every front end's loop; its hook is where they checkpoint, so it must see each
// completed iteration's state once, and never the iteration that ended the run.
TEST(Explorer, RunCallsBetweenIterationsAfterTheStartAndEveryCompletedIteration) {
  ExplorationConfig c = smallConfig();
  c.stop.max_iterations = 3;
  LoopRun r(c);
  std::vector<int> seen;
  const RunSummary s = r.explorer.run(&r.rec, [&] { seen.push_back(r.explorer.state().summary.iterations); });
  ASSERT_EQ(s.stop_reason, StopReason::MaxIterations) << s.error;
  ASSERT_EQ(s.iterations, 3);
  // After the start frame and after each of the 3 iterations; the 4th step only finds the budget
  // spent, records nothing, and is followed by finish(), not by the hook.
  EXPECT_EQ(seen, (std::vector<int>{0, 1, 2, 3}));
}

// Advisor mode: another motion stack moves the arm; capture() maps where it is and proposeViews()
// advises from the new map, until the stop rule says the scene is done.
TEST(Explorer, AdvisorCapturesWhereTheArmIsAndProposesFromTheNewMap) {
  ExplorationConfig c = smallConfig();
  c.stop.score_threshold = 0.001;  // Eq. 2's stop, which says when the advice is "done"
  c.stop.max_iterations = 12;
  LoopRun r(c);
  const std::size_t all = r.explorer.map().stats().unknown;
  const CaptureResult first = r.explorer.capture();
  EXPECT_GT(first.revealed, 0u);
  EXPECT_EQ(first.revealed, all - first.stats_after.unknown);
  EXPECT_EQ(first.pose_distance_m, 0.0);
  const CaptureResult again = r.explorer.capture();  // the same pose: a second frame, no travel
  EXPECT_EQ(again.pose_distance_m, 0.0);
  EXPECT_EQ(again.stats_after.unknown, first.stats_after.unknown - again.revealed);

  double moved = 0;
  int captures = 0;
  for (; captures < 30; ++captures) {
    const ViewProposal p = r.explorer.proposeViews();
    if (p.done) break;
    ASSERT_FALSE(p.order.empty());
    const views::Candidate& best = p.record.candidates[p.order.front()].candidate;
    const Vec3 from = r.world.robot.cameraPose(r.sim_arm.joints()).translation();
    // The test is the user's motion stack: a straight joint move to the proposed joints, sensing on
    // the way (frames that are no view), then the view itself.
    std::vector<VectorX> path;
    const VectorX q_from = r.sim_arm.joints();
    for (int k = 0; k <= 8; ++k) path.push_back(q_from + (best.joints - q_from) * (k / 8.0));
    const auto on_the_way = [&](std::size_t i) {
      if (i > 0 && i + 1 < path.size()) EXPECT_EQ(r.explorer.capture(CaptureKind::OnTheWay).pose_distance_m, 0.0);
    };
    ASSERT_TRUE(r.sim_arm.followPath(path, on_the_way).completed);
    const CaptureResult got = r.explorer.capture(CaptureKind::View);
    EXPECT_NEAR(got.pose_distance_m, (best.T_W_C.translation() - from).norm(), 1e-9);
    EXPECT_TRUE(got.T_W_C.isApprox(best.T_W_C, 1e-9));
    EXPECT_TRUE(got.advised_view);
    EXPECT_EQ(got.stats_after.unknown, r.explorer.map().stats().unknown);
    moved += got.pose_distance_m;
  }
  EXPECT_LT(captures, 30) << "the stop rule never said done";
  EXPECT_GT(moved, 0.0);
  EXPECT_GT(r.explorer.map().stats().knownFraction(), first.stats_after.knownFraction() + 0.3);
}

TEST(Explorer, InterruptMidIterationDropsThatIteration) {
  LoopRun r(smallConfig());
  r.rec.on_stage = [&](const std::string& s) {
    if (s == "plan" && r.rec.records.size() == 1) r.explorer.requestStop();
  };
  const RunSummary s = r.go();
  EXPECT_EQ(s.stop_reason, StopReason::Interrupted);
  EXPECT_EQ(s.iterations, 1);
  EXPECT_EQ(r.arm.moves, 1);  // the arm was never commanded in the dropped iteration
}

TEST(Explorer, AFrameMissingOnceIsAskedForAgain) {
  LoopRun clean(smallConfig());
  clean.go();
  LoopRun r(smallConfig());
  r.camera.fault = [](int call) { return call == 3 ? FaultyCamera::Fault::NoFrame : FaultyCamera::Fault::None; };
  const RunSummary s = r.go();
  EXPECT_EQ(s.stop_reason, StopReason::MaxIterations) << s.error;
  // The retried frame is the one the camera would have given: the same run.
  expectSameRecords(r.rec.records, clean.rec.records);
  EXPECT_EQ(logOdds(r.explorer.map()), logOdds(clean.explorer.map()));
}

TEST(Explorer, ACameraThatStopsGivingFramesEndsTheRunNamed) {
  LoopRun r(smallConfig());
  r.camera.fault = [](int call) { return call >= 5 ? FaultyCamera::Fault::NoFrame : FaultyCamera::Fault::None; };
  const RunSummary s = r.go();
  EXPECT_EQ(s.stop_reason, StopReason::SensorFailure);
  EXPECT_NE(s.error.find("no frame"), std::string::npos) << s.error;
  EXPECT_EQ(r.camera.calls, 5 + kSenseAttempts);
  LoopRun at_start(smallConfig());
  at_start.camera.fault = [](int) { return FaultyCamera::Fault::NoFrame; };
  EXPECT_EQ(at_start.go().stop_reason, StopReason::SensorFailure);
  EXPECT_TRUE(at_start.rec.records.empty());
}

TEST(Explorer, EmptyAndAllNaNFramesChangeNothingAndTheRunGoesOn) {
  for (const auto fault : {FaultyCamera::Fault::Empty, FaultyCamera::Fault::AllNaN}) {
    LoopRun r(smallConfig());
    r.camera.fault = [&](int call) { return call >= 1 && call <= 4 ? fault : FaultyCamera::Fault::None; };
    const RunSummary s = r.go();
    EXPECT_EQ(s.stop_reason, StopReason::MaxIterations) << s.error;
    EXPECT_EQ(s.iterations, 4);
  }
}

TEST(Explorer, AFrameTheMapRejectsIsAnError) {
  LoopRun r(smallConfig());
  r.camera.fault = [](int call) { return call == 2 ? FaultyCamera::Fault::OriginOutside : FaultyCamera::Fault::None; };
  const RunSummary s = r.go();
  EXPECT_EQ(s.stop_reason, StopReason::Error);
  EXPECT_NE(s.error.find("frame rejected by the map"), std::string::npos) << s.error;
}

TEST(Explorer, AnArmThatStopsHalfWayIsReplannedFromWhereItIs) {
  LoopRun r(smallConfig());
  r.arm.stop_at = [](int move) { return move == 1 ? std::optional<std::size_t>(3) : std::nullopt; };
  const RunSummary s = r.go();
  EXPECT_EQ(s.stop_reason, StopReason::MaxIterations) << s.error;
  ASSERT_GE(r.rec.records.size(), 3u);
  const IterationRecord& cut = r.rec.records[1];
  EXPECT_FALSE(cut.visited);
  EXPECT_NE(cut.fault.find("waypoint 3"), std::string::npos) << cut.fault;
  EXPECT_EQ(cut.pose_distance_m, 0.0);
  ASSERT_EQ(cut.joint_path.size(), 4u);  // what the arm did travel
  EXPECT_EQ(s.views, 3);
  // The next plan starts where the arm stopped.
  EXPECT_TRUE(r.arm.paths[2].front().isApprox(r.arm.paths[1][3], 1e-12));
}

TEST(Explorer, AnArmThatKeepsStoppingEndsTheRunNamed) {
  LoopRun r(smallConfig());
  r.arm.stop_at = [](int) { return std::optional<std::size_t>(1); };
  const RunSummary s = r.go();
  EXPECT_EQ(s.stop_reason, StopReason::ArmFailure);
  EXPECT_EQ(s.iterations, kArmFaultLimit);
  EXPECT_EQ(s.views, 0);
}

TEST(Explorer, AnArmReportingAnotherConfigurationIsPlannedFromWhatItReports) {
  LoopRun r(smallConfig());
  const double off = 5.0 * M_PI / 180.0;
  r.rec.on_iteration = [&](const IterationRecord&) { r.arm.report_offset_rad = off; };
  const RunSummary s = r.go();
  EXPECT_EQ(s.stop_reason, StopReason::MaxIterations) << s.error;
  ASSERT_EQ(r.rec.records.size(), 4u);
  EXPECT_EQ(r.rec.records[0].arm_deviation_rad, 0.0);
  for (std::size_t m = 1; m < r.arm.paths.size(); ++m) {
    VectorX expected_start = r.arm.paths[m - 1].back();
    expected_start[0] += off;
    EXPECT_TRUE(r.arm.paths[m].front().isApprox(expected_start, 1e-12)) << "move " << m;
  }
  EXPECT_NEAR(r.rec.records[1].arm_deviation_rad, off, 1e-12);
  EXPECT_TRUE(r.sim_arm.collisions().empty());
}

TEST(Explorer, ThresholdStopsBeforeMovingUnlessTheFinalViewIsVisited) {
  ExplorationConfig c = smallConfig();
  c.stop.score_threshold = 1.0;  // above any Eq. 2 score
  LoopRun r(c);
  RunSummary s = r.go();
  EXPECT_EQ(s.stop_reason, StopReason::ScoreBelowThreshold);
  EXPECT_EQ(s.iterations, 1);
  EXPECT_EQ(s.views, 0);
  EXPECT_EQ(r.arm.moves, 0);
  c.stop.visit_final_view = true;
  LoopRun v(c);
  s = v.go();
  EXPECT_EQ(s.stop_reason, StopReason::ScoreBelowThreshold);
  EXPECT_EQ(s.views, 1);
}

TEST(Explorer, StallStopsWhenViewsRevealTooLittle) {
  ExplorationConfig c = smallConfig();
  c.stop.stall_iterations = 1;
  c.stop.stall_fraction = 1.0;  // no view reveals the whole volume
  LoopRun r(c);
  const RunSummary s = r.go();
  EXPECT_EQ(s.stop_reason, StopReason::NoProgress);
  EXPECT_EQ(s.views, 1);
}

// sampling.exclude_visited_m (compare's budget protocol): no candidate of any iteration lies within
// the distance of the start or of an earlier visited view, and the loop state keeps them all.
TEST(Explorer, CandidatesNearAVisitedViewAreDropped) {
  ExplorationConfig c = smallConfig();
  c.sampling.exclude_visited_m = 0.25;
  LoopRun r(c);
  const Vec3 start = r.world.robot.cameraPose(r.world.q0).translation();
  const RunSummary s = r.go();
  ASSERT_GE(s.views, 2) << s.error;
  std::vector<Vec3> visited{start};
  std::size_t near_without_rule = 0;
  for (const IterationRecord& it : r.rec.records) {
    for (const CandidateRecord& cand : it.candidates)
      for (const Vec3& v : visited) EXPECT_GE((cand.candidate.T_W_C.translation() - v).norm(), 0.25) << it.iteration;
    if (it.visited) visited.push_back(r.world.robot.cameraPose(it.joint_path.back()).translation());
  }
  EXPECT_EQ(r.explorer.state().visited_W.size(), visited.size());
  // Without the rule, the same run has candidates that close (the test can fail).
  LoopRun plain(smallConfig());
  plain.go();
  std::vector<Vec3> seen{start};
  for (const IterationRecord& it : plain.rec.records) {
    for (const CandidateRecord& cand : it.candidates)
      for (const Vec3& v : seen) near_without_rule += (cand.candidate.T_W_C.translation() - v).norm() < 0.25;
    if (it.visited) seen.push_back(plain.world.robot.cameraPose(it.joint_path.back()).translation());
  }
  EXPECT_GT(near_without_rule, 0u);
  EXPECT_TRUE(plain.explorer.state().visited_W.empty());
}

TEST(Explorer, NoCandidatesWhenNoPoseIsHighEnough) {
  ExplorationConfig c = smallConfig();
  c.sampling.min_height_m = 50.0;
  LoopRun r(c);
  const RunSummary s = r.go();
  EXPECT_EQ(s.stop_reason, StopReason::NoCandidates);
  ASSERT_EQ(r.rec.records.size(), 1u);
  EXPECT_GT(r.rec.records[0].sampling.too_low, 0u);
  EXPECT_EQ(r.arm.moves, 0);
}

TEST(Explorer, AllPlansFailedWhenThePlannerFindsNothingAndTriesTheNextCandidates) {
  ExplorationConfig c = smallConfig();
  c.planning.try_direct = false;
  c.planning.camera_line.enabled = false;
  c.planning.time_limit_s = 1e-9;  // the sampling planner gets no time
  c.stop.max_plan_attempts = 3;
  LoopRun r(c);
  const RunSummary s = r.go();
  EXPECT_EQ(s.stop_reason, StopReason::AllPlansFailed);
  ASSERT_EQ(r.rec.records.size(), 1u);
  const IterationRecord& it = r.rec.records[0];
  EXPECT_EQ(it.plan_attempts, 3);  // the best, then the next best twice
  EXPECT_EQ(it.plan_failures, 3);
  EXPECT_FALSE(it.chosen);
  int tried = 0;
  for (const auto& cand : it.candidates) tried += cand.plan_status != planning::PlanStatus::NotTried;
  EXPECT_EQ(tried, 3);
  EXPECT_EQ(r.arm.moves, 0);
}

TEST(Explorer, APlanThatFailsFallsBackToTheNextBestCandidateInOrder) {
  // The sampling planner gets no time, so only goals the direct joint segment reaches can be
  // planned to: the loop must walk down the ranking until one is.
  ExplorationConfig c = smallConfig();
  c.planning.camera_line.enabled = false;
  c.planning.time_limit_s = 1e-9;
  c.stop.max_plan_attempts = 30;
  c.stop.max_iterations = 6;
  c.seed = 2;  // two of its six iterations need the fallback (seed 7 needs none)
  LoopRun r(c);
  r.go();
  int fallbacks = 0;
  for (const IterationRecord& it : r.rec.records) {
    if (!it.chosen || it.plan_failures == 0) continue;
    ++fallbacks;
    // The ranking, computed here: utility descending, ties in sampling order.
    std::vector<std::size_t> order(it.candidates.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      const double ua = it.candidates[a].utility, ub = it.candidates[b].utility;
      return ua != ub ? ua > ub : a < b;
    });
    const auto k = static_cast<std::size_t>(it.plan_failures);
    EXPECT_EQ(it.plan_attempts, it.plan_failures + 1);
    for (std::size_t i = 0; i < k; ++i) {
      EXPECT_NE(it.candidates[order[i]].plan_status, planning::PlanStatus::NotTried) << "rank " << i << " was skipped";
      EXPECT_NE(it.candidates[order[i]].plan_status, planning::PlanStatus::Success) << "rank " << i;
    }
    EXPECT_EQ(*it.chosen, order[k]);  // the first that planned, in ranking order
    EXPECT_EQ(it.candidates[order[k]].plan_status, planning::PlanStatus::Success);
    for (std::size_t i = k + 1; i < order.size(); ++i) EXPECT_EQ(it.candidates[order[i]].plan_status, planning::PlanStatus::NotTried);
  }
  EXPECT_GT(fallbacks, 0) << "no iteration needed the fallback; the test does not test it";
}

// A camera that sees nothing but free space: every ray ends on a far wall behind the volume.
class WallCamera : public CameraInterface {
 public:
  WallCamera(const robot::RobotModel& robot, const ArmInterface& arm) : robot_(robot), arm_(arm) {}
  std::optional<PointCloud> capture() override {
    const Isometry3 T = robot_.cameraPose(arm_.joints());
    PointCloud c;
    c.origin_W = T.translation();
    for (int u = -60; u <= 60; ++u)
      for (int v = -60; v <= 60; ++v)
        c.points_W.push_back((T * Vec3(0.0625 * u, 0.0625 * v, 1.5)).cast<float>());
    return c;
  }

 private:
  const robot::RobotModel& robot_;
  const ArmInterface& arm_;
};

TEST(Explorer, StopsWhenNothingIsUnknown) {
  ExplorationConfig c = smallConfig();
  c.map.filter_scale = 4;  // the filter volume holds the camera and the wall
  World w(c);
  simulation::SimulatedArm arm(w.robot, w.q0, &w.judge);
  WallCamera cam(w.robot, arm);
  // A box 0.6 m ahead (the camera outside it whatever the view direction), which the first
  // frame's rays cross completely before they end on the wall at 1.5 m.
  const Isometry3 T = w.robot.cameraPose(w.q0);
  const Vec3 centre = T * Vec3(0, 0, 0.6);
  const Aabb box{centre - Vec3::Constant(0.25), centre + Vec3::Constant(0.25)};
  Explorer e(c, w.robot, box, cam, arm);
  const RunSummary s = e.run();
  EXPECT_EQ(s.stop_reason, StopReason::NoUnknownVoxels) << s.error;
  EXPECT_LE(s.iterations, 1);  // a corner voxel may need a second look from the first goal
  EXPECT_EQ(s.final_stats.unknown, 0u);
}

// The Explorer checks the config it is given in code like one read from a file, before any
// frame is taken: a bad value is an InputError naming the section and key.
TEST(Explorer, ChecksItsOwnConfig) {
  ExplorationConfig c = smallConfig();
  World w(c);
  simulation::SimulatedArm arm(w.robot, w.q0, &w.judge);
  WallCamera cam(w.robot, arm);
  const Aabb box{Vec3(0.5, -0.3, 0.2), Vec3(1.1, 0.3, 0.8)};
  c.stop.max_iterations = 0;
  try {
    Explorer e(c, w.robot, box, cam, arm);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("max_iterations"), std::string::npos) << e.what();
  }
  c = smallConfig();
  c.sampling.n_candidates = 10001;  // over the documented cap
  EXPECT_THROW(Explorer(c, w.robot, box, cam, arm), InputError);
}

}  // namespace
}  // namespace nbv::exploration
