#include "nbv/planning/collision_checker.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "nbv/core/error.hpp"
#include "nbv/robot/shape_geometry.hpp"

namespace nbv::planning {

namespace geom = robot::geom;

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

struct CollisionChecker::Impl {
  const robot::RobotModel* robot = nullptr;
  CollisionConfig config;
  /// The robot's moving shapes (robot.movingShapes()), padded by padding_m, and their links.
  std::vector<robot::CollisionShape> map_shapes;
  std::vector<int> map_links;
  /// Per link index, its shapes padded by self_padding_m (static ones included).
  std::vector<std::vector<robot::CollisionShape>> self_shapes;
  std::vector<std::pair<int, int>> self_pairs;

  // Fast engine: obstacle flags of the filter grid, and 3-D prefix sums of their counts per
  // kCell^3 cell, which answer "any obstacle near this voxel box?" in O(1) before any exact test.
  // Per cell rather than per voxel: a voxel-level uint32 prefix was 4 bytes per filter voxel, at
  // 10 mm 114 MB of a run's peak (docs/BENCHMARKS.md); per 4^3 cell it is 1/64 of that. The test
  // stays conservative (a box with no obstacle in its cells has none), so every answer, and the
  // first voxel hit, is the voxel scan's as before.
  static constexpr int kCellShift = 2;
  map::VoxelGrid grid;
  std::vector<std::uint8_t> obstacle;
  Vec3i cells = Vec3i::Zero();  // cells per axis
  std::vector<std::uint32_t> prefix;
  std::size_t obstacle_count = 0;

  /// Set: the map test is this reference's (tests, benchmarks), resolved once at construction.
  std::unique_ptr<MapReference> reference;

  std::size_t pidx(int x, int y, int z) const {
    return static_cast<std::size_t>(x) +
           static_cast<std::size_t>(cells.x() + 1) *
               (static_cast<std::size_t>(y) + static_cast<std::size_t>(cells.y() + 1) * static_cast<std::size_t>(z));
  }
  /// Obstacles in the cells that hold the local voxel box [lo, hi] (inclusive): 0 only when the
  /// box holds none.
  std::uint32_t boxCount(const Vec3i& lo, const Vec3i& hi) const {
    const int x0 = lo.x() >> kCellShift, y0 = lo.y() >> kCellShift, z0 = lo.z() >> kCellShift;
    const int x1 = (hi.x() >> kCellShift) + 1, y1 = (hi.y() >> kCellShift) + 1, z1 = (hi.z() >> kCellShift) + 1;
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
      if (config.isObstacle(st, ex.contains(idx))) {
        obstacle[i] = 1;
        ++obstacle_count;
      }
    }
  }

  void buildPrefix() {
    const int dx = grid.dims.x(), dy = grid.dims.y(), dz = grid.dims.z();
    const int c = 1 << kCellShift;
    cells = Vec3i((dx + c - 1) >> kCellShift, (dy + c - 1) >> kCellShift, (dz + c - 1) >> kCellShift);
    prefix.assign(static_cast<std::size_t>(cells.x() + 1) * (cells.y() + 1) * (cells.z() + 1), 0);
    // Each cell's own count at its prefix slot first, then the sums in place.
    for (int z = 0; z < dz; ++z)
      for (int y = 0; y < dy; ++y)
        for (int x = 0; x < dx; ++x) {
          const std::size_t li = static_cast<std::size_t>(x) +
                                 static_cast<std::size_t>(dx) * (static_cast<std::size_t>(y) + static_cast<std::size_t>(dy) * z);
          prefix[pidx((x >> kCellShift) + 1, (y >> kCellShift) + 1, (z >> kCellShift) + 1)] += obstacle[li];
        }
    for (int z = 1; z <= cells.z(); ++z)
      for (int y = 1; y <= cells.y(); ++y)
        for (int x = 1; x <= cells.x(); ++x)
          prefix[pidx(x, y, z)] += prefix[pidx(x - 1, y, z)] + prefix[pidx(x, y - 1, z)] + prefix[pidx(x, y, z - 1)] -
                                   prefix[pidx(x - 1, y - 1, z)] - prefix[pidx(x - 1, y, z - 1)] -
                                   prefix[pidx(x, y - 1, z - 1)] + prefix[pidx(x - 1, y - 1, z - 1)];
  }

