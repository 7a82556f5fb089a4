#pragma once
// Learning what cannot be seen (beyond the paper). Eq. 2 counts every unknown voxel a ray can
// reach, also where a real sensor returns nothing: open space with no surface behind it within
// range, voxels grazed by a ray whose beam is stopped by the surface next to them, the inside of
// a surface seen edge-on. Such voxels stay unknown however often they are "expected", so a view
// aimed at them keeps its score while revealing nothing, and the stop threshold is never reached.
//
// The rule: when a visited view expected a voxel and the voxel is still unknown after the move
// (all the frames taken along the path and at the goal are in the map), that is evidence that it
// cannot be seen *that way*: from that direction. The miss is recorded with the direction from the
// view's camera to the voxel. In every later evaluation, a voxel expected from a camera whose
// direction to it lies within `miss_cone_deg` of k recorded misses weighs miss_discount^k; seen
// from a new direction it weighs 1 again.
//
// A pixel with no return is the same evidence, and far more of it (`no_return`): its ray crossed
// every voxel on its way to the sensor's range with nothing behind them to return, so each voxel
// it crossed that is still unknown after the frame was in the sensor's line of sight and was not
// revealed from that direction. This is what keeps the predictions of open scenes honest: voxels
// in front of open sky or of a background beyond the sensor's range are revealed only from
// directions with a surface behind them, and every frame, also those taken on the way, tells
// which directions have none. A voxel that becomes known leaves the unknown set and no
// longer matters. Unknown voxels stay obstacles to the planner whatever their weight: only the
// gain is discounted, never safety.

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "nbv/core/config.hpp"
#include "nbv/map/occupancy_map.hpp"
#include "nbv/scoring/score.hpp"

namespace nbv::scoring {

/// `learning:` section (beyond the paper; configs/paper.yaml turns it off).
struct VisibilityLearningConfig {
  bool enabled = true;
  /// Weight factor per miss, in [0, 1). 0: a voxel a visited view expected and did not reveal
  /// counts for nothing afterwards; 0.5 halves its weight per miss.
  double miss_discount = 0.25;
  /// Half-angle of the cone of directions a miss discounts (degrees, in (0, 180]; 180: every
  /// direction, i.e. the voxel itself is discounted).
  double miss_cone_deg = 30.0;
  /// Learn from the frames' no-return pixels too (rule above; the sensor must report them, see
  /// ExplorationConfig::reportsNoReturn). Off: only the visited views' expected voxels.
  bool no_return = true;
  /// Half-angle of the cone a no-return miss discounts (degrees). Narrower than miss_cone_deg: a
  /// no-return ray tells about its own line only, and a view a little steeper may find the floor
  /// or an object behind the voxel within range where that ray found nothing.
  double no_return_cone_deg = 10.0;
  /// Predict which rays return (nbv/evaluation/no_return_space.hpp): the space outside the
  /// exploration volume that no-return rays crossed is kept, and a ray predicted to end there
  /// with nothing within range reveals nothing. Off when the sensor clears along no-return rays.
  bool no_return_space = true;

  void validate(const std::string& where) const;
};

/// The `learning:` section, one line per field (nbv/core/config.hpp).
template <class V>
void declare(V& v, VisibilityLearningConfig& c) {
  using config::Check;
  v("enabled", c.enabled, "learn from visited views where the prediction missed");
  v("miss_discount", c.miss_discount, "weight factor per miss", Check::range(0, 1, false, true));
  v("miss_cone_deg", c.miss_cone_deg, "half-angle of the cone of directions a miss discounts, degrees",
    Check::range(0, 180, true, false));
  v("no_return", c.no_return, "learn from no-return pixels: an unknown voxel their ray crossed is missed from its direction");
  v("no_return_cone_deg", c.no_return_cone_deg, "half-angle of the cone of directions a no-return miss discounts, degrees",
    Check::range(0, 180, true, false));
  v("no_return_space", c.no_return_space,
    "predict which rays return: a ray that would end, with nothing within range, in space no-return rays crossed reveals nothing");
}
/// Errors in a file name the key path ("learning.miss_discount").
constexpr config::ErrorStyle errorStyle(const VisibilityLearningConfig*) { return config::ErrorStyle::KeyPath; }

/// Reads a `learning:` section; unknown keys and bad values are InputErrors naming the key.
VisibilityLearningConfig loadVisibilityLearningConfig(const YamlReader& section);

/// Per-voxel weights of the exploration grid, learnt from visited views (rule above). With
/// learning disabled every weight is 1 and gain() equals countGain(). Not thread-safe to update;
/// gain() and weight() are const and may be called concurrently.
class VisibilityWeights {
 public:
  VisibilityWeights(const map::VoxelGrid& exploration_grid, VisibilityLearningConfig config);

