#pragma once
// A serial arm read from URDF (urdfdom), its kinematic chain in orocos-KDL, the camera mounted on
// the tool flange, and simple per-link collision shapes for planning. KDL and urdfdom types stay
// in the .cpp.

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nbv/core/rng.hpp"
#include "nbv/core/types.hpp"

namespace nbv::robot {

/// One collision primitive attached to a link, from the URDF's <collision> elements.
/// Capsules are URDF cylinders with hemispherical caps (radius added at both ends), which bound
/// the link more tightly than boxes while keeping distance tests cheap.
struct CollisionShape {
  enum class Type { Sphere, Capsule, Box };
  Type type = Type::Sphere;
  std::string link;              ///< link the shape is attached to
  Isometry3 T_L_S = Isometry3::Identity();  ///< shape frame in link frame; capsule axis = z
  double radius_m = 0;           ///< sphere, capsule
  double length_m = 0;           ///< capsule: distance between the two cap centres
  Vec3 size_m = Vec3::Zero();    ///< box: full extents
  /// Index into RobotModel::collisionMeshes() of the URDF <mesh> this shape is part of the cover
  /// of; -1 for a URDF primitive (sphere, cylinder, box).
  int mesh = -1;

  /// This shape grown by pad_m: the one padding rule of every collision test (the planner's map
  /// and self tests, the FCL reference, the judge). Sphere and capsule radii grow by pad_m, box
  /// full extents by 2 * pad_m (a box stays a box, with sharp corners: a slight superset of the
  /// Minkowski sum); the capsule length and the shape frame are unchanged.
  CollisionShape padded(double pad_m) const;
};

/// A URDF <collision><mesh> as read (assimp), scaled and placed in its link's frame: the original
/// geometry that the engine's tests see only through its capsule cover (collisionShapes() entries
/// with `mesh` set), kept for the references that test the cover (FCL on the meshes) and for the
/// ground-truth judge.
struct CollisionMesh {
  std::string link;
  std::string file;                          ///< absolute path of the mesh file
  std::vector<Vec3> vertices_L;              ///< link frame (URDF origin and scale applied)
  std::vector<std::array<int, 3>> triangles;
};

/// Inverse-kinematics options. The tolerances apply to every solver; the restart and iteration
/// fields only to the numerical (KDL) solver — the analytic UR solver always enumerates every branch.
struct IkOptions {
  int max_restarts = 30;
  double position_tolerance_m = 1e-6;
  double orientation_tolerance_rad = 1e-6;
  int max_iterations = 500;
  /// KDL only, inverseKinematics() only: keep restarting until this many solutions are found (or
  /// restarts run out) and return the one closest to the seed; 1 = the first verified solution
  /// (fastest). inverseKinematicsAll() always runs every restart.
  int solutions_to_compare = 1;
};

/// Which inverse-kinematics solver a RobotModel uses (robot YAML `kinematics.ik`).
enum class IkSolver {
  Kdl,  ///< numerical: KDL Levenberg-Marquardt from the seed plus random restarts (any serial arm)
  Ur,   ///< closed form for UR-type arms (6R, shoulder offset, three parallel axes), all 8 branches
};

/// Standard-DH lengths of a UR-type arm, `T_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)` with
/// alpha = (pi/2, 0, 0, pi/2, -pi/2, 0) and a1 = d2 = d3 = a4 = a5 = a6 = 0 (metres).
struct UrDhParameters {
  double d1 = 0, a2 = 0, a3 = 0, d4 = 0, d5 = 0, d6 = 0;
};

/// Robot YAML `kinematics:` section. For `Ur`, the analytic model is
/// T_base_tip(q) = T_base_dh0 * DH(q) * T_dh6_tip; RobotModel checks it against the URDF chain.
struct KinematicsConfig {
  IkSolver ik = IkSolver::Kdl;
  UrDhParameters dh;                             ///< used by IkSolver::Ur
  Isometry3 T_base_dh0 = Isometry3::Identity();  ///< DH frame 0 in base_link
  Isometry3 T_dh6_tip = Isometry3::Identity();   ///< tip_link in DH frame 6
};

/// Robot description file (robots/<name>.yaml): the URDF, the chain's base and tip links, the
/// hand-eye transform T_flange_camera and the IK solver.
struct RobotConfig {
  std::string file;            ///< the YAML it was loaded from (error messages); empty when built in code
  std::string urdf_file;       ///< absolute after loading
  std::string base_link = "base_link";
  std::string tip_link = "tool0";
  Isometry3 T_F_C = Isometry3::Identity();  ///< camera optical frame in flange frame
  KinematicsConfig kinematics;
  /// Robot YAML `joint_limits: {<joint>: {velocity: rad/s, acceleration: rad/s^2}}`, by joint
  /// name; a value <= 0 or absent = not given. A URDF has no acceleration limits; a velocity here
  /// can only tighten the URDF's.
  std::vector<std::pair<std::string, std::pair<double, double>>> joint_limits;  ///< (velocity, acceleration)
};

/// Loads a robot description YAML; paths inside it are relative to the file. InputError on bad input.
RobotConfig loadRobotConfig(const std::string& file);

/// The collision mesh files (absolute) the description's URDF names on its chain
/// base_link..tip_link, in chain order: inputs of the robot besides the YAML and URDF (what a
/// cache key of the world hashes). InputError as RobotModel's constructor.
std::vector<std::string> collisionMeshFiles(const RobotConfig& config);

/// Kinematics of one arm placed in the world. Thread safety: all const members may be called
/// concurrently (each call uses its own KDL solver instance; the analytic IK has no state).
class RobotModel {
 public:
  /// Builds the chain base_link..tip_link from the URDF. InputError naming file and link when the
  /// URDF cannot be parsed or the links do not form a chain. With `kinematics.ik: ur`, the analytic
  /// FK must reproduce the URDF chain's FK on a few hundred random configurations (1e-9 m / rad);
  /// otherwise InputError naming the robot YAML and `kinematics.dh`.
  RobotModel(const RobotConfig& config, const Isometry3& T_W_B);
  ~RobotModel();
  RobotModel(RobotModel&&) noexcept;
  RobotModel& operator=(RobotModel&&) noexcept;

