// Generated clutter scenes: deterministic, loadable, and valid by construction (objects on the
// table inside the exploration volume, footprints apart, the start configuration free).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "nbv/core/error.hpp"
#include "nbv/judge/collision_judge.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/scene/generate.hpp"
#include "nbv/scene/scene.hpp"

namespace nbv::scene {
namespace {

Scene loadText(const std::string& text, const std::string& stem) {
  const auto path = std::filesystem::temp_directory_path() / (stem + ".yaml");
  std::ofstream(path) << text;
  Scene s = loadScene(path.string());
  std::filesystem::remove(path);
  return s;
}

TEST(GenerateScene, SameSeedSameTextOtherSeedOtherScene) {
  EXPECT_EQ(generateClutterScene(3), generateClutterScene(3));
  EXPECT_NE(generateClutterScene(3), generateClutterScene(4));
  EXPECT_THROW(generateClutterScene(1, ClutterOptions{0, true}), InputError);
  EXPECT_THROW(generateClutterScene(1, ClutterOptions{31, true}), InputError);
}

TEST(GenerateScene, ValidByConstructionOverManySeeds) {
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const Scene s = loadText(generateClutterScene(seed, ClutterOptions{12, true}), "nbv_generated_" + std::to_string(seed));
    const robot::RobotModel robot(robot::loadRobotConfig(s.robot.robot_file), s.robot.T_W_B);
    const VectorX q0 = Eigen::Map<const VectorX>(s.robot.start_joints.data(), robot.dof());
    const judge::CollisionJudge judge(s, robot);
    EXPECT_FALSE(judge.collidingLink(q0)) << "seed " << seed << ": " << judge.collidingLink(q0).value_or("");
    int objects = 0;
    for (const TriangleMesh& m : s.meshes) {
      if (m.name.rfind("object_", 0) != 0) continue;
      ++objects;
      Aabb box{Vec3::Constant(1e9), Vec3::Constant(-1e9)};
      for (const Vec3f& v : m.vertices_W) {
        box.min = box.min.cwiseMin(v.cast<double>());
        box.max = box.max.cwiseMax(v.cast<double>());
      }
      EXPECT_GE(box.min.z(), 0.6 - 1e-3) << m.name << " below the table top";
      EXPECT_LE(box.max.z(), 0.6 + 0.25 + 1e-3) << m.name;
      EXPECT_TRUE((box.min.array() >= s.exploration_volume.min.array() - 1e-6).all()) << m.name;
      EXPECT_TRUE((box.max.array() <= s.exploration_volume.max.array() + 1e-6).all()) << m.name;
      EXPECT_GE(box.min.x(), 0.65 - 1e-3) << m.name;
    }
    EXPECT_GE(objects, 6) << "seed " << seed;
  }
}

}  // namespace
}  // namespace nbv::scene
