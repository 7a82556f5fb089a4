#pragma once
// The per-pixel information-gain metrics of Delmerico, Isler, Sabzevari and Scaramuzza, "A
// comparison of volumetric information gain metrics for active 3D object reconstruction",
// Autonomous Robots 42 (2018), as implemented by their
// reference code uzh-rpg/rpg_ig_active_reconstruction (ig_active_reconstruction_octomap/.../ig/*),
// plus a frontier count, each behind the ViewEvaluator interface over our map.
//
// Common to all of them (docs/STRATEGIES.md has the table):
//  - Rays: one per pixel (every pixel_stride-th per axis), from the camera origin through the
//    pixel centre, as PerPixelEvaluator casts them. The reference casts each ray to its first
//    occupied voxel (castRay ignoring unknown cells), or to max_ray_depth when it hits none, and
//    hands the occupied voxel to the metric as the ray's "end point". Ours end the same way, with
//    the depth camera's far plane (depth max_range_m) as the max ray depth, at the edge of the
//    exploration volume, and at any occupied voxel of the filter volume (as the sensor would).
//  - Measurements: only voxels of the exploration volume whose centre depth is in (min_range,
//    max_range] carry information; the others are transparent (an occupied one still ends the ray,
//    contributing nothing).
//  - Classes (the reference's Utils, EvaluationConfig::metric_thresholds): a voxel whose P_o is in
//    the band [0.2, 0.8] is unknown to the metrics (a never-observed voxel has the prior 0.5; a
//    voxel seen free once, P_o 0.4, or a surface seen once, 0.7, is still unknown), above 0.8
//    occupied, below 0.2 free. Rays end at the map's occupied voxels (P_o > 0.5), as the sensor
//    and the reference's castRay; an end point counts as an occupied surface (RSV, RSE, VGAF) only
//    above 0.8. Algorithm 1's counts and the stop rule keep the map's own classes.
//  - Probabilities: P_o from OccupancyMap::logOdds, p = 1 / (1 + exp(-l)); unknown voxels take the
//    reference's prior p_unknown_prior = 0.5. Entropy in nats: H(x) = -P_o ln P_o - (1 - P_o) ln(1 - P_o).
//  - Visibility likelihood, two conventions, both named (docs/STRATEGIES.md):
//      oa, uv, rse:   P_v(x_n) = prod_{i<n} P_o(x_i), the reference code's (p_vis_ *= p_occ;
//                     its issue #9), the one its published results came from;
//      oa_paper, uv_paper, rse_paper: P_v(x_n) = prod_{i<n} (1 - P_o(x_i)), as the paper writes it.
//    Under the paper's form a ray's sum of P_v H tends to H(p)/p through space of P_o = p: 3.07
//    through clamped free space (p 0.1192), 1.39 through unknown space, so views through known
//    free space outscore views into the unknown; the reference's product damps a ray after a few
//    free voxels instead.
//  - Gain of a view: G_v = sum over the view's rays of the ray's sum of I(x), so a voxel
//    met by several rays counts once per ray, as in the reference (except for frontier, which
//    counts distinct voxels).
//  - Occlusion (PC, VGAF): the reference marks, at every scan insertion, the unknown voxels up to
//    occlusion_update_dist_m = 0.3 m behind each measured point along its sensor ray with their
//    step distance from the point (occDist, the smallest over scans) and gives them maxDist = 2 x
//    0.3 m / resolution cells. Our map keeps no per-scan record, so the context derives the same
//    band from the current map: an unknown exploration voxel is occluded at distance d when its
//    6-connected (DDA step, L1) distance to the nearest occupied exploration voxel is d <= 0.3 m /
//    resolution (unknown voxels cannot lie in front of a surface seen from there: the ray carved
//    them free). maxDist follows the reference.
//
// Every metric evaluator also fills n_first / n_posterior and expected_voxels exactly as
// VoxelSortingEvaluator does (it runs Algorithm 1 for them), so the stop rule (the Eq. 2 score of
// those counts under stop.score_threshold) is the paper's and default's, whatever ranks the views.
// Algorithm 1 is far cheaper than a second per-pixel walk (docs/STRATEGIES.md, Cost), and it counts
// every unknown voxel of the frustum, not only those a subsampled ray grid meets.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "nbv/evaluation/view_evaluator.hpp"

