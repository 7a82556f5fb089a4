#pragma once
// The ground-truth world of the simulator: triangle meshes, the exploration volume, and where the
// robot stands. Only the simulator and the judges (coverage oracle, collision judge) read a Scene;
// the exploration loop never does (see DESIGN.md).

#include <string>
#include <vector>

#include "nbv/core/types.hpp"

namespace nbv::scene {

/// Triangles in the world frame (the scene file's poses and scales already applied).
struct TriangleMesh {
  std::string name;                       ///< "meshes[2]" or the object's name from the file
  std::vector<Vec3f> vertices_W;
  std::vector<Eigen::Vector3i> triangles; ///< indices into vertices_W, counter-clockwise
};

/// Where the arm stands and how it starts.
struct RobotPlacement {
  std::string robot_file;           ///< robot description YAML (robots/ur10e.yaml by default), absolute
  Isometry3 T_W_B = Isometry3::Identity();  ///< robot base in world
  std::vector<double> start_joints; ///< radians, one per joint of the arm
};

/// A loaded scene file.
struct Scene {
  std::string name;   ///< built-in name or file stem
  std::string file;   ///< absolute path of the YAML it was read from
  std::vector<TriangleMesh> meshes;
  Aabb exploration_volume;
  RobotPlacement robot;

  std::size_t triangleCount() const;
};

/// Loads a scene by built-in name (scenes/<name>.yaml under dataDir()) or by file path.
/// Throws InputError naming the file, the field and the bad value.
Scene loadScene(const std::string& name_or_file);

/// Throws InputError naming the scene file and `robot.start_joints` when the start configuration
/// does not have `dof` angles (the scene cannot know the arm's joint count by itself).
void checkStartJoints(const Scene& scene, int dof);

/// Names of the built-in scenes (the YAML files under scenes/), sorted.
std::vector<std::string> builtinSceneNames();

/// The scene the CLI uses when none is given.
inline constexpr const char* kDefaultScene = "shelf_cabinet";

}  // namespace nbv::scene
