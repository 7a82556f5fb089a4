#pragma once
// Shared internals of the two map backends: scan filtering, OctoMap's float log-odds parameters and
// the .bt/.ot validation. Not installed; OctoMap types may appear only in the backends' .cpp files.

#include <cmath>
#include <iostream>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "nbv/map/occupancy_map.hpp"

namespace nbv::map::detail {

/// Mutes std::cerr for its lifetime. OctoMap's file functions print progress there
/// (OCTOMAP_DEBUG_STR, e.g. " done."); a library must not write to the terminal, and
/// `nbv explore --quiet` promises errors only. Our own errors are exceptions, unaffected.
class MuteStdErr {
 public:
  MuteStdErr() : saved_(std::cerr.rdbuf(nullptr)) {}
  ~MuteStdErr() { std::cerr.rdbuf(saved_); }
  MuteStdErr(const MuteStdErr&) = delete;
  MuteStdErr& operator=(const MuteStdErr&) = delete;

 private:
  std::streambuf* saved_;
};

/// OctoMap's logodds(): computed in double, stored as float (octomap_utils.h).
inline float logodds(double p) { return static_cast<float>(std::log(p / (1.0 - p))); }

/// Log-odds parameters exactly as octomap::OccupancyOcTreeBase holds them.
struct LogOddsParams {
  float hit = 0, miss = 0, clamp_min = 0, clamp_max = 0, occ_threshold = 0;
  explicit LogOddsParams(const MapConfig& c)
      : hit(logodds(c.prob_hit)),
        miss(logodds(c.prob_miss)),
        clamp_min(logodds(c.clamp_min)),
        clamp_max(logodds(c.clamp_max)),
        occ_threshold(logodds(c.occupancy_threshold)) {}
  /// updateNodeLogOdds(): add, then clamp (min tested first, as OctoMap does).
  float update(float value, float delta) const {
    value += delta;
    if (value < clamp_min) return clamp_min;
    if (value > clamp_max) return clamp_max;
    return value;
  }
  VoxelState classify(float value) const {
    return value >= occ_threshold ? VoxelState::Occupied : VoxelState::Free;
  }
};

/// One scan after filtering: float points (OctoMap's point3d precision) and the float origin.
struct PreparedScan {
  float origin[3] = {0, 0, 0};
  std::vector<float> xyz;  ///< 3 floats per point
  std::size_t size() const { return xyz.size() / 3; }
  /// Ends of the free-only rays, 3 floats each: points outside the filter volume (far_points:
  /// carve), then no-return ends, as given (prepareScan), discretized by the backend when
  /// MapConfig::discretize, then cut by cutFreeRays.
  std::vector<float> free_xyz;
  std::size_t freeSize() const { return free_xyz.size() / 3; }
  IntegrationStats stats;
};

/// Checks the origin (finite, inside the filter volume: InputError otherwise), drops NaN/infinite
/// and absurdly far points and points outside the filter volume, counts what was dropped and warns
/// once per scan. max-range truncation is left to the backend (OctoMap semantics) but counted here.
PreparedScan prepareScan(const PointCloud& cloud, const MapConfig& config, const Aabb& filter_volume);
/// Same, into `scan`, reusing its buffer.
void prepareScan(const PointCloud& cloud, const MapConfig& config, const Aabb& filter_volume, PreparedScan& scan);

/// Segment o -> p against `box` (slab test in double on the float coordinates): the parameter
/// range [t0, t1] within [0, 1] where the segment is inside. False when it misses the box.
bool segmentInBox(const float o[3], const float p[3], const Aabb& box, double& t0, double& t1);

/// Where free-only rays are cut: the filter grid's voxels (not the filter volume, whose faces
/// need not lie on voxel boundaries) grown by half a voxel. A ray cut there ends in the middle of
/// the first voxel beyond the grid, so it frees every stored voxel it crosses, and its end key,
/// which computeRayKeys leaves out, is one the map does not store.
Aabb freeRayBox(const VoxelGrid& filter_grid);

/// The free-only rays of `scan` cut where they leave `box` (freeRayBox) and at max_range_m
/// (whichever comes first), in place: end = o + (p - o) * t in double, stored as float. A ray
/// that misses the box is removed. Both backends call this same code, so their free-only
/// segments are bit-identical and only the key walk (computeRayKeys / its copy) differs.
void cutFreeRays(PreparedScan& scan, const MapConfig& config, const Aabb& box);

/// OctoMap's float ray length test: (p - origin).norm() <= maxrange, norm in float squares.
inline double octoNorm(float dx, float dy, float dz) {
  const float sq = dx * dx + dy * dy + dz * dz;
  return std::sqrt(static_cast<double>(sq));
}

/// Header fields of a validated .bt/.ot file and where its node stream starts.
struct OctreeFileInfo {
  bool binary = true;        ///< .bt (true) or .ot (false)
  std::string id;
  std::size_t size = 0;      ///< node count from the header (verified against the stream)
  double resolution = 0;
  std::size_t data_offset = 0;
};

/// Validates a whole .bt or .ot file held in memory before OctoMap sees it: header lines, id
/// "OcTree", size, res > 0, and a node stream that nests at most 16 levels, holds exactly `size`
/// nodes and ends at the end of the file. InputError naming `file` and the reason otherwise.
OctreeFileInfo validateOctreeFile(const std::string& bytes, const std::string& file, bool binary);

}  // namespace nbv::map::detail

