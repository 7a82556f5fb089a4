#pragma once
// State validity for the planner: the arm's collision shapes against the occupancy map, plus
// self-collision. The engine's one map test is "fast", our exact primitive-vs-voxel test on a dense
// snapshot of the map. FCL's shape-vs-OcTree collision, the independent reference it is proven
// equal to, is not part of the engine: nbv::collision_reference plugs it in through MapReference
// (tests, benchmarks), chosen once at construction, never per state. The arm's geometry rules
// (moving shapes, padding, self-collision pairs) are the robot's. No FCL, OctoMap or OMPL type
// appears here (DESIGN.md example 8). Semantics are documented in docs/PLANNING.md.

#include <cstdint>
#include <functional>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nbv/core/types.hpp"
#include "nbv/core/config.hpp"
#include "nbv/core/registry.hpp"
#include "nbv/map/occupancy_map.hpp"
#include "nbv/robot/robot_model.hpp"

namespace nbv::planning {

/// One `planning.backend`: a map test the engine's checker runs. There is one, `fast`; the key
/// stays so run configs keep their form.
struct CollisionBackendEntry {
  std::string name;
  std::string description;  ///< one line, for listings and docs
};
/// Every collision backend (its allowed values and the docs are read from it).
const Registry<CollisionBackendEntry>& collisionBackends();

/// Collision parameters (keys of the YAML section `planning:`).
struct CollisionConfig {
  /// Safety padding added to every link shape for the map check: sphere and capsule radii grow by
  /// padding_m, box full extents by 2 * padding_m (a box stays a box, with sharp corners).
  double padding_m = 0.02;
  /// Unknown voxels of the exploration volume are obstacles: the arm must not sweep through what
  /// it has not seen. Unknown voxels of the filter volume outside the exploration volume, and
  /// everything outside the filter volume, are free (nothing is known there, and treating them as
  /// obstacles would wall the arm in).
  bool unknown_is_obstacle = true;
  /// A name of collisionBackends(), the engine's map tests; "fcl" is refused with an error that
  /// says where the FCL reference went (nbv::collision_reference: tests, benchmarks and the judge only).
  std::string backend = "fast";
  /// Padding of the shapes in the self-collision test. 0: the URDF shapes as they are (the robot's
  /// selfCollisionPairs() already excludes links that touch at rest).
  double self_padding_m = 0.0;
  /// No moving link (padded) may go below the plane the robot is mounted on: the base frame's
  /// xy-plane. The floor or table under an arm is part of its workcell and known before anything
  /// is seen, while the map rarely sees the floor around the base (it lies outside the
  /// exploration volume, where unknown counts as free).
  bool mounting_plane = true;

  void validate(const std::string& where) const;
  /// The one rule of what the map test treats as an obstacle: an occupied voxel, or an unknown one
  /// inside the exploration volume when unknown_is_obstacle.
  bool isObstacle(map::VoxelState state, bool in_exploration_volume) const {
    return state == map::VoxelState::Occupied ||
           (state == map::VoxelState::Unknown && unknown_is_obstacle && in_exploration_volume);
  }
};

/// The collision keys, flat in the `planning:` section (nbv/core/config.hpp).
template <class V>
void declare(V& v, CollisionConfig& c) {
  using config::Check;
  v("padding_m", c.padding_m, "safety padding of every link shape for the map check, m", Check::atLeast(0).finite());
  v("unknown_is_obstacle", c.unknown_is_obstacle, "unknown voxels of the exploration volume are obstacles");
  v.rule("backend", c.backend != "fcl",
         "fcl is not an engine backend: the FCL map reference is for tests, benchmarks and the "
         "ground-truth judge only (nbv::collision_reference); the engine checks with " +
             collisionBackends().namesText() + ", proven equal to it");
  v("backend", c.backend, "the map test (FCL is the tests' reference, not a backend)",
    Check::oneOf(collisionBackends().names()));
  v("self_padding_m", c.self_padding_m, "padding of the shapes in the self-collision test, m",
    Check::atLeast(0).finite());
  v("mounting_plane", c.mounting_plane, "no moving link may go below the plane the robot is mounted on");
}

/// An independent map test a checker can use instead of its own: the FCL reference of
/// nbv::collision_reference, for the tests and benchmarks that prove the fast test equal to it.
/// Built once per checker from the checker's snapshot; collides() may be called concurrently.
class MapReference {
 public:
  virtual ~MapReference() = default;
  /// True when shape k (of the `shapes` it was built from), its frame at T_W_S in the world,
  /// touches an obstacle voxel.
  virtual bool collides(std::size_t k, const Isometry3& T_W_S) const = 0;
};

/// Builds a MapReference from the checker's snapshot: `obstacle` holds one flag per voxel of
/// `grid`, `shapes` are the moving shapes, already padded, in the checker's order.
using MapReferenceFactory = std::function<std::unique_ptr<MapReference>(
    const map::VoxelGrid& grid, const std::vector<std::uint8_t>& obstacle,
    const std::vector<robot::CollisionShape>& shapes)>;

/// What made a state invalid (for diagnostics and plan messages).
struct CollisionInfo {
  enum class Kind { Limits, Mount, Map, Self };
  Kind kind = Kind::Map;
  std::string link;                     ///< the colliding link (Limits: empty)
  std::string other_link;               ///< Self: the other link
  std::optional<map::VoxelIndex> voxel; ///< Map, fast test: the first obstacle voxel hit
  std::string describe() const;
};

/// Arm (and camera body, a collision shape on the tool link) vs the map's occupied voxels (and,
/// optionally, the unknown voxels of the exploration volume), plus self-collision between the
/// non-adjacent link pairs of robot.selfCollisionPairs(). Only robot.movingShapes() enter the map
/// and mounting-plane tests: the others (the base; on the UR10e also the shoulder capsule, coaxial
/// with joint 1) occupy the same space in every state. Shapes are padded by
/// robot::CollisionShape::padded (padding_m for the map, self_padding_m for self-collision).
///
/// The checker takes a snapshot of the map at construction; later integrate() calls are not seen.
/// Thread safety: const members may be called concurrently. The robot model must outlive it.
class CollisionChecker {
 public:
  /// InputError on a bad config (names the key).
  CollisionChecker(const robot::RobotModel& robot, const map::OccupancyMap& map,
                   const CollisionConfig& config);
  /// The same checker with the map test delegated to `reference` (the FCL reference of
  /// nbv::collision_reference; an empty factory keeps the fast test). Everything else (limits,
  /// mounting plane, self-collision, obstacle flags) is unchanged.
  CollisionChecker(const robot::RobotModel& robot, const map::OccupancyMap& map, const CollisionConfig& config,
                   const MapReferenceFactory& reference);
  ~CollisionChecker();
  CollisionChecker(CollisionChecker&&) noexcept;
  CollisionChecker& operator=(CollisionChecker&&) noexcept;

  /// True when q is within the joint limits and collision-free. q.size() must equal robot.dof()
  /// (std::invalid_argument otherwise).
  bool isValid(const VectorX& q) const;
  /// The first collision found (limits, mounting plane, then map link by link, then self),
  /// nullopt when valid.
  std::optional<CollisionInfo> firstCollision(const VectorX& q) const;
  /// Only the map part (no limits, no mounting plane, no self-collision): for engine comparisons.
  bool mapCollides(const VectorX& q) const;
  /// Only the self-collision part.
  bool selfCollides(const VectorX& q) const;

  const CollisionConfig& config() const;
  /// Number of obstacle voxels in the snapshot (occupied + unknown-as-obstacle).
  std::size_t obstacleVoxelCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nbv::planning
