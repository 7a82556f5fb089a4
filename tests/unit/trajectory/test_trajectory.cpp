// nbv::trajectory: the timed path stays within every joint's velocity and acceleration limit on
// the controller's own (quintic) interpolation, starts and ends at rest, passes every waypoint,
// and stops only where the path turns.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "nbv/core/error.hpp"
#include "nbv/trajectory/time_parameterisation.hpp"

using namespace nbv;
using namespace nbv::trajectory;

namespace {

VectorX vec(std::initializer_list<double> v) {
  VectorX out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out(i++) = x;
  return out;
}

/// A planner-like path: random vertices, each straight segment interpolated at `step` rad.
std::vector<VectorX> densePath(std::mt19937& gen, int dof, int vertices, double step) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<VectorX> vs;
  for (int i = 0; i < vertices; ++i) {
    VectorX q(dof);
    for (int j = 0; j < dof; ++j) q(j) = u(gen);
    vs.push_back(q);
  }
  std::vector<VectorX> path{vs.front()};
  for (std::size_t i = 1; i < vs.size(); ++i) {
    const int n = std::max(1, static_cast<int>(std::ceil((vs[i] - vs[i - 1]).cwiseAbs().maxCoeff() / step)));
    for (int k = 1; k <= n; ++k) path.push_back(vs[i - 1] + (vs[i] - vs[i - 1]) * (double(k) / n));
  }
  return path;
}

JointLimits randomLimits(std::mt19937& gen, int dof) {
  std::uniform_real_distribution<double> v(0.3, 3.0), a(0.5, 10.0);
  JointLimits l{VectorX(dof), VectorX(dof)};
  for (int j = 0; j < dof; ++j) l.max_velocity(j) = v(gen), l.max_acceleration(j) = a(gen);
  return l;
}

/// The largest |velocity| / limit and |acceleration| / limit over the quintic interpolation,
/// sampled every dt.
std::pair<double, double> peakRatios(const Trajectory& traj, const JointLimits& l, double dt) {
  double rv = 0, ra = 0;
  for (double t = 0; t <= traj.duration() + dt; t += dt) {
    const TrajectoryPoint s = sampleQuintic(traj, t);
    rv = std::max(rv, s.qd.cwiseAbs().cwiseQuotient(l.max_velocity).maxCoeff());
    ra = std::max(ra, s.qdd.cwiseAbs().cwiseQuotient(l.max_acceleration).maxCoeff());
  }
  for (const TrajectoryPoint& p : traj.points) {
    rv = std::max(rv, p.qd.cwiseAbs().cwiseQuotient(l.max_velocity).maxCoeff());
    ra = std::max(ra, p.qdd.cwiseAbs().cwiseQuotient(l.max_acceleration).maxCoeff());
  }
  return {rv, ra};
}

}  // namespace

TEST(Parameterise, NoJointExceedsItsLimitsOnTheControllersInterpolation) {
  std::mt19937 gen(25);
  for (int trial = 0; trial < 20; ++trial) {
    const auto path = densePath(gen, 6, 2 + trial % 5, 0.05);
    const JointLimits l = randomLimits(gen, 6);
    const Trajectory traj = parameterise(path, l);
    const auto [rv, ra] = peakRatios(traj, l, 1e-3);
    EXPECT_LE(rv, 1 + 1e-6) << "trial " << trial;
    EXPECT_LE(ra, 1 + 1e-6) << "trial " << trial;
    // Time-optimal within the profile family: the slowest joint is saturated somewhere.
    EXPECT_GT(std::max(rv, ra), 0.99) << "trial " << trial;
  }
}

