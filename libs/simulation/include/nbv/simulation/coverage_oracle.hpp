#pragma once
// The coverage judge beside the loop (never read by it): which voxels of the exploration volume
// can be observed at all from collision-free reachable camera poses. Found by sensing the
// ground-truth scene, noise off, from a dense random set of such poses into a map of the same
// configuration; the voxels that map knows are "observable".

#include <cstdint>
#include <vector>

#include "nbv/judge/collision_judge.hpp"
#include "nbv/map/occupancy_map.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/scene/ray_caster.hpp"
#include "nbv/sensor/camera.hpp"

namespace nbv::simulation {

/// How densely the oracle senses.
struct OracleConfig {
  int n_poses = 400;                 ///< reachable, collision-free camera poses to sense from
  int max_attempts = 20000;          ///< sampling budget
  double min_reach_m = 0.3;          ///< camera distance from the shoulder, lower bound
  bool front_hemisphere = true;      ///< same restriction as the view sampler
  std::uint64_t seed = 12345;        ///< fixed: the oracle is the same for every run seed
};

OracleConfig loadOracleConfig(const YamlReader& section);

/// Observable voxels of an exploration volume.
class CoverageOracle {
 public:
  /// Senses the scene from cfg.n_poses random reachable poses looking into the volume.
  static CoverageOracle compute(const scene::RayCaster& caster, const robot::RobotModel& robot,
                                const judge::CollisionJudge& judge,
                                const sensor::CameraIntrinsics& camera, const map::MapConfig& map_config,
                                const Aabb& exploration_volume, const OracleConfig& cfg);

  /// |known(map) ∩ observable| / |observable|; 0 when nothing is observable. The map must use
  /// the same exploration grid.
  double observableKnownFraction(const map::OccupancyMap& map) const;
  std::size_t observableCount() const { return observable_count_; }
  std::size_t posesUsed() const { return poses_used_; }
  /// One flag per exploration-grid voxel, in the grid's linear order.
  const std::vector<std::uint8_t>& observable() const { return observable_; }

 private:
  std::vector<std::uint8_t> observable_;
  std::size_t observable_count_ = 0;
  std::size_t poses_used_ = 0;
  map::VoxelGrid grid_;
};

}  // namespace nbv::simulation
