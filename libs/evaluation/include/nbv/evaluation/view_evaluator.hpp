#pragma once
// Estimating what a camera pose would reveal (paper sections 3.4-3.5): the voxel-sorting ray
// casting of Algorithm 1 and, behind the same interface, the per-pixel ray casting it replaces.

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
#include "nbv/map/unknown_set.hpp"
#include "nbv/evaluation/no_return_space.hpp"
#include "nbv/sensor/camera.hpp"

namespace nbv::evaluation {

/// What one pose is expected to reveal. A voxel is "expected to become known" when it is an
/// unknown voxel of the exploration volume, its centre's depth in the camera lies in
/// (min_range, max_range], and some ray from the camera origin reaches it before any occupied
/// voxel. n_first counts those that are the first such voxel on the ray that registered them,
/// n_posterior those with an unknown exploration voxel (beyond the near plane) before them on it.
struct ViewEvaluation {
  std::size_t n_first = 0, n_posterior = 0;
  /// The voxels counted in n_first + n_posterior, each once, in the order they were registered.
  std::vector<map::VoxelIndex> expected_voxels;
  /// Parallel to expected_voxels: 1 where the voxel was counted in n_posterior, 0 in n_first (so a
  /// scorer can weight single voxels, e.g. by the learnt visibility of the exploration loop).
  std::vector<std::uint8_t> expected_posterior;
  /// Audit trail, filled only when VoxelSortingEvaluator::setRecordRayTargets(true): for each
  /// expected voxel, the target voxel of the ray that registered it.
  std::vector<map::VoxelIndex> registered_by_target;
  /// Voxels a ray reached before any occupied voxel but not counted, because the ray is predicted
  /// to return nothing (the context's NoReturnSpace); each once per pose at most per ray.
  std::size_t no_return_voxels = 0;
  std::size_t ray_steps = 0;       ///< voxels traversed by all rays (DDA steps)
  std::size_t rays_cast = 0;
  std::size_t frustum_voxels = 0;  ///< unknown exploration voxels whose centre is in the frustum
  /// The information-gain value of the metric evaluators (nbv/evaluation/metrics.hpp), what
  /// scoring.type `metric` ranks by; empty for voxel_sorting and per_pixel, which only count.
  std::optional<double> metric;
  std::size_t expected() const { return n_first + n_posterior; }
};

/// Per-voxel layers some evaluators read besides the states (built by EvaluationContext only when
/// an evaluator asks for them, ViewEvaluator::needs()): occupancy probabilities and entropies, the
/// frontier flags, the occlusion distances (nbv/evaluation/metrics.hpp).
/// How the metrics class a voxel by its occupancy probability P_o (never observed: the prior 0.5),
/// the reference code's rule (rpg_ig_active_reconstruction's Utils: p_unknown_lower_bound and
/// p_unknown_upper_bound): unknown when P_o is in [unknown_min, unknown_max], occupied above
/// unknown_max, free below unknown_min. Rays still end at the map's occupied voxels (P_o > 0.5), as
/// the sensor and the reference's castRay do.
struct MetricThresholds {
  double unknown_min = 0.2;
  double unknown_max = 0.8;
};

class CoarseSummary;  // nbv/evaluation/coarse_summary.hpp

struct ContextNeeds {
  bool flags = false;          ///< per-voxel flags (occupied, inside, unknown)
  bool probabilities = false;  ///< and occupancy probabilities and entropies
  bool frontier = false;       ///< and frontier flags
  bool occlusion = false;      ///< and occlusion distances
  MetricThresholds thresholds; ///< the metrics' unknown and occupied classes (flags)
  bool any() const { return flags || probabilities || frontier || occlusion; }
};
struct MapLayers;
namespace detail {
struct ScratchPool;  // view_evaluator.cpp
std::shared_ptr<ScratchPool> makeScratchPool();
}  // namespace detail

/// Per-iteration data shared read-only by all candidate evaluations: the map's grids, a direct
/// pointer to its dense states when the backend has one, and the unknown voxels of the exploration
/// volume with their centres (paper 3.5: "after computing the central point of all unknown
/// voxels"). Build it after the last integrate() of the iteration; it holds a reference to `map`,
/// which must outlive it and not change while it is used. Thread safety: immutable.
class EvaluationContext {
 public:
  /// @param unknown the iteration's snapshot of `map`'s unknown voxels (map::UnknownSet::of(map)),
  /// the one clustering and sampling read.
  /// @param no_return where rays return nothing (nbv/evaluation/no_return_space.hpp), built on
  /// `map`'s grids; nullptr: every ray that reaches a voxel is predicted to return, as in the paper.
  /// Held by reference, like `map`.
  EvaluationContext(const map::OccupancyMap& map, const map::UnknownSet& unknown, const ContextNeeds& needs = {},
                    const NoReturnSpace* no_return = nullptr);
  /// Takes its own snapshot of the unknown voxels (for callers without an iteration's).
  explicit EvaluationContext(const map::OccupancyMap& map, const ContextNeeds& needs = {});

