#pragma once
// Conditional randomized view sampling (paper 3.3, Eq. 1): positions at random within the arm's
// reach, each looking at the centroid of an unknown-voxel cluster, kept when the arm can reach the
// exact camera pose and the view sees at least one unknown voxel.

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "nbv/core/rng.hpp"
#include "nbv/core/types.hpp"
#include "nbv/core/config.hpp"
#include "nbv/map/clusters.hpp"
#include "nbv/map/occupancy_map.hpp"
#include "nbv/map/unknown_set.hpp"
#include "nbv/robot/robot_model.hpp"
#include "nbv/sensor/camera.hpp"

namespace nbv::views {

/// `sampling:` section. Positions are drawn uniformly in a spherical shell about the shoulder
/// point T_W_B * shoulder_offset_B between min_reach_m and max_reach_m.
struct SamplingConfig {
  /// N of Eq. 1. The paper uses 150 (configs/paper.yaml). The default, 600, is chosen by
  /// measurement (docs/EXPLORATION.md, issue 22): every measured run of the built-in and open
  /// scenes ends at >= 98.98 % observable known with no more views than at 150, for about 4x the
  /// evaluation per iteration, which stays well under a second at 40 mm.
  int n_candidates = 600;
  /// How N is shared among the clusters (clusterQuotas). "equal": Eq. 1, N / N_clusters each
  /// (the paper). Beyond the paper: "size", in proportion to the cluster's size; "sqrt_size", in
  /// proportion to its square root (a 4-voxel cluster gets fewer than a 4,000-voxel one, but not
  /// 1/1000 of them). The size is the voxel count, or what the caller passes as the clusters'
  /// weights (the loop: each voxel weighted by its prediction history, learnt_size /
  /// learnt_sqrt_size). Every cluster keeps at least one.
  std::string quota = "equal";
  int max_attempts_per_candidate = 40;   ///< a cluster with quota q gets q * this attempts
  /// What each attempt looks at. "centroid": its cluster's centroid (paper 3.3). "cluster_voxel":
  /// an unknown voxel of its cluster drawn at random, so that the views of a cluster larger than
  /// what one frustum covers from within the arm's reach spread over it (a short-reach arm looking
  /// at a deep cluster's centroid sees only its middle). "frontier_voxel": an unknown voxel of the
  /// cluster with a free 6-neighbour, drawn at random (the centroid when it has none). "reach"
  /// (the default): the centroid when the reach shell (max_reach_m from the shoulder) reaches the
  /// exploration volume's top face, else frontier_voxel's: an arm that can raise its camera to
  /// the volume's top keeps the paper's rule, a shorter one aims where its views can see.
  std::string look_at = "reach";
  bool front_hemisphere = true;          ///< paper 3.3: keep the arm from occluding the volume
  /// Direction of the front hemisphere; none = horizontal direction from the shoulder to the
  /// exploration volume's centre (so it works for any scene placement).
  std::optional<Vec3> front_direction_W;
  Vec3 shoulder_offset_B = Vec3::Zero();  ///< reach-shell centre in the base frame
  double min_reach_m = 0.35;
  std::optional<double> max_reach_m;     ///< none = robot.reachRadius()
  double min_height_m = 0.05;            ///< world z the camera must stay above (floor, table)
  std::optional<double> min_distance_to_target_m;  ///< camera to cluster centroid; none = camera min range
  int ik_max_restarts = 5;               ///< random IK restarts after the seeded attempt
  unsigned threads = 0;                  ///< 0 = all cores; results do not depend on it
  /// The exploration loop drops the candidates whose camera lies within this distance of a view
  /// it has visited (the start pose included): the reference harness's discard_visited on our
  /// continuous view space (`nbv compare --protocol budget:N`). 0 = off (the default).
  double exclude_visited_m = 0;

