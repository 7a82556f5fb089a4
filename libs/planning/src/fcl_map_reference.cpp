#include "fcl_map_reference.hpp"

#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <octomap/OcTree.h>

#include <sstream>
#include <stdexcept>

#include "nbv/map/occupancy_map.hpp"

namespace nbv::planning {

struct FclMapReference::Impl {
  std::shared_ptr<fcl::OcTree<double>> octree;
  std::vector<std::shared_ptr<fcl::CollisionGeometry<double>>> shapes;
};

FclMapReference::FclMapReference(const map::VoxelGrid& grid, const std::vector<std::uint8_t>& obstacle,
                                 const std::vector<robot::CollisionShape>& shapes)
    : impl_(std::make_unique<Impl>()) {
  // Occupied = obstacle voxel, absent = free, which is how FCL reads an octree; every node is at
  // the clamping maximum, far above the occupancy threshold FCL copies from the tree.
  std::stringstream bt;
  map::writeOctreeBinary(bt, grid, obstacle);
  auto tree = std::make_shared<octomap::OcTree>(grid.resolution_m);
  if (!tree->readBinary(bt)) throw std::logic_error("FclMapReference: OctoMap could not read the map's octree");
  impl_->octree = std::make_shared<fcl::OcTree<double>>(std::shared_ptr<const octomap::OcTree>(tree));
  for (const robot::CollisionShape& s : shapes) {
    switch (s.type) {
      case robot::CollisionShape::Type::Sphere:
        impl_->shapes.push_back(std::make_shared<fcl::Sphere<double>>(s.radius_m));
        break;
      case robot::CollisionShape::Type::Capsule:
        impl_->shapes.push_back(std::make_shared<fcl::Capsule<double>>(s.radius_m, s.length_m));
        break;
      case robot::CollisionShape::Type::Box:
        impl_->shapes.push_back(std::make_shared<fcl::Box<double>>(s.size_m.x(), s.size_m.y(), s.size_m.z()));
        break;
    }
    impl_->shapes.back()->computeLocalAABB();
  }
}

FclMapReference::~FclMapReference() = default;

bool FclMapReference::collides(std::size_t k, const Isometry3& T_W_S) const {
  fcl::CollisionRequest<double> request;  // one contact, no contact details: a boolean query
  fcl::CollisionResult<double> result;
  fcl::collide(impl_->octree.get(), fcl::Transform3<double>::Identity(), impl_->shapes[k].get(), T_W_S, request,
               result);
  return result.isCollision();
}

}  // namespace nbv::planning
