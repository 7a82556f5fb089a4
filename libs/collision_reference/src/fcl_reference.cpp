#include "nbv/collision_reference/fcl_reference.hpp"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision_object.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "nbv/map/occupancy_map.hpp"

namespace nbv::collision_reference {

namespace {

/// The FCL primitive of a robot shape (already padded where the caller pads), local AABB computed.
std::shared_ptr<fcl::CollisionGeometryd> makeGeometry(const robot::CollisionShape& s) {
  std::shared_ptr<fcl::CollisionGeometryd> g;
  switch (s.type) {
    case robot::CollisionShape::Type::Sphere:
      g = std::make_shared<fcl::Sphered>(s.radius_m);
      break;
    case robot::CollisionShape::Type::Capsule:
      g = std::make_shared<fcl::Capsuled>(s.radius_m, s.length_m);
      break;
    case robot::CollisionShape::Type::Box:
      g = std::make_shared<fcl::Boxd>(s.size_m.x(), s.size_m.y(), s.size_m.z());
      break;
  }
  if (!g) throw std::logic_error("unknown collision shape type");
  g->computeLocalAABB();
  return g;
}

/// The obstacle voxels as an fcl::OcTree and one FCL primitive per shape.
class FclMapReference final : public planning::MapReference {
 public:
  FclMapReference(const map::VoxelGrid& grid, const std::vector<std::uint8_t>& obstacle,
                  const std::vector<robot::CollisionShape>& shapes) {
    // Occupied = obstacle voxel, absent = free, which is how FCL reads an octree; every node is at
    // the clamping maximum, far above the occupancy threshold FCL copies from the tree.
    std::stringstream bt;
    map::writeOctreeBinary(bt, grid, obstacle);
    auto tree = std::make_shared<octomap::OcTree>(grid.resolution_m);
    if (!tree->readBinary(bt)) throw std::logic_error("FclMapReference: OctoMap could not read the map's octree");
    octree_ = std::make_shared<fcl::OcTree<double>>(std::shared_ptr<const octomap::OcTree>(tree));
    for (const robot::CollisionShape& s : shapes) shapes_.push_back(makeGeometry(s));
  }

  bool collides(std::size_t k, const Isometry3& T_W_S) const override {
    fcl::CollisionRequestd request;  // one contact, no contact details: a boolean query
    fcl::CollisionResultd result;
    fcl::collide(octree_.get(), fcl::Transform3d::Identity(), shapes_[k].get(), T_W_S, request, result);
    return result.isCollision();
  }

 private:
  std::shared_ptr<fcl::OcTree<double>> octree_;
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> shapes_;
};

}  // namespace

planning::MapReferenceFactory fclMapReference() {
  return [](const map::VoxelGrid& grid, const std::vector<std::uint8_t>& obstacle,
            const std::vector<robot::CollisionShape>& shapes) -> std::unique_ptr<planning::MapReference> {
    return std::make_unique<FclMapReference>(grid, obstacle, shapes);
  };
}

struct FclSelfCollision::Impl {
  const robot::RobotModel* robot = nullptr;
  std::vector<std::shared_ptr<const fcl::CollisionGeometryd>> geometries;  ///< immutable, per shape
};

FclSelfCollision::FclSelfCollision(const robot::RobotModel& robot) : impl_(std::make_unique<Impl>()) {
  impl_->robot = &robot;
  for (const robot::CollisionShape& s : robot.collisionShapes()) impl_->geometries.push_back(makeGeometry(s));
}

FclSelfCollision::~FclSelfCollision() = default;
FclSelfCollision::FclSelfCollision(FclSelfCollision&&) noexcept = default;
FclSelfCollision& FclSelfCollision::operator=(FclSelfCollision&&) noexcept = default;

bool FclSelfCollision::linksCollide(const std::vector<Isometry3>& link_poses_W, int a, int b) const {
  const std::vector<robot::CollisionShape>& shapes = impl_->robot->collisionShapes();
  const std::vector<int>& shape_link = impl_->robot->shapeLinks();
  const std::vector<std::shared_ptr<const fcl::CollisionGeometryd>>& g = impl_->geometries;
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (shape_link[i] != a) continue;
    const fcl::CollisionObjectd oa(std::const_pointer_cast<fcl::CollisionGeometryd>(g[i]),
                                   link_poses_W[static_cast<std::size_t>(a)] * shapes[i].T_L_S);
    for (std::size_t k = 0; k < g.size(); ++k) {
      if (shape_link[k] != b) continue;
      const fcl::CollisionObjectd ob(std::const_pointer_cast<fcl::CollisionGeometryd>(g[k]),
                                     link_poses_W[static_cast<std::size_t>(b)] * shapes[k].T_L_S);
      fcl::CollisionRequestd request;
      fcl::CollisionResultd result;
      if (fcl::collide(&oa, &ob, request, result) > 0) return true;
    }
  }
  return false;
}