  void validate(const std::string& where) const;
};

/// The `sampling:` section (paper 3.3), one line per field (nbv/core/config.hpp).
template <class V>
void declare(V& v, SamplingConfig& c) {
  using config::Check;
  // Caps (issue 24): each candidate is sampled, solved by IK and ray cast every iteration, so 10^4
  // already takes minutes per iteration; beyond that a value is a typo, not a plan.
  v("n_candidates", c.n_candidates, "N of Eq. 1: candidate views per iteration (at most 10000)",
    Check::range(1, 10000));
  v("quota", c.quota, "how N is shared among clusters: equal (Eq. 1), or by size, sqrt_size, learnt_size, learnt_sqrt_size",
    Check::oneOf({"equal", "size", "sqrt_size", "learnt_size", "learnt_sqrt_size"}));
  v("max_attempts_per_candidate", c.max_attempts_per_candidate,
    "a cluster with quota q gets q x this attempts (at most 10000)", Check::range(1, 10000));
  v("look_at", c.look_at,
    "what an attempt looks at: centroid (its cluster's, paper 3.3), cluster_voxel (a random unknown voxel of its "
    "cluster), frontier_voxel (a random unknown voxel of its cluster next to a free one) or reach (the centroid when "
    "the reach shell reaches the exploration volume's top face, else frontier_voxel's)",
    Check::oneOf({"centroid", "cluster_voxel", "frontier_voxel", "reach"}));
  v("front_hemisphere", c.front_hemisphere, "keep views in front of the arm (paper 3.3)");
  v("front_direction_W", c.front_direction_W,
    "front direction; none = horizontal, shoulder to the volume's centre", Check::nonZero());
  v("shoulder_offset_B", c.shoulder_offset_B, "reach-shell centre in the base frame, m");
  v("min_reach_m", c.min_reach_m, "camera distance from the shoulder, lower bound", Check::atLeast(0));
  v("max_reach_m", c.max_reach_m, "camera distance from the shoulder, upper bound; none = the robot's reach");
  v("min_height_m", c.min_height_m, "world z the camera must stay above (floor, table)");
  v("min_distance_to_target_m", c.min_distance_to_target_m,
    "camera to cluster centroid, lower bound; none = the camera's min range", Check::atLeast(0));
  v("ik_max_restarts", c.ik_max_restarts, "random IK restarts after the seeded attempt", Check::atLeast(0));
  v("threads", c.threads, "0 = all cores; results do not depend on it");
  v("exclude_visited_m", c.exclude_visited_m,
    "the loop drops candidates whose camera is within this distance of a visited view's (the start included); 0 = off",
    Check::atLeast(0));
  v.rule("max_reach_m", !c.max_reach_m || *c.max_reach_m > c.min_reach_m,
         "must exceed min_reach_m, got " + config::num(c.max_reach_m.value_or(0)));
}

/// Reads a `sampling:` section; unknown keys and bad values are InputErrors naming the key.
SamplingConfig loadSamplingConfig(const YamlReader& section);

/// A reachable, plausible camera pose and the joints that reach it.
struct Candidate {
  Isometry3 T_W_C = Isometry3::Identity();
  VectorX joints;
  int cluster = -1;  ///< index into the clusters it was aimed at
};

/// Why attempts were rejected (each attempt counts once, for the first failing test in the
/// order hemisphere, height, distance, plausibility, reach, goal validity).
struct SamplingStats {
  std::size_t attempts = 0, unreachable = 0, implausible = 0, out_of_hemisphere = 0, too_close = 0,
              too_low = 0;
  /// Reachable poses none of whose IK solutions passed the goal check (GoalCheck).
  std::size_t goal_in_collision = 0;
  std::vector<int> quota_per_cluster;  ///< clusterQuotas (Eq. 1: max(1, round(N / N_clusters)) each)
  std::vector<int> kept_per_cluster;
};

struct SamplingResult {
  std::vector<Candidate> candidates;  ///< cluster by cluster, in attempt order
  SamplingStats stats;
};

/// Eq. 1: poses per cluster, round(n_poses / n_clusters), at least 1 (0 when there are no clusters).
int posesPerCluster(int n_poses, std::size_t n_clusters);

/// Each cluster's quota of candidates (SamplingConfig::quota): "equal" gives posesPerCluster() to
/// every cluster (Eq. 1); "size" / "learnt_size" give max(1, round(N x s_c / sum s)) with s_c the
/// cluster's size, "sqrt_size" / "learnt_sqrt_size" the same with sqrt(s_c), so the total stays
/// near N (1 each when every size is 0). InputError for another rule or a negative size.
std::vector<int> clusterQuotas(int n_poses, const std::vector<double>& cluster_sizes, const std::string& rule);
/// Whether the rule wants the caller's learnt cluster weights (learnt_*), not the voxel counts.
inline bool quotaUsesLearntSizes(const std::string& rule) { return rule.rfind("learnt_", 0) == 0; }

/// Paper 3.3 orientation: z from `position_W` towards `target_W`, y = z x r for the random unit
/// vector r, x = y x z. Draws r from rng until z x r is not degenerate.
Isometry3 lookAtPose(const Vec3& position_W, const Vec3& target_W, Rng& rng);

/// How far the robot's reach shell (SamplingConfig::max_reach_m, none = robot.reachRadius(), about
/// the shoulder T_W_B * shoulder_offset_B) reaches past the exploration volume's top face: the
/// shell's radius less the distance from the shoulder to the face's nearest point, m. Negative
/// when the shell misses the top face: look_at "reach" then aims at frontier voxels (docs/ROBOT.md,
/// Where the arm stands: the FR3 on a pedestal in front of the shelf).
double reachPastVolumeTop(const robot::RobotModel& robot, const SamplingConfig& cfg, const Aabb& volume);

/// Accepts or rejects a goal configuration (the planner's own collision check, so that every
/// candidate can be planned to). Called concurrently: it must be thread-safe.
using GoalCheck = std::function<bool(const VectorX& q)>;

/// Samples up to clusterQuotas() candidates for each cluster (Eq. 1), drawing until each
/// cluster's quota is met or its attempt budget is spent. A pose counts only when some IK
/// solution passes `goal_valid` (empty: every solution passes); the candidate's joints are the
/// valid solution nearest to `current_joints` (RobotModel::inverseKinematicsAll). Attempt k of
/// cluster c uses rng-derived stream (c, k), and attempts are judged in order, so the same rng
/// state gives the same candidates for any thread count. Advances `rng` by one draw.
/// `cluster_weights` (one per cluster, or empty for the voxel counts) are the sizes of the
/// learnt_* quota rules; InputError when non-empty with another length.
SamplingResult sampleViews(const map::OccupancyMap& map, const std::vector<map::Cluster>& clusters,
                           const robot::RobotModel& robot, const sensor::CameraIntrinsics& camera,
                           const VectorX& current_joints, const SamplingConfig& cfg, Rng& rng,
                           const GoalCheck& goal_valid = {}, const std::vector<double>& cluster_weights = {});
/// Same, with the iteration's snapshot of the map's unknown voxels (map::UnknownSet::of(map)): a
/// pose is plausible when it sees one of them.
SamplingResult sampleViews(const map::OccupancyMap& map, const map::UnknownSet& unknown,
                           const std::vector<map::Cluster>& clusters, const robot::RobotModel& robot,
                           const sensor::CameraIntrinsics& camera, const VectorX& current_joints,
                           const SamplingConfig& cfg, Rng& rng, const GoalCheck& goal_valid = {},
                           const std::vector<double>& cluster_weights = {});

/// Why a camera pose someone placed (not sampled) is not a view the loop can go to: the sampler's
/// own tests of a position and a pose, in its order (checkViewPose).
enum class PoseRefusal {
  None,
  OutsideReach,     ///< outside the reach shell about the shoulder (min_reach_m .. max_reach_m)
  OutOfHemisphere,  ///< behind the arm (front_hemisphere)
  TooLow,           ///< below min_height_m
  Unreachable,      ///< no IK solution
  GoalInCollision,  ///< IK solutions, none of which passes the goal check
};

/// What checkViewPose found.
struct PoseCheck {
  PoseRefusal refusal = PoseRefusal::None;
  VectorX joints;            ///< refusal None: the valid IK solution nearest the current joints
  VectorX nearest_solution;  ///< GoalInCollision (and None): the IK solution nearest the current joints
  double shoulder_distance_m = 0;         ///< the camera's distance from the reach shell's centre
  std::pair<double, double> reach_m{0, 0};  ///< the reach shell's radii
};

/// The sampler's tests (the reach shell, the front hemisphere, the minimum height, IK, the goal
/// check) applied to a given camera pose, as sampleViews applies them to a drawn one: a view a
/// person placed passes the tests every sampled candidate passed. The distance to a target and
/// the plausibility (sees an unknown voxel) are the sampler's way of drawing, not tests of a view,
/// and are not applied. Same (pose, joints, rng state), same answer.
PoseCheck checkViewPose(const map::OccupancyMap& map, const robot::RobotModel& robot,
                        const sensor::CameraIntrinsics& camera, const VectorX& current_joints,
                        const SamplingConfig& cfg, const Isometry3& T_W_C, Rng& rng, const GoalCheck& goal_valid = {});

}  // namespace nbv::views
