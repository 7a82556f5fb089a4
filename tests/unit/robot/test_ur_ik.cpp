// Tests of the closed-form UR inverse kinematics (kinematics.ik: ur) and of inverseKinematicsAll
// on both solvers, against the shipped UR10e description.
#include <gtest/gtest.h>

#include "../../common/expect_input_error.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include "nbv/core/error.hpp"
#include "nbv/core/parallel.hpp"
#include "nbv/robot/robot_model.hpp"
#include "ur_kinematics.hpp"  // white box: the analytic FK itself

namespace fs = std::filesystem;
using namespace nbv;
using namespace nbv::robot;

namespace {

const std::string kRobotYaml = std::string(NBV_SOURCE_DIR) + "/robots/ur10e.yaml";
const std::string kUrdf = std::string(NBV_SOURCE_DIR) + "/robots/ur10e.urdf";
const UrDhParameters kUr10eDh{0.1807, -0.6127, -0.57155, 0.17415, 0.11985, 0.11655};

RobotModel loadUr() { return RobotModel(loadRobotConfig(kRobotYaml), Isometry3::Identity()); }

/// The same arm on the numerical solver: the reference the analytic one is measured against.
RobotModel loadKdl() {
  RobotConfig cfg = loadRobotConfig(kRobotYaml);
  cfg.kinematics = KinematicsConfig{};
  return RobotModel(cfg, Isometry3::Identity());
}

double positionError(const Isometry3& A, const Isometry3& B) { return (A.translation() - B.translation()).norm(); }
double rotationError(const Isometry3& A, const Isometry3& B) {
  return Eigen::AngleAxisd(A.linear().transpose() * B.linear()).angle();
}

/// Largest joint difference modulo 2*pi.
double wrappedDistance(const VectorX& a, const VectorX& b) {
  double worst = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(std::remainder(a(i) - b(i), 2 * M_PI)));
  return worst;
}

bool containsModulo2Pi(const std::vector<VectorX>& sols, const VectorX& q, double tol) {
  return std::any_of(sols.begin(), sols.end(), [&](const VectorX& s) { return wrappedDistance(s, q) < tol; });
}

/// The contract every inverseKinematicsAll answer keeps, whatever the solver.
void expectValidSolutionSet(const RobotModel& robot, const std::vector<VectorX>& sols, const Isometry3& target,
                            const VectorX& seed) {
  for (std::size_t k = 0; k < sols.size(); ++k) {
    const VectorX& s = sols[k];
    ASSERT_TRUE(robot.withinLimits(s)) << s.transpose();
    EXPECT_LT(positionError(robot.cameraPose(s), target), 1e-6);
    EXPECT_LT(rotationError(robot.cameraPose(s), target), 1e-6);
    if (k > 0) {
      EXPECT_LE((sols[k - 1] - seed).norm(), (s - seed).norm());  // nearest first
    }
    for (std::size_t j = 0; j < k; ++j) EXPECT_GT((sols[j] - s).cwiseAbs().maxCoeff(), 1e-4);  // distinct
    // Each joint is the 2*pi-equivalent nearest the seed among those within the limits.
    for (int i = 0; i < robot.dof(); ++i) {
      for (const double shift : {-2 * M_PI, 2 * M_PI}) {
        const double alt = s(i) + shift;
        if (alt < robot.lowerLimits()(i) || alt > robot.upperLimits()(i)) continue;
        EXPECT_GE(std::abs(alt - seed(i)), std::abs(s(i) - seed(i))) << "joint " << i;
      }
    }
  }
}

struct TempDir {
  fs::path path;
  TempDir() {
    static int counter = 0;
    path = fs::temp_directory_path() / ("nbv_ur_ik_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::create_directories(path);
    std::ifstream in(kUrdf);
    std::ofstream(path / "arm.urdf") << std::string(std::istreambuf_iterator<char>(in), {});
  }
  ~TempDir() { fs::remove_all(path); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path / name) << text;
    return (path / name).string();
  }
};

const std::string kGoodKinematics =
    "kinematics:\n"
    "  ik: ur\n"
    "  dh: {d1: 0.1807, a2: -0.6127, a3: -0.57155, d4: 0.17415, d5: 0.11985, d6: 0.11655}\n"
    "  base_link_to_dh0: {position: [0, 0, 0], rpy_deg: [0, 0, 180]}\n";

using test::expectInputError;

}  // namespace

