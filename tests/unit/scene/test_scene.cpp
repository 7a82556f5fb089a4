#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "nbv/core/error.hpp"
#include "nbv/scene/scene.hpp"

using namespace nbv;
using namespace nbv::scene;
namespace fs = std::filesystem;

namespace {

// The volumes stated in docs/SCENES.md (the first two are the paper's Table 1 values).
const std::map<std::string, double> kDocumentedVolumes_m3 = {
    {"shelf_cabinet", 3.531}, {"occluded_chair", 2.140}, {"bin_picking", 1.200}, {"open_cell", 1.200}};

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("nbv_scene_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = path_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

const std::string kRobot = "robot: {file: " NBV_SOURCE_DIR "/robots/ur10e.yaml, start_joints: [0, 0, 0, 0, 0, 0]}\n";
const std::string kVolume = "exploration_volume: {min: [0, 0, 0], max: [1, 1, 1]}\n";
const std::string kBox = "primitives:\n  - {type: box, size_m: [1, 1, 1]}\n";

// Loads the text as a scene file and returns the InputError message ("" when it loaded).
std::string loadError(const TempDir& dir, const std::string& text, std::string* file = nullptr) {
  const std::string f = dir.write("scene.yaml", text);
  if (file) *file = f;
  try {
    loadScene(f);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(Scene, BuiltinScenesLoadWithDocumentedVolumes) {
  const auto names = builtinSceneNames();
  ASSERT_EQ(names.size(), kDocumentedVolumes_m3.size());
  for (const auto& n : names) {
    SCOPED_TRACE(n);
    ASSERT_TRUE(kDocumentedVolumes_m3.count(n)) << "undocumented built-in scene";
    const Scene s = loadScene(n);
    EXPECT_EQ(s.name, n);
    EXPECT_NEAR(s.exploration_volume.volume(), kDocumentedVolumes_m3.at(n), 0.0005);
    EXPECT_GT(s.triangleCount(), 100u);
    EXPECT_TRUE(fs::path(s.file).is_absolute());
    EXPECT_TRUE(fs::path(s.robot.robot_file).is_absolute());
    EXPECT_TRUE(fs::exists(s.robot.robot_file));
    EXPECT_EQ(s.robot.start_joints.size(), 6u);
    // Every object reaches into the exploration volume (no stray geometry), and a floor at z = 0
    // lies under everything.
    bool has_floor = false;
    for (const auto& m : s.meshes) {
      Aabb b{Vec3::Constant(1e9), Vec3::Constant(-1e9)};
      for (const auto& v : m.vertices_W) {
        b.min = b.min.cwiseMin(v.cast<double>());
        b.max = b.max.cwiseMax(v.cast<double>());
      }
      // The room (floor, walls, ceiling) is the background behind the volume, outside it on purpose.
      const bool room = m.name == "floor" || m.name == "ceiling" || m.name.rfind("wall_", 0) == 0;
      EXPECT_TRUE(room || ((b.max.array() >= s.exploration_volume.min.array()).all() &&
                           (b.min.array() <= s.exploration_volume.max.array()).all()))
          << m.name << " lies outside the exploration volume";
      EXPECT_GE(b.min.z(), -0.05) << m.name << " is below the floor";
      if (m.name == "floor") {
        has_floor = true;
        EXPECT_NEAR(b.max.z(), 0.0, 1e-6);
        EXPECT_TRUE((b.min.head<2>().array() < s.exploration_volume.min.head<2>().array()).all());
        EXPECT_TRUE((b.max.head<2>().array() > s.exploration_volume.max.head<2>().array()).all());
      }
    }
    EXPECT_TRUE(has_floor);
  }
  EXPECT_NO_THROW(loadScene(kDefaultScene));
}

TEST(Scene, LoadsByPathAndUnknownNameIsAnError) {
  const Scene s = loadScene(std::string(NBV_SOURCE_DIR) + "/scenes/occluded_chair.yaml");
  EXPECT_EQ(s.name, "occluded_chair");
  try {
    loadScene("no_such_scene");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "no_such_scene"));
    EXPECT_TRUE(contains(e.what(), "shelf_cabinet"));  // lists the built-in ones
  }
}

TEST(Scene, PrimitivesArePlacedByPose) {
  TempDir dir;
  const std::string f = dir.write("s.yaml", kRobot + kVolume + R"(primitives:
  - {name: b, type: box, size_m: [0.2, 0.4, 0.6], position: [1, 2, 3], rpy_deg: [0, 0, 90]}
  - {name: q, type: box, size_m: [0.2, 0.4, 0.6], position: [0, 0, 0], quaternion: [0.7071068, 0, 0, 0.7071068]}
)");
  const Scene s = loadScene(f);
  ASSERT_EQ(s.meshes.size(), 2u);
  EXPECT_EQ(s.meshes[0].name, "b");
  EXPECT_EQ(s.meshes[0].triangles.size(), 12u);
  Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
  for (const auto& v : s.meshes[0].vertices_W) {
    lo = lo.cwiseMin(v.cast<double>());
    hi = hi.cwiseMax(v.cast<double>());
  }
  // A 90 degree yaw swaps the x and y extents.
  EXPECT_TRUE(lo.isApprox(Vec3(0.8, 1.9, 2.7), 1e-5)) << lo.transpose();
  EXPECT_TRUE(hi.isApprox(Vec3(1.2, 2.1, 3.3), 1e-5)) << hi.transpose();
  float max_x = -1;
  for (const auto& v : s.meshes[1].vertices_W) max_x = std::max(max_x, v.x());
  EXPECT_NEAR(max_x, 0.2, 1e-5);
}

TEST(Scene, MeshFilesAreScaledAndPlaced) {
  TempDir dir;
  dir.write("parts/tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  dir.write("parts/tri.stl",
            "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n"
            "endfacet\nendsolid t\n");
  const std::string f = dir.write("s.yaml", kRobot + kVolume + R"(meshes:
  - {file: parts/tri.obj, scale: 2.0, position: [10, 0, 0]}
  - {name: flat, file: parts/tri.stl, scale: [1, 3, 1], position: [0, 0, 5]}
)");
  const Scene s = loadScene(f);
  ASSERT_EQ(s.meshes.size(), 2u);
  EXPECT_EQ(s.meshes[0].triangles.size(), 4u);
  EXPECT_EQ(s.meshes[1].triangles.size(), 1u);
  EXPECT_EQ(s.meshes[1].name, "flat");
  float max_x = -1, max_y1 = -1;
  for (const auto& v : s.meshes[0].vertices_W) max_x = std::max(max_x, v.x());
  for (const auto& v : s.meshes[1].vertices_W) {
    max_y1 = std::max(max_y1, v.y());
    EXPECT_FLOAT_EQ(v.z(), 5.0f);
  }
  EXPECT_FLOAT_EQ(max_x, 12.0f);
  EXPECT_FLOAT_EQ(max_y1, 3.0f);
}

TEST(Scene, RobotFileResolvesNextToSceneFirst) {
  TempDir dir;
  dir.write("robots/ur10e.yaml", "urdf: x.urdf\n");
  const std::string f = dir.write("s.yaml", "robot: {start_joints: [0, 0, 0, 0, 0, 0]}\n" + kVolume + kBox);
  const Scene s = loadScene(f);
  EXPECT_EQ(fs::path(s.robot.robot_file), (dir.path() / "robots/ur10e.yaml").lexically_normal());
  // Without a local copy the data directory's robots/ur10e.yaml is used.
  fs::remove_all(dir.path() / "robots");
  const Scene s2 = loadScene(f);
  EXPECT_TRUE(contains(s2.robot.robot_file, "robots/ur10e.yaml"));
  EXPECT_TRUE(fs::exists(s2.robot.robot_file));
}

TEST(SceneErrors, MissingMeshFileNamesFileFieldAndPath) {
  TempDir dir;
  std::string file;
  const std::string e = loadError(dir, kRobot + kVolume + "meshes:\n  - {file: nowhere/gone.stl}\n", &file);
  EXPECT_TRUE(contains(e, file)) << e;
  EXPECT_TRUE(contains(e, "meshes[0].file")) << e;
  EXPECT_TRUE(contains(e, "gone.stl")) << e;
}

TEST(SceneErrors, UnreadableMeshIsAnError) {
  TempDir dir;
  dir.write("junk.obj", "this is not a mesh\n");
  const std::string e = loadError(dir, kRobot + kVolume + "meshes:\n  - {file: junk.obj}\n");
  EXPECT_TRUE(contains(e, "meshes[0].file")) << e;
}

// A mesh vertex that is NaN or infinite is refused naming the scene file, the field, the mesh file
// and the vertex (it used to load, and the object was then never judged).
TEST(SceneErrors, NonFiniteMeshVerticesAreRejected) {
  TempDir dir;
  for (const std::string bad : {"nan", "inf"}) {
    dir.write("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv " + bad + " 0 1\nf 1 2 3\nf 1 2 4\n");
    const std::string e = loadError(dir, kRobot + kVolume + "meshes:\n  - {file: bad.obj}\n");
    EXPECT_NE(e.find("meshes[0].file"), std::string::npos) << e;
    EXPECT_NE(e.find("bad.obj' vertex 3 is not finite"), std::string::npos) << e;
  }
}

TEST(SceneErrors, UnknownPrimitiveType) {
  TempDir dir;
  std::string file;
  const std::string e =
      loadError(dir, kRobot + kVolume + "primitives:\n  - {type: box, size_m: [1,1,1]}\n  - {type: pyramid}\n", &file);
  EXPECT_TRUE(contains(e, file)) << e;
  EXPECT_TRUE(contains(e, "primitives[1].type")) << e;
  EXPECT_TRUE(contains(e, "'pyramid'")) << e;
}

TEST(SceneErrors, NonPositiveSizes) {
  TempDir dir;
  std::string e = loadError(dir, kRobot + kVolume + "primitives:\n  - {type: box, size_m: [1, -0.5, 1]}\n");
  EXPECT_TRUE(contains(e, "primitives[0].size_m")) << e;
  EXPECT_TRUE(contains(e, "-0.5")) << e;
  e = loadError(dir, kRobot + kVolume + "primitives:\n  - {type: cylinder, radius_m: 0, height_m: 1}\n");
  EXPECT_TRUE(contains(e, "primitives[0].radius_m")) << e;
  e = loadError(dir, kRobot + kVolume + "primitives:\n  - {type: sphere, radius_m: -1}\n");
  EXPECT_TRUE(contains(e, "primitives[0].radius_m")) << e;
  dir.write("a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  e = loadError(dir, kRobot + kVolume + "meshes:\n  - {file: a.obj, scale: -2}\n");
  EXPECT_TRUE(contains(e, "meshes[0].scale")) << e;
  EXPECT_TRUE(contains(e, "-2")) << e;
}

TEST(SceneErrors, NaNIsRejected) {
  TempDir dir;
  std::string e = loadError(dir, kRobot + kVolume + "primitives:\n  - {type: sphere, radius_m: .nan}\n");
  EXPECT_TRUE(contains(e, "primitives[0].radius_m")) << e;
  EXPECT_TRUE(contains(e, "finite")) << e;
  e = loadError(dir, kRobot + "exploration_volume: {min: [0, .nan, 0], max: [1, 1, 1]}\n" + kBox);
  EXPECT_TRUE(contains(e, "exploration_volume.min")) << e;
  e = loadError(dir, kRobot + kVolume + "primitives:\n  - {type: box, size_m: [1,1,1], position: [0, .inf, 0]}\n");
  EXPECT_TRUE(contains(e, "primitives[0].position")) << e;
}

TEST(SceneErrors, DegenerateExplorationVolume) {
  TempDir dir;
  std::string file;
  std::string e = loadError(dir, kRobot + "exploration_volume: {min: [0, 0, 0], max: [1, 0, 1]}\n" + kBox, &file);
  EXPECT_TRUE(contains(e, file)) << e;
  EXPECT_TRUE(contains(e, "exploration_volume.max")) << e;
  e = loadError(dir, kRobot + "exploration_volume: {min: [2, 0, 0], max: [1, 1, 1]}\n" + kBox);
  EXPECT_TRUE(contains(e, "exploration_volume.max")) << e;
  EXPECT_TRUE(contains(e, "[2, 0, 0]")) << e;
  e = loadError(dir, kRobot + "exploration_volume: {min: [0, 0], max: [1, 1, 1]}\n" + kBox);
  EXPECT_TRUE(contains(e, "exploration_volume.min")) << e;
  e = loadError(dir, kRobot + kBox);
  EXPECT_TRUE(contains(e, "exploration_volume")) << e;
}

TEST(SceneErrors, UnknownKeysAndBadPoses) {
  TempDir dir;
  std::string e = loadError(dir, kRobot + kVolume + kBox + "lighting: bright\n");
  EXPECT_TRUE(contains(e, "lighting")) << e;
  e = loadError(dir, kRobot + kVolume + "primitives:\n  - {type: box, size_m: [1,1,1], colour: red}\n");
  EXPECT_TRUE(contains(e, "primitives[0].colour")) << e;
  e = loadError(dir, kRobot + kVolume + "primitives:\n  - {type: box, size_m: [1,1,1], quaternion: [1, 0.2, 0, 0]}\n");
  EXPECT_TRUE(contains(e, "primitives[0].quaternion")) << e;
  EXPECT_TRUE(contains(e, "unit")) << e;
  e = loadError(dir, kRobot + kVolume +
                         "primitives:\n  - {type: box, size_m: [1,1,1], rpy_deg: [0,0,0], quaternion: [1,0,0,0]}\n");
  EXPECT_TRUE(contains(e, "primitives[0].quaternion")) << e;
  e = loadError(dir, "robot: {file: missing_robot.yaml, start_joints: [0]}\n" + kVolume + kBox);
  EXPECT_TRUE(contains(e, "robot.file")) << e;
  EXPECT_TRUE(contains(e, "missing_robot.yaml")) << e;
}

TEST(SceneErrors, ContainerWallsMustLeaveRoom) {
  TempDir dir;
  std::string e = loadError(
      dir, kRobot + kVolume + "primitives:\n  - {type: open_box, size_m: [0.2, 0.2, 0.2], wall_thickness_m: 0.1}\n");
  EXPECT_TRUE(contains(e, "primitives[0].wall_thickness_m")) << e;
  e = loadError(dir, kRobot + kVolume +
                         "primitives:\n  - {type: open_prism, base_m: [[0,0],[1,0],[0,1]], height_m: 1, "
                         "wall_thickness_m: 0.4}\n");
  EXPECT_TRUE(contains(e, "primitives[0].wall_thickness_m")) << e;
  e = loadError(dir, kRobot + kVolume +
                         "primitives:\n  - {type: open_prism, base_m: [[0,0],[1,0],[2,0]], height_m: 1, "
                         "wall_thickness_m: 0.01}\n");
  EXPECT_TRUE(contains(e, "primitives[0].base_m")) << e;
}

TEST(SceneErrors, StartJointsMustMatchTheArm) {
  TempDir dir;
  const std::string f = dir.write("s.yaml", std::string("robot: {file: ") + NBV_SOURCE_DIR +
                                                "/robots/ur10e.yaml, start_joints: [0, 1, 2]}\n" + kVolume + kBox);
  const Scene s = loadScene(f);
  EXPECT_NO_THROW(checkStartJoints(s, 3));
  try {
    checkStartJoints(s, 6);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), f)) << e.what();
    EXPECT_TRUE(contains(e.what(), "robot.start_joints")) << e.what();
    EXPECT_TRUE(contains(e.what(), "[0, 1, 2]")) << e.what();
  }
  const std::string e = loadError(dir, std::string("robot: {start_joints: []}\n") + kVolume + kBox);
  EXPECT_TRUE(contains(e, "robot.start_joints")) << e;
}