  /// This context on `summary`'s coarse cells, for the coarse-to-fine evaluation
  /// (EvaluationConfig::coarse_factor): a coarse cell's state is its voxels' maximum in the order
  /// free < unknown < occupied (max-pooled: a cell with an occupied voxel occludes, else one with
  /// an unknown exploration voxel is unknown, kWalkNoReturn when one of its unknown voxels is in
  /// the no-return space), its unknown voxels are the coarse exploration cells that are unknown, at
  /// the cells' centres, and fineUnknown() their exact counts (those of occupied cells are not
  /// counted: they lie on a surface, mostly behind it). `summary` must be a
  /// CoarseSummary of this context's map, updated after the map's last change (it is read, not
  /// updated, here); held by reference. O(coarse cells). std::logic_error for a summary of other
  /// grids or a context with metric layers.
  EvaluationContext coarsened(const CoarseSummary& summary) const;
  /// The coarse summary's factor for a coarsened() context, 1 for the map's own grids.
  int factor() const { return factor_; }
  /// Unknown exploration voxels of the map inside exploration cell `cell`: for a coarsened()
  /// context its summary's exact count, for the map's own grids 1 or 0.
  std::uint32_t fineUnknown(const map::VoxelIndex& cell) const;

  const map::OccupancyMap& map() const { return *map_; }
  const map::VoxelGrid& explorationGrid() const { return exploration_grid_; }
  const map::VoxelGrid& filterGrid() const { return filter_grid_; }
  /// Dense filter-grid states, nullptr for backends without them (then state(idx) is used).
  const map::VoxelState* denseStates() const { return dense_; }
  /// Unknown voxels of the exploration volume: exploration-grid linear indices, ascending.
  const std::vector<std::uint32_t>& unknownLinear() const { return unknown_linear_; }
  /// Their centres, structure of arrays (float: the frustum test is the hot loop).
  const std::vector<float>& cx() const { return cx_; }
  const std::vector<float>& cy() const { return cy_; }
  const std::vector<float>& cz() const { return cz_; }
  std::size_t unknownCount() const { return unknown_linear_.size(); }
  /// World box around every occupied voxel of the filter volume outside the exploration grid
  /// (nullopt when there is none). Before a ray enters the exploration grid nothing can be
  /// counted, only occluded, so walks start where the ray first meets this box or the grid.
  const std::optional<Aabb>& outsideOccluderBox() const { return outside_occluders_; }
  /// What a walk needs of each voxel, one byte per voxel of walkGrid() (kWalk* values), built only
  /// when the map has dense states (empty otherwise): the walks read it on a linear index.
  const std::vector<std::uint8_t>& walkCodes() const { return walk_codes_; }
  /// The filter grid padded by two voxels per side: a walk clipped to the filter volume starts and
  /// ends at most one voxel beyond it.
  const map::VoxelGrid& walkGrid() const { return walk_grid_; }
  // Flags: a voxel's code is one of 0, kWalkOccupied, kWalkUnknown or kWalkOutsideUnknown, the
  // last two possibly with kWalkNoReturn; a coarse cell's (coarsened()) also kWalkUnknown with
  // kWalkOutsideUnknown.
  static constexpr std::uint8_t kWalkNothing = 0;   ///< free, outside the filter volume, or (without a no-return space) unknown outside the exploration volume
  static constexpr std::uint8_t kWalkOccupied = 1;  ///< occupied voxel of the filter volume
  static constexpr std::uint8_t kWalkUnknown = 2;   ///< unknown voxel of the exploration volume
  /// With a no-return space only: the unknown voxel is in it.
  static constexpr std::uint8_t kWalkNoReturn = 4;
  /// With a no-return space only: unknown voxel of the filter volume outside the exploration volume.
  static constexpr std::uint8_t kWalkOutsideUnknown = 8;
  /// The no-return space the walks predict returns from (nullptr: none, every ray returns).
  const NoReturnSpace* noReturnSpace() const { return no_return_; }
  /// The layers asked for at construction (nullptr when none were).
  const MapLayers* layers() const { return layers_.get(); }
  /// The evaluators' working memory for this context (thread-safe; freed with the context and
  /// its copies, so an iteration's evaluation memory goes when its context does).
  detail::ScratchPool& scratchPool() const { return *scratch_; }
  /// Bytes that working memory holds now (0 before the first evaluation).
  std::size_t scratchBytes() const;

