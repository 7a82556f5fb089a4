#include "nbv/planning/collision_checker.hpp"

#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "geometry.hpp"
#include "nbv/core/error.hpp"

namespace nbv::planning {

using geom::WorldShape;

std::string CollisionInfo::describe() const {
  std::ostringstream s;
  switch (kind) {
    case Kind::Limits:
      s << "outside the joint limits";
      break;
    case Kind::Self:
      s << "self-collision " << link << " / " << other_link;
      break;
    case Kind::Mount:
      s << "link " << link << " goes below the plane the robot is mounted on";
      break;
    case Kind::Map:
      s << "link " << link << " hits the map";
      if (voxel) s << " at voxel [" << voxel->x() << ", " << voxel->y() << ", " << voxel->z() << "]";
      break;
  }
  return s.str();
}

namespace {

/// A shape in its link frame, unpadded.
struct LinkShape {
  robot::CollisionShape::Type type;
  int link = 0;
  Isometry3 T_L_S;
  double radius = 0, length = 0;
  Vec3 half = Vec3::Zero();
};

WorldShape place(const LinkShape& s, const Isometry3& T_W_L, double pad) {
  WorldShape w;
  const Isometry3 T_W_S = T_W_L * s.T_L_S;
  switch (s.type) {
    case robot::CollisionShape::Type::Sphere:
      w.type = WorldShape::Type::Sphere;
      w.a = T_W_S.translation();
      w.radius = s.radius + pad;
      break;
    case robot::CollisionShape::Type::Capsule:
      w.type = WorldShape::Type::Capsule;
      w.a = T_W_S * Vec3(0, 0, -0.5 * s.length);
      w.b = T_W_S * Vec3(0, 0, 0.5 * s.length);
      w.radius = s.radius + pad;
      break;
    case robot::CollisionShape::Type::Box:
      w.type = WorldShape::Type::Box;
      w.a = T_W_S.translation();
      w.R = T_W_S.linear();
      w.half = s.half.array() + pad;
      break;
  }
  geom::computeAabb(w);
  return w;
}

}  // namespace

struct CollisionChecker::Impl {
  const robot::RobotModel* robot = nullptr;
  CollisionConfig config;
  std::vector<LinkShape> shapes;
  std::vector<int> map_shapes;                 ///< indices into shapes, moving links only
  std::vector<std::vector<int>> link_shapes;   ///< per link index, its shapes
  std::vector<std::pair<int, int>> self_pairs;

  // Fast backend: obstacle flags of the filter grid and their 3-D prefix sums, which answer
  // "any obstacle in this voxel box?" in O(1) before any exact test.
  map::VoxelGrid grid;
  std::vector<std::uint8_t> obstacle;
  std::vector<std::uint32_t> prefix;
  std::size_t obstacle_count = 0;

  // FCL backend.
  std::shared_ptr<fcl::OcTree<double>> octree;
  std::vector<std::shared_ptr<fcl::CollisionGeometry<double>>> fcl_shapes;  ///< per map_shapes entry

  std::size_t pidx(int x, int y, int z) const {
    return static_cast<std::size_t>(x) +
           static_cast<std::size_t>(grid.dims.x() + 1) *
               (static_cast<std::size_t>(y) + static_cast<std::size_t>(grid.dims.y() + 1) * static_cast<std::size_t>(z));
  }
  /// Obstacles in the local voxel box [lo, hi] (inclusive).
  std::uint32_t boxCount(const Vec3i& lo, const Vec3i& hi) const {
    const int x0 = lo.x(), y0 = lo.y(), z0 = lo.z(), x1 = hi.x() + 1, y1 = hi.y() + 1, z1 = hi.z() + 1;
    // Inclusion-exclusion in signed arithmetic; the result is a non-negative count.
    const std::int64_t v = std::int64_t(prefix[pidx(x1, y1, z1)]) - prefix[pidx(x0, y1, z1)] -
                           prefix[pidx(x1, y0, z1)] - prefix[pidx(x1, y1, z0)] + prefix[pidx(x0, y0, z1)] +
                           prefix[pidx(x0, y1, z0)] + prefix[pidx(x1, y0, z0)] - prefix[pidx(x0, y0, z0)];
    return static_cast<std::uint32_t>(v);
  }