namespace nbv::map::detail {

/// What both backends offer beyond the public interface, for loading files.
class MapBackend : public OccupancyMap {
 public:
  /// Sets one finest-level voxel of the filter grid to `log_odds` (voxels outside are ignored).
  virtual void loadVoxel(const VoxelIndex& idx, float log_odds) = 0;
  /// Rebuilds caches after a series of loadVoxel calls.
  virtual void finishLoad() = 0;
  /// Makes one voxel unknown again (a tile's NaN, MapTileLoader); the octomap backend deletes
  /// the node.
  virtual void unloadVoxel(const VoxelIndex& idx) = 0;

 protected:
  MapBackend(const MapConfig& config, const Aabb& exploration_volume)
      : OccupancyMap(config, exploration_volume) {}
};

std::unique_ptr<MapBackend> makeOctomapBackend(const MapConfig& config, const Aabb& exploration_volume);

/// The work of the octomap backend's integrate(cloud) in ray walks, for `nbv bench map`'s
/// walk_steps rows: the points' rays (computeUpdate's, one per endpoint key with discretize, cut
/// at max range) and the free-only rays (far points under carve, no-return ends; discretized and
/// cut as integrate() does), each with the keys computeRayKeys gives them. The fast backend walks
/// the same rays with the same keys (agreement 1.000000), so this is its walk too.
struct WalkCount {
  std::size_t point_rays = 0, point_keys = 0, free_rays = 0, free_keys = 0;
};
WalkCount countOctomapWalk(const PointCloud& cloud, const MapConfig& config, const Aabb& exploration_volume);
std::unique_ptr<MapBackend> makeFastBackend(const MapConfig& config, const Aabb& exploration_volume);

/// Calls its argument once for each known voxel (index, log-odds), in a fixed order.
using KnownVoxels = std::function<void(const std::function<void(const VoxelIndex&, float)>&)>;
/// The known voxels of a map, written through octomap::OcTree (setNodeValue, prune) as .bt or .ot
/// chosen by the extension of `path`. Streamed into the tree, not gathered first: at 10 mm a list
/// of them was 256 MB of the run's peak, on top of the tree (docs/BENCHMARKS.md).
void writeVoxelsAsOctree(const KnownVoxels& known, const MapConfig& config, const std::string& path);

/// "bt" or "ot" from the path's extension; InputError otherwise.
bool isBinaryOctreePath(const std::string& path);

}  // namespace nbv::map::detail
