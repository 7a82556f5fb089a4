// Tests of nbv::robot against the shipped UR10e description.
#include <gtest/gtest.h>

#include "../../common/expect_input_error.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>

#include "nbv/collision_reference/fcl_reference.hpp"
#include "nbv/core/error.hpp"
#include "nbv/core/parallel.hpp"
#include "nbv/robot/hand_eye.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/robot/shape_geometry.hpp"

namespace fs = std::filesystem;
using namespace nbv;
using namespace nbv::robot;

namespace {

const std::string kRobotYaml = std::string(NBV_SOURCE_DIR) + "/robots/ur10e.yaml";
const std::string kUrdf = std::string(NBV_SOURCE_DIR) + "/robots/ur10e.urdf";

/// Start configuration documented in docs/ROBOT.md (elbow up): camera at (0.5, 0, 0.9), looking
/// along +x, pitched 30 degrees down, image x = world -y.
VectorX startJoints() {
  VectorX q(6);
  q << -0.540497121825, -2.113313807071, 1.777333224624, -2.213009460077, -1.108925178295, -0.291505168578;
  return q;
}

Isometry3 startCameraTarget() {
  const double a = 30.0 * M_PI / 180.0;
  const Vec3 z(std::cos(a), 0, -std::sin(a));  // optical axis: forward-down
  const Vec3 x(0, -1, 0);                       // image right = world -y when facing +x
  Isometry3 T = Isometry3::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = z.cross(x);
  T.linear().col(2) = z;
  T.translation() = Vec3(0.5, 0.0, 0.9);
  return T;
}

/// Standard DH link transform Rz(theta) Tz(d) Tx(a) Rx(alpha), written out by hand.
Isometry3 dh(double theta, double d, double a, double alpha) {
  const double ct = std::cos(theta), st = std::sin(theta), ca = std::cos(alpha), sa = std::sin(alpha);
  Isometry3 T = Isometry3::Identity();
  T.matrix() << ct, -st * ca, st * sa, a * ct,  //
      st, ct * ca, -ct * sa, a * st,            //
      0, sa, ca, d,                             //
      0, 0, 0, 1;
  return T;
}

/// Published UR10e DH kinematics; base_link is the DH base rotated by pi about z (ur_description).
Isometry3 ur10eDhFlange(const VectorX& q) {
  const double d[6] = {0.1807, 0, 0, 0.17415, 0.11985, 0.11655};
  const double a[6] = {0, -0.6127, -0.57155, 0, 0, 0};
  const double alpha[6] = {M_PI / 2, 0, 0, M_PI / 2, -M_PI / 2, 0};
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI, Vec3::UnitZ()).toRotationMatrix();
  for (int i = 0; i < 6; ++i) T = T * dh(q(i), d[i], a[i], alpha[i]);
  return T;
}

double rotationError(const Isometry3& A, const Isometry3& B) {
  return Eigen::AngleAxisd(A.linear().transpose() * B.linear()).angle();
}

double positionError(const Isometry3& A, const Isometry3& B) {
  return (A.translation() - B.translation()).norm();
}

RobotModel loadUr10e(const Isometry3& T_W_B = Isometry3::Identity()) {
  return RobotModel(loadRobotConfig(kRobotYaml), T_W_B);
}

/// The shipped arm on the numerical (KDL) solver instead of the analytic one.
RobotModel loadUr10eKdl(const Isometry3& T_W_B = Isometry3::Identity()) {
  RobotConfig cfg = loadRobotConfig(kRobotYaml);
  cfg.kinematics = KinematicsConfig{};
  return RobotModel(cfg, T_W_B);
}

/// The IK tests below hold for both solvers.
std::vector<RobotModel> bothSolvers(const Isometry3& T_W_B = Isometry3::Identity()) {
  std::vector<RobotModel> out;
  out.push_back(loadUr10e(T_W_B));
  out.push_back(loadUr10eKdl(T_W_B));
  return out;
}

const char* solverName(const RobotModel& robot) { return robot.ikSolver() == IkSolver::Ur ? "ur" : "kdl"; }

/// A scratch directory for broken robot descriptions.
struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("nbv_robot_test_" + std::to_string(::getpid()) + "_" +
                                        std::to_string(counter()++));
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path / name) << text;
    return (path / name).string();
  }
  static int& counter() {
    static int c = 0;
    return c;
  }
};

std::string readFile(const std::string& f) {
  std::ifstream in(f);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

using test::expectInputError;

}  // namespace

