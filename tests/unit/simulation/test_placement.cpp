// Where the shipped scenes' arms stand (docs/ROBOT.md, Where the arm stands): every base rests on a
// scene box whose top is its base plane (the floor, or the FR3's pedestal in front of the shelf),
// and views::reachPastVolumeTop, the number look_at: reach tests, is the reach shell's radius less
// the distance to the volume's top face.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "nbv/robot/robot_model.hpp"
#include "nbv/robot_meshes/robot_meshes.hpp"
#include "nbv/scene/scene.hpp"
#include "nbv/views/view_sampler.hpp"

using namespace nbv;
namespace fs = std::filesystem;

namespace {

/// A scene primitive's triangle mesh whose top face holds the base origin: the arm stands on it.
bool standsOnSomething(const scene::Scene& sc) {
  const Vec3 b = sc.robot.T_W_B.translation();
  for (const scene::TriangleMesh& m : sc.meshes) {
    if (m.vertices_W.empty()) continue;
    Vec3 lo = m.vertices_W.front().cast<double>(), hi = lo;
    for (const Vec3f& v : m.vertices_W) {
      lo = lo.cwiseMin(v.cast<double>());
      hi = hi.cwiseMax(v.cast<double>());
    }
    if (std::abs(hi.z() - b.z()) < 1e-6 && lo.x() <= b.x() && b.x() <= hi.x() && lo.y() <= b.y() && b.y() <= hi.y())
      return true;
  }
  return false;
}

}  // namespace

TEST(ShippedScenes, EveryArmStandsOnSomethingAndFr3ShelfReachesPastTheTop) {
  robot_meshes::install();
  int checked = 0;
  for (const std::string dir : {"scenes", "scenes/fr3"}) {
    for (const auto& e : fs::directory_iterator(fs::path(NBV_SOURCE_DIR) / dir)) {
      if (e.path().extension() != ".yaml") continue;
      SCOPED_TRACE(e.path().string());
      const scene::Scene sc = scene::loadScene(e.path().string());
      EXPECT_TRUE(standsOnSomething(sc)) << "nothing under the base at z " << sc.robot.T_W_B.translation().z();
      ++checked;
    }
  }
  EXPECT_EQ(checked, 7);  // the 4 UR10e scenes and the FR3's 3
  // The FR3 on its 0.3 m pedestal in front of the 1.345 m shelf: 0.11 m past the top face (on the
  // floor it would be 0.165 m short, and look_at: reach would aim at frontier voxels).
  const scene::Scene shelf = scene::loadScene(std::string(NBV_SOURCE_DIR) + "/scenes/fr3/shelf_cabinet.yaml");
  const robot::RobotModel fr3(robot::loadRobotConfig(shelf.robot.robot_file), shelf.robot.T_W_B);
  EXPECT_NEAR(views::reachPastVolumeTop(fr3, views::SamplingConfig{}, shelf.exploration_volume), 0.11, 0.01);
}

// The rule's number: the shell's radius less the distance to the top face's nearest point.
TEST(ShippedScenes, ReachPastVolumeTopIsTheShellBeyondTheNearestTopPoint) {
  robot_meshes::install();
  const scene::Scene sc = scene::loadScene(std::string(NBV_SOURCE_DIR) + "/scenes/fr3/bin_picking.yaml");
  const robot::RobotModel robot(robot::loadRobotConfig(sc.robot.robot_file), sc.robot.T_W_B);
  const Aabb vol{Vec3(0.5, -1, 0), Vec3(2, 1, 1.2)};  // nearest top point (0.5, 0, 1.2) from the origin
  views::SamplingConfig cfg;
  EXPECT_NEAR(views::reachPastVolumeTop(robot, cfg, vol), robot.reachRadius() - std::hypot(0.5, 1.2), 1e-12);
  cfg.max_reach_m = 1.0;
  EXPECT_NEAR(views::reachPastVolumeTop(robot, cfg, vol), 1.0 - 1.3, 1e-12);
  cfg.shoulder_offset_B = Vec3(0, 0, 0.2);
  EXPECT_NEAR(views::reachPastVolumeTop(robot, cfg, vol), 1.0 - std::hypot(0.5, 1.0), 1e-12);
}