  void buildSnapshot(const map::OccupancyMap& map) {
    grid = map.filterGrid();
    const map::VoxelGrid& ex = map.explorationGrid();
    const std::size_t n = grid.count();
    obstacle.assign(n, 0);
    const map::VoxelState* dense = map.denseFilterStates();
    for (std::size_t i = 0; i < n; ++i) {
      const map::VoxelIndex idx = grid.fromLinear(i);
      const map::VoxelState st = dense ? dense[i] : map.state(idx);
      if (st == map::VoxelState::Occupied ||
          (st == map::VoxelState::Unknown && config.unknown_is_obstacle && ex.contains(idx))) {
        obstacle[i] = 1;
        ++obstacle_count;
      }
    }
  }

  void buildPrefix() {
    const int dx = grid.dims.x(), dy = grid.dims.y(), dz = grid.dims.z();
    prefix.assign(static_cast<std::size_t>(dx + 1) * (dy + 1) * (dz + 1), 0);
    for (int z = 0; z < dz; ++z)
      for (int y = 0; y < dy; ++y)
        for (int x = 0; x < dx; ++x) {
          const std::size_t li = static_cast<std::size_t>(x) +
                                 static_cast<std::size_t>(dx) * (static_cast<std::size_t>(y) + static_cast<std::size_t>(dy) * z);
          prefix[pidx(x + 1, y + 1, z + 1)] = obstacle[li] + prefix[pidx(x, y + 1, z + 1)] +
                                              prefix[pidx(x + 1, y, z + 1)] + prefix[pidx(x + 1, y + 1, z)] -
                                              prefix[pidx(x, y, z + 1)] - prefix[pidx(x, y + 1, z)] -
                                              prefix[pidx(x + 1, y, z)] + prefix[pidx(x, y, z)];
        }
  }

  void buildOctree() {
    // occupied = obstacle voxel; absent = free, which is how FCL reads an octree. All nodes get
    // the clamping maximum, far above the occupancy threshold FCL copies from the tree.
    auto tree = std::make_shared<octomap::OcTree>(grid.resolution_m);
    const float lo = tree->getClampingThresMaxLog();
    for (std::size_t i = 0; i < obstacle.size(); ++i) {
      if (!obstacle[i]) continue;
      const map::VoxelIndex idx = grid.fromLinear(i);
      const octomap::OcTreeKey key(static_cast<octomap::key_type>(idx.x() + 32768),
                                   static_cast<octomap::key_type>(idx.y() + 32768),
                                   static_cast<octomap::key_type>(idx.z() + 32768));
      tree->setNodeValue(key, lo, true);
    }
    tree->updateInnerOccupancy();
    tree->prune();
    octree = std::make_shared<fcl::OcTree<double>>(std::shared_ptr<const octomap::OcTree>(tree));
    const double pad = config.padding_m;
    for (int si : map_shapes) {
      const LinkShape& s = shapes[static_cast<std::size_t>(si)];
      switch (s.type) {
        case robot::CollisionShape::Type::Sphere:
          fcl_shapes.push_back(std::make_shared<fcl::Sphere<double>>(s.radius + pad));
          break;
        case robot::CollisionShape::Type::Capsule:
          fcl_shapes.push_back(std::make_shared<fcl::Capsule<double>>(s.radius + pad, s.length));
          break;
        case robot::CollisionShape::Type::Box: {
          const Vec3 full = 2.0 * (s.half.array() + pad).matrix();
          fcl_shapes.push_back(std::make_shared<fcl::Box<double>>(full.x(), full.y(), full.z()));
          break;
        }
      }
      fcl_shapes.back()->computeLocalAABB();
    }
  }