TEST(RobotModel, LoadsTheUr10eChain) {
  const RobotModel robot = loadUr10e();
  ASSERT_EQ(robot.dof(), 6);
  EXPECT_EQ(robot.jointNames().front(), "shoulder_pan_joint");
  EXPECT_EQ(robot.jointNames().back(), "wrist_3_joint");
  EXPECT_NEAR(robot.upperLimits()(2), M_PI, 1e-12);
  EXPECT_NEAR(robot.lowerLimits()(0), -2 * M_PI, 1e-12);
  EXPECT_NEAR(robot.T_F_C().translation().z(), 0.07, 1e-12);
  const std::vector<std::string> expected = {"base_link",   "shoulder_link", "upper_arm_link", "forearm_link",
                                             "wrist_1_link", "wrist_2_link", "wrist_3_link",   "tool0"};
  EXPECT_EQ(robot.linkNames(), expected);
}

TEST(RobotModel, VelocityLimitsComeFromTheUrdf) {
  // robots/ur10e.urdf: the UR10e's published joint speeds, 120 deg/s for the two big joints and
  // 180 deg/s for the others.
  const RobotModel robot = loadUr10e();
  ASSERT_EQ(robot.velocityLimits().size(), 6);
  EXPECT_DOUBLE_EQ(robot.velocityLimits()(0), 2.0944);
  EXPECT_DOUBLE_EQ(robot.velocityLimits()(1), 2.0944);
  for (int j = 2; j < 6; ++j) EXPECT_DOUBLE_EQ(robot.velocityLimits()(j), 3.1416) << j;
}

TEST(RobotModel, AccelerationLimitsComeFromTheRobotFileAndItsVelocitiesOnlyTighten) {
  const RobotModel robot = loadUr10e();
  ASSERT_EQ(robot.accelerationLimits().size(), 6);
  for (int j = 0; j < 6; ++j) EXPECT_DOUBLE_EQ(robot.accelerationLimits()(j), 5.0) << j;
  TempDir dir;
  dir.write("arm.urdf", readFile(kUrdf));
  const RobotModel some(loadRobotConfig(dir.write("l.yaml", "urdf: arm.urdf\njoint_limits:\n  elbow_joint: "
                                                              "{acceleration: 2.5, velocity: 1.0}\n  wrist_1_joint: "
                                                              "{velocity: 9.0}\n")),
                        Isometry3::Identity());
  EXPECT_DOUBLE_EQ(some.accelerationLimits()(2), 2.5);
  EXPECT_TRUE(std::isinf(some.accelerationLimits()(0)));
  EXPECT_DOUBLE_EQ(some.velocityLimits()(2), 1.0);
  EXPECT_DOUBLE_EQ(some.velocityLimits()(3), 3.1416) << "a looser velocity than the URDF's is not taken";
  const std::string unknown = dir.write("u.yaml", "urdf: arm.urdf\njoint_limits: {gripper_joint: {acceleration: 1}}\n");
  expectInputError([&] { RobotModel(loadRobotConfig(unknown), Isometry3::Identity()); },
                   {"u.yaml", "joint_limits.gripper_joint", (dir.path / "arm.urdf").string(), "'gripper_joint'"});
  const std::string bad = dir.write("b.yaml", "urdf: arm.urdf\njoint_limits: {elbow_joint: {acceleration: -1}}\n");
  expectInputError([&] { loadRobotConfig(bad); }, {"b.yaml", "joint_limits.elbow_joint.acceleration"});
}

TEST(RobotModel, ForwardKinematicsMatchesPublishedDh) {
  const RobotModel robot = loadUr10e();
  Rng rng(1);
  for (int i = 0; i < 500; ++i) {
    const VectorX q = robot.randomConfiguration(rng);
    const Isometry3 T_dh = ur10eDhFlange(q);
    const Isometry3 T_fk = robot.flangePose(q);
    ASSERT_LT(positionError(T_dh, T_fk), 1e-9) << q.transpose();
    ASSERT_LT(rotationError(T_dh, T_fk), 1e-9) << q.transpose();
  }
  // At q = 0 the arm is stretched out along +x of base_link at shoulder height.
  const Isometry3 T0 = robot.flangePose(VectorX::Zero(6));
  EXPECT_NEAR(T0.translation().x(), 0.6127 + 0.57155, 1e-9);
  EXPECT_NEAR(T0.translation().y(), 0.17415 + 0.11655, 1e-9);
  EXPECT_NEAR(T0.translation().z(), 0.1807 - 0.11985, 1e-9);
}