TEST(RobotUrIk, ShippedDescriptionUsesTheAnalyticSolver) {
  const RobotConfig cfg = loadRobotConfig(kRobotYaml);
  EXPECT_EQ(cfg.kinematics.ik, IkSolver::Ur);
  EXPECT_DOUBLE_EQ(cfg.kinematics.dh.a3, -0.57155);
  EXPECT_EQ(loadUr().ikSolver(), IkSolver::Ur);
  EXPECT_EQ(loadKdl().ikSolver(), IkSolver::Kdl);
  EXPECT_EQ(RobotConfig{}.kinematics.ik, IkSolver::Kdl);  // no section: numerical
}

TEST(RobotUrIk, AnalyticFkMatchesKdlFk) {
  const RobotModel kdl = loadKdl();
  const Isometry3 T_B_D0(Eigen::AngleAxisd(M_PI, Vec3::UnitZ()));
  Rng rng(11);
  for (int i = 0; i < 1000; ++i) {
    const VectorX q = kdl.randomConfiguration(rng);
    const Isometry3 T_an = T_B_D0 * detail::urForward(kUr10eDh, q);
    ASSERT_LT(positionError(T_an, kdl.flangePose(q)), 1e-9) << q.transpose();
    ASSERT_LT(rotationError(T_an, kdl.flangePose(q)), 1e-9) << q.transpose();
  }
}

TEST(RobotUrIk, RoundTripFindsTheOriginalBranch) {
  const RobotModel robot = loadUr();
  Rng rng(12);
  for (int i = 0; i < 1000; ++i) {
    const VectorX q = robot.randomConfiguration(rng);
    const VectorX seed = robot.randomConfiguration(rng);
    const Isometry3 target = robot.cameraPose(q);
    const std::vector<VectorX> sols = robot.inverseKinematicsAll(target, seed, rng);
    ASSERT_FALSE(sols.empty()) << q.transpose();
    ASSERT_TRUE(containsModulo2Pi(sols, q, 1e-6)) << q.transpose();
    expectValidSolutionSet(robot, sols, target, seed);
    if (HasFatalFailure()) return;
  }
}

TEST(RobotUrIk, GenericPosesHaveEightDistinctBranches) {
  // The wrist-1 centre is within d5 of the wrist-2 centre p5 in the arm plane, and p5's in-plane
  // distance rho from the shoulder is the same on both shoulder branches. So when rho +- d5 stays
  // inside the elbow's annulus [|a2| - |a3|, |a2| + |a3|], every branch reaches; all 8 then also
  // fit the UR10e limits (elbow +-pi, the rest +-2pi).
  const RobotModel robot = loadUr();
  const UrDhParameters& dh = kUr10eDh;
  const double inner = std::abs(dh.a2) - std::abs(dh.a3) + dh.d5, outer = std::abs(dh.a2) + std::abs(dh.a3) - dh.d5;
  Rng rng(13);
  int generic = 0;
  for (int i = 0; i < 1000; ++i) {
    const VectorX q = robot.randomConfiguration(rng);
    const Isometry3 F = robot.flangePose(q);
    const Vec3 p5 = F.translation() - dh.d6 * F.linear().col(2);
    const double rho = std::sqrt((p5 - Vec3(0, 0, dh.d1)).squaredNorm() - dh.d4 * dh.d4);
    const std::vector<VectorX> sols = robot.inverseKinematicsAll(robot.cameraPose(q), VectorX::Zero(6), rng);
    ASSERT_FALSE(sols.empty());
    EXPECT_LE(sols.size(), 8u);
    if (rho < inner + 1e-3 || rho > outer - 1e-3) continue;
    ++generic;
    ASSERT_EQ(sols.size(), 8u) << q.transpose();
    for (std::size_t a = 0; a < sols.size(); ++a) {
      for (std::size_t b = 0; b < a; ++b) EXPECT_GT(wrappedDistance(sols[a], sols[b]), 1e-4);  // not 2*pi twins
    }
  }
  EXPECT_GT(generic, 500);
}