 private:
  EvaluationContext() = default;
  const map::OccupancyMap* map_ = nullptr;
  const map::VoxelState* dense_ = nullptr;
  int factor_ = 1;
  map::VoxelGrid exploration_grid_, filter_grid_;
  const CoarseSummary* summary_ = nullptr;  // coarsened() only
  const NoReturnSpace* no_return_ = nullptr;
  std::optional<Aabb> outside_occluders_;
  map::VoxelGrid walk_grid_;
  std::vector<std::uint8_t> walk_codes_;
  std::vector<std::uint32_t> unknown_linear_;
  std::vector<float> cx_, cy_, cz_;
  std::shared_ptr<const MapLayers> layers_;
  std::shared_ptr<detail::ScratchPool> scratch_ = detail::makeScratchPool();
};

/// Estimates what a pose would reveal. Thread safety: evaluate() is const and may be called
/// concurrently (the scratch memory is the context's, EvaluationContext::scratchPool).
class ViewEvaluator {
 public:
  virtual ~ViewEvaluator();
  virtual ViewEvaluation evaluate(const EvaluationContext& ctx, const Isometry3& T_W_C) const = 0;
  virtual std::string name() const = 0;
  /// What the context must hold for evaluate(): build it as EvaluationContext(map, needs()).
  virtual ContextNeeds needs() const { return {}; }
};

struct EvaluationConfig;

/// One `evaluation.type`: its name, written only here (the registry's table in
/// view_evaluator.cpp, the metrics' in metrics.cpp), and how to build it.
struct EvaluatorEntry {
  std::string name;
  std::string description;  ///< one line, for listings and docs/STRATEGIES.md
  bool has_metric = false;  ///< its evaluations fill ViewEvaluation::metric (scoring.type metric ranks by it)
  std::function<std::unique_ptr<ViewEvaluator>(const EvaluationConfig&, const sensor::CameraIntrinsics&)> make;
};
/// Every view evaluator, in listing order: voxel_sorting (Algorithm 1), per_pixel, then the metrics
/// of nbv/evaluation/metrics.hpp. The allowed values of `evaluation.type`, makeEvaluator's error and
/// the docs are read from it.
const Registry<EvaluatorEntry>& evaluators();

/// `evaluation:` section of a config.
struct EvaluationConfig {
  /// A name of evaluators(): Algorithm 1, the per-pixel reference, or a metric.
  std::string type = "voxel_sorting";
  int pixel_stride = 1;                ///< per-pixel evaluators: one ray every `pixel_stride` pixels per axis
  unsigned threads = 0;                ///< evaluateAll threads, 0 = all cores
  MetricThresholds metric_thresholds;  ///< the metrics' voxel classes (not Algorithm 1's counts)
  /// Coarse-to-fine (voxel_sorting only): every candidate is evaluated on
  /// EvaluationContext::coarsened(coarse_factor), its counts the fine unknown voxels of the coarse
  /// cells it registers, and the coarse_top_k best of that ranking again on the map itself, so the
  /// chosen view's counts are exact. 1: every candidate exactly (the paper).
  int coarse_factor = 1;
  int coarse_top_k = 16;
  /// With coarse_factor > 1: also evaluate every candidate exactly and record whether the view
  /// ranked first is the same (IterationRecord::coarse_agreed); for measuring, it costs both.
  bool coarse_check = false;
  bool coarseToFine() const { return coarse_factor > 1 && type == "voxel_sorting"; }