  /// Fast backend: the first obstacle voxel overlapping a placed shape.
  std::optional<map::VoxelIndex> fastHit(const WorldShape& s) const {
    const double res = grid.resolution_m;
    Vec3i lo, hi;
    for (int i = 0; i < 3; ++i) {
      // One voxel of slack each side: the exact test decides, the range only has to cover.
      lo[i] = std::max(static_cast<int>(std::floor(s.aabb_min[i] / res)) - 1 - grid.min_index[i], 0);
      hi[i] = std::min(static_cast<int>(std::floor(s.aabb_max[i] / res)) + 1 - grid.min_index[i], grid.dims[i] - 1);
      if (lo[i] > hi[i]) return std::nullopt;
    }
    if (boxCount(lo, hi) == 0) return std::nullopt;
    const double half_diag = 0.5 * std::sqrt(3.0) * res;
    const bool capsule = s.type == WorldShape::Type::Capsule;
    const Vec3 d = s.b - s.a;
    const double r_in = s.radius, r_out = s.radius + half_diag;
    const std::size_t dx = static_cast<std::size_t>(grid.dims.x()), dy = static_cast<std::size_t>(grid.dims.y());
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y) {
        const std::size_t row = dx * (static_cast<std::size_t>(y) + dy * static_cast<std::size_t>(z));
        for (int x = lo.x(); x <= hi.x(); ++x) {
          if (!obstacle[row + static_cast<std::size_t>(x)]) continue;
          const map::VoxelIndex idx = grid.min_index + map::VoxelIndex(x, y, z);
          const Vec3 bmin = idx.cast<double>() * res;
          const Vec3 bmax = (idx.array() + 1).cast<double>().matrix() * res;
          if (capsule) {
            // Bounds through the voxel centre settle most voxels without the exact test.
            const double c2 = geom::pointSegmentDistSq(0.5 * (bmin + bmax), s.a, d);
            if (c2 <= r_in * r_in) return idx;
            if (c2 > r_out * r_out) continue;
          }
          if (geom::shapeAabbOverlap(s, bmin, bmax)) return idx;
        }
      }
    return std::nullopt;
  }

  bool fclHit(std::size_t k, const WorldShape& s, const Isometry3& T_W_S) const {
    (void)s;
    fcl::CollisionRequest<double> request;  // one contact, no contact details: a boolean query
    fcl::CollisionResult<double> result;
    fcl::collide(octree.get(), fcl::Transform3<double>::Identity(), fcl_shapes[k].get(), T_W_S, request, result);
    return result.isCollision();
  }

  bool withinLimits(const VectorX& q) const {
    const VectorX& lo = robot->lowerLimits();
    const VectorX& hi = robot->upperLimits();
    for (Eigen::Index i = 0; i < q.size(); ++i)
      if (!(q[i] >= lo[i] && q[i] <= hi[i])) return false;
    return true;
  }

  void checkSize(const VectorX& q) const {
    if (q.size() != robot->dof())
      throw std::invalid_argument("CollisionChecker: joint vector has " + std::to_string(q.size()) +
                                  " entries, the robot has " + std::to_string(robot->dof()) + " joints");
  }

  /// Map part; fills info when given.
  /// Lowest point of a placed (padded) shape along the unit normal n.
  static double lowestAlong(const WorldShape& w, const Vec3& n) {
    switch (w.type) {
      case WorldShape::Type::Sphere:
        return n.dot(w.a) - w.radius;
      case WorldShape::Type::Capsule:
        return std::min(n.dot(w.a), n.dot(w.b)) - w.radius;
      case WorldShape::Type::Box:
        return n.dot(w.a) - (w.R.transpose() * n).cwiseAbs().dot(w.half);
    }
    return 0;
  }