TEST(RobotUrIk, NearestSolutionIsTheSeedBranch) {
  const RobotModel robot = loadUr();
  Rng rng(14);
  int checked = 0;
  for (int i = 0; i < 1000; ++i) {
    const VectorX q = robot.randomConfiguration(rng);
    VectorX noise(6);
    for (int j = 0; j < 6; ++j) noise(j) = rng.uniform(-0.01, 0.01);
    const VectorX seed = q + noise;
    const Isometry3 target = robot.cameraPose(q);
    const std::vector<VectorX> all = robot.inverseKinematicsAll(target, seed, rng);
    const std::optional<VectorX> best = robot.inverseKinematics(target, seed, rng);
    ASSERT_TRUE(best);
    ASSERT_FALSE(all.empty());
    EXPECT_EQ(*best, all.front());  // bit for bit
    for (const VectorX& s : all) EXPECT_LE((*best - seed).norm(), (s - seed).norm());
    // Near a singularity another branch can lie within the noise of q; elsewhere q must win.
    double other = std::numeric_limits<double>::infinity();
    for (const VectorX& s : all) {
      if ((s - q).norm() > 1e-6) other = std::min(other, (s - q).norm());
    }
    if (other < 4 * noise.norm()) continue;
    ++checked;
    ASSERT_LT((*best - q).norm(), 1e-6) << q.transpose();
  }
  EXPECT_GT(checked, 950);
}

TEST(RobotUrIk, SmoothCameraPathGivesSmoothJoints) {
  // The reason for this solver: the camera moving a little must not flip a branch (the base
  // joint turning 170 degrees between two nearby views, as seen with first-found KDL solutions).
  const RobotModel robot = loadUr();
  Rng rng(15);
  VectorX q = (VectorX(6) << 0.4, -1.3, 1.5, -1.8, -1.4, 0.3).finished();
  const VectorX dq = (VectorX(6) << 0.012, -0.006, 0.009, 0.004, 0.01, -0.015).finished();
  VectorX current = q;
  for (int step = 0; step < 100; ++step) {
    q += dq;
    const std::optional<VectorX> sol = robot.inverseKinematics(robot.cameraPose(q), current, rng);
    ASSERT_TRUE(sol);
    EXPECT_LT((*sol - current).cwiseAbs().maxCoeff(), 0.02) << "step " << step;
    current = *sol;
  }
}

TEST(RobotUrIk, WidelyLimitedJointsTakeTheEquivalentNearestTheSeed) {
  const RobotModel robot = loadUr();
  Rng rng(16);
  const VectorX q = (VectorX(6) << -0.5, -1.0, 1.2, -0.7, 1.1, 0.4).finished();
  // Seed one turn away on joints 1 and 6: the answer follows the seed, not the principal value.
  VectorX seed = q;
  seed(0) += 2 * M_PI - 0.01;
  seed(5) -= 2 * M_PI - 0.02;
  const std::optional<VectorX> sol = robot.inverseKinematics(robot.cameraPose(q), seed, rng);
  ASSERT_TRUE(sol);
  EXPECT_NEAR((*sol)(0), q(0) + 2 * M_PI, 1e-9);
  EXPECT_NEAR((*sol)(5), q(5) - 2 * M_PI, 1e-9);
  EXPECT_LT((sol->segment(1, 4) - q.segment(1, 4)).norm(), 1e-9);
  // Seed beyond the upper limit: the nearest equivalent that is still inside the limits.
  seed = q;
  seed(0) = 9.0;
  const std::optional<VectorX> clamped = robot.inverseKinematics(robot.cameraPose(q), seed, rng);
  ASSERT_TRUE(clamped);
  EXPECT_NEAR((*clamped)(0), q(0) + 2 * M_PI, 1e-9);
  EXPECT_TRUE(robot.withinLimits(*clamped));
}

