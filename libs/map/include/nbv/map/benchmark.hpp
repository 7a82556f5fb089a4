#pragma once
// Side-by-side measurements of the fast backend against OctoMap on the same input, for
// `nbv bench map` and docs/BENCHMARKS.md. Lives in the library because the baselines call
// octomap::OcTree directly, and OctoMap stays out of the CLI (DESIGN.md example 8).

#include <optional>
#include <string>
#include <vector>

#include "nbv/core/point_cloud.hpp"
#include "nbv/map/occupancy_map.hpp"

namespace nbv::map {

/// One measured (case, resolution, implementation).
struct MapBenchRow {
  std::string case_name;  ///< "integrate", "integrate_far", "walk_steps", "unknown_scan" or "cluster"
  double resolution_m = 0;
  /// integrate: "octomap", "octomap_discretize", "fast" or "fast_discretize"; integrate_far:
  /// "octomap_carve", "fast_carve", "fast_drop" and their "_discretize" forms; walk_steps (under
  /// carve): "point_rays" and "free_only_rays" and their "_discretize" forms; unknown_scan:
  /// "octomap_search" or "fast"; cluster: "fast".
  std::string impl;
  double median = 0;      ///< ms per frame (integrate) or ns per exploration voxel (the others)
  std::vector<double> samples;
  /// integrate only: median process CPU time in ms (all threads). On a loaded machine wall time
  /// mostly measures waiting for a core; CPU time is the work done.
  double cpu_median_ms = 0;
  std::vector<double> cpu_samples;
  /// integrate only: fraction of exploration-volume voxels whose state equals insertPointCloud's
  /// on the same cloud, discretize off (fast_discretize: discretize on, its own reference).
  /// integrate_far: *_carve rows, state and log-odds equal to the octomap backend's under carve in
  /// the same discretize mode; fast_drop rows, state equal to insertPointCloud's.
  std::optional<double> agreement;
  std::size_t voxels = 0;  ///< exploration-volume voxels
  /// walk_steps only: rays walked and the keys OcTree::computeRayKeys gives them (each key a DDA
  /// step), the work behind the integrate_far rows' times.
  std::size_t rays = 0, keys = 0;
};

struct MapBenchOptions {
  std::vector<double> resolutions_m = {0.01, 0.02, 0.04};
  int repeat = 5;
  unsigned threads = 0;  ///< fast backend threads (0 = all cores)
};

/// Integrates `cloud` into fresh maps (fast backend vs OcTree::insertPointCloud with discretize
/// off and on; the OctoMap runs get the same filtered cloud the map would use), then times unknown
/// extraction over the exploration volume (fast explorationStates scan vs OcTree::search per key)
/// and clustering. Medians over `repeat` runs. The integrate rows run under far_points: drop (what
/// insertPointCloud does with the filtered cloud); when the cloud has points beyond the filter
/// volume, "integrate_far" rows time the same cloud under carve (fast and octomap backends) and
/// drop (fast), with and without discretize, and "walk_steps" rows count the rays and DDA steps
/// of the points and of the free-only rays (what carving adds) in both discretize modes.
std::vector<MapBenchRow> runMapBenchmarks(const PointCloud& cloud, const Aabb& exploration_volume,
                                          const MapBenchOptions& options);

}  // namespace nbv::map
