// KDL's IK in a process that also loads OMPL, as every front end does (planning links OMPL):
// libompl.so exports its own instantiations of Eigen::JacobiSVD<MatrixXd>, and when it is loaded
// before liborocos-kdl they interpose KDL's, and the LMA solver aborts in an Eigen assertion
// (SVDBase::matrixU). nbv::robot's link options put KDL first (libs/robot/CMakeLists.txt).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "nbv/planning/motion_planner.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/robot_meshes/robot_meshes.hpp"

namespace nbv {
namespace {

TEST(KdlBesideOmpl, RedundantArmIkSolvesInAProcessThatLoadsOmpl) {
  robot_meshes::install();
  const robot::RobotModel fr3(robot::loadRobotConfig(std::string(NBV_SOURCE_DIR) + "/robots/fr3.yaml"),
                              Isometry3::Identity());
  ASSERT_EQ(fr3.ikSolver(), robot::IkSolver::Kdl);
  // OMPL really is in this process.
  std::stringstream maps;
  maps << std::ifstream("/proc/self/maps").rdbuf();
  ASSERT_NE(maps.str().find("libompl"), std::string::npos);
  Rng rng(5);
  int solved = 0;
  for (int i = 0; i < 20; ++i) {
    const VectorX q = fr3.randomConfiguration(rng);
    const VectorX seed = 0.5 * (fr3.lowerLimits() + fr3.upperLimits());
    if (const auto s = fr3.inverseKinematics(fr3.cameraPose(q), seed, rng)) {
      ++solved;
      EXPECT_LT((fr3.cameraPose(*s).translation() - fr3.cameraPose(q).translation()).norm(), 1e-5);
    }
  }
  EXPECT_GE(solved, 18);
}

}  // namespace
}  // namespace nbv