TEST(RobotUrIk, SingularPosesGiveVerifiedFiniteSolutions) {
  const RobotModel robot = loadUr();
  Rng rng(17);
  const std::vector<VectorX> singular = {
      // wrist: q5 = 0, axis 6 parallel to axes 2-4 (q6 is free, taken from the seed)
      (VectorX(6) << 0.3, -1.1, 1.3, -0.6, 0.0, 0.9).finished(),
      (VectorX(6) << -2.0, -2.0, -1.0, 0.5, M_PI, -0.4).finished(),
      // shoulder: upper arm and forearm vertical, wrist-2 centre exactly d4 from the base axis
      (VectorX(6) << 0.3, -M_PI / 2, 0.0, M_PI / 2, 0.7, 0.2).finished(),
      // elbow: fully stretched
      (VectorX(6) << 1.0, -0.4, 0.0, -1.2, 0.8, 0.1).finished(),
      // all three at once
      (VectorX(6) << 0.0, -M_PI / 2, 0.0, M_PI / 2, 0.0, 0.0).finished(),
  };
  for (const VectorX& q : singular) {
    const Isometry3 target = robot.cameraPose(q);
    const std::vector<VectorX> sols = robot.inverseKinematicsAll(target, q, rng);
    ASSERT_FALSE(sols.empty()) << q.transpose();
    for (const VectorX& s : sols) ASSERT_TRUE(s.allFinite()) << s.transpose();
    expectValidSolutionSet(robot, sols, target, q);
    EXPECT_LT((sols.front() - q).norm(), 1e-6) << q.transpose() << "\n" << sols.front().transpose();
    // A seed off the free joint: still a verified solution, still finite.
    const VectorX seed = q + VectorX::Constant(6, 0.3);
    const std::optional<VectorX> sol = robot.inverseKinematics(target, seed, rng);
    ASSERT_TRUE(sol);
    EXPECT_LT(positionError(robot.cameraPose(*sol), target), 1e-6);
    EXPECT_LT(rotationError(robot.cameraPose(*sol), target), 1e-6);
  }
}

TEST(RobotUrIk, UnreachablePosesReturnEmpty) {
  const RobotModel robot = loadUr();
  Rng rng(18);
  Isometry3 far = Isometry3::Identity();
  far.translation() = Vec3(3.0, 0.0, 0.5);
  EXPECT_TRUE(robot.inverseKinematicsAll(far, VectorX::Zero(6), rng).empty());
  EXPECT_FALSE(robot.inverseKinematics(far, VectorX::Zero(6), rng));
  // Inside the reach bound but the wrist-2 centre would be 0.14 m from the base axis (< d4).
  Isometry3 inner = Isometry3::Identity();
  inner.linear().col(0) = Vec3(0, -1, 0);
  inner.linear().col(1) = Vec3(0, 0, -1);
  inner.linear().col(2) = Vec3(1, 0, 0);
  inner.translation() = Vec3(0.05, 0.0, 0.9);
  EXPECT_TRUE(robot.inverseKinematicsAll(inner, VectorX::Zero(6), rng).empty());
  EXPECT_FALSE(robot.inverseKinematics(inner, VectorX::Zero(6), rng));
  // Beyond the elbow's full stretch, inside the bound.
  Isometry3 edge = Isometry3::Identity();
  edge.translation() = Vec3(1.5, 0.0, 0.2);
  EXPECT_TRUE(robot.inverseKinematicsAll(edge, VectorX::Zero(6), rng).empty());
}

TEST(RobotUrIk, RespectsNarrowJointLimits) {
  // Shoulder pan limited to [-0.3, 0.3]: only branches with q1 inside survive.
  TempDir dir;
  std::ifstream in(kUrdf);
  std::string urdf(std::istreambuf_iterator<char>(in), {});
  const std::string from = "<limit lower=\"-6.283185307179586\" upper=\"6.283185307179586\" effort=\"330\"";
  const std::size_t pos = urdf.find(from);
  ASSERT_NE(pos, std::string::npos);
  urdf.replace(pos, from.size(), "<limit lower=\"-0.3\" upper=\"0.3\" effort=\"330\"");
  dir.write("arm.urdf", urdf);
  const std::string yaml = "urdf: arm.urdf\ncamera_mount: {position: [0, 0, 0.07], rpy_deg: [0, 0, 0]}\n";
  const RobotModel narrow(loadRobotConfig(dir.write("narrow.yaml", yaml + kGoodKinematics)), Isometry3::Identity());
  ASSERT_EQ(narrow.ikSolver(), IkSolver::Ur);
  const RobotModel full = loadUr();
  Rng rng(19);
  VectorX q = (VectorX(6) << 1.5, -1.2, 1.4, -1.0, -1.5, 0.2).finished();
  EXPECT_TRUE(narrow.inverseKinematicsAll(full.cameraPose(q), VectorX::Zero(6), rng).empty());
  q(0) = 0.2;
  const std::vector<VectorX> sols = narrow.inverseKinematicsAll(full.cameraPose(q), VectorX::Zero(6), rng);
  ASSERT_FALSE(sols.empty());
  EXPECT_LT(sols.size(), 8u);
  EXPECT_TRUE(containsModulo2Pi(sols, q, 1e-6));
  for (const VectorX& s : sols) EXPECT_LE(std::abs(s(0)), 0.3);
}