  /// Throws InputError "<where>: <key>: ..." for the first value its declaration rejects.
  void validate(const std::string& where) const;
};

/// The `evaluation:` section, one line per field (nbv/core/config.hpp).
template <class V>
void declare(V& v, EvaluationConfig& c) {
  using config::Check;
  v("type", c.type,
    "the view evaluator: Algorithm 1, the per-pixel reference, or a per-pixel metric (docs/STRATEGIES.md)",
    Check::oneOf(evaluators().names()));
  v("pixel_stride", c.pixel_stride, "per-pixel evaluators (per_pixel and the metrics): one ray every this many pixels per axis",
    Check::atLeast(1));
  v("threads", c.threads, "evaluateAll threads, 0 = all cores");
  v("metric_unknown_min", c.metric_thresholds.unknown_min,
    "metrics: a voxel whose occupancy probability is in [metric_unknown_min, metric_unknown_max] is unknown, "
    "below it free (the reference code's p_unknown_lower_bound)",
    Check::range(0.0, 0.5));
  v("metric_unknown_max", c.metric_thresholds.unknown_max,
    "metrics: above this occupancy probability a voxel is occupied (rear side end points, VGAF); the reference "
    "code's p_unknown_upper_bound",
    Check::range(0.5, 1.0));
  v("coarse_factor", c.coarse_factor,
    "voxel_sorting: evaluate every candidate on the map coarsened this many times per axis (max-pooled, exact unknown "
    "counts per coarse cell), then the coarse_top_k best exactly; 1 = every candidate exactly, the paper",
    Check::range(1, 8));
  v("coarse_top_k", c.coarse_top_k, "with coarse_factor > 1: how many of the coarse ranking's best are evaluated again exactly",
    Check::atLeast(1));
  v("coarse_check", c.coarse_check,
    "with coarse_factor > 1: also evaluate every candidate exactly and record whether the first-ranked view is the "
    "same (coarse_agreed in the iteration records); doubles the evaluation time");
}
/// Errors in a file name the key path ("evaluation.type").
constexpr config::ErrorStyle errorStyle(const EvaluationConfig*) { return config::ErrorStyle::KeyPath; }

/// Reads an `evaluation:` section; unknown keys and bad values are InputErrors.
EvaluationConfig loadEvaluationConfig(const YamlReader& section);

/// evaluators().get(config.type).make(config, camera): InputError naming the type and the known
/// ones when it is unknown.
std::unique_ptr<ViewEvaluator> makeEvaluator(const EvaluationConfig& config,
                                             const sensor::CameraIntrinsics& camera);

/// Algorithm 1 (paper 3.5), voxel-based ray casting:
///  1. unknown exploration voxels whose centre lies in the frustum (image bounds, depth in
///     [min_range, max_range]);
///  2. sorted by distance to the camera origin, furthest first, ties by linear index;
///  3. for each one not yet visited, one ray from the origin through its centre, walked by 3D DDA
///     on the world-aligned grid from the origin to the far end of the frustum (depth max_range).
///     We walk past the target, as OctoMap's castRay to "ray_endpoint" does: unknown voxels
///     beyond the target are seen by the same beam. Parts of the ray that cannot change the
///     result are skipped: beyond the exploration grid nothing is counted, and before it only an
///     occupied voxel matters, so the walk starts where the ray meets the exploration grid or the
///     box of the occupied voxels outside it (EvaluationContext::outsideOccluderBox), whichever
///     comes first, and ends where it leaves the exploration grid.
///     Given a NoReturnSpace (EvaluationContext), a ray that registered voxels and left the
///     exploration grid without meeting an occupied voxel is followed on to its far end or the
///     filter volume's edge; when it is predicted to return nothing (no_return_space.hpp) its
///     registrations are taken back (those voxels stay visited, and a later ray may register them).
///     Every unknown exploration voxel passed is marked visited (no ray of its own); those with
///     centre depth in (min_range, max_range] are registered in passing order (first / posterior)
///     unless registered before. After an occupied voxel (any voxel of the filter volume) the ray
///     is still walked, marking voxels visited but not registering them, up to where every voxel
///     left on it lies further from the camera than the ray's target (those were sorted before the
///     target, so their marks could no longer change which rays are cast).
/// The walks use the project's one ray walker (nbv/map/ray_walker.hpp).
/// Reads the map's dense states when it has them, else map.state(idx) (same algorithm).
class VoxelSortingEvaluator final : public ViewEvaluator {
 public:
  explicit VoxelSortingEvaluator(const sensor::CameraIntrinsics& camera);
  ViewEvaluation evaluate(const EvaluationContext& ctx, const Isometry3& T_W_C) const override;
  static constexpr const char* kType = "voxel_sorting";  ///< its evaluation.type
  std::string name() const override { return kType; }
  /// Forces the map.state(idx) path even when dense states exist (benchmarks, agreement tests).
  void setForceStateQueries(bool on) { force_state_queries_ = on; }
  /// Fills ViewEvaluation::registered_by_target (tests and audits).
  void setRecordRayTargets(bool on) { record_targets_ = on; }