TEST(RobotModel, CameraPoseIsBaseTimesFkTimesMount) {
  Isometry3 T_W_B = Isometry3::Identity();
  T_W_B.linear() = Eigen::AngleAxisd(0.7, Vec3(0.2, 0.3, 1).normalized()).toRotationMatrix();
  T_W_B.translation() = Vec3(1.0, -2.0, 0.5);
  const RobotModel robot = loadUr10e(T_W_B);
  Isometry3 T_F_C = Isometry3::Identity();
  T_F_C.translation() = Vec3(0, 0, 0.07);  // robots/ur10e.yaml
  Rng rng(2);
  for (int i = 0; i < 200; ++i) {
    const VectorX q = robot.randomConfiguration(rng);
    const Isometry3 expected = T_W_B * ur10eDhFlange(q) * T_F_C;
    ASSERT_LT(positionError(expected, robot.cameraPose(q)), 1e-9);
    ASSERT_LT(rotationError(expected, robot.cameraPose(q)), 1e-9);
  }
  // The optical axis is the flange z axis.
  const VectorX q = robot.randomConfiguration(rng);
  EXPECT_LT((robot.cameraPose(q).linear().col(2) - robot.flangePose(q).linear().col(2)).norm(), 1e-12);
}

TEST(RobotModel, SetMountChangesCameraPose) {
  RobotModel robot = loadUr10e();
  Isometry3 T_F_C = Isometry3::Identity();
  T_F_C.linear() = Eigen::AngleAxisd(0.3, Vec3::UnitX()).toRotationMatrix();
  T_F_C.translation() = Vec3(0.02, -0.01, 0.1);
  robot.setT_F_C(T_F_C);
  const VectorX q = VectorX::Constant(6, 0.4);
  const Isometry3 expected = ur10eDhFlange(q) * T_F_C;
  EXPECT_LT(positionError(expected, robot.cameraPose(q)), 1e-9);
  EXPECT_LT(rotationError(expected, robot.cameraPose(q)), 1e-9);
}

TEST(RobotModel, IkRoundTripOnThousandRandomConfigurations) {
  for (const RobotModel& robot : bothSolvers()) {
    SCOPED_TRACE(solverName(robot));
    Rng rng(3);
    int failures = 0;
    double worst_pos = 0, worst_rot = 0;
    for (int i = 0; i < 1000; ++i) {
      const VectorX q = robot.randomConfiguration(rng);
      const VectorX seed = robot.randomConfiguration(rng);  // not q: IK must really search
      const Isometry3 target = robot.cameraPose(q);
      const std::optional<VectorX> sol = robot.inverseKinematics(target, seed, rng);
      if (!sol) {
        ++failures;
        continue;
      }
      ASSERT_TRUE(robot.withinLimits(*sol)) << sol->transpose();
      const Isometry3 achieved = robot.cameraPose(*sol);
      worst_pos = std::max(worst_pos, positionError(achieved, target));
      worst_rot = std::max(worst_rot, rotationError(achieved, target));
    }
    EXPECT_EQ(failures, 0);
    EXPECT_LT(worst_pos, 1e-6);
    EXPECT_LT(worst_rot, 1e-6);
  }
}

TEST(RobotModel, IkWithAPlacedBase) {
  Isometry3 T_W_B = Isometry3::Identity();
  T_W_B.linear() = Eigen::AngleAxisd(2.0, Vec3::UnitZ()).toRotationMatrix();
  T_W_B.translation() = Vec3(-0.5, 1.5, 0.2);
  for (const RobotModel& robot : bothSolvers(T_W_B)) {
    SCOPED_TRACE(solverName(robot));
    Rng rng(30);
    for (int i = 0; i < 100; ++i) {
      const Isometry3 target = robot.cameraPose(robot.randomConfiguration(rng));
      const auto sol = robot.inverseKinematics(target, VectorX::Zero(6), rng);
      ASSERT_TRUE(sol);
      EXPECT_LT(positionError(robot.cameraPose(*sol), target), 1e-6);
      EXPECT_LT(rotationError(robot.cameraPose(*sol), target), 1e-6);
    }
  }
}

TEST(RobotModel, IkSolvesNearlyStretchedArms) {
  // The fail-fast reach bound must not reject poses of the (almost) fully stretched arm.
  for (const RobotModel& robot : bothSolvers()) {
    SCOPED_TRACE(solverName(robot));
    Rng rng(31);
    int failures = 0;
    for (int i = 0; i < 200; ++i) {
      VectorX q = robot.randomConfiguration(rng);
      q(2) = rng.uniform(-0.05, 0.05);
      if (!robot.inverseKinematics(robot.cameraPose(q), robot.randomConfiguration(rng), rng)) ++failures;
    }
    EXPECT_EQ(failures, 0);
  }
}

