// The shipped arms besides the UR10e (UR5e, FR3) and URDF mesh collision geometry: FK against the
// published kinematics, IK round trips, and the capsule cover of the meshes against FCL on the
// meshes themselves.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "../../common/expect_input_error.hpp"
#include "nbv/collision_reference/fcl_reference.hpp"
#include "nbv/robot/mesh_loader.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/robot/shape_geometry.hpp"
#include "nbv/robot_meshes/robot_meshes.hpp"

namespace fs = std::filesystem;
using namespace nbv;
using namespace nbv::robot;

namespace {

std::string robotFile(const std::string& name) { return std::string(NBV_SOURCE_DIR) + "/robots/" + name + ".yaml"; }

RobotModel load(const std::string& name) {
  robot_meshes::install();
  return RobotModel(loadRobotConfig(robotFile(name)), Isometry3::Identity());
}

/// robots/fr3.yaml with its URDF and meshes copied to a fresh directory: paths no earlier test
/// read, so the process's mesh cache cannot answer for the loader.
RobotConfig freshFr3Copy(const fs::path& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir / "meshes");
  fs::copy_file(std::string(NBV_SOURCE_DIR) + "/robots/fr3.urdf", dir / "fr3.urdf");
  fs::copy(std::string(NBV_SOURCE_DIR) + "/robots/meshes/fr3", dir / "meshes" / "fr3", fs::copy_options::recursive);
  RobotConfig cfg = loadRobotConfig(robotFile("fr3"));
  cfg.urdf_file = (dir / "fr3.urdf").string();
  return cfg;
}

/// Craig's modified DH link transform Rx(alpha) Tx(a) Rz(theta) Tz(d) (Franka's convention).
Isometry3 mdh(double a, double d, double alpha, double theta) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::AngleAxisd(alpha, Vec3::UnitX()).toRotationMatrix();
  T.translation() = T.linear() * Vec3(0, 0, d) + Vec3(a, 0, 0);
  T.linear() = T.linear() * Eigen::AngleAxisd(theta, Vec3::UnitZ()).toRotationMatrix();
  return T;
}

/// FR3 flange pose from the manufacturer's published modified-DH table.
Isometry3 fr3DhFlange(const VectorX& q) {
  const double a[8] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088, 0};
  const double d[8] = {0.333, 0, 0.316, 0, 0.384, 0, 0, 0.107};
  const double alpha[8] = {0, -M_PI / 2, M_PI / 2, M_PI / 2, -M_PI / 2, M_PI / 2, M_PI / 2, 0};
  Isometry3 T = Isometry3::Identity();
  for (int i = 0; i < 8; ++i) T = T * mdh(a[i], d[i], alpha[i], i < 7 ? q(i) : 0.0);
  return T;
}

/// Standard DH Rz(theta) Tz(d) Tx(a) Rx(alpha) (UR's convention).
Isometry3 dh(double theta, double d, double a, double alpha) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::AngleAxisd(theta, Vec3::UnitZ()).toRotationMatrix();
  T.translation() = Vec3(0, 0, d) + T.linear() * Vec3(a, 0, 0);
  T.linear() = T.linear() * Eigen::AngleAxisd(alpha, Vec3::UnitX()).toRotationMatrix();
  return T;
}

/// UR5e flange from the published DH table; base_link is the DH base turned by pi about z.
Isometry3 ur5eDhFlange(const VectorX& q) {
  const double d[6] = {0.1625, 0, 0, 0.1333, 0.0997, 0.0996};
  const double a[6] = {0, -0.425, -0.3922, 0, 0, 0};
  const double alpha[6] = {M_PI / 2, 0, 0, M_PI / 2, -M_PI / 2, 0};
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI, Vec3::UnitZ()).toRotationMatrix();
  for (int i = 0; i < 6; ++i) T = T * dh(q(i), d[i], a[i], alpha[i]);
  return T;
}

double poseError(const Isometry3& A, const Isometry3& B) {
  return std::max((A.translation() - B.translation()).norm(),
                  Eigen::AngleAxisd(A.linear().transpose() * B.linear()).angle());
}

/// True when some cover shape of `link` (robot.linkNames() index) overlaps the box: the engine's
/// exact test on the shapes the engine uses.
bool coverTouchesBox(const RobotModel& robot, const std::vector<Isometry3>& poses, int link, const Vec3& lo,
                     const Vec3& hi) {
  for (std::size_t k = 0; k < robot.collisionShapes().size(); ++k) {
    if (robot.shapeLinks()[k] != link) continue;
    if (geom::shapeAabbOverlap(geom::place(robot.collisionShapes()[k], poses[static_cast<std::size_t>(link)]), lo, hi))
      return true;
  }
  return false;
}

