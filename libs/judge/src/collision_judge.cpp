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
  Vec3 local_half = Vec3::Zero();  ///< half extents of the padded shape's local AABB
};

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
      const Vec3 c = T_W_S.translation();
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

  // Static shapes (placed geometry independent of every joint) are skipped, as in the planner's
  // checker; see the header.
  const auto& names = robot.linkNames();
  const VectorX lo = robot.lowerLimits(), hi = robot.upperLimits();
  const VectorX mid = 0.5 * (lo + hi);
  std::vector<std::vector<Isometry3>> probes{robot.linkPoses(mid)};
  for (int j = 0; j < robot.dof(); ++j) {
    VectorX q = mid;
    q[j] += std::min(1.0, 0.5 * (hi[j] - lo[j]));
    probes.push_back(robot.linkPoses(q));
  }
  auto isStatic = [&](const robot::CollisionShape& cs, std::size_t link) {
    constexpr double eps = 1e-9;
    const Isometry3 T0 = probes[0][link] * cs.T_L_S;
    for (std::size_t k = 1; k < probes.size(); ++k) {
      const Isometry3 T = probes[k][link] * cs.T_L_S;
      switch (cs.type) {
        case robot::CollisionShape::Type::Sphere:
          if ((T.translation() - T0.translation()).norm() > eps) return false;
          break;
        case robot::CollisionShape::Type::Capsule: {
          const Vec3 h(0, 0, 0.5 * cs.length_m);
          const Vec3 a = T * h, b = T * (-h), a0 = T0 * h, b0 = T0 * (-h);
          if (!(((a - a0).norm() < eps && (b - b0).norm() < eps) || ((a - b0).norm() < eps && (b - a0).norm() < eps)))
            return false;
          break;
        }
        case robot::CollisionShape::Type::Box:
          if ((T.matrix() - T0.matrix()).norm() > eps) return false;
          break;
      }
    }
    return true;
  };

  for (const robot::CollisionShape& cs : robot.collisionShapes()) {
    int link = -1;
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == cs.link) link = static_cast<int>(i);
    if (link < 0) throw std::logic_error("CollisionJudge: shape on unknown link " + cs.link);
    if (isStatic(cs, static_cast<std::size_t>(link))) continue;
    Shape s;
    s.link = link;
    s.T_L_S = cs.T_L_S;
    switch (cs.type) {
      case robot::CollisionShape::Type::Sphere:
        s.geometry = std::make_shared<fcl::Sphere<double>>(cs.radius_m + padding_m);
        s.local_half = Vec3::Constant(cs.radius_m + padding_m);
        break;
      case robot::CollisionShape::Type::Capsule:
        s.geometry = std::make_shared<fcl::Capsule<double>>(cs.radius_m + padding_m, cs.length_m);
        s.local_half = Vec3(cs.radius_m + padding_m, cs.radius_m + padding_m, 0.5 * cs.length_m + cs.radius_m + padding_m);
        break;
      case robot::CollisionShape::Type::Box: {
        const Vec3 full = cs.size_m.array() + 2 * padding_m;
        s.geometry = std::make_shared<fcl::Box<double>>(full.x(), full.y(), full.z());
        s.local_half = 0.5 * full;
        break;
      }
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