TEST(RobotModel, IkPrefersTheSeedBranch) {
  for (const RobotModel& robot : bothSolvers()) {
    SCOPED_TRACE(solverName(robot));
    Rng rng(4);
    const VectorX q = (VectorX(6) << 0.3, -1.2, 1.4, -1.0, -1.5, 0.2).finished();
    const VectorX near = q + VectorX::Constant(6, 0.05);
    const std::optional<VectorX> sol = robot.inverseKinematics(robot.cameraPose(q), near, rng);
    ASSERT_TRUE(sol);
    EXPECT_LT((*sol - q).norm(), 1e-6);  // a nearby seed gives the nearby branch
  }
}

TEST(RobotModel, IkRefusesUnreachablePoseQuickly) {
  for (const RobotModel& robot : bothSolvers()) {
    SCOPED_TRACE(solverName(robot));
    Rng rng(5);
    Isometry3 far = Isometry3::Identity();
    far.translation() = Vec3(3.0, 0.0, 0.5);
    const auto t0 = std::chrono::steady_clock::now();
    const std::optional<VectorX> sol = robot.inverseKinematics(far, VectorX::Zero(6), rng);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_FALSE(sol);
    EXPECT_LT(ms, 5.0);
    // Within the bound but still out of reach (1.5 m from the shoulder): a clear failure, too.
    Isometry3 edge = Isometry3::Identity();
    edge.translation() = Vec3(1.5, 0.0, 0.2);
    EXPECT_FALSE(robot.inverseKinematics(edge, VectorX::Zero(6), rng));
  }
}

TEST(RobotModel, ReachRadiusBoundsTheCamera) {
  const RobotModel robot = loadUr10e();
  EXPECT_GT(robot.reachRadius(), 1.3);
  EXPECT_LT(robot.reachRadius(), 1.8);
  Rng rng(6);
  double max_d = 0;
  for (int i = 0; i < 5000; ++i) max_d = std::max(max_d, robot.cameraPose(robot.randomConfiguration(rng)).translation().norm());
  EXPECT_LE(max_d, robot.reachRadius());
  EXPECT_GT(max_d, 1.2);  // the UR10e reaches about 1.3 m
}

TEST(RobotModel, IkRespectsNarrowJointLimits) {
  // Same arm with shoulder_pan limited to [-0.3, 0.3]: a target needing q1 = 1.5 (or its
  // shoulder-flipped twin 1.5 - pi) is unreachable, one needing q1 = 0.2 is found within limits.
  TempDir dir;
  std::string urdf = readFile(kUrdf);
  const std::string from = "<limit lower=\"-6.283185307179586\" upper=\"6.283185307179586\" effort=\"330\"";
  const std::size_t pos = urdf.find(from);
  ASSERT_NE(pos, std::string::npos);
  urdf.replace(pos, from.size(), "<limit lower=\"-0.3\" upper=\"0.3\" effort=\"330\"");
  RobotConfig cfg;
  cfg.urdf_file = dir.write("narrow.urdf", urdf);
  cfg.T_F_C.translation() = Vec3(0, 0, 0.07);
  const RobotModel narrow(cfg, Isometry3::Identity());
  const RobotModel full = loadUr10e();
  Rng rng(7);
  VectorX q = (VectorX(6) << 1.5, -1.2, 1.4, -1.0, -1.5, 0.2).finished();
  EXPECT_FALSE(narrow.inverseKinematics(full.cameraPose(q), VectorX::Zero(6), rng));
  EXPECT_TRUE(full.inverseKinematics(full.cameraPose(q), VectorX::Zero(6), rng));
  q(0) = 0.2;
  const auto sol = narrow.inverseKinematics(full.cameraPose(q), VectorX::Zero(6), rng);
  ASSERT_TRUE(sol);
  EXPECT_TRUE(narrow.withinLimits(*sol));
  EXPECT_LE(std::abs((*sol)(0)), 0.3);
}

TEST(RobotModel, IkIsDeterministicForTheSameSeed) {
  for (const RobotModel& robot : bothSolvers()) {
    SCOPED_TRACE(solverName(robot));
    Rng targets(8);
    IkOptions opt;
    opt.solutions_to_compare = 3;  // exercises several random restarts
    for (int i = 0; i < 50; ++i) {
      const Isometry3 target = robot.cameraPose(robot.randomConfiguration(targets));
      const VectorX seed = robot.randomConfiguration(targets);
      Rng a(100 + i), b(100 + i);
      const auto sa = robot.inverseKinematics(target, seed, a, opt);
      const auto sb = robot.inverseKinematics(target, seed, b, opt);
      ASSERT_EQ(sa.has_value(), sb.has_value());
      if (sa) {
        ASSERT_EQ(*sa, *sb);  // bitwise identical
      }
    }
  }
}