TEST(RobotUrIk, BadKinematicsSectionIsAnInputError) {
  TempDir dir;
  auto model = [&](const std::string& name, const std::string& yaml) {
    const std::string file = dir.write(name, "urdf: arm.urdf\n" + yaml);
    return [file] { RobotModel(loadRobotConfig(file), Isometry3::Identity()); };
  };
  // Values that load but do not describe the URDF: caught by the FK comparison at construction.
  std::string wrong_d1 = kGoodKinematics;
  wrong_d1.replace(wrong_d1.find("d1: 0.1807"), 10, "d1: 0.1800");
  expectInputError(model("d1.yaml", wrong_d1), {"d1.yaml", "kinematics.dh", "arm.urdf"});
  std::string wrong_sign = kGoodKinematics;
  wrong_sign.replace(wrong_sign.find("a2: -0.6127"), 11, "a2: 0.6127");
  expectInputError(model("sign.yaml", wrong_sign), {"sign.yaml", "kinematics.dh"});
  std::string no_base_yaw = kGoodKinematics;
  no_base_yaw.replace(no_base_yaw.find("[0, 0, 180]"), 11, "[0, 0, 0]");
  expectInputError(model("yaw.yaml", no_base_yaw), {"yaw.yaml", "kinematics.dh"});
  expectInputError(model("short.yaml", "tip_link: forearm_link\n" + kGoodKinematics),
                   {"short.yaml", "kinematics.ik", "3 movable joints"});

  // Malformed sections: caught by the loader.
  auto load = [&](const std::string& name, const std::string& yaml) {
    const std::string file = dir.write(name, "urdf: arm.urdf\n" + yaml);
    return [file] { loadRobotConfig(file); };
  };
  expectInputError(load("solver.yaml", "kinematics: {ik: ikfast}\n"), {"solver.yaml", "kinematics.ik", "ikfast"});
  expectInputError(load("key.yaml", kGoodKinematics + "  solver: ur\n"), {"key.yaml", "solver"});
  std::string extra = kGoodKinematics;
  extra.replace(extra.find("d6: 0.11655"), 11, "d6: 0.11655, d7: 0.1");
  expectInputError(load("extra.yaml", extra), {"extra.yaml", "d7"});
  std::string missing = kGoodKinematics;
  missing.replace(missing.find(", d5: 0.11985"), 13, "");
  expectInputError(load("missing.yaml", missing), {"missing.yaml", "kinematics.dh.d5"});
  std::string zero = kGoodKinematics;
  zero.replace(zero.find("a3: -0.57155"), 12, "a3: 0");
  expectInputError(load("zero.yaml", zero), {"zero.yaml", "kinematics.dh.a3"});
  expectInputError(load("nodh.yaml", "kinematics: {ik: ur}\n"), {"nodh.yaml", "kinematics.dh"});
  expectInputError(load("kdl.yaml", "kinematics: {ik: kdl, dh: {d1: 0.1807}}\n"), {"kdl.yaml", "kinematics.dh", "ik: ur"});
  expectInputError(load("frame.yaml", kGoodKinematics + "  dh6_to_tip: {position: [0, 0, 0]}\n"),
                   {"frame.yaml", "kinematics.dh6_to_tip.rpy_deg"});
  // The good section loads and constructs.
  EXPECT_NO_THROW(model("good.yaml", kGoodKinematics)());
}

TEST(RobotUrIk, KdlSolutionsAreAmongTheAnalyticOnes) {
  const RobotModel ur = loadUr();
  const RobotModel kdl = loadKdl();
  Rng gen(20);
  IkOptions opt;
  opt.max_restarts = 10;
  for (int i = 0; i < 30; ++i) {
    const VectorX q = ur.randomConfiguration(gen);
    const VectorX seed = ur.randomConfiguration(gen);
    const Isometry3 target = ur.cameraPose(q);
    Rng rng(200 + i);
    const std::vector<VectorX> numeric = kdl.inverseKinematicsAll(target, seed, rng, opt);
    const std::vector<VectorX> analytic = ur.inverseKinematicsAll(target, seed, rng, opt);
    ASSERT_FALSE(numeric.empty());
    expectValidSolutionSet(kdl, numeric, target, seed);
    // Both are wrapped towards the same seed, so the same branch gives the same numbers — up to
    // the LMA's joint-space accuracy, which near a singularity is ~1e-5 rad for a 1e-7 m pose error.
    for (const VectorX& s : numeric) {
      EXPECT_TRUE(std::any_of(analytic.begin(), analytic.end(),
                              [&](const VectorX& a) { return (a - s).cwiseAbs().maxCoeff() < 1e-3; }))
          << s.transpose();
    }
    // The analytic nearest is never farther than anything the restarts found.
    EXPECT_LE((analytic.front() - seed).norm(), (numeric.front() - seed).norm() + 1e-3);
  }
}

