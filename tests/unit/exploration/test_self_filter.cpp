// The arm in its own view (issue 21): the simulated camera renders the robot's links, and the
// loop's self-filter keeps them out of the map.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include <unistd.h>

#include "nbv/exploration/explorer.hpp"
#include "nbv/exploration/self_filter.hpp"
#include "nbv/judge/collision_judge.hpp"
#include "nbv/map/occupancy_map.hpp"
#include "nbv/scene/ray_caster.hpp"
#include "nbv/scene/scene.hpp"
#include "nbv/sensor_sim/depth_renderer.hpp"
#include "nbv/simulation/arm_geometry.hpp"
#include "nbv/simulation/simulated_robot.hpp"

namespace nbv::exploration {
namespace {

namespace fs = std::filesystem;

/// Occupied voxels of the filter grid whose centres lie inside (or on) one of `shapes`.
std::size_t occupiedInside(const map::OccupancyMap& m, const std::vector<robot::geom::WorldShape>& shapes) {
  const map::VoxelGrid& g = m.filterGrid();
  std::set<std::size_t> hits;
  for (const auto& s : shapes) {
    const map::VoxelIndex lo = g.indexOf(s.aabb_min), hi = g.indexOf(s.aabb_max);
    for (int x = lo.x(); x <= hi.x(); ++x)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int z = lo.z(); z <= hi.z(); ++z) {
          const map::VoxelIndex idx(x, y, z);
          if (!g.contains(idx) || m.state(idx) != map::VoxelState::Occupied) continue;
          const Vec3 c = g.center(idx);
          if (robot::geom::shapeAabbOverlap(s, c, c)) hits.insert(g.linear(idx));
        }
  }
  return hits.size();
}

struct Arm {
  scene::Scene sc = scene::loadScene("bin_picking");
  robot::RobotModel robot{robot::loadRobotConfig(sc.robot.robot_file), sc.robot.T_W_B};
  scene::RayCaster caster{sc};
  judge::CollisionJudge judge{sc, robot};
};

/// A collision-free configuration from which the camera sees its own links (at least `min_points`
/// points on them), from a fixed seeded draw: the test does not depend on a hand-picked pose.
std::optional<VectorX> poseSeeingTheArm(const Arm& w, const sensor_sim::DepthRenderer& r, std::size_t min_points) {
  Rng rng(2020);
  for (int i = 0; i < 3000; ++i) {
    const VectorX q = w.robot.randomConfiguration(rng);
    if (w.judge.collidingLink(q)) continue;
    const simulation::ArmGeometry arm(w.robot, q);
    Rng noise(1);
    const sensor_sim::Frame with = r.render(w.robot.cameraPose(q), noise, &arm);
    if (with.geometry_pixels < min_points) continue;
    // Points on the links (within 5 mm of the unpadded shapes), counted here rather than by the
    // filter under test.
    std::vector<robot::geom::WorldShape> near_links;
    const std::vector<Isometry3> poses = w.robot.linkPoses(q);
    for (std::size_t k = 0; k < w.robot.collisionShapes().size(); ++k)
      near_links.push_back(robot::geom::place(w.robot.collisionShapes()[k].padded(0.005),
                                              poses[static_cast<std::size_t>(w.robot.shapeLinks()[k])]));
    std::size_t on = 0;
    for (const auto& p : with.cloud.points_W)
      for (const auto& s : near_links)
        if (robot::geom::shapeAabbOverlap(s, p.cast<double>(), p.cast<double>())) {
          ++on;
          break;
        }
    if (on >= min_points) return q;
  }
  return std::nullopt;
}

}  // namespace

TEST(SelfFilter, LinksInViewAreOccupiedWithoutTheFilterAndNeverWithIt) {
  const Arm w;
  const auto cam = sensor::CameraIntrinsics::fromFov(160, 120, 58.0, 45.0);
  const sensor_sim::DepthRenderer renderer(w.caster, cam, sensor_sim::DepthNoise{}, 0);
  const auto q = poseSeeingTheArm(w, renderer, 300);
  ASSERT_TRUE(q) << "no configuration of the draw sees the arm";
  const simulation::ArmGeometry arm(w.robot, *q);
  Rng rng(3);
  const sensor_sim::Frame f = renderer.render(w.robot.cameraPose(*q), rng, &arm);

  map::MapConfig mc;
  mc.resolution_m = 0.04;
  // A map whose filter volume holds the arm: the base at the origin and the camera.
  const Aabb volume{Vec3(-1.2, -1.2, 0.0), Vec3(1.2, 1.2, 1.6)};
  const SelfFilter filter(w.robot, 0.04);
  // The links themselves (unpadded) and, for the filtered map, the filter's padded shapes.
  std::vector<robot::geom::WorldShape> links = SelfFilter(w.robot, 0.0).placed(*q), padded = filter.placed(*q);

  auto plain = map::makeOccupancyMap(mc, volume);
  plain->integrate(f.cloud);
  EXPECT_GT(occupiedInside(*plain, links), 0u) << "without the filter the arm is mapped as an obstacle";

  PointCloud filtered = f.cloud;
  const std::size_t removed = filter.apply(filtered, *q);
  EXPECT_GT(removed, 300u);
  EXPECT_EQ(filtered.size() + removed, f.cloud.size());
  for (const auto& p : filtered.points_W)
    for (const auto& s : padded) ASSERT_FALSE(robot::geom::shapeAabbOverlap(s, p.cast<double>(), p.cast<double>()));
  auto clean = map::makeOccupancyMap(mc, volume);
  clean->integrate(filtered);
  EXPECT_EQ(occupiedInside(*clean, links), 0u);
  // The scene around the arm is still mapped.
  EXPECT_GT(clean->stats().occupied, 0u);
}