TEST(RobotModel, ParallelIkMatchesSerial) {
  for (const RobotModel& robot : bothSolvers()) {
    SCOPED_TRACE(solverName(robot));
    Rng gen(9);
    const int n = 200;
    std::vector<Isometry3> targets;
    for (int i = 0; i < n; ++i) targets.push_back(robot.cameraPose(robot.randomConfiguration(gen)));
    const Rng base(10);
    auto solve = [&](std::size_t i) {
      Rng rng = base.fork(i);
      return robot.inverseKinematics(targets[i], VectorX::Zero(6), rng);
    };
    std::vector<std::optional<VectorX>> serial(n), parallel(n);
    for (int i = 0; i < n; ++i) serial[i] = solve(i);
    parallelFor(n, 4, [&](std::size_t i) { parallel[i] = solve(i); });
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(serial[i].has_value(), parallel[i].has_value()) << i;
      if (serial[i]) {
        ASSERT_EQ(*serial[i], *parallel[i]) << i;
      }
    }
  }
}

TEST(RobotModel, LinkPosesAndShapes) {
  const RobotModel robot = loadUr10e();
  const VectorX q = (VectorX(6) << 0.1, -0.9, 1.2, -0.5, 0.7, -0.3).finished();
  const std::vector<Isometry3> poses = robot.linkPoses(q);
  ASSERT_EQ(poses.size(), robot.linkNames().size());
  EXPECT_TRUE(poses.front().isApprox(Isometry3::Identity()));  // base_link at T_W_B
  EXPECT_LT(positionError(poses.back(), robot.flangePose(q)), 1e-12);  // tool0 = flange
  for (const CollisionShape& s : robot.collisionShapes()) {
    EXPECT_NE(std::find(robot.linkNames().begin(), robot.linkNames().end(), s.link), robot.linkNames().end());
  }
  // Upper-arm cylinder became a capsule along the arm (shape z = link -x direction).
  const auto it = std::find_if(robot.collisionShapes().begin(), robot.collisionShapes().end(),
                               [](const CollisionShape& s) { return s.link == "upper_arm_link"; });
  ASSERT_NE(it, robot.collisionShapes().end());
  EXPECT_EQ(it->type, CollisionShape::Type::Capsule);
  EXPECT_NEAR(it->length_m, 0.6127, 1e-12);
  EXPECT_NEAR(std::abs(it->T_L_S.linear().col(2).x()), 1.0, 1e-9);
}

TEST(RobotModel, SelfCollisionRule) {
  const RobotModel robot = loadUr10e();
  const auto& pairs = robot.selfCollisionPairs();
  auto index = [&](const std::string& n) {
    return static_cast<int>(std::find(robot.linkNames().begin(), robot.linkNames().end(), n) - robot.linkNames().begin());
  };
  auto has = [&](const std::string& a, const std::string& b) {
    const int i = std::min(index(a), index(b)), j = std::max(index(a), index(b));
    return std::find(pairs.begin(), pairs.end(), std::make_pair(i, j)) != pairs.end();
  };
  EXPECT_FALSE(has("upper_arm_link", "forearm_link"));  // adjacent
  EXPECT_FALSE(has("wrist_3_link", "tool0"));           // rigidly attached
  EXPECT_TRUE(has("base_link", "forearm_link"));
  EXPECT_TRUE(has("shoulder_link", "wrist_1_link"));
  EXPECT_TRUE(has("upper_arm_link", "tool0"));
  EXPECT_TRUE(has("wrist_1_link", "wrist_3_link"));  // two joints apart, apart at q = 0
  EXPECT_EQ(pairs.size(), 20u);                     // 28 pairs minus 7 adjacent minus 1 rigid
  const collision_reference::FclSelfCollision fcl(robot);
  EXPECT_FALSE(fcl.collides(VectorX::Zero(6)));
  EXPECT_FALSE(fcl.collides(startJoints()));
  // Elbow folded almost completely: the wrist lands on the shoulder.
  EXPECT_TRUE(fcl.collides((VectorX(6) << 0, -1.0, 3.1, 0, 0, 0).finished()));
}

