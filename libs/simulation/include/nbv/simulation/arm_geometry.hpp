#pragma once
// The robot's own links as the simulated camera sees them: every collision shape of the
// RobotModel (unpadded: the shapes are the arm's geometry; the padding is the planner's and the
// self-filter's margin) placed at one joint state, ray cast exactly (sphere, capsule, oriented
// box). A FrameGeometry of the DepthRenderer, so the scene's static BVH is never rebuilt.

#include <vector>

#include "nbv/robot/robot_model.hpp"
#include "nbv/robot/shape_geometry.hpp"
#include "nbv/sensor_sim/depth_renderer.hpp"

namespace nbv::simulation {

class ArmGeometry : public sensor_sim::FrameGeometry {
 public:
  /// All of robot.collisionShapes() at joints q (static ones too: the base is visible as well).
  ArmGeometry(const robot::RobotModel& robot, const VectorX& q);
  /// Shapes already placed (tests).
  explicit ArmGeometry(std::vector<robot::geom::WorldShape> shapes) : shapes_(std::move(shapes)) {}
  /// Exact first hit of each ray with the shapes. A shape that contains the ray origin is skipped
  /// (a camera cannot see the inside of the link it rides on).
  void castRays(const Vec3f& origin_W, const Vec3f* dirs_W, std::size_t n, float* t_hit,
                unsigned char* hit) const override;
  /// Distance to the first hit along unit dir from origin (outside the shape), +infinity if none.
  static double rayShape(const robot::geom::WorldShape& s, const Vec3& origin, const Vec3& dir);
  const std::vector<robot::geom::WorldShape>& shapes() const { return shapes_; }

 private:
  std::vector<robot::geom::WorldShape> shapes_;
};

}  // namespace nbv::simulation