  /// Records the outcome of a view visited with its camera at `camera_W`: each of `expected` (the
  /// view's expected voxels, taken before the move) that is unknown in `map` now gets one more
  /// miss in the direction camera -> voxel. Returns how many did.
  std::size_t recordVisit(const std::vector<map::VoxelIndex>& expected, const map::OccupancyMap& map,
                          const Vec3& camera_W);

  /// Records one frame's no-return rays, from `origin_W` to each of `ends_W` (rule above): each
  /// exploration voxel a ray crosses that is unknown in `map` (the map after this frame) gets a
  /// no-return miss in the ray's direction, at most one per voxel and frame, and none where the
  /// voxel already holds one within half of no_return_cone_deg (the same evidence again). A
  /// no-return miss weighs miss_discount for views within no_return_cone_deg of it. At most
  /// kNoReturnRaysPerFrame rays are walked, evenly spaced in `ends_W`'s order: a voxel subtends
  /// many pixels, so the rest add nothing. Returns the voxels that got a miss.
  std::size_t recordNoReturn(const Vec3& origin_W, const std::vector<Vec3f>& ends_W, const map::OccupancyMap& map);
  static constexpr std::size_t kNoReturnRaysPerFrame = 20000;
  /// Directions kept per voxel and kind: beyond a handful the weight is ~0 anyway, and the cap
  /// bounds memory and time.
  static constexpr std::size_t kMaxDirections = 16;

  /// The counts of a view with its camera at `camera_W`, each expected voxel weighted
  /// (ViewEvaluation::expected_posterior tells first from posterior).
  Gain gain(const evaluation::ViewEvaluation& e, const Vec3& camera_W) const;
  /// Weight of one exploration voxel seen from `camera_W` (1 outside the grid).
  double weight(const map::VoxelIndex& idx, const Vec3& camera_W) const;
  /// Misses recorded for one voxel, from any direction (visited views' and no-return rays').
  int misses(const map::VoxelIndex& idx) const;
  /// Of those, the no-return rays'.
  int noReturnMisses(const map::VoxelIndex& idx) const;
  /// Voxels with at least one miss of either kind.
  std::size_t discountedVoxels() const { return discounted_; }
  const VisibilityLearningConfig& config() const { return cfg_; }

  /// Miss directions (unit, camera -> voxel) by exploration-grid linear index: the learnt state,
  /// saved with a run so that a resumed run weighs voxels as the uninterrupted one would.
  using MissMap = std::unordered_map<std::uint32_t, std::vector<Vec3f>>;
  const MissMap& missDirections() const { return misses_; }
  /// The no-return misses, the same way (recordNoReturn).
  const MissMap& noReturnDirections() const { return no_return_; }
  /// Replaces the learnt state; InputError for an index outside the grid or an empty entry.
  void restoreMisses(MissMap misses, MissMap no_return = {});

 private:
  map::VoxelGrid grid_;
  VisibilityLearningConfig cfg_;
  double cos_cone_ = 0;
  // Miss directions (unit, camera -> voxel) of the voxels with misses only: a few per voxel and
  // few voxels, so sparse storage keeps memory independent of the grid size.
  MissMap misses_;
  MissMap no_return_;  // recordNoReturn's, with their own cone
  std::size_t discounted_ = 0;
  double cos_no_return_cone_ = 0, cos_half_no_return_cone_ = 0;
  // recordNoReturn's one-entry-per-voxel-and-frame marks (frame counter per grid voxel), kept
  // between calls so that a frame costs no allocation; not part of the learnt state.
  std::vector<std::uint32_t> frame_mark_;
  std::uint32_t frame_ = 0;
};

}  // namespace nbv::scoring