  /// A moving shape (padded like the map test) reaching below the base frame's xy-plane.
  bool mountCollision(const std::vector<Isometry3>& poses, CollisionInfo* info) const {
    if (!config.mounting_plane) return false;
    const Vec3 n = robot->T_W_B().linear().col(2);
    const double d = n.dot(robot->T_W_B().translation());
    for (std::size_t k = map_shapes.size(); k-- > 0;) {
      const LinkShape& ls = shapes[static_cast<std::size_t>(map_shapes[k])];
      if (lowestAlong(place(ls, poses[static_cast<std::size_t>(ls.link)], config.padding_m), n) < d) {
        if (info) {
          info->kind = CollisionInfo::Kind::Mount;
          info->link = robot->linkNames()[static_cast<std::size_t>(ls.link)];
        }
        return true;
      }
    }
    return false;
  }

  bool mapCollision(const std::vector<Isometry3>& poses, CollisionInfo* info) const {
    if (obstacle_count == 0) return false;
    // Distal links first: the camera and wrist are the parts that reach into the scene.
    for (std::size_t k = map_shapes.size(); k-- > 0;) {
      const LinkShape& ls = shapes[static_cast<std::size_t>(map_shapes[k])];
      const Isometry3& T_W_L = poses[static_cast<std::size_t>(ls.link)];
      const WorldShape w = place(ls, T_W_L, config.padding_m);
      if (config.backend == "fcl") {
        if (fclHit(k, w, T_W_L * ls.T_L_S)) {
          if (info) {
            info->kind = CollisionInfo::Kind::Map;
            info->link = robot->linkNames()[static_cast<std::size_t>(ls.link)];
          }
          return true;
        }
      } else if (auto v = fastHit(w)) {
        if (info) {
          info->kind = CollisionInfo::Kind::Map;
          info->link = robot->linkNames()[static_cast<std::size_t>(ls.link)];
          info->voxel = *v;
        }
        return true;
      }
    }
    return false;
  }

  bool selfCollision(const std::vector<Isometry3>& poses, CollisionInfo* info) const {
    const double pad = config.self_padding_m;
    for (const auto& [i, j] : self_pairs) {
      for (int si : link_shapes[static_cast<std::size_t>(i)]) {
        const WorldShape a = place(shapes[static_cast<std::size_t>(si)], poses[static_cast<std::size_t>(i)], pad);
        for (int sj : link_shapes[static_cast<std::size_t>(j)]) {
          const WorldShape b = place(shapes[static_cast<std::size_t>(sj)], poses[static_cast<std::size_t>(j)], pad);
          // AABB rejection first: most pairs are far apart.
          if ((a.aabb_max.array() < b.aabb_min.array()).any() || (b.aabb_max.array() < a.aabb_min.array()).any())
            continue;
          if (geom::shapeShapeOverlap(a, b)) {
            if (info) {
              info->kind = CollisionInfo::Kind::Self;
              info->link = robot->linkNames()[static_cast<std::size_t>(i)];
              info->other_link = robot->linkNames()[static_cast<std::size_t>(j)];
            }
            return true;
          }
        }
      }
    }
    return false;
  }
};

