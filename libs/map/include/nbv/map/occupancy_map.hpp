#pragma once
// The occupancy map of the paper's section 3.1: OctoMap's probabilistic semantics over a bounded
// exploration volume, fed by clouds clipped to a larger point-cloud filter volume. Two backends
// sit behind this interface: "octomap" (octomap::OcTree, the reference) and "fast" (our grid,
// dense or in sparse blocks, the default). No OctoMap type appears in this header (DESIGN.md example 8).

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nbv/core/point_cloud.hpp"
#include "nbv/core/config.hpp"
#include "nbv/map/voxel_grid.hpp"

namespace nbv::map {

/// Map parameters. Probabilities are OctoMap's defaults.
struct MapConfig {
  std::string backend = "fast";   ///< "fast" or "octomap"
  double resolution_m = 0.04;     ///< paper Table 1
  /// Side of the point-cloud filter volume relative to the exploration volume's side, about the
  /// same centre. 2.0 follows the paper's Fig. 3 caption ("each side is two times bigger", i.e. 8x
  /// the volume); the text's "five times larger" volume would be a side factor of 1.71. We take
  /// the caption: rays from points up to half a volume side beyond each face still carve free
  /// space inside, at 8x the memory of the exploration volume for the dense backend.
  double filter_scale = 2.0;
  double prob_hit = 0.7;
  double prob_miss = 0.4;
  double clamp_min = 0.1192;       ///< OctoMap's default 0.1192 (log-odds -2)
  double clamp_max = 0.971;        ///< OctoMap's default 0.971 (log-odds 3.5)
  double occupancy_threshold = 0.5;
  std::optional<double> max_range_m;  ///< rays longer than this are truncated (free only); none = unlimited
  /// Points farther than this from the sensor are treated as invalid ("absurdly far") and counted.
  double absurd_range_m = 100.0;
  unsigned threads = 0;            ///< fast backend integration threads (0 = all cores)
  /// The fast backend keeps log-odds and states of the whole filter grid in flat arrays (5 bytes
  /// per voxel) while they fit in this many MiB, and in 8^3-voxel blocks allocated where the
  /// sensor saw something otherwise (same results; memory grows with what is seen). 128 MiB
  /// keeps shelf_cabinet dense at 20 mm and 40 mm (17 MiB, 2 MiB) and sparse at 10 mm (135 MiB).
  double dense_budget_mb = 128;
  /// OcTree::insertPointCloud's `discretize`: one ray per distinct endpoint voxel, cast to the
  /// voxel's centre (computeDiscreteUpdate), instead of one ray per point. The occupied voxels
  /// are the same; free space is carved by fewer, slightly moved rays. Beyond the paper (whose
  /// mode, configs/paper.yaml, casts every point): a 640x480 frame at 40 mm has about 100x fewer
  /// endpoint voxels than points, so sensing while moving costs ~10x less for the same coverage
  /// (docs/RESULTS.md measures it on and off).
  bool discretize = true;
  /// What a valid point outside the filter volume does. "carve": its ray still frees the voxels
  /// up to where it leaves the filter volume, with no occupied update at its end (OctoMap's rule
  /// for a ray longer than maxrange in insertPointCloud). "drop": the point is dropped whole and
  /// its ray carves nothing (paper Fig. 2, configs/paper.yaml). Carve is a departure: rays to a
  /// background beyond the filter volume (a real cell's walls) would otherwise never carve the
  /// free space in front of it, and the evaluator's predictions through it never come true.
  std::string far_points = "carve";

