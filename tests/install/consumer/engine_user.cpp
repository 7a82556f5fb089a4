// Uses the installed engine as a robot-side front end would: the engine config and the robot file
// from the installed data, the arm's kinematics and a timed trajectory; a mesh URDF (FR3) refused,
// since an engine-only program registers no mesh loader.
#include <iostream>

#include <cstdlib>
#include <string>

#include "nbv/core/error.hpp"
#include "nbv/core/yaml.hpp"
#include "nbv/io/engine_config.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/trajectory/time_parameterisation.hpp"

int main() {
  const std::string data = NBV_DATA;
  const nbv::exploration::ExplorationConfig cfg =
      nbv::io::readExplorationConfig(nbv::YamlReader::fromFile(data + "/configs/default.yaml"), {"noise", "oracle"});
  const nbv::robot::RobotModel robot(nbv::robot::loadRobotConfig(data + "/robots/ur10e.yaml"),
                                     nbv::Isometry3::Identity());
  const nbv::VectorX q0 = nbv::VectorX::Zero(robot.dof()), q1 = nbv::VectorX::Constant(robot.dof(), 0.5);
  const nbv::trajectory::Trajectory t =
      nbv::trajectory::parameterise({q0, q1}, {robot.velocityLimits(), robot.accelerationLimits()});
  std::cout << "resolution " << cfg.map.resolution_m << " dof " << robot.dof() << " camera z "
            << robot.cameraPose(q0).translation().z() << " move " << t.points.back().t << " s\n";
  // Without nbv::robot_meshes a URDF with collision meshes is refused, naming the mesh and the component.
  try {
    nbv::robot::RobotModel fr3(nbv::robot::loadRobotConfig(std::getenv("NBV_FR3")), nbv::Isometry3::Identity());
    std::cerr << "a mesh URDF was accepted without a mesh loader\n";
    return 1;
  } catch (const nbv::InputError& e) {
    const std::string m = e.what();
    if (m.find("link0.obj") == std::string::npos || m.find("nbv::robot_meshes") == std::string::npos) {
      std::cerr << "unclear error: " << m << "\n";
      return 1;
    }
  }
  return robot.dof() == 6 && t.points.back().t > 0 ? 0 : 1;
}