// The pair rule's q = 0 overlap test is the exact primitive test (shape_geometry.hpp), not FCL:
// it must give FCL's verdict for every link pair there (so the pairs are the ones FCL chose), and
// for the checked pairs at random configurations too. (Unchecked pairs may touch exactly: tool0's
// shapes sit on wrist_3_link's, where FCL's GJK tolerance decides either way with the rounding.)
TEST(RobotModel, SelfCollisionPairsEqualFcl) {
  const RobotModel robot = loadUr10e();
  const collision_reference::FclSelfCollision fcl(robot);
  const auto exact = [&](const std::vector<Isometry3>& poses, int a, int b) {
    for (std::size_t i = 0; i < robot.collisionShapes().size(); ++i) {
      if (robot.shapeLinks()[i] != a) continue;
      for (std::size_t k = 0; k < robot.collisionShapes().size(); ++k) {
        if (robot.shapeLinks()[k] != b) continue;
        if (geom::shapeShapeOverlap(geom::place(robot.collisionShapes()[i], poses[static_cast<std::size_t>(a)]),
                                    geom::place(robot.collisionShapes()[k], poses[static_cast<std::size_t>(b)])))
          return true;
      }
    }
    return false;
  };
  Rng rng(21);
  const int n = static_cast<int>(robot.linkNames().size());
  int overlapping = 0;
  for (int c = 0; c < 300; ++c) {
    const VectorX q = c == 0 ? VectorX(VectorX::Zero(6)) : robot.randomConfiguration(rng);
    const std::vector<Isometry3> poses = robot.linkPoses(q);
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b) {
        const bool checked =
            std::find(robot.selfCollisionPairs().begin(), robot.selfCollisionPairs().end(), std::make_pair(a, b)) !=
            robot.selfCollisionPairs().end();
        if (c > 0 && !checked) continue;
        const bool ours = exact(poses, a, b);
        EXPECT_EQ(ours, fcl.linksCollide(poses, a, b)) << "q #" << c << " links " << a << ", " << b;
        overlapping += ours;
      }
  }
  EXPECT_GT(overlapping, 5);  // both verdicts occur (adjacent links touch at q = 0, folded arms collide)
}

// The static-shape rule: on the UR10e the base and the shoulder (coaxial with joint 1) never move;
// every other shape does, wherever the base is placed.
TEST(RobotModel, MovingShapesLeaveOutBaseAndShoulder) {
  for (const Isometry3& T_W_B : {Isometry3(Isometry3::Identity()),
                                 Isometry3(Eigen::Translation3d(0.3, -0.2, 0.8) * Eigen::AngleAxisd(0.7, Vec3::UnitX()))}) {
    const RobotModel robot = loadUr10e(T_W_B);
    const auto& shapes = robot.collisionShapes();
    ASSERT_EQ(robot.shapeLinks().size(), shapes.size());
    std::vector<bool> moving(shapes.size(), false);
    for (int k : robot.movingShapes()) moving[static_cast<std::size_t>(k)] = true;
    for (std::size_t k = 0; k < shapes.size(); ++k) {
      EXPECT_EQ(robot.linkNames()[static_cast<std::size_t>(robot.shapeLinks()[k])], shapes[k].link);
      const bool fixed = shapes[k].link == "base_link" || shapes[k].link == "shoulder_link";
      EXPECT_EQ(moving[k], !fixed) << shapes[k].link;
    }
    EXPECT_TRUE(std::is_sorted(robot.movingShapes().begin(), robot.movingShapes().end()));
  }
}

TEST(CollisionShape, PaddedGrowsRadiiAndBoxExtents) {
  CollisionShape c;
  c.type = CollisionShape::Type::Capsule;
  c.radius_m = 0.05;
  c.length_m = 0.4;
  const CollisionShape cp = c.padded(0.02);
  EXPECT_DOUBLE_EQ(cp.radius_m, 0.07);
  EXPECT_DOUBLE_EQ(cp.length_m, 0.4);
  CollisionShape b;
  b.type = CollisionShape::Type::Box;
  b.size_m = Vec3(0.1, 0.2, 0.3);
  const CollisionShape bp = b.padded(0.02);
  EXPECT_TRUE(bp.size_m.isApprox(Vec3(0.14, 0.24, 0.34)));
  EXPECT_EQ(bp.T_L_S.matrix(), b.T_L_S.matrix());
}

TEST(RobotModel, StartConfigurationLooksForwardDown) {
  const RobotModel robot = loadUr10e();
  const VectorX q = startJoints();
  ASSERT_TRUE(robot.withinLimits(q));
  const Isometry3 T = robot.cameraPose(q);
  EXPECT_LT(positionError(T, startCameraTarget()), 1e-6) << T.translation().transpose();
  EXPECT_LT(rotationError(T, startCameraTarget()), 1e-6);
}