  /// Throws InputError "<where>: <key>: ..." for the first value its declaration rejects.
  void validate(const std::string& where) const;
};

/// The `map:` section, one line per field (nbv/core/config.hpp).
template <class V>
void declare(V& v, MapConfig& c) {
  using config::Check;
  const Check probability = Check::range(0, 1, true, true);
  v("backend", c.backend, "fast (our grid, dense or sparse) or octomap (octomap::OcTree reference)",
    Check::oneOf({"fast", "octomap"}));
  v("resolution_m", c.resolution_m, "voxel side, m (paper Table 1)", Check::range(0.001, 10));
  v("filter_scale", c.filter_scale, "filter volume side / exploration volume side (paper Fig. 3)",
    Check::range(1, 10));
  v("prob_hit", c.prob_hit, "hit probability (OctoMap's default)", probability);
  v("prob_miss", c.prob_miss, "miss probability", probability);
  v("clamp_min", c.clamp_min, "lower clamping probability", probability);
  v("clamp_max", c.clamp_max, "upper clamping probability", probability);
  v("occupancy_threshold", c.occupancy_threshold, "occupied above this probability", probability);
  v("max_range_m", c.max_range_m, "rays longer than this are cut (free only); none = no limit",
    Check::above(0).finite());
  v("absurd_range_m", c.absurd_range_m, "points farther than this from the sensor are dropped as invalid",
    Check::above(0).finite());
  v("threads", c.threads, "integration threads, 0 = all cores", Check::atMost(256));
  v("dense_budget_mb", c.dense_budget_mb,
    "fast backend: flat arrays over the filter grid up to this many MiB (5 bytes/voxel), sparse 8^3 blocks beyond",
    Check::atLeast(0).finite());
  v("discretize", c.discretize,
    "one ray per distinct endpoint voxel, to its centre (OctoMap's insertPointCloud discretize)");
  v("far_points", c.far_points,
    "points outside the filter volume: carve (free ray up to the volume's boundary, no endpoint) or drop (paper Fig. 2)",
    Check::oneOf({"carve", "drop"}));
  v.rule("prob_hit", c.prob_hit > 0.5, "must be > 0.5, got " + config::num(c.prob_hit));
  v.rule("prob_miss", c.prob_miss < 0.5, "must be < 0.5, got " + config::num(c.prob_miss));
  v.rule("clamp_min", c.clamp_min < c.clamp_max,
         "must be below clamp_max (" + config::num(c.clamp_max) + "), got " + config::num(c.clamp_min));
  v.rule("occupancy_threshold", c.occupancy_threshold >= c.clamp_min && c.occupancy_threshold <= c.clamp_max,
         "must lie within [clamp_min, clamp_max], got " + config::num(c.occupancy_threshold));
}

/// Reads a `map:` section; unknown keys and bad values are InputErrors naming the key.
MapConfig loadMapConfig(const YamlReader& section);

/// What happened to the points of one scan.
struct IntegrationStats {
  std::size_t points_in = 0;
  std::size_t points_used = 0;            ///< inside the filter volume and valid
  std::size_t dropped_invalid = 0;        ///< NaN, infinite or beyond absurd_range_m (points and no-return ends)
  /// Valid points outside the filter volume that updated nothing: all of them under
  /// far_points: drop; under carve, those whose ray misses the filter volume (origin outside it).
  std::size_t dropped_outside_filter = 0;
  std::size_t truncated_max_range = 0;    ///< rays cut at max_range_m (free space only)
  /// Valid points outside the filter volume whose ray was carved (far_points: carve): free
  /// space up to the filter volume's boundary, no endpoint. Counted before discretize.
  std::size_t far_points_carved = 0;
  std::size_t no_return_in = 0;           ///< PointCloud::no_return_W entries
  /// No-return rays cast as free-only rays (valid, and crossing the filter volume); counted
  /// before discretize.
  std::size_t no_return_used = 0;
};

/// Voxel counts and volumes of the exploration volume.
struct VolumeStats {
  std::size_t voxels = 0, unknown = 0, free = 0, occupied = 0;
  double voxel_volume_m3 = 0;
  std::size_t known() const { return free + occupied; }
  double knownFraction() const { return voxels ? double(known()) / double(voxels) : 0.0; }
  double unknownVolume() const { return double(unknown) * voxel_volume_m3; }
  double knownVolume() const { return double(known()) * voxel_volume_m3; }
  double freeVolume() const { return double(free) * voxel_volume_m3; }
  double occupiedVolume() const { return double(occupied) * voxel_volume_m3; }
};

/// Occupancy map of one exploration volume. Thread safety: const members may be called
/// concurrently with each other; integrate() and load must not overlap any other call.
class OccupancyMap {
 public:
  virtual ~OccupancyMap() = default;

