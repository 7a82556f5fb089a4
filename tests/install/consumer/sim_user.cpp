// The simulation component: a built-in scene found through the installed data (NBV_DATA_DIR).
#include <iostream>

#include "nbv/scene/scene.hpp"

int main() {
  const nbv::scene::Scene s = nbv::scene::loadScene("shelf_cabinet");
  std::cout << "scene " << s.name << " triangles " << s.triangleCount() << "\n";
  return s.triangleCount() > 0 ? 0 : 1;
}