 private:
  sensor::CameraIntrinsics camera_;
  bool force_state_queries_ = false;
  bool record_targets_ = false;
};

/// Reference: one ray per camera pixel (every `pixel_stride`-th pixel per axis), walked until the
/// first occupied voxel, the far end of the frustum or the filter volume's edge; unknown
/// exploration voxels with centre depth in (min_range, max_range] are counted once per pose, the
/// first crossing deciding first / posterior.
class PerPixelEvaluator final : public ViewEvaluator {
 public:
  PerPixelEvaluator(const sensor::CameraIntrinsics& camera, int pixel_stride = 1);
  ViewEvaluation evaluate(const EvaluationContext& ctx, const Isometry3& T_W_C) const override;
  static constexpr const char* kType = "per_pixel";  ///< its evaluation.type
  std::string name() const override { return pixel_stride_ == 1 ? kType : kType + std::string("_stride") + std::to_string(pixel_stride_); }
  /// The rays walked, in C with z = 1: CameraIntrinsics::pixelRays(pixel_stride), the renderer's.
  const std::vector<Vec3>& pixelRays() const { return rays_C_; }

 private:
  sensor::CameraIntrinsics camera_;
  int pixel_stride_;
  std::vector<Vec3> rays_C_;  // unnormalised pixel rays, z = 1
};

/// Evaluates every pose; result i belongs to poses[i] whatever the thread count (0 = all cores).
std::vector<ViewEvaluation> evaluateAll(const ViewEvaluator& evaluator, const EvaluationContext& ctx,
                                        const std::vector<Isometry3>& poses, unsigned threads);

/// Lower bound for any frustum-based evaluation, for the benchmarks: touches every voxel of the
/// exploration grid once with the frustum test and returns how many centres are inside.
std::size_t frustumTouchBound(const map::VoxelGrid& exploration_grid,
                              const sensor::CameraIntrinsics& camera, const Isometry3& T_W_C);

/// True when the ray from `origin_W` to the centre of `target` (filter-grid voxels) passes an
/// occupied voxel before reaching `target` (brute-force visibility for tests and audits).
bool occludedOnSegment(const map::OccupancyMap& map, const Vec3& origin_W, const map::VoxelIndex& target);

/// Calls visit(idx) for each voxel the segment a -> b passes through, in order, until visit returns
/// false or the voxel containing b is reached (Amanatides-Woo 3D DDA on the world-aligned grid).
/// Returns the number of voxels visited.
template <typename Visit>
std::size_t walkSegment(const Vec3& a, const Vec3& b, double resolution, Visit&& visit);

}  // namespace nbv::evaluation

#include "nbv/evaluation/detail/dda.hpp"