TEST(RobotConfigFile, LoadsMountFromRpyAndQuaternion) {
  TempDir dir;
  const std::string urdf = dir.write("arm.urdf", readFile(kUrdf));
  const RobotConfig a = loadRobotConfig(dir.write("a.yaml", "urdf: arm.urdf\ncamera_mount: {position: [0, 0, 0.05], rpy_deg: [0, 0, 90]}\n"));
  EXPECT_EQ(a.urdf_file, urdf);
  EXPECT_NEAR(a.T_F_C.translation().z(), 0.05, 1e-15);
  EXPECT_LT((a.T_F_C.linear().col(0) - Vec3::UnitY()).norm(), 1e-12);
  const RobotConfig b = loadRobotConfig(dir.write("b.yaml", "urdf: arm.urdf\ncamera_mount: {position: [0, 0, 0.05], quaternion: [0.70710678, 0, 0, 0.70710678]}\n"));
  EXPECT_TRUE(a.T_F_C.isApprox(b.T_F_C, 1e-7));
}

// One hand-eye source: a URDF camera link fixed below the tip gives T_F_C; a file that also gives
// camera_mount must give the same transform, else the error names both.
TEST(RobotConfigFile, HandEyeFromTheUrdfCameraLinkOrTheMountNeverTwoDifferent) {
  TempDir dir;
  std::string urdf = readFile(kUrdf);
  const std::string camera =
      "  <link name=\"camera_body\"/>\n  <link name=\"camera_optical\"/>\n  <link name=\"camera_moving\"/>\n"
      "  <joint name=\"tool0_camera_body\" type=\"fixed\"><parent link=\"tool0\"/><child link=\"camera_body\"/>"
      "<origin xyz=\"0.01 0.02 0.03\" rpy=\"0 0 1.5707963267948966\"/></joint>\n"
      "  <joint name=\"camera_body_optical\" type=\"fixed\"><parent link=\"camera_body\"/><child link=\"camera_optical\"/>"
      "<origin xyz=\"0 0 0.02\" rpy=\"0 0 0\"/></joint>\n"
      "  <joint name=\"camera_pan\" type=\"revolute\"><parent link=\"tool0\"/><child link=\"camera_moving\"/>"
      "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n";
  urdf.insert(urdf.rfind("</robot>"), camera);
  dir.write("arm.urdf", urdf);
  // tool0 -> camera_optical: (0.01, 0.02, 0.05), yawed 90 degrees.
  const RobotConfig from_urdf = loadRobotConfig(dir.write("u.yaml", "urdf: arm.urdf\ncamera_link: camera_optical\n"));
  EXPECT_LT((from_urdf.T_F_C.translation() - Vec3(0.01, 0.02, 0.05)).norm(), 1e-12);
  EXPECT_LT((from_urdf.T_F_C.linear().col(0) - Vec3::UnitY()).norm(), 1e-12);
  const RobotConfig agree = loadRobotConfig(dir.write(
      "a.yaml", "urdf: arm.urdf\ncamera_link: camera_optical\ncamera_mount: {position: [0.01, 0.02, 0.05], rpy_deg: [0, 0, 90]}\n"));
  EXPECT_TRUE(agree.T_F_C.isApprox(from_urdf.T_F_C, 1e-12));
  const std::string differ = dir.write(
      "d.yaml", "urdf: arm.urdf\ncamera_link: camera_optical\ncamera_mount: {position: [0.01, 0.02, 0.06], rpy_deg: [0, 0, 90]}\n");
  expectInputError([&] { loadRobotConfig(differ); },
                   {"d.yaml", "camera_mount", "tool0 -> camera_optical", "[0.0100, 0.0200, 0.0600]",
                    "[0.0100, 0.0200, 0.0500]", "0.0100 m"});
  expectInputError([&] { loadRobotConfig(dir.write("m.yaml", "urdf: arm.urdf\ncamera_link: camera_moving\n")); },
                   {"arm.urdf", "camera_link", "camera_pan", "not fixed"});
  expectInputError([&] { loadRobotConfig(dir.write("n.yaml", "urdf: arm.urdf\ncamera_link: lens\n")); },
                   {"arm.urdf", "camera_link", "lens"});
  expectInputError([&] { loadRobotConfig(dir.write("b.yaml", "urdf: arm.urdf\ncamera_link: base_link\n")); },
                   {"arm.urdf", "camera_link", "not below 'tool0'"});
  // Within the tolerance two sources are one mount; the message names both and the difference.
  Isometry3 near = from_urdf.T_F_C;
  near.translation().x() += 5e-4;
  EXPECT_FALSE(handEyeMismatch(from_urdf.T_F_C, "a", near, "b"));
  near.translation().x() += 1e-3;
  const auto text = handEyeMismatch(from_urdf.T_F_C, "urdf", near, "tf");
  ASSERT_TRUE(text);
  EXPECT_NE(text->find("urdf ("), std::string::npos) << *text;
  EXPECT_NE(text->find("tf ("), std::string::npos) << *text;
}