CollisionChecker::CollisionChecker(const robot::RobotModel& robot, const map::OccupancyMap& map,
                                   const CollisionConfig& config)
    : impl_(std::make_unique<Impl>()) {
  config.validate("planning");
  Impl& m = *impl_;
  m.robot = &robot;
  m.config = config;

  const auto& names = robot.linkNames();
  m.link_shapes.resize(names.size());
  for (const robot::CollisionShape& cs : robot.collisionShapes()) {
    int link = -1;
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == cs.link) link = static_cast<int>(i);
    if (link < 0) throw std::logic_error("CollisionChecker: shape on unknown link " + cs.link);
    LinkShape s;
    s.type = cs.type;
    s.link = link;
    s.T_L_S = cs.T_L_S;
    s.radius = cs.radius_m;
    s.length = cs.length_m;
    s.half = 0.5 * cs.size_m;
    m.link_shapes[static_cast<std::size_t>(link)].push_back(static_cast<int>(m.shapes.size()));
    m.shapes.push_back(s);
  }
  m.self_pairs = robot.selfCollisionPairs();

  // A shape is static when its placed geometry does not change as any joint moves on its own:
  // the base's, and a shoulder capsule coaxial with the first joint. Such a shape occupies the
  // same space in every state, so a map collision there would invalidate every state.
  const VectorX lo = robot.lowerLimits(), hi = robot.upperLimits();
  const VectorX mid = 0.5 * (lo + hi);
  const std::vector<Isometry3> ref = robot.linkPoses(mid);
  std::vector<bool> moves(m.shapes.size(), false);
  auto same = [](const WorldShape& a, const WorldShape& b) {
    constexpr double eps = 1e-9;
    switch (a.type) {
      case WorldShape::Type::Sphere:
        return (a.a - b.a).norm() < eps;
      case WorldShape::Type::Capsule:
        return ((a.a - b.a).norm() < eps && (a.b - b.b).norm() < eps) ||
               ((a.a - b.b).norm() < eps && (a.b - b.a).norm() < eps);
      case WorldShape::Type::Box:
        return (a.a - b.a).norm() < eps && (a.R - b.R).norm() < eps;
    }
    return false;
  };
  for (int j = 0; j < robot.dof(); ++j) {
    VectorX q = mid;
    q[j] += std::min(1.0, 0.5 * (hi[j] - lo[j]));
    const std::vector<Isometry3> p = robot.linkPoses(q);
    for (std::size_t i = 0; i < m.shapes.size(); ++i) {
      const std::size_t l = static_cast<std::size_t>(m.shapes[i].link);
      if (!same(place(m.shapes[i], p[l], 0.0), place(m.shapes[i], ref[l], 0.0))) moves[i] = true;
    }
  }
  for (std::size_t i = 0; i < m.shapes.size(); ++i)
    if (moves[i]) m.map_shapes.push_back(static_cast<int>(i));

  m.buildSnapshot(map);
  if (m.config.backend == "fcl") {
    m.buildOctree();
    m.obstacle.clear();
    m.obstacle.shrink_to_fit();
  } else {
    m.buildPrefix();
  }
}

CollisionChecker::~CollisionChecker() = default;
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;
CollisionChecker& CollisionChecker::operator=(CollisionChecker&&) noexcept = default;

bool CollisionChecker::isValid(const VectorX& q) const {
  impl_->checkSize(q);
  if (!impl_->withinLimits(q)) return false;
  const std::vector<Isometry3> poses = impl_->robot->linkPoses(q);
  return !impl_->mountCollision(poses, nullptr) && !impl_->mapCollision(poses, nullptr) &&
         !impl_->selfCollision(poses, nullptr);
}

std::optional<CollisionInfo> CollisionChecker::firstCollision(const VectorX& q) const {
  impl_->checkSize(q);
  CollisionInfo info;
  if (!impl_->withinLimits(q)) {
    info.kind = CollisionInfo::Kind::Limits;
    return info;
  }
  const std::vector<Isometry3> poses = impl_->robot->linkPoses(q);
  if (impl_->mountCollision(poses, &info) || impl_->mapCollision(poses, &info) || impl_->selfCollision(poses, &info))
    return info;
  return std::nullopt;
}

bool CollisionChecker::mapCollides(const VectorX& q) const {
  impl_->checkSize(q);
  return impl_->mapCollision(impl_->robot->linkPoses(q), nullptr);
}

bool CollisionChecker::selfCollides(const VectorX& q) const {
  impl_->checkSize(q);
  return impl_->selfCollision(impl_->robot->linkPoses(q), nullptr);
}

const CollisionConfig& CollisionChecker::config() const { return impl_->config; }
std::size_t CollisionChecker::obstacleVoxelCount() const { return impl_->obstacle_count; }

}  // namespace nbv::planning