  /// Inserts one scan (OctoMap insertPointCloud semantics, with MapConfig::discretize): every
  /// valid point inside the filter volume (or, discretized, every distinct endpoint voxel's
  /// centre) casts a ray from origin_W; voxels on the ray are updated free, the
  /// endpoint voxel occupied, and a voxel holding an endpoint is updated as occupied only. Each
  /// voxel is updated at most once per scan. Free-only rays (no endpoint update): every valid
  /// point outside the filter volume under far_points: carve, and every no_return_W end; each is
  /// cut where it leaves the filter volume (and at max_range_m), and the voxel holding its cut
  /// end is not updated (OctoMap's max-range rule). With discretize, the free-only rays are
  /// discretized among themselves first (one per distinct end voxel, to its centre), then cut.
  /// A scan with no point and no no-return ray is a no-op. Throws InputError when origin_W is
  /// not finite or farther than absurd_range_m from the filter volume.
  virtual IntegrationStats integrate(const PointCloud& cloud) = 0;

  /// State of any voxel; voxels outside the filter volume are Unknown.
  virtual VoxelState state(const VoxelIndex& idx) const = 0;
  VoxelState stateAt(const Vec3& p_W) const { return state(explorationGrid().indexOf(p_W)); }
  /// Occupancy log-odds of a voxel, nullopt when unknown (for agreement tests).
  virtual std::optional<float> logOdds(const VoxelIndex& idx) const = 0;

  /// Voxels whose centres lie in the exploration volume.
  const VoxelGrid& explorationGrid() const { return exploration_grid_; }
  /// Voxels whose centres lie in the point-cloud filter volume (superset of the above).
  const VoxelGrid& filterGrid() const { return filter_grid_; }
  const Aabb& explorationVolume() const { return exploration_volume_; }
  /// The box the exploration grid's voxels fill: explorationVolume() snapped to whole voxels
  /// (those whose centres lie in it). Volumes, known and unknown fractions are measured on this
  /// box; the filter volume and the sampler's front direction keep the declared one.
  Aabb explorationGridBox() const { return exploration_grid_.bounds(); }
  /// Empty when the exploration volume is a whole number of voxels on the grid; otherwise the
  /// warning a run prints, naming the declared box, the resolution and the snapped box.
  std::string gridSnapWarning() const;
  const Aabb& filterVolume() const { return filter_volume_; }
  const MapConfig& config() const { return config_; }
  double resolution() const { return config_.resolution_m; }

  /// States of the exploration grid in its linear order, kept current by integrate().
  virtual const std::vector<VoxelState>& explorationStates() const = 0;
  /// Dense states of the whole filter grid in its linear order, when the backend keeps one
  /// (the fast backend does; octomap returns nullptr). Lets ray casting skip virtual calls.
  virtual const VoxelState* denseFilterStates() const { return nullptr; }

  /// Unknown voxels of the exploration volume, in the grid's linear order.
  std::vector<VoxelIndex> unknownVoxels() const;
  /// Same, into `out` (cleared first), reusing its capacity: a fresh multi-megabyte vector costs
  /// more in page faults than the scan itself at 10 mm.
  void unknownVoxels(std::vector<VoxelIndex>& out) const;
  VolumeStats stats() const;

  /// Writes .bt (binary, max-likelihood states) or .ot (full log-odds), chosen by extension;
  /// readable by octovis and octomap_server. Atomic (nbv::writeFileAtomically): the old file or
  /// the whole new one. InputError on an unknown extension, IoError when it cannot be written.
  virtual void save(const std::string& path) const = 0;
  /// Writes the centres of the occupied voxels of the filter volume as a PLY point cloud.
  void exportOccupiedPly(const std::string& path) const;

  virtual std::string backendName() const = 0;

  /// Forgets every observation (all voxels unknown again), keeping the allocated memory.
  virtual void clear() = 0;