bool coverSelfCollides(const RobotModel& robot, const std::vector<Isometry3>& poses) {
  const auto& shapes = robot.collisionShapes();
  for (const auto& [a, b] : robot.selfCollisionPairs())
    for (std::size_t i = 0; i < shapes.size(); ++i) {
      if (robot.shapeLinks()[i] != a) continue;
      for (std::size_t k = 0; k < shapes.size(); ++k)
        if (robot.shapeLinks()[k] == b &&
            geom::shapeShapeOverlap(geom::place(shapes[i], poses[static_cast<std::size_t>(a)]),
                                    geom::place(shapes[k], poses[static_cast<std::size_t>(b)])))
          return true;
    }
  return false;
}

}  // namespace

TEST(ShippedArms, Fr3ForwardKinematicsIsThePublishedTable) {
  const RobotModel robot = load("fr3");
  ASSERT_EQ(robot.dof(), 7);
  EXPECT_EQ(robot.ikSolver(), IkSolver::Kdl);
  // Published FR3 limits (Franka's interface specification).
  const VectorX lo = (VectorX(7) << -2.7437, -1.7837, -2.9007, -3.0421, -2.8065, 0.5445, -3.0159).finished();
  const VectorX hi = (VectorX(7) << 2.7437, 1.7837, 2.9007, -0.1518, 2.8065, 4.5169, 3.0159).finished();
  EXPECT_LT((robot.lowerLimits() - lo).norm(), 1e-12);
  EXPECT_LT((robot.upperLimits() - hi).norm(), 1e-12);
  Rng rng(7);
  for (int i = 0; i < 500; ++i) {
    const VectorX q = robot.randomConfiguration(rng);
    ASSERT_LT(poseError(robot.flangePose(q), fr3DhFlange(q)), 1e-9) << i;
  }
  // Published poses: the flange 0.088 m ahead at 0.926 m, pointing down, at q = 0; libfranka's
  // ready pose [0, -pi/4, 0, -3pi/4, 0, pi/2, pi/4] puts it at (0.307, 0, 0.590).
  const Isometry3 F0 = robot.flangePose(VectorX::Zero(7));
  EXPECT_LT((F0.translation() - Vec3(0.088, 0, 0.926)).norm(), 1e-9);
  EXPECT_NEAR(F0.linear().col(2).z(), -1.0, 1e-12);
  const VectorX ready = (VectorX(7) << 0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4).finished();
  EXPECT_LT((robot.flangePose(ready).translation() - Vec3(0.3070, 0, 0.5903)).norm(), 5e-4);
}

TEST(ShippedArms, Ur5eIsTheUrClosedFormWithItsOwnDhTable) {
  const RobotModel robot = load("ur5e");
  ASSERT_EQ(robot.dof(), 6);
  EXPECT_EQ(robot.ikSolver(), IkSolver::Ur);  // the constructor checked DH == URDF to 1e-9
  Rng rng(5);
  for (int i = 0; i < 500; ++i) {
    const VectorX q = robot.randomConfiguration(rng);
    ASSERT_LT(poseError(robot.flangePose(q), ur5eDhFlange(q)), 1e-9) << i;
  }
  // Published: stretched along +x of base_link at q = 0, (-(a2 + a3), d4 + d6, d1 - d5).
  EXPECT_LT((robot.flangePose(VectorX::Zero(6)).translation() - Vec3(0.8172, 0.2329, 0.0628)).norm(), 1e-9);
}

// Every IK answer is verified by FK inside RobotModel; here the round trip is checked outside it,
// from a random seed (any solution) and from a seed near the configuration (the nearest one).
TEST(ShippedArms, IkRoundTrips) {
  for (const std::string name : {"ur5e", "fr3"}) {
    const RobotModel robot = load(name);
    Rng rng(11);
    int solved = 0, near_seed = 0, n = 200;
    for (int i = 0; i < n; ++i) {
      const VectorX q = robot.randomConfiguration(rng);
      const Isometry3 T = robot.cameraPose(q);
      const auto any = robot.inverseKinematics(T, robot.randomConfiguration(rng), rng);
      if (any) {
        ++solved;
        ASSERT_LT(poseError(robot.cameraPose(*any), T), 1e-5) << name << " #" << i;
        ASSERT_TRUE(robot.withinLimits(*any));
      }
      VectorX seed = q;
      for (int j = 0; j < seed.size(); ++j) seed(j) += rng.uniform(-0.02, 0.02);
      seed = seed.cwiseMax(robot.lowerLimits()).cwiseMin(robot.upperLimits());
      const auto near = robot.inverseKinematics(T, seed, rng);
      ASSERT_TRUE(near) << name << " #" << i;
      near_seed += (*near - q).norm() < 0.1;
    }
    std::cout << name << ": IK from a random seed solved " << solved << " / " << n << ", from a near seed "
              << near_seed << " / " << n << " returned the configuration itself\n";
    EXPECT_GE(solved, n * 95 / 100) << name;
    EXPECT_GE(near_seed, n * 95 / 100) << name;
  }
}