TEST(RobotUrIk, KdlNearestIsTheFrontOfAllWhenEveryRestartRuns) {
  const RobotModel kdl = loadKdl();
  Rng gen(21);
  IkOptions opt;
  opt.max_restarts = 8;
  opt.solutions_to_compare = 1000;  // never stop early: same work as inverseKinematicsAll
  for (int i = 0; i < 10; ++i) {
    const Isometry3 target = kdl.cameraPose(kdl.randomConfiguration(gen));
    const VectorX seed = kdl.randomConfiguration(gen);
    Rng a(300 + i), b(300 + i);
    const std::vector<VectorX> all = kdl.inverseKinematicsAll(target, seed, a, opt);
    const std::optional<VectorX> best = kdl.inverseKinematics(target, seed, b, opt);
    ASSERT_EQ(best.has_value(), !all.empty());
    if (best) {
      EXPECT_EQ(*best, all.front());
    }
  }
}

TEST(RobotUrIk, ParallelAllMatchesSerialOnBothSolvers) {
  for (const RobotModel& robot : {loadUr(), loadKdl()}) {
    Rng gen(22);
    const int n = 64;
    std::vector<Isometry3> targets;
    for (int i = 0; i < n; ++i) targets.push_back(robot.cameraPose(robot.randomConfiguration(gen)));
    const Rng base(23);
    IkOptions opt;
    opt.max_restarts = 4;
    auto solve = [&](std::size_t i) {
      Rng rng = base.fork(i);
      return robot.inverseKinematicsAll(targets[i], VectorX::Zero(6), rng, opt);
    };
    std::vector<std::vector<VectorX>> serial(n), parallel(n);
    for (int i = 0; i < n; ++i) serial[static_cast<std::size_t>(i)] = solve(static_cast<std::size_t>(i));
    parallelFor(n, 4, [&](std::size_t i) { parallel[i] = solve(i); });
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(serial[static_cast<std::size_t>(i)], parallel[static_cast<std::size_t>(i)]) << i;
    }
  }
}

TEST(RobotUrIk, FollowsAMountChangeAndAPlacedBase) {
  Isometry3 T_W_B = Isometry3::Identity();
  T_W_B.linear() = Eigen::AngleAxisd(0.8, Vec3(0.1, -0.2, 1).normalized()).toRotationMatrix();
  T_W_B.translation() = Vec3(0.4, -1.0, 0.3);
  RobotModel robot(loadRobotConfig(kRobotYaml), T_W_B);
  Isometry3 T_F_C = Isometry3::Identity();
  T_F_C.linear() = Eigen::AngleAxisd(0.3, Vec3::UnitX()).toRotationMatrix();
  T_F_C.translation() = Vec3(0.02, -0.01, 0.1);
  robot.setT_F_C(T_F_C);  // hand-eye calibration result arriving at run time
  Rng rng(24);
  for (int i = 0; i < 200; ++i) {
    const VectorX q = robot.randomConfiguration(rng);
    const Isometry3 target = robot.cameraPose(q);
    const std::vector<VectorX> sols = robot.inverseKinematicsAll(target, q, rng);
    ASSERT_FALSE(sols.empty());
    EXPECT_LT((sols.front() - q).norm(), 1e-6);
    expectValidSolutionSet(robot, sols, target, q);
  }
}

TEST(RobotUrIk, DescriptionWithoutKinematicsSectionUsesKdl) {
  TempDir dir;
  const RobotConfig cfg = loadRobotConfig(dir.write("plain.yaml", "urdf: arm.urdf\n"));
  EXPECT_EQ(cfg.kinematics.ik, IkSolver::Kdl);
  EXPECT_EQ(loadRobotConfig(dir.write("kdl.yaml", "urdf: arm.urdf\nkinematics: {ik: kdl}\n")).kinematics.ik,
            IkSolver::Kdl);
  EXPECT_EQ(RobotModel(cfg, Isometry3::Identity()).ikSolver(), IkSolver::Kdl);
}