namespace nbv::evaluation {

/// The metrics (evaluation.type in parentheses).
enum class Metric {
  OcclusionAware,          ///< (oa)   occlusion aware VI: I_o(x) = P_v(x) H(x), every measurement on the ray (reference P_v)
  OcclusionAwarePaper,     ///< (oa_paper) the same with the paper's P_v
  UnobservedVoxel,         ///< (uv)   unobserved voxel VI: I_u(x) = P_v(x) H(x) if x is unknown, else 0 (reference P_v)
  UnobservedVoxelPaper,    ///< (uv_paper) the same with the paper's P_v
  RearSideVoxel,           ///< (rsv)  rear side voxel VI: I_b(x) = 1 if x is an occupied end point directly after an unknown voxel on the ray
  RearSideEntropy,         ///< (rse)  rear side entropy VI: P_v H summed over the unknown run just before an occupied end point, plus the end point's (reference P_v)
  RearSideEntropyPaper,    ///< (rse_paper) the same with the paper's P_v
  ProximityCount,          ///< (pc)   proximity count VI: I_p(x) = maxDist - occDist(x) for occluded unknown x
  VasquezGomezAreaFactor,  ///< (vgaf) Vasquez-Gomez area factor: f(occupied share; 0.2) + f(occplane share; 0.8) of the rays (Vasquez-Gomez et al. 2014)
  AverageEntropy,          ///< (ae)   average entropy: mean H over the voxels of the rays that end on an occupied voxel
  Frontier,                ///< (frontier) distinct frontier voxels (free, 6-adjacent to unknown) the rays reach
};

/// The metric an evaluation.type names, nullopt for voxel_sorting, per_pixel and unknown names.
std::optional<Metric> metricFromType(const std::string& evaluation_type);
/// Its evaluation.type ("oa", ...).
const char* typeName(Metric m);
/// The registry entries of the metrics (evaluators() appends them after the counting evaluators).
std::vector<EvaluatorEntry> metricEvaluators();
/// The metrics' evaluation.type names as text ("oa, uv, ... or frontier").
std::string metricTypesText();
/// True when evaluators of this evaluation.type fill ViewEvaluation::metric.
inline bool hasMetric(const std::string& evaluation_type) { return metricFromType(evaluation_type).has_value(); }

/// Constants of the reference implementation (its defaults; not run-config keys).
struct MetricConstants {
  static constexpr double kUnknownPrior = 0.5;         ///< p_unknown_prior
  static constexpr double kOcclusionDistM = 0.3;       ///< occlusion_update_dist_m
  static constexpr double kVgafOccupiedAlpha = 0.2;    ///< p_occupied_des_: desired fraction of occupied hits
  static constexpr double kVgafOccplaneAlpha = 0.8;    ///< p_occplane_des_: desired fraction of occplane hits
};

/// Entropy of a binary variable with probability p, in nats; 0 at p = 0 or 1.
double entropy(double p);
/// Vasquez-Gomez's area factor f(x; alpha): 0 at x = 0 and 1, its maximum 1 at x = alpha, cubic on
/// each side (f = -2x^3/alpha^3 + 3x^2/alpha^2 for x <= alpha; the reference's mirror cubic above).
double areaFactor(double x, double alpha);

/// The layers EvaluationContext builds for ContextNeeds. Voxel flags on the context's walk grid,
/// values on the exploration grid (linear indices).
struct MapLayers {
  static constexpr std::uint8_t kOccupied = 1;  ///< occupied voxel of the filter volume
  static constexpr std::uint8_t kInside = 2;    ///< voxel of the exploration volume
  static constexpr std::uint8_t kUnknown = 4;   ///< unknown voxel of the exploration volume
  static constexpr std::uint8_t kFrontier = 8;  ///< free exploration voxel with an unknown exploration 6-neighbour (needs.frontier)
  static constexpr std::uint8_t kOccluded = 16; ///< unknown exploration voxel with occ_dist > 0 (needs.occlusion)
  static constexpr std::uint8_t kNever = 32;    ///< never-observed exploration voxel (the map's Unknown)
  static constexpr std::uint8_t kSurface = 64;  ///< exploration voxel above thresholds.unknown_max (occupied to the metrics)
  std::vector<std::uint8_t> flags;
  std::vector<float> p_occ;             ///< P_o (0.5 for unknown), when needs.probabilities
  std::vector<float> entropy;           ///< H(P_o), when needs.probabilities
  std::vector<std::uint8_t> occ_dist;   ///< occlusion distance in cells, 0 = not occluded, when needs.occlusion
  double max_dist = 0;                  ///< maxDist of PC, cells
  bool has_frontier = false;            ///< kFrontier flags were computed
};

/// Builds the layers of `map` for `needs` (walk_grid: EvaluationContext::walkGrid()).
MapLayers buildMapLayers(const map::OccupancyMap& map, const map::VoxelGrid& walk_grid, const ContextNeeds& needs);

/// One metric, per-pixel ray casting (see the file comment); fills ViewEvaluation::metric and
/// Algorithm 1's counts. Thread safety: evaluate() is const and may be called concurrently.
class MetricEvaluator final : public ViewEvaluator {
 public:
  MetricEvaluator(Metric metric, const sensor::CameraIntrinsics& camera, int pixel_stride = 1,
                  MetricThresholds thresholds = {});
  ViewEvaluation evaluate(const EvaluationContext& ctx, const Isometry3& T_W_C) const override;
  std::string name() const override { return typeName(metric_); }
  ContextNeeds needs() const override;
  Metric metric() const { return metric_; }
  /// The metric's rays, in C with z = 1: CameraIntrinsics::pixelRays(pixel_stride), the renderer's.
  const std::vector<Vec3>& pixelRays() const { return rays_C_; }
  /// The metric alone (no counts), for tests and benchmarks; ray_steps receives the metric
  /// walk's DDA steps when given.
  double metricValue(const EvaluationContext& ctx, const Isometry3& T_W_C, std::size_t* ray_steps = nullptr) const;

 private:
  Metric metric_;
  MetricThresholds thresholds_;
  sensor::CameraIntrinsics camera_;
  VoxelSortingEvaluator counts_;
  std::vector<Vec3> rays_C_;  // unnormalised pixel rays, z = 1 (PerPixelEvaluator's)
};

}  // namespace nbv::evaluation