TEST(MeshCover, EveryMeshPointLiesInsideItsCover) {
  const RobotModel robot = load("fr3");
  ASSERT_EQ(robot.collisionMeshes().size(), 8u);
  Rng rng(3);
  for (std::size_t m = 0; m < robot.collisionMeshes().size(); ++m) {
    const CollisionMesh& mesh = robot.collisionMeshes()[m];
    std::vector<geom::WorldShape> cover;
    for (const CollisionShape& s : robot.collisionShapes())
      if (s.mesh == static_cast<int>(m)) cover.push_back(geom::place(s, Isometry3::Identity()));
    ASSERT_FALSE(cover.empty()) << mesh.link;
    ASSERT_LE(cover.size(), 3u) << mesh.link;
    const auto inside = [&](const Vec3& p) {
      for (const geom::WorldShape& c : cover)
        if (geom::pointSegmentDistSq(p, c.a, c.b - c.a) <= c.radius * c.radius) return true;
      return false;
    };
    for (const Vec3& v : mesh.vertices_L) ASSERT_TRUE(inside(v)) << mesh.link << " vertex " << v.transpose();
    for (const auto& t : mesh.triangles) {
      double u = rng.uniform(0, 1), w = rng.uniform(0, 1);
      if (u + w > 1) u = 1 - u, w = 1 - w;
      const Vec3 p = mesh.vertices_L[static_cast<std::size_t>(t[0])] +
                     u * (mesh.vertices_L[static_cast<std::size_t>(t[1])] - mesh.vertices_L[static_cast<std::size_t>(t[0])]) +
                     w * (mesh.vertices_L[static_cast<std::size_t>(t[2])] - mesh.vertices_L[static_cast<std::size_t>(t[0])]);
      ASSERT_TRUE(inside(p)) << mesh.link;
    }
  }
}

// The reference test of the cover: FCL on the original meshes (and the URDF's primitives) over
// 2,000 random configurations, against random boxes near the arm (the map and scene tests) and
// against the arm itself (the self-collision pairs). A state FCL finds colliding is never free
// under the cover; how often the cover is stricter is reported.
TEST(MeshCover, FclOnTheMeshesFindsNoCollisionTheCoverMisses) {
  const RobotModel robot = load("fr3");
  const collision_reference::FclOriginalGeometry fcl(robot);
  Rng rng(2024);
  const int configurations = 2000, boxes_per_state = 6;
  int env_fcl = 0, env_cover = 0, env_false_negative = 0, env_false_positive = 0, env_tests = 0;
  int self_fcl = 0, self_cover = 0, self_false_negative = 0, self_false_positive = 0;
  const int links = static_cast<int>(robot.linkNames().size());
  for (int c = 0; c < configurations; ++c) {
    const VectorX q = robot.randomConfiguration(rng);
    const std::vector<Isometry3> poses = robot.linkPoses(q);
    for (int b = 0; b < boxes_per_state; ++b) {
      // A voxel-sized to shelf-sized box near a random link, so that both verdicts occur often.
      const int l = static_cast<int>(rng.uniform(0, links - 1e-9));
      const Vec3 centre = poses[static_cast<std::size_t>(l)].translation() +
                          Vec3(rng.uniform(-0.15, 0.15), rng.uniform(-0.15, 0.15), rng.uniform(-0.15, 0.15));
      const Vec3 half(rng.uniform(0.005, 0.06), rng.uniform(0.005, 0.06), rng.uniform(0.005, 0.06));
      for (int k = 0; k < links; ++k) {
        const bool ref = fcl.linkTouchesBox(poses, k, centre - half, centre + half);
        const bool ours = coverTouchesBox(robot, poses, k, centre - half, centre + half);
        ++env_tests;
        env_fcl += ref;
        env_cover += ours;
        env_false_negative += ref && !ours;
        env_false_positive += ours && !ref;
      }
    }
    const bool ref = fcl.selfCollides(q), ours = coverSelfCollides(robot, poses);
    self_fcl += ref;
    self_cover += ours;
    self_false_negative += ref && !ours;
    self_false_positive += ours && !ref;
  }
  std::cout << "link-box tests: " << env_tests << ", FCL on meshes colliding " << env_fcl << ", cover " << env_cover
            << ", false negatives " << env_false_negative << ", false positives " << env_false_positive << " ("
            << 100.0 * env_false_positive / std::max(1, env_tests - env_fcl) << " % of the free ones)\n"
            << "self-collision over " << configurations << " states: FCL " << self_fcl << ", cover " << self_cover
            << ", false negatives " << self_false_negative << ", false positives " << self_false_positive << " ("
            << 100.0 * self_false_positive / std::max(1, configurations - self_fcl) << " % of the free states)\n";
  EXPECT_EQ(env_false_negative, 0);
  EXPECT_EQ(self_false_negative, 0);
  EXPECT_GT(env_fcl, 500);  // the boxes do hit the meshes: the test can see a miss
  EXPECT_GT(self_fcl, 20);
}