  int dof() const;
  /// The solver behind inverseKinematics() / inverseKinematicsAll().
  IkSolver ikSolver() const;
  const std::vector<std::string>& jointNames() const;
  const VectorX& lowerLimits() const;
  const VectorX& upperLimits() const;
  /// The URDF's <limit velocity> per joint (rad/s for revolute joints), tightened by the robot
  /// file's `joint_limits.<joint>.velocity`, +infinity where neither gives one: what a front end
  /// time-parameterises a joint path within.
  const VectorX& velocityLimits() const;
  /// The robot file's `joint_limits.<joint>.acceleration` per joint (rad/s^2), +infinity where it
  /// gives none: what a front end's time parameterisation (nbv::trajectory) needs besides the
  /// velocity limits.
  const VectorX& accelerationLimits() const;
  bool withinLimits(const VectorX& q) const;
  /// Uniform random configuration within the joint limits.
  VectorX randomConfiguration(Rng& rng) const;

  /// Flange pose in the world for joint vector q (size dof()).
  Isometry3 flangePose(const VectorX& q) const;
  /// Camera optical frame in the world: T_W_B * FK(q) * T_F_C.
  Isometry3 cameraPose(const VectorX& q) const;

  /// Every IK solution for the camera pose T_W_C within the joint limits, each verified by FK
  /// (IkOptions tolerances), duplicates removed, each revolute joint moved by multiples of 2*pi to
  /// the equivalent nearest the seed within limits, sorted by Euclidean (L2) joint-space distance
  /// to `seed` (nearest first; ties broken by lexicographic joint order).
  /// UR arms: all analytic branches (up to 8; at a singularity the free joint is taken from the
  /// seed); rng is not used. KDL arms: the distinct solutions found from the seed and from every
  /// one of IkOptions::max_restarts random restarts drawn from rng. Empty when unreachable (targets
  /// whose flange lies beyond the arm's reach are rejected before any solver runs). Same (target,
  /// seed, rng state), same answer.
  std::vector<VectorX> inverseKinematicsAll(const Isometry3& T_W_C, const VectorX& seed, Rng& rng,
                                            const IkOptions& options = {}) const;

  /// The IK solution nearest to `seed` (L2 joint distance), nullopt when none was found: for UR
  /// arms exactly inverseKinematicsAll(...).front(), i.e. the nearest over all branches. For KDL
  /// arms the restarts stop after IkOptions::solutions_to_compare verified solutions (default 1)
  /// and the nearest of those is returned. Same (target, seed, rng state), same answer.
  std::optional<VectorX> inverseKinematics(const Isometry3& T_W_C, const VectorX& seed, Rng& rng,
                                           const IkOptions& options = {}) const;

  /// World poses of every link that carries collision shapes, in the order of linkNames().
  std::vector<Isometry3> linkPoses(const VectorX& q) const;
  const std::vector<std::string>& linkNames() const;
  /// Collision shapes of all links (link names match linkNames()): the URDF's primitives and, for
  /// each URDF <mesh>, its capsule cover (docs/ROBOT.md, Mesh collision geometry): every point of
  /// the mesh lies inside the union of its cover's capsules, so a test that finds the cover free
  /// proves the mesh free.
  const std::vector<CollisionShape>& collisionShapes() const;
  /// The URDF's collision meshes, in the link frames (CollisionShape::mesh indexes this).
  const std::vector<CollisionMesh>& collisionMeshes() const;
  /// The linkNames() index of each shape of collisionShapes() (same order).
  const std::vector<int>& shapeLinks() const;
  /// Indices into collisionShapes(), ascending, of the shapes that move: those whose placed
  /// geometry changes when some joint moves alone (from mid-range, by min(1, half its range)).
  /// The others (the base; on the UR10e also the shoulder capsule, coaxial with joint 1) occupy
  /// the same space in every state, so every test against the environment (the planner's map and
  /// mounting-plane tests, the judge) leaves them out: a base resting on an observed floor would
  /// otherwise invalidate every state.
  const std::vector<int>& movingShapes() const;
  /// Pairs (i, j), i < j, of linkNames() indices that may collide. Rule (docs/ROBOT.md): links 0
  /// or 1 movable joints apart are never checked; links 2 joints apart are checked unless their
  /// shapes already overlap at q = 0 (the exact test of shape_geometry.hpp; FCL's verdict, which
  /// nbv::collision_reference checks in the tests); links 3 or more joints apart are always checked.
  /// The self-collision test itself is the planner's (CollisionChecker::selfCollides).
  const std::vector<std::pair<int, int>>& selfCollisionPairs() const;

  /// An upper bound of the camera's distance from the base origin over all configurations, for
  /// sampling positions within reach: |shoulder| + maximum flange distance from the shoulder +
  /// |mount offset|. The flange term is the smaller of the segment-length sum (a proof) and the
  /// numerically maximised distance plus 1 cm (tight). UR10e with the default mount: 1.62 m.
  double reachRadius() const;
  const Isometry3& T_W_B() const;
  const Isometry3& T_F_C() const;
  void setT_F_C(const Isometry3& T_F_C);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nbv::robot
