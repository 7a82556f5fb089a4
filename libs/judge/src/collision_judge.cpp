#include "nbv/judge/collision_judge.hpp"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "nbv/core/error.hpp"

namespace nbv::judge {

namespace {

struct Mesh {
  std::string name;
  std::shared_ptr<fcl::BVHModel<fcl::OBBRSS<double>>> model;
  Vec3 min, max;  ///< world AABB
};

struct Shape {
  int link = 0;
  Isometry3 T_L_S = Isometry3::Identity();
  std::shared_ptr<fcl::CollisionGeometry<double>> geometry;
  Vec3 local_centre = Vec3::Zero();  ///< centre of the padded shape's local AABB (in the shape frame)
  Vec3 local_half = Vec3::Zero();    ///< its half extents
};

/// A URDF collision mesh of the robot as a BVH in its link frame, with its local AABB.
Shape meshShape(const robot::CollisionMesh& m, int link) {
  Shape s;
  s.link = link;
  auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSS<double>>>();
  std::vector<fcl::Vector3<double>> vertices(m.vertices_L.begin(), m.vertices_L.end());
  std::vector<fcl::Triangle> triangles;
  for (const auto& t : m.triangles)
    triangles.emplace_back(static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]), static_cast<std::size_t>(t[2]));
  bvh->beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
  bvh->addSubModel(vertices, triangles);
  bvh->endModel();
  bvh->computeLocalAABB();
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Vec3& v : m.vertices_L) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  s.local_centre = 0.5 * (lo + hi);
  s.local_half = 0.5 * (hi - lo);
  s.geometry = bvh;
  return s;
}

}  // namespace

struct CollisionJudge::Impl {
  const robot::RobotModel* robot = nullptr;
  std::vector<Mesh> meshes;
  std::vector<Shape> shapes;  ///< moving links only

  std::optional<std::pair<std::string, std::string>> first(const VectorX& q) const {
    if (q.size() != robot->dof())
      throw std::invalid_argument("CollisionJudge: joint vector has " + std::to_string(q.size()) +
                                  " entries, the robot has " + std::to_string(robot->dof()) + " joints");
    const std::vector<Isometry3> poses = robot->linkPoses(q);
    fcl::CollisionRequest<double> request;
    for (const Shape& s : shapes) {
      const Isometry3 T_W_S = poses[static_cast<std::size_t>(s.link)] * s.T_L_S;
      // World AABB of the shape's local box, for a cheap per-mesh rejection.
      const Vec3 e = T_W_S.linear().cwiseAbs() * s.local_half;
      const Vec3 c = T_W_S * s.local_centre;
      for (const Mesh& m : meshes) {
        if (((c + e).array() < m.min.array()).any() || ((c - e).array() > m.max.array()).any()) continue;
        fcl::CollisionResult<double> result;
        fcl::collide(m.model.get(), fcl::Transform3<double>::Identity(), s.geometry.get(), T_W_S, request, result);
        if (result.isCollision()) return std::make_pair(robot->linkNames()[static_cast<std::size_t>(s.link)], m.name);
      }
    }
    return std::nullopt;
  }
};

