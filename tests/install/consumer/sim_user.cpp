// The simulation component: a built-in scene found through the installed data (NBV_DATA_DIR), and
// the FR3, whose URDF has collision meshes, read through nbv::robot_meshes.
#include <cstdlib>
#include <iostream>

#include "nbv/robot/robot_model.hpp"
#include "nbv/robot_meshes/robot_meshes.hpp"
#include "nbv/scene/scene.hpp"

int main() {
  const nbv::scene::Scene s = nbv::scene::loadScene("shelf_cabinet");
  std::cout << "scene " << s.name << " triangles " << s.triangleCount() << "\n";
  nbv::robot_meshes::install();
  const nbv::robot::RobotModel fr3(nbv::robot::loadRobotConfig(std::getenv("NBV_FR3")), nbv::Isometry3::Identity());
  std::cout << "fr3 meshes " << fr3.collisionMeshes().size() << "\n";
  return s.triangleCount() > 0 && fr3.collisionMeshes().size() == 8 ? 0 : 1;
}