  /// Fast engine: the first obstacle voxel overlapping a placed shape.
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
      if (lowestAlong(geom::place(map_shapes[k], poses[static_cast<std::size_t>(map_links[k])]), n) < d) {
        if (info) {
          info->kind = CollisionInfo::Kind::Mount;
          info->link = robot->linkNames()[static_cast<std::size_t>(map_links[k])];
        }
        return true;
      }
    }
    return false;
  }

  /// Map part; fills info when given. The test was chosen at construction: one branch per call
  /// picks the loop instantiated for it.
  bool mapCollision(const std::vector<Isometry3>& poses, CollisionInfo* info) const {
    if (obstacle_count == 0) return false;
    if (reference)
      return firstMapHit(poses, info, [&](std::size_t k, const WorldShape&, const Isometry3& T_W_L) {
        return reference->collides(k, T_W_L * map_shapes[k].T_L_S);
      });
    return firstMapHit(poses, info, [&](std::size_t, const WorldShape& w, const Isometry3&) {
      const std::optional<map::VoxelIndex> v = fastHit(w);
      if (v && info) info->voxel = *v;
      return v.has_value();
    });
  }

  /// hit(k, placed shape, link pose) -> bool, over the moving shapes.
  template <typename Hit>
  bool firstMapHit(const std::vector<Isometry3>& poses, CollisionInfo* info, const Hit& hit) const {
    // Distal links first: the camera and wrist are the parts that reach into the scene.
    for (std::size_t k = map_shapes.size(); k-- > 0;) {
      const Isometry3& T_W_L = poses[static_cast<std::size_t>(map_links[k])];
      if (hit(k, geom::place(map_shapes[k], T_W_L), T_W_L)) {
        if (info) {
          info->kind = CollisionInfo::Kind::Map;
          info->link = robot->linkNames()[static_cast<std::size_t>(map_links[k])];
        }
        return true;
      }
    }
    return false;
  }

  bool selfCollision(const std::vector<Isometry3>& poses, CollisionInfo* info) const {
    for (const auto& [i, j] : self_pairs) {
      for (const robot::CollisionShape& si : self_shapes[static_cast<std::size_t>(i)]) {
        const WorldShape a = geom::place(si, poses[static_cast<std::size_t>(i)]);
        for (const robot::CollisionShape& sj : self_shapes[static_cast<std::size_t>(j)]) {
          const WorldShape b = geom::place(sj, poses[static_cast<std::size_t>(j)]);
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

const Registry<CollisionBackendEntry>& collisionBackends() {
  static const Registry<CollisionBackendEntry> registry(
      "planning.backend", "collision backend",
      {{"fast", "our exact primitive-vs-voxel test on a dense snapshot of the map (shape_geometry.hpp)"}});
  return registry;
}

CollisionChecker::CollisionChecker(const robot::RobotModel& robot, const map::OccupancyMap& map,
                                   const CollisionConfig& config)
    : CollisionChecker(robot, map, config, MapReferenceFactory()) {}

CollisionChecker::CollisionChecker(const robot::RobotModel& robot, const map::OccupancyMap& map,
                                   const CollisionConfig& config, const MapReferenceFactory& reference)
    : impl_(std::make_unique<Impl>()) {
  config.validate("planning");
  Impl& m = *impl_;
  m.robot = &robot;
  m.config = config;

  // The arm's geometry rules are the robot's: which shapes move, the padding, the pairs.
  const std::vector<robot::CollisionShape>& shapes = robot.collisionShapes();
  const std::vector<int>& links = robot.shapeLinks();
  m.self_shapes.resize(robot.linkNames().size());
  for (std::size_t k = 0; k < shapes.size(); ++k)
    m.self_shapes[static_cast<std::size_t>(links[k])].push_back(shapes[k].padded(config.self_padding_m));
  for (int k : robot.movingShapes()) {
    m.map_shapes.push_back(shapes[static_cast<std::size_t>(k)].padded(config.padding_m));
    m.map_links.push_back(links[static_cast<std::size_t>(k)]);
  }
  m.self_pairs = robot.selfCollisionPairs();

  m.buildSnapshot(map);
  if (reference) {
    m.reference = reference(m.grid, m.obstacle, m.map_shapes);
    if (!m.reference) throw std::invalid_argument("CollisionChecker: the map reference factory returned nothing");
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