CollisionJudge::CollisionJudge(const scene::Scene& scene, const robot::RobotModel& robot, double padding_m)
    : impl_(std::make_unique<Impl>()) {
  if (!(padding_m >= 0) || !std::isfinite(padding_m))
    throw InputError("", "judge padding_m", "must be finite and >= 0, got " + std::to_string(padding_m));
  Impl& m = *impl_;
  m.robot = &robot;

  for (const scene::TriangleMesh& tm : scene.meshes) {
    if (tm.triangles.empty()) continue;
    Mesh mesh;
    mesh.name = tm.name;
    mesh.model = std::make_shared<fcl::BVHModel<fcl::OBBRSS<double>>>();
    std::vector<fcl::Vector3<double>> vertices;
    vertices.reserve(tm.vertices_W.size());
    mesh.min = Vec3::Constant(std::numeric_limits<double>::infinity());
    mesh.max = -mesh.min;
    for (const Vec3f& v : tm.vertices_W) {
      vertices.push_back(v.cast<double>());
      mesh.min = mesh.min.cwiseMin(v.cast<double>());
      mesh.max = mesh.max.cwiseMax(v.cast<double>());
    }
    std::vector<fcl::Triangle> triangles;
    triangles.reserve(tm.triangles.size());
    for (const Eigen::Vector3i& t : tm.triangles) {
      for (int k = 0; k < 3; ++k)
        if (t[k] < 0 || static_cast<std::size_t>(t[k]) >= tm.vertices_W.size())
          throw InputError(scene.file, tm.name, "triangle index " + std::to_string(t[k]) + " out of range");
      triangles.emplace_back(static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]),
                             static_cast<std::size_t>(t[2]));
    }
    mesh.model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
    mesh.model->addSubModel(vertices, triangles);
    mesh.model->endModel();
    mesh.model->computeLocalAABB();
    m.meshes.push_back(std::move(mesh));
  }

  // Static shapes are skipped and shapes padded by the robot's rules, as in the planner's checker.
  // A URDF mesh is judged as itself, unless a padding is asked for: a mesh cannot be grown
  // exactly, so then its padded capsule cover (a superset) stands in for it.
  const std::vector<robot::CollisionShape>& shapes = robot.collisionShapes();
  std::vector<bool> mesh_added(robot.collisionMeshes().size(), false);
  for (int k : robot.movingShapes()) {
    const robot::CollisionShape cs = shapes[static_cast<std::size_t>(k)].padded(padding_m);
    if (cs.mesh >= 0 && padding_m == 0) {
      if (!mesh_added[static_cast<std::size_t>(cs.mesh)])
        m.shapes.push_back(meshShape(robot.collisionMeshes()[static_cast<std::size_t>(cs.mesh)],
                                     robot.shapeLinks()[static_cast<std::size_t>(k)]));
      mesh_added[static_cast<std::size_t>(cs.mesh)] = true;
      continue;
    }
    Shape s;
    s.link = robot.shapeLinks()[static_cast<std::size_t>(k)];
    s.T_L_S = cs.T_L_S;
    switch (cs.type) {
      case robot::CollisionShape::Type::Sphere:
        s.geometry = std::make_shared<fcl::Sphere<double>>(cs.radius_m);
        s.local_half = Vec3::Constant(cs.radius_m);
        break;
      case robot::CollisionShape::Type::Capsule:
        s.geometry = std::make_shared<fcl::Capsule<double>>(cs.radius_m, cs.length_m);
        s.local_half = Vec3(cs.radius_m, cs.radius_m, 0.5 * cs.length_m + cs.radius_m);
        break;
      case robot::CollisionShape::Type::Box:
        s.geometry = std::make_shared<fcl::Box<double>>(cs.size_m.x(), cs.size_m.y(), cs.size_m.z());
        s.local_half = 0.5 * cs.size_m;
        break;
    }
    s.geometry->computeLocalAABB();
    m.shapes.push_back(std::move(s));
  }
  // Distal links first: they are the ones that reach into the scene.
  std::reverse(m.shapes.begin(), m.shapes.end());
}

CollisionJudge::~CollisionJudge() = default;
CollisionJudge::CollisionJudge(CollisionJudge&&) noexcept = default;
CollisionJudge& CollisionJudge::operator=(CollisionJudge&&) noexcept = default;

bool CollisionJudge::collides(const VectorX& q) const { return impl_->first(q).has_value(); }

std::optional<std::string> CollisionJudge::collidingLink(const VectorX& q) const {
  if (auto c = impl_->first(q)) return c->first;
  return std::nullopt;
}

std::optional<std::pair<std::string, std::string>> CollisionJudge::firstContact(const VectorX& q) const {
  return impl_->first(q);
}

}  // namespace nbv::judge