bool FclSelfCollision::collides(const VectorX& q) const {
  const std::vector<Isometry3> poses = impl_->robot->linkPoses(q);
  for (const auto& [a, b] : impl_->robot->selfCollisionPairs())
    if (linksCollide(poses, a, b)) return true;
  return false;
}

}  // namespace nbv::collision_reference

namespace nbv::collision_reference {

namespace {

struct LinkGeometry {
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  Isometry3 T_L_G = Isometry3::Identity();
};

bool touch(const LinkGeometry& a, const Isometry3& T_W_A, const LinkGeometry& b, const Isometry3& T_W_B) {
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  fcl::collide(a.geometry.get(), T_W_A * a.T_L_G, b.geometry.get(), T_W_B * b.T_L_G, request, result);
  return result.isCollision();
}

}  // namespace

struct FclOriginalGeometry::Impl {
  const robot::RobotModel* robot = nullptr;
  std::vector<std::vector<LinkGeometry>> links;  ///< by robot.linkNames() index
};

FclOriginalGeometry::FclOriginalGeometry(const robot::RobotModel& robot) : impl_(std::make_unique<Impl>()) {
  impl_->robot = &robot;
  impl_->links.resize(robot.linkNames().size());
  const auto linkIndex = [&](const std::string& name) {
    const auto& names = robot.linkNames();
    return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
  };
  for (const robot::CollisionMesh& m : robot.collisionMeshes()) {
    auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
    std::vector<fcl::Vector3d> vertices(m.vertices_L.begin(), m.vertices_L.end());
    std::vector<fcl::Triangle> triangles;
    for (const auto& t : m.triangles)
      triangles.emplace_back(static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]),
                             static_cast<std::size_t>(t[2]));
    bvh->beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
    bvh->addSubModel(vertices, triangles);
    bvh->endModel();
    bvh->computeLocalAABB();
    impl_->links[linkIndex(m.link)].push_back({bvh, Isometry3::Identity()});
  }
  for (const robot::CollisionShape& s : robot.collisionShapes())
    if (s.mesh < 0) impl_->links[linkIndex(s.link)].push_back({makeGeometry(s), s.T_L_S});
}

FclOriginalGeometry::~FclOriginalGeometry() = default;
FclOriginalGeometry::FclOriginalGeometry(FclOriginalGeometry&&) noexcept = default;
FclOriginalGeometry& FclOriginalGeometry::operator=(FclOriginalGeometry&&) noexcept = default;

bool FclOriginalGeometry::linksCollide(const std::vector<Isometry3>& link_poses_W, int a, int b) const {
  for (const LinkGeometry& ga : impl_->links[static_cast<std::size_t>(a)])
    for (const LinkGeometry& gb : impl_->links[static_cast<std::size_t>(b)])
      if (touch(ga, link_poses_W[static_cast<std::size_t>(a)], gb, link_poses_W[static_cast<std::size_t>(b)]))
        return true;
  return false;
}

bool FclOriginalGeometry::selfCollides(const VectorX& q) const {
  const std::vector<Isometry3> poses = impl_->robot->linkPoses(q);
  for (const auto& [a, b] : impl_->robot->selfCollisionPairs())
    if (linksCollide(poses, a, b)) return true;
  return false;
}

bool FclOriginalGeometry::linkTouchesBox(const std::vector<Isometry3>& link_poses_W, int l, const Vec3& box_min,
                                         const Vec3& box_max) const {
  LinkGeometry box{std::make_shared<fcl::Boxd>(box_max - box_min), Isometry3::Identity()};
  box.geometry->computeLocalAABB();
  Isometry3 T_W_box = Isometry3::Identity();
  T_W_box.translation() = 0.5 * (box_min + box_max);
  for (const LinkGeometry& g : impl_->links[static_cast<std::size_t>(l)])
    if (touch(g, link_poses_W[static_cast<std::size_t>(l)], box, T_W_box)) return true;
  return false;
}

}  // namespace nbv::collision_reference
