#pragma once
// How few views could cover a scene: a set cover over the coverage oracle's poses. The loop
// cannot beat it (it does not know the scene), so it says how far a run's view count is from
// what the scene allows, and when a target such as "0.75x the paper's views" cannot be met at all.
//
// Each oracle pose's frame, integrated alone into an empty map, makes a set of observable voxels
// known. Integration only ever makes voxels known, so the voxels a set of views makes known are
// the union of those sets, whatever their order: a covering problem. Minimum set cover is NP-hard;
// the greedy cover (take the view that adds most, repeat) is within ln(n) + 1 of the optimum
// (Chvatal 1979) and gives an upper bound, and the largest single sets give a lower bound.

#include <cstdint>
#include <functional>
#include <vector>

#include "nbv/simulation/sim_world.hpp"

namespace nbv::simulation {

/// The voxels (exploration-grid linear indices, sorted, unique) one view makes known.
using VoxelSet = std::vector<std::uint32_t>;

struct ViewCover {
  std::size_t observable = 0;     ///< |universe|: the oracle's observable voxels
  std::size_t poses = 0;          ///< views the cover chose from
  double start_fraction = 0;      ///< of the observable voxels, known after the start frame alone
  std::vector<std::size_t> chosen;  ///< greedy order, indices into the views
  std::vector<double> fraction;     ///< known fraction of the observable voxels after each chosen view
  /// Views the greedy cover needs, after the start frame, to reach the target; -1 if the views
  /// together never reach it. The optimum needs at most this many.
  int greedy_views = -1;
  /// No `lower_bound - 1` views reach the target: even the largest sets, counted as disjoint,
  /// add too little. -1 when the target is unreachable.
  int lower_bound = -1;
};

/// Greedy cover of `target` (0-1] of `universe` voxels by `views`, after `start` (known before any
/// view). Ties go to the lower index, so the result is reproducible. Voxels outside [0, universe)
/// are a logic error.
ViewCover greedyViewCover(const std::vector<VoxelSet>& views, const VoxelSet& start, std::size_t universe,
                          double target);

/// A view to choose from: the camera pose and the arm's joints there (the arm is in the frame).
struct ArmView {
  Isometry3 T_W_C = Isometry3::Identity();
  VectorX q;
};

/// The cover of `world`'s scene, after the frame at the scene's start joints, counted over the
/// voxels its coverage oracle (world.config().oracle, computed afresh) calls observable. The views
/// to choose from are `views` (for example the candidates runs sampled), or the oracle's own
/// random poses when `views` is empty. Every frame is sensed through the oracle's camera
/// (OracleCamera). `stop_requested` as for CoverageOracle::compute.
ViewCover sceneViewCover(const SimWorld& world, double target, const std::vector<ArmView>& views = {},
                         const std::function<bool()>& stop_requested = {});

}  // namespace nbv::simulation