TEST(RobotConfigFile, ErrorsNameFileAndField) {
  TempDir dir;
  dir.write("arm.urdf", readFile(kUrdf));
  const std::string missing = dir.write("missing.yaml", "urdf: nothere.urdf\n");
  expectInputError([&] { loadRobotConfig(missing); }, {"missing.yaml", "urdf", "nothere.urdf"});
  // A name the OS refuses to look up (longer than NAME_MAX; found by fuzz_robot_config) is not
  // there either: std::filesystem's throwing overload escaped as filesystem_error.
  const std::string too_long = dir.write("long.yaml", "urdf: " + std::string(300, 'z') + ".urdf\n");
  expectInputError([&] { loadRobotConfig(too_long); }, {"long.yaml", "urdf", "not found"});
  const std::string unknown = dir.write("unknown.yaml", "urdf: arm.urdf\ntip_lnk: tool0\n");
  expectInputError([&] { loadRobotConfig(unknown); }, {"unknown.yaml", "tip_lnk"});
  const std::string quat = dir.write("quat.yaml", "urdf: arm.urdf\ncamera_mount: {position: [0, 0, 0.05], quaternion: [2, 0, 0, 0]}\n");
  expectInputError([&] { loadRobotConfig(quat); }, {"quat.yaml", "camera_mount.quaternion"});
  const std::string pos = dir.write("pos.yaml", "urdf: arm.urdf\ncamera_mount: {position: [0, 0.05], rpy_deg: [0, 0, 0]}\n");
  expectInputError([&] { loadRobotConfig(pos); }, {"pos.yaml", "camera_mount.position"});
  const std::string both = dir.write("both.yaml", "urdf: arm.urdf\ncamera_mount: {position: [0, 0, 0], rpy_deg: [0, 0, 0], quaternion: [1, 0, 0, 0]}\n");
  expectInputError([&] { loadRobotConfig(both); }, {"both.yaml", "camera_mount"});
  const std::string noori = dir.write("noori.yaml", "urdf: arm.urdf\ncamera_mount: {position: [0, 0, 0]}\n");
  expectInputError([&] { loadRobotConfig(noori); }, {"noori.yaml", "camera_mount.rpy_deg"});
  const std::string nan = dir.write("nan.yaml", "urdf: arm.urdf\ncamera_mount: {position: [0, .nan, 0], rpy_deg: [0, 0, 0]}\n");
  expectInputError([&] { loadRobotConfig(nan); }, {"nan.yaml", "camera_mount.position"});

  // Errors found in the URDF name the URDF file and the link.
  const std::string bad_link = dir.write("link.yaml", "urdf: arm.urdf\ntip_link: gripper\n");
  expectInputError([&] { RobotModel(loadRobotConfig(bad_link), Isometry3::Identity()); }, {"arm.urdf", "tip_link", "gripper"});
  const std::string bad_base = dir.write("base.yaml", "urdf: arm.urdf\nbase_link: world\n");
  expectInputError([&] { RobotModel(loadRobotConfig(bad_base), Isometry3::Identity()); }, {"arm.urdf", "base_link", "world"});
  const std::string reversed = dir.write("rev.yaml", "urdf: arm.urdf\nbase_link: tool0\ntip_link: base_link\n");
  expectInputError([&] { RobotModel(loadRobotConfig(reversed), Isometry3::Identity()); }, {"arm.urdf", "do not form a chain"});
  const std::string not_xml = dir.write("broken.urdf", "<robot name='x'><link name='a'></robot>");
  RobotConfig cfg;
  cfg.urdf_file = not_xml;
  expectInputError([&] { RobotModel(cfg, Isometry3::Identity()); }, {"broken.urdf", "urdf"});
  cfg.urdf_file = (dir.path / "gone.urdf").string();
  expectInputError([&] { RobotModel(cfg, Isometry3::Identity()); }, {"gone.urdf", "not found"});
}