TEST(MeshLoader, WithoutOneAMeshUrdfNamesTheUrdfTheLinkAndTheMesh) {
  const fs::path dir = fs::temp_directory_path() / ("nbv_no_loader_" + std::to_string(::getpid()));
  const RobotConfig cfg = freshFr3Copy(dir);
  setMeshLoader({});
  ASSERT_FALSE(hasMeshLoader());
  test::expectInputError([&] { RobotModel(cfg, Isometry3::Identity()); },
                         {cfg.urdf_file, "link fr3_link0 collision", (dir / "meshes/fr3/link0.obj").string(),
                          "no mesh loader", "nbv::robot_meshes"});
  // A URDF of primitives needs none.
  EXPECT_NO_THROW(load("ur10e"));
  robot_meshes::install();
  EXPECT_TRUE(hasMeshLoader());
  EXPECT_NO_THROW(RobotModel(cfg, Isometry3::Identity()));
  fs::remove_all(dir);
}

TEST(MeshLoader, TheRegisteredLoaderReadsEveryMesh) {
  const fs::path dir = fs::temp_directory_path() / ("nbv_own_loader_" + std::to_string(::getpid()));
  const RobotConfig cfg = freshFr3Copy(dir);
  // A loader of the front end's own: every mesh becomes one triangle, so each cover is one capsule
  // whose length is the triangle's long side.
  std::vector<std::string> read;
  setMeshLoader([&](const std::string& file, const std::string& owner, const std::string&) {
    EXPECT_EQ(owner, cfg.urdf_file);
    read.push_back(file);
    return MeshTriangles{{Vec3(0, 0, 0), Vec3(0.3, 0, 0), Vec3(0, 0.01, 0)}, {{0, 1, 2}}};
  });
  const RobotModel robot(cfg, Isometry3::Identity());
  robot_meshes::install();
  EXPECT_EQ(read.size(), 8u);  // fr3_link0 .. fr3_link7
  ASSERT_EQ(robot.collisionMeshes().size(), 8u);
  EXPECT_EQ(robot.collisionMeshes()[0].vertices_L.size(), 3u);
  int covers = 0;
  for (const CollisionShape& s : robot.collisionShapes())
    if (s.mesh >= 0) {
      ++covers;
      EXPECT_NEAR(s.length_m, 0.3, 0.02);
    }
  EXPECT_EQ(covers, 8);
  fs::remove_all(dir);
}

TEST(MeshCover, MissingMeshNamesTheUrdfAndTheLink) {
  robot_meshes::install();
  const fs::path dir = fs::temp_directory_path() / ("nbv_mesh_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::string urdf;
  {
    std::ifstream in(std::string(NBV_SOURCE_DIR) + "/robots/fr3.urdf");
    urdf.assign(std::istreambuf_iterator<char>(in), {});
  }
  // Absolute paths (the other links load), file:// (resolved too), and one package:// that is nowhere.
  const std::string meshes = "\"meshes/fr3/", abs = "\"" + std::string(NBV_SOURCE_DIR) + "/robots/meshes/fr3/";
  for (std::size_t at; (at = urdf.find(meshes)) != std::string::npos;) urdf.replace(at, meshes.size(), abs);
  const std::string link1 = abs + "link1.obj", link3 = abs + "link3.obj";
  urdf.replace(urdf.find(link1), link1.size(), "\"file://" + link1.substr(1));
  urdf.replace(urdf.find(link3), link3.size(), "\"package://nbv_no_such_package/link3.obj");
  std::ofstream(dir / "fr3.urdf") << urdf;
  RobotConfig cfg = loadRobotConfig(robotFile("fr3"));
  cfg.urdf_file = (dir / "fr3.urdf").string();
  test::expectInputError([&] { RobotModel(cfg, Isometry3::Identity()); },
                         {(dir / "fr3.urdf").string(), "link fr3_link3 collision", "nbv_no_such_package"});
  fs::remove_all(dir);
}
