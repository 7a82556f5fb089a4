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

TEST(GenerateScene, RoomIsARoomSizeCellWithObjectsOnItsTables) {
  EXPECT_THROW(generateClutterScene(1, ClutterOptions{81, true, ClutterLayout::Room}), InputError);
  EXPECT_NE(generateClutterScene(2, ClutterOptions{30, true, ClutterLayout::Room}), generateClutterScene(2, ClutterOptions{30, true}));
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Scene s = loadText(generateClutterScene(seed, ClutterOptions{40, true, ClutterLayout::Room}), "nbv_room_" + std::to_string(seed));
    EXPECT_EQ(s.name, "room_" + std::to_string(seed));
    const Vec3 size = s.exploration_volume.max - s.exploration_volume.min;
    EXPECT_NEAR(size.x(), 4.0, 1e-9);
    EXPECT_NEAR(size.y(), 3.0, 1e-9);
    EXPECT_NEAR(size.z(), 1.7, 1e-9);
    const robot::RobotModel robot(robot::loadRobotConfig(s.robot.robot_file), s.robot.T_W_B);
    const judge::CollisionJudge judge(s, robot);
    EXPECT_FALSE(judge.collidingLink(Eigen::Map<const VectorX>(s.robot.start_joints.data(), robot.dof())));
    int objects = 0;
    double far_x = 0;
    for (const TriangleMesh& m : s.meshes) {
      if (m.name.rfind("object_", 0) != 0) continue;
      ++objects;
      for (const Vec3f& v : m.vertices_W) {
        EXPECT_GE(v.z(), 0.6 - 1e-3) << m.name << " below a table top";
        EXPECT_TRUE((v.cast<double>().array() >= s.exploration_volume.min.array() - 1e-6).all()) << m.name;
        EXPECT_TRUE((v.cast<double>().array() <= s.exploration_volume.max.array() + 1e-6).all()) << m.name;
        far_x = std::max(far_x, static_cast<double>(v.x()));
      }
    }
    EXPECT_GE(objects, 30) << "seed " << seed;
    EXPECT_GT(far_x, 3.0) << "objects spread over the far tables";
  }
}

}  // namespace

namespace {
Aabb boundsOf(const TriangleMesh& m) {
  Aabb b{Vec3::Constant(1e9), Vec3::Constant(-1e9)};
  for (const Vec3f& v : m.vertices_W) {
    b.min = b.min.cwiseMin(v.cast<double>());
    b.max = b.max.cwiseMax(v.cast<double>());
  }
  return b;
}
}  // namespace

TEST(GenerateScene, OpenLayoutPutsTheBackgroundBeyondTheFilterVolumeOrNowhere) {
  // The filter volume: the exploration volume's side x 2 about its centre (map.filter_scale).
  const auto openScene = [](std::uint64_t seed, OpenWalls walls) {
    ClutterOptions o;
    o.layout = ClutterLayout::Open;
    o.walls = walls;
    return loadText(generateClutterScene(seed, o), "nbv_open_" + std::to_string(seed));
  };
  int none = 0, far = 0, on_floor = 0, on_table = 0;
  for (std::uint64_t seed = 1; seed <= 9; ++seed) {
    const Scene s = openScene(seed, OpenWalls::Auto);
    EXPECT_EQ(s.name, "open_" + std::to_string(seed));
    const Vec3 c = s.exploration_volume.center(), half = s.exploration_volume.max - c;
    const Aabb filter{c - 2 * half, c + 2 * half};
    const robot::RobotModel robot(robot::loadRobotConfig(s.robot.robot_file), s.robot.T_W_B);
    const judge::CollisionJudge judge(s, robot);
    EXPECT_FALSE(judge.collidingLink(Eigen::Map<const VectorX>(s.robot.start_joints.data(), robot.dof())));
    int walls = 0;
    bool table = false;
    for (const TriangleMesh& m : s.meshes) {
      const Aabb b = boundsOf(m);
      if (m.name.rfind("wall_", 0) == 0) {
        ++walls;
        // The wall's inner face is 3-6 m from the volume's centre, and outside the filter volume.
        const double d = m.name == "wall_back" ? b.min.x() - c.x() : m.name == "wall_left" ? b.min.y() - c.y() : c.y() - b.max.y();
        EXPECT_GE(d, 3.0 - 1e-3) << m.name;
        EXPECT_LE(d, 6.0 + 1e-3) << m.name;
        EXPECT_FALSE((b.max.array() >= filter.min.array()).all() && (b.min.array() <= filter.max.array()).all())
            << m.name << " reaches into the filter volume";
      }
      if (m.name == "table_top") table = true;
      if (m.name.rfind("object_", 0) == 0) {
        EXPECT_TRUE((b.min.array() >= s.exploration_volume.min.array() - 1e-3).all()) << m.name << " " << b.min.transpose() << " rounding of the file's 3 decimals at most";
        EXPECT_TRUE((b.max.array() <= s.exploration_volume.max.array() + 1e-6).all()) << m.name;
      }
    }
    EXPECT_TRUE(walls == 0 || walls == 3) << walls;
    (walls ? far : none)++;
    (table ? on_table : on_floor)++;
    // The near twin: same objects, the background inside the filter volume.
    const Scene n = openScene(seed, OpenWalls::Near);
    std::size_t objects_far = 0, objects_near = 0;
    for (const TriangleMesh& m : s.meshes) objects_far += m.name.rfind("object_", 0) == 0 ? m.vertices_W.size() : 0;
    for (const TriangleMesh& m : n.meshes) {
      const Aabb b = boundsOf(m);
      if (m.name.rfind("object_", 0) == 0) objects_near += m.vertices_W.size();
      if (m.name.rfind("wall_", 0) == 0 || m.name == "floor") {
        EXPECT_TRUE((b.max.array() >= filter.min.array()).all() && (b.min.array() <= filter.max.array()).all() &&
                    b.min.x() < filter.max.x() && b.max.x() > filter.min.x())
            << m.name;
      }
      if (m.name == "wall_back") {
        EXPECT_LT(b.min.x(), filter.max.x());
      }
    }
    EXPECT_EQ(objects_far, objects_near) << "seed " << seed << ": the near twin has other objects";
  }
  // Both backgrounds and both supports are reached by seed.
  EXPECT_GT(none, 0);
  EXPECT_GT(far, 0);
  EXPECT_GT(on_floor, 0);
  EXPECT_GT(on_table, 0);
  // The options choose.
  for (const TriangleMesh& m : openScene(2, OpenWalls::None).meshes) EXPECT_NE(m.name.rfind("wall_", 0), 0u) << m.name;
  int walls = 0;
  for (const TriangleMesh& m : openScene(2, OpenWalls::Far).meshes) walls += m.name.rfind("wall_", 0) == 0;
  EXPECT_EQ(walls, 3);
}

}  // namespace nbv::scene