  /// Tiles: the filter grid cut into cubes of kTileSide^3 voxels from its minimum corner, for
  /// snapshots that write what changed (io's binary checkpoint). Tile t = tx + nx * (ty + ny * tz)
  /// with (nx, ny, nz) = tileDims(); voxel o of a tile = x | y << 3 | z << 6 in the tile's local
  /// coordinates; voxels of a tile beyond the grid are unknown.
  static constexpr int kTileSide = 8;
  static constexpr std::size_t kTileVoxels = 512;
  VoxelIndex tileDims() const;
  std::size_t tileCount() const;
  /// A counter that grows whenever voxels change (a scan, clear(), a load).
  virtual std::uint64_t changeCount() const { return 0; }
  /// Whether tiles(since) reports only the tiles changed after changeCount() was `since`;
  /// otherwise every tile holding a known voxel is reported whatever `since` is.
  virtual bool tracksChanges() const { return false; }
  /// Calls f(tile, log_odds) in increasing tile order for each tile changed after changeCount()
  /// was `since` (when tracksChanges(); 0 = every tile with a known voxel); log_odds holds the
  /// tile's kTileVoxels values, NaN for unknown, valid during the call only.
  virtual void tiles(std::uint64_t since, const std::function<void(std::uint32_t, const float*)>& f) const;
  /// The states of `n` voxels with these log-odds as tiles() reports them (NaN: unknown), by the
  /// config's occupancy_threshold as state() classes them.
  void statesOfLogOdds(const float* log_odds, std::size_t n, VoxelState* out) const;

 protected:
  OccupancyMap(const MapConfig& config, const Aabb& exploration_volume);
  MapConfig config_;
  Aabb exploration_volume_, filter_volume_;
  VoxelGrid exploration_grid_, filter_grid_;
};

/// What is wrong with `config.resolution_m` for `exploration_volume` (a non-empty finite box):
/// too coarse (no voxel centre in the volume) or too fine (the filter volume over 2^31 voxels),
/// naming the value, the volume's size and the voxel count; nullopt when it is fine. The map's
/// constructor refuses the same (InputError at map.resolution_m); front ends call it first to
/// name their config file too.
std::optional<std::string> resolutionProblem(const MapConfig& config, const Aabb& exploration_volume);

/// A map of the configured backend; InputError on a bad config or an empty exploration volume.
std::unique_ptr<OccupancyMap> makeOccupancyMap(const MapConfig& config, const Aabb& exploration_volume);

/// Loads a .bt or .ot file into a map of the configured backend. The file is validated before
/// OctoMap parses it (header, sizes, node nesting depth at most 16, stream length), and a file that
/// fails is rejected whole with an InputError naming it. The file's resolution must equal the
/// config's.
std::unique_ptr<OccupancyMap> loadOccupancyMap(const std::string& file, const MapConfig& config,
                                               const Aabb& exploration_volume);

/// Builds a map from tiles (OccupancyMap::tiles; io's checkpoint chain): setTile() replaces the
/// tile's voxels, NaN making a voxel unknown; finish() hands the map over once.
class MapTileLoader {
 public:
  MapTileLoader(const MapConfig& config, const Aabb& exploration_volume);
  ~MapTileLoader();
  std::size_t tileCount() const;
  /// The map being built, for its grids and tiles; its voxels are complete after finish() only.
  const OccupancyMap& map() const { return *map_; }
  /// std::out_of_range when `tile` >= tileCount().
  void setTile(std::uint32_t tile, const float* log_odds);
  std::unique_ptr<OccupancyMap> finish();

 private:
  std::unique_ptr<OccupancyMap> map_;
};

/// Writes the flagged voxels of `grid` (one flag per linear index; nonzero = occupied) to `out`
/// as an OctoMap binary tree (.bt stream): occupied leaves at the clamping maximum, every other
/// voxel absent, pruned. Keys come from OctoMap's own coordToKey at the voxel centres. OctoMap's
/// file format is the interface, so no OctoMap type appears here; a consumer that needs an
/// octomap::OcTree (the planner's FCL reference) reads it back with OcTree::readBinary.
/// std::invalid_argument when `occupied` does not have one flag per voxel.
void writeOctreeBinary(std::ostream& out, const VoxelGrid& grid, const std::vector<std::uint8_t>& occupied);

}  // namespace nbv::map