TEST(Parameterise, StartsAndEndsAtRestWithStrictlyIncreasingTimes) {
  std::mt19937 gen(7);
  const auto path = densePath(gen, 6, 4, 0.05);
  const Trajectory traj = parameterise(path, randomLimits(gen, 6));
  ASSERT_GE(traj.points.size(), 3u);
  EXPECT_EQ(traj.points.front().t, 0.0);
  for (const TrajectoryPoint* p : {&traj.points.front(), &traj.points.back()}) {
    EXPECT_EQ(p->qd.cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(p->qdd.cwiseAbs().maxCoeff(), 0.0);
  }
  EXPECT_EQ(traj.points.back().q, path.back());
  for (std::size_t i = 1; i < traj.points.size(); ++i) EXPECT_GT(traj.points[i].t, traj.points[i - 1].t) << i;
  for (std::size_t i = 1; i < traj.points.size(); ++i)
    EXPECT_LE(traj.points[i].t - traj.points[i - 1].t, 0.1 + 1e-12) << "max_point_spacing_s";
}

TEST(Parameterise, PassesThroughEveryWaypointInOrder) {
  std::mt19937 gen(11);
  auto path = densePath(gen, 6, 5, 0.03);
  path.insert(path.begin() + 10, path[10]);  // a repeated waypoint is passed at the same time
  const Trajectory traj = parameterise(path, randomLimits(gen, 6));
  ASSERT_EQ(traj.waypoint_point.size(), path.size());
  for (std::size_t i = 0; i < path.size(); ++i) {
    const TrajectoryPoint& p = traj.points[traj.waypoint_point[i]];
    EXPECT_LT((p.q - path[i]).cwiseAbs().maxCoeff(), 1e-9) << "waypoint " << i;
    if (i > 0) {
      EXPECT_GE(traj.waypoint_point[i], traj.waypoint_point[i - 1]);
    }
  }
  EXPECT_EQ(traj.waypoint_point[10], traj.waypoint_point[11]);
  EXPECT_EQ(traj.waypoint_point.back(), traj.points.size() - 1);
}

TEST(Parameterise, StopsAtCornersOnlyAndTheQuinticIsTheMotionItself) {
  // Two straight segments, each interpolated densely, at a right angle.
  std::vector<VectorX> path;
  for (int k = 0; k <= 10; ++k) path.push_back(vec({0.1 * k, 0.0}));
  for (int k = 1; k <= 10; ++k) path.push_back(vec({1.0, 0.1 * k}));
  const JointLimits l{vec({1.0, 1.0}), vec({2.0, 2.0})};
  const Trajectory traj = parameterise(path, l);
  EXPECT_EQ(traj.points[traj.waypoint_point[10]].qd.norm(), 0.0) << "at rest at the corner";
  EXPECT_GT(traj.points[traj.waypoint_point[5]].qd.norm(), 0.5) << "moving through a collinear waypoint";
  // Each unit run: ramps at v = 1 would cover 1.5 v^2 / a = 0.75 < 1, so t1 = 0.75 s and a
  // cruise of 0.25 s: 1.75 s per run.
  EXPECT_NEAR(traj.duration(), 2 * 1.75, 1e-9);
  // Extra points change nothing on a quintic controller: the motion between points is a
  // polynomial of degree <= 4 that the quintic through the points reproduces.
  ParameteriseOptions sparse;
  sparse.max_point_spacing_s = 0;
  const Trajectory coarse = parameterise(path, l, sparse);
  EXPECT_LT(coarse.points.size(), traj.points.size());
  for (double t = 0; t < traj.duration(); t += 0.0137) {
    const TrajectoryPoint a = sampleQuintic(traj, t), b = sampleQuintic(coarse, t);
    EXPECT_LT((a.q - b.q).cwiseAbs().maxCoeff(), 1e-9) << t;
    EXPECT_LT((a.qdd - b.qdd).cwiseAbs().maxCoeff(), 1e-7) << t;
  }
}

TEST(Parameterise, ShortRunsNeverReachCruiseAndStayWithinTheAccelerationLimit) {
  const std::vector<VectorX> path{vec({0.0}), vec({0.01})};
  const JointLimits l{vec({1.0}), vec({1.0})};
  const Trajectory traj = parameterise(path, l);
  // Triangular: t1 = sqrt(1.5 / (a / |D|)), no cruise.
  EXPECT_NEAR(traj.duration(), 2 * std::sqrt(1.5 * 0.01), 1e-12);
  const auto [rv, ra] = peakRatios(traj, l, 1e-4);
  EXPECT_LT(rv, 1.0);
  EXPECT_NEAR(ra, 1.0, 1e-6);
}

TEST(Parameterise, InfiniteVelocityLimitIsAllowedAndOneWaypointIsAtRest) {
  const JointLimits l{vec({std::numeric_limits<double>::infinity(), 1.0}), vec({1.0, 1.0})};
  const Trajectory traj = parameterise({vec({0, 0}), vec({1, 0})}, l);
  EXPECT_NEAR(traj.duration(), 2 * std::sqrt(1.5), 1e-12);
  const Trajectory still = parameterise({vec({0, 0}), vec({0, 0})}, l);
  ASSERT_EQ(still.points.size(), 1u);
  EXPECT_EQ(still.waypoint_point, (std::vector<std::size_t>{0, 0}));
}

TEST(Parameterise, BadInputNamesWhatIsWrong) {
  const JointLimits l{vec({1.0, 1.0}), vec({1.0, 1.0})};
  auto message = [](const auto& f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no InputError");
  };
  EXPECT_NE(message([&] { parameterise({}, l); }).find("empty"), std::string::npos);
  EXPECT_NE(message([&] { parameterise({vec({0, 0}), vec({1})}, l); }).find("waypoint 1"), std::string::npos);
  EXPECT_NE(message([&] { parameterise({vec({0, NAN})}, l); }).find("not finite"), std::string::npos);
  const JointLimits no_acc{vec({1.0, 1.0}), vec({1.0, std::numeric_limits<double>::infinity()})};
  EXPECT_NE(message([&] { parameterise({vec({0, 0})}, no_acc); }).find("joint 1: acceleration limit"),
            std::string::npos);
  const JointLimits zero_v{vec({0.0, 1.0}), vec({1.0, 1.0})};
  EXPECT_NE(message([&] { parameterise({vec({0, 0})}, zero_v); }).find("joint 0: velocity limit"), std::string::npos);
}
