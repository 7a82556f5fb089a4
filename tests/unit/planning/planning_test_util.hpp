#pragma once
// Small deterministic worlds for the planning and judge tests: the UR10e model, maps built from
// synthetic clouds, and the arm's padded shapes placed in the world by the checker's own placement
// (its exact primitive tests are proven against FCL in test_geometry).

#include <memory>
#include <vector>

#include "nbv/core/data_path.hpp"
#include "nbv/core/point_cloud.hpp"
#include "nbv/core/rng.hpp"
#include "nbv/map/occupancy_map.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/scene/scene.hpp"
#include "nbv/robot/shape_geometry.hpp"

namespace nbv::test {

inline robot::RobotModel loadUr10e() {
  return robot::RobotModel(robot::loadRobotConfig(dataPath("robots/ur10e.yaml")), Isometry3::Identity());
}

inline VectorX q6(double a, double b, double c, double d, double e, double f) {
  VectorX q(6);
  q << a, b, c, d, e, f;
  return q;
}

/// The planner tests' problem on the UR10e: start and goal either side of the straight joint line's
/// midpoint kWallMid, inside the block wallMap() builds.
inline const VectorX kWallStart = q6(-1.2, -1.2, 1.3, -1.6, -1.5708, 0.0);
inline const VectorX kWallGoal = q6(1.2, -1.2, 1.3, -1.6, -1.5708, 0.0);
inline const VectorX kWallMid = q6(0.0, -1.2, 1.3, -1.6, -1.5708, 0.0);

inline map::MapConfig mapConfig(double res, const std::string& backend = "fast");
/// A solid 0.36 m block around the flange at kWallMid, in a 40 mm map of the block plus 0.4 m.
inline std::unique_ptr<map::OccupancyMap> wallMap(const robot::RobotModel& robot);

inline map::MapConfig mapConfig(double res, const std::string& backend) {
  map::MapConfig c;
  c.resolution_m = res;
  c.backend = backend;
  c.threads = 1;
  return c;
}

/// One point at every voxel centre of `box`: after integration every voxel of the box is occupied.
inline PointCloud solidBlockCloud(const Aabb& box, double res, const Vec3& origin) {
  PointCloud c;
  c.origin_W = origin;
  const map::VoxelGrid g = map::VoxelGrid::covering(box, res);
  for (std::size_t i = 0; i < g.count(); ++i) c.points_W.push_back(g.center(g.fromLinear(i)).cast<float>());
  return c;
}

inline std::unique_ptr<map::OccupancyMap> wallMap(const robot::RobotModel& robot) {
  const Vec3 p = robot.flangePose(kWallMid).translation();
  const Aabb block{p - Vec3::Constant(0.18), p + Vec3::Constant(0.18)};
  const Aabb volume{block.min - Vec3::Constant(0.4), block.max + Vec3::Constant(0.4)};
  auto map = map::makeOccupancyMap(mapConfig(0.04), volume);
  map->integrate(solidBlockCloud(block, 0.04, p + Vec3(0, 0, 0.5)));
  return map;
}

/// Area-weighted random points on a scene's triangles.
inline std::vector<Vec3f> samplePointsOnMeshes(const std::vector<scene::TriangleMesh>& meshes, std::size_t n, Rng& rng) {
  std::vector<std::pair<const scene::TriangleMesh*, int>> tris;
  std::vector<double> cum;
  double total = 0;
  for (const auto& m : meshes)
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
      const auto& f = m.triangles[t];
      const Vec3 a = m.vertices_W[f[0]].cast<double>(), b = m.vertices_W[f[1]].cast<double>(),
                 c = m.vertices_W[f[2]].cast<double>();
      total += 0.5 * (b - a).cross(c - a).norm();
      tris.emplace_back(&m, static_cast<int>(t));
      cum.push_back(total);
    }
  std::vector<Vec3f> out;
  for (std::size_t i = 0; i < n; ++i) {
    const double u = rng.uniform(0, total);
    const std::size_t k = static_cast<std::size_t>(std::lower_bound(cum.begin(), cum.end(), u) - cum.begin());
    const auto& m = *tris[std::min(k, tris.size() - 1)].first;
    const auto& f = m.triangles[static_cast<std::size_t>(tris[std::min(k, tris.size() - 1)].second)];
    double s = rng.uniform(), t = rng.uniform();
    if (s + t > 1) {
      s = 1 - s;
      t = 1 - t;
    }
    const Vec3 a = m.vertices_W[f[0]].cast<double>(), b = m.vertices_W[f[1]].cast<double>(),
               c = m.vertices_W[f[2]].cast<double>();
    out.push_back((a + s * (b - a) + t * (c - a)).cast<float>());
  }
  return out;
}

/// A closed axis-aligned box as a triangle mesh (12 triangles).
inline scene::TriangleMesh boxMesh(const std::string& name, const Vec3& center, const Vec3& size) {
  scene::TriangleMesh m;
  m.name = name;
  const Vec3 h = 0.5 * size;
  for (int i = 0; i < 8; ++i)
    m.vertices_W.push_back((center + Vec3((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z())).cast<float>());
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f) m.triangles.emplace_back(t[0], t[1], t[2]);
  return m;
}

/// The arm's shapes at q with padding, in the world (all links, static ones included), placed
/// and padded exactly as the checker does (geom::place, robot::CollisionShape::padded).
inline std::vector<robot::geom::WorldShape> placedShapes(const robot::RobotModel& robot, const VectorX& q, double pad) {
  const std::vector<Isometry3> poses = robot.linkPoses(q);
  std::vector<robot::geom::WorldShape> out;
  for (std::size_t k = 0; k < robot.collisionShapes().size(); ++k)
    out.push_back(robot::geom::place(robot.collisionShapes()[k].padded(pad),
                                        poses[static_cast<std::size_t>(robot.shapeLinks()[k])]));
  return out;
}

}  // namespace nbv::test
