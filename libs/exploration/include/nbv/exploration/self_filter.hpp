#pragma once
// The self-filter of the sense stage: a camera on the arm sees the arm (looking down past the
// forearm, or near the base), and a link mapped as an occupied voxel would block the arm's own
// plans. Before each captured cloud is integrated, the loop drops every point that lies inside the
// robot's collision shapes, padded, at the joint state of the frame (what robot_self_filter does
// for ROS users). Every front end gets it through Explorer (sensor.self_filter).

#include <cstddef>
#include <vector>

#include "nbv/core/point_cloud.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/robot/shape_geometry.hpp"

namespace nbv::exploration {

class SelfFilter {
 public:
  /// Pads every shape of robot.collisionShapes() (the static base too) by padding_m once
  /// (CollisionShape::padded, the planner's padding rule).
  SelfFilter(const robot::RobotModel& robot, double padding_m);
  /// Removes from cloud.points_W every point inside (or on) a padded shape placed at joints q,
  /// keeping the others in order; no_return_W is left alone (a ray with no return met no link).
  /// Returns the number of points removed.
  std::size_t apply(PointCloud& cloud, const VectorX& q) const;
  /// The padded shapes placed at q (tests).
  std::vector<robot::geom::WorldShape> placed(const VectorX& q) const;

 private:
  const robot::RobotModel& robot_;
  std::vector<robot::CollisionShape> padded_;
};

}  // namespace nbv::exploration
