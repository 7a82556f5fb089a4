#pragma once
// The coverage judge beside the loop (never read by it): which voxels of the exploration volume
// can be observed at all from collision-free reachable camera poses. Found by sensing the
// ground-truth scene, noise off, from a dense random set of such poses into a map of the same
// configuration; the voxels that map knows are "observable". The oracle senses as the run does
// (OracleSensing): the arm is rendered at each pose's joint state and the run's sensor section
// decides what a no-return pixel clears and what the self-filter removes, so "observable" means
// what this run's camera could see.

#include <functional>
#include <memory>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "nbv/core/config.hpp"
#include "nbv/core/rng.hpp"
#include "nbv/judge/collision_judge.hpp"
#include "nbv/map/occupancy_map.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/scene/ray_caster.hpp"
#include "nbv/sensor/camera.hpp"
#include "nbv/sensor/sensor_config.hpp"

namespace nbv::simulation {

/// How densely the oracle senses.
struct OracleConfig {
  int n_poses = 400;                 ///< reachable, collision-free camera poses to sense from
  int max_attempts = 20000;          ///< sampling budget
  double min_reach_m = 0.3;          ///< camera distance from the shoulder, lower bound
  bool front_hemisphere = true;      ///< same restriction as the view sampler
  std::uint64_t seed = 12345;        ///< fixed: the oracle is the same for every run seed

  /// Throws InputError "<where>: <key>: ..." for the first value its declaration rejects.
  void validate(const std::string& where) const;
};

/// The oracle's keys of the `oracle:` section (nbv/core/config.hpp).
template <class V>
void declare(V& v, OracleConfig& c) {
  using config::Check;
  v("n_poses", c.n_poses, "reachable, collision-free camera poses to sense from (at most 100000)",
    Check::range(1, 100000));
  v("max_attempts", c.max_attempts, "sampling budget (at most 10^8)", Check::atMost(1e8));
  v("min_reach_m", c.min_reach_m, "camera distance from the shoulder, lower bound", Check::atLeast(0));
  v("front_hemisphere", c.front_hemisphere, "same restriction as the view sampler");
  v("seed", c.seed, "fixed: the oracle is the same for every run seed");
  v.rule("max_attempts", c.max_attempts >= c.n_poses, "must be at least n_poses (" + std::to_string(c.n_poses) + ")");
}
/// Errors in a file name the key path ("oracle.n_poses").
constexpr config::ErrorStyle errorStyle(const OracleConfig*) { return config::ErrorStyle::KeyPath; }

OracleConfig loadOracleConfig(const YamlReader& section);

/// How the oracle's frames are made, as the run's are (SimulatedCamera, Explorer's sense stage).
struct OracleSensing {
  /// The run's `sensor:` section: no_return (clear_to_max_range frees the voxels along a
  /// no-return pixel's ray) and the self-filter (points on the arm's padded shapes are dropped).
  sensor::SensorConfig sensor;
  /// Render the robot's own links at each pose's joint state (SimulatedCamera's default): the arm
  /// hides what lies behind it. False only to measure what it hides.
  bool render_arm = true;
};

/// The oracle's camera: one frame from a pose at a joint state, noise off, made as `sensing`
/// says (no-return rays where the run clears along them; the arm rendered and self-filtered).
/// CoverageOracle::compute senses through it, and so does any analysis that must see what the
/// oracle sees (nbv/simulation/view_cover.hpp). render() is const and safe to call concurrently.
class OracleCamera {
 public:
  /// `threads` per frame (0: all cores); the references must outlive the camera.
  OracleCamera(const scene::RayCaster& caster, const robot::RobotModel& robot, const sensor::CameraIntrinsics& camera,
               const OracleSensing& sensing, unsigned threads);
  ~OracleCamera();
  PointCloud sense(const Isometry3& T_W_C, const VectorX& q, Rng& rng) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Observable voxels of an exploration volume.
class CoverageOracle {
 public:
  /// The map configuration the oracle senses into for a run's `map`: the fast backend, one exact
  /// ray per point (discretize off) and all cores. Every strategy of a comparison, whatever its
  /// integration, is then judged against the same observable set (and shares one cached oracle).
  static map::MapConfig mapConfig(const map::MapConfig& run_map);

  /// Told each pose the oracle senses from and its frame, in the order they enter the map, on
  /// compute's thread: for analyses of single views (nbv/simulation/view_cover.hpp).
  using PoseObserver = std::function<void(const Isometry3& T_W_C, const PointCloud& frame)>;

  /// Senses the scene from cfg.n_poses random reachable poses looking into the volume, into a map
  /// of mapConfig(map_config), each frame made as `sensing` says. `stop_requested` (may be empty) is asked before each batch of
  /// poses; when it returns true the computation ends with nbv::Interrupted (a signal during a
  /// run's set-up), having changed nothing. `on_pose` (may be empty) sees every frame used.
  static CoverageOracle compute(const scene::RayCaster& caster, const robot::RobotModel& robot,
                                const judge::CollisionJudge& judge,
                                const sensor::CameraIntrinsics& camera, const map::MapConfig& map_config,
                                const Aabb& exploration_volume, const OracleConfig& cfg,
                                const OracleSensing& sensing, const std::function<bool()>& stop_requested = {},
                                const PoseObserver& on_pose = {});

  /// |known(map) ∩ observable| / |observable|; 0 when nothing is observable. The map must use
  /// the same exploration grid.
  double observableKnownFraction(const map::OccupancyMap& map) const;
  std::size_t observableCount() const { return observable_count_; }
  std::size_t posesUsed() const { return poses_used_; }
  /// One flag per exploration-grid voxel, in the grid's linear order.
  const std::vector<std::uint8_t>& observable() const { return observable_; }
  const map::VoxelGrid& grid() const { return grid_; }

  /// Writes the oracle to `file` under `key` (nbv/simulation/oracle_cache.hpp's format): into a
  /// temporary file beside it, then renamed, so a reader never sees half a file. InputError when
  /// the file cannot be written.
  void save(const std::string& file, const std::string& key) const;
  /// Reads a file save() wrote under `key`; nullopt with `why` set when the file is missing
  /// ("missing"), for another key, or corrupt (magic, size, checksum or counts).
  static std::optional<CoverageOracle> load(const std::string& file, const std::string& key, std::string& why);

 private:
  std::vector<std::uint8_t> observable_;
  std::size_t observable_count_ = 0;
  std::size_t poses_used_ = 0;
  map::VoxelGrid grid_;
};

}  // namespace nbv::simulation