namespace {
/// Adds points on the arm's links (their centres: inside every shape) to each frame, so the loop's
/// hook is tested whatever the views are.
class CameraSeeingLinks : public CameraInterface {
 public:
  CameraSeeingLinks(CameraInterface& inner, const robot::RobotModel& robot, const ArmInterface& arm)
      : inner_(inner), robot_(robot), arm_(arm) {}
  std::optional<PointCloud> capture() override {
    std::optional<PointCloud> c = inner_.capture();
    for (const auto& s : SelfFilter(robot_, 0.0).placed(arm_.joints())) c->points_W.push_back(s.a.cast<float>());
    ++frames;
    return c;
  }
  int frames = 0;

 private:
  CameraInterface& inner_;
  const robot::RobotModel& robot_;
  const ArmInterface& arm_;
};

struct Records : ExplorationObserver {
  std::vector<IterationRecord> records;
  void onIteration(const IterationRecord& r, const map::OccupancyMap&) override { records.push_back(r); }
};

ExplorationConfig shortRun(bool self_filter) {
  ExplorationConfig c;
  c.seed = 3;
  c.map.resolution_m = 0.08;
  c.camera = sensor::CameraIntrinsics::fromFov(160, 120, 58.0, 45.0);
  c.sampling.n_candidates = 30;
  c.stop.max_iterations = 3;
  c.planning.time_limit_s = 1.0;
  c.sensor.self_filter = self_filter;
  // At least half an 80 mm voxel's diagonal (0.069 m): a voxel whose centre is inside a link
  // then holds no point that survives the filter.
  c.sensor.self_filter_padding_m = 0.07;
  return c;
}

struct ShortRun {
  explicit ShortRun(bool self_filter)
      : cfg(shortRun(self_filter)),
        sim_arm(w.robot, q0(), &w.judge),
        renderer(w.caster, cfg.camera, sensor_sim::DepthNoise{}, 0),
        sim_camera(renderer, w.robot, sim_arm, 11),
        camera(sim_camera, w.robot, sim_arm),
        explorer(cfg, w.robot, w.sc.exploration_volume, camera, sim_arm) {
    summary = explorer.run(&rec);
  }
  VectorX q0() const {
    return Eigen::Map<const VectorX>(w.sc.robot.start_joints.data(), static_cast<Eigen::Index>(w.sc.robot.start_joints.size()));
  }
  Arm w;
  ExplorationConfig cfg;
  simulation::SimulatedArm sim_arm;
  sensor_sim::DepthRenderer renderer;
  simulation::SimulatedCamera sim_camera;
  CameraSeeingLinks camera;
  Explorer explorer;
  Records rec;
  RunSummary summary;
};
}  // namespace

TEST(SelfFilter, TheLoopFiltersEveryFrameAndFinalBtHoldsNoVoxelInsideTheArm) {
  const ShortRun run(true);
  ASSERT_FALSE(run.rec.records.empty());
  ASSERT_GT(run.summary.views, 0);
  // Each frame of a move carried one point per shape; the record counts them (at least those).
  const std::size_t shapes = run.w.robot.collisionShapes().size();
  for (const auto& r : run.rec.records) EXPECT_GE(r.self_filtered_points, shapes * r.sensing_poses.size());
  std::size_t moved_frames = 0;
  for (const auto& r : run.rec.records) moved_frames += r.sensing_poses.size();
  EXPECT_GT(moved_frames, 0u);
  EXPECT_TRUE(run.sim_arm.collisions().empty());

  // final.bt as the run writer saves it, read back.
  const fs::path bt = fs::temp_directory_path() / ("nbv_self_filter_" + std::to_string(::getpid()) + ".bt");
  run.explorer.map().save(bt.string());
  const auto final_map = map::loadOccupancyMap(bt.string(), run.cfg.map, run.w.sc.exploration_volume);
  fs::remove(bt);
  const VectorX q_final = run.sim_arm.joints();
  EXPECT_EQ(occupiedInside(*final_map, SelfFilter(run.w.robot, run.cfg.sensor.self_filter_padding_m).placed(q_final)), 0u)
      << "the arm appears in final.bt at its final state";

  // The same run without the filter maps the arm (so the check above can fail).
  const ShortRun unfiltered(false);
  for (const auto& r : unfiltered.rec.records) EXPECT_EQ(r.self_filtered_points, 0u);
  EXPECT_GT(occupiedInside(unfiltered.explorer.map(),
                           SelfFilter(unfiltered.w.robot, 0.0).placed(unfiltered.sim_arm.joints())), 0u);
}

}  // namespace nbv::exploration
