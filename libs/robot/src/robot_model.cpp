// RobotModel: KDL forward/inverse kinematics of the URDF chain, the analytic UR inverse
// kinematics, the hand-eye mount and the collision shapes. Every const member builds its own
// solver objects and works on a per-thread copy of the KDL::Chain: KDL::Joint::pose() caches its
// last result in mutable members, so even "read-only" use of one shared chain from several
// threads is a data race.
#include "nbv/robot/robot_model.hpp"

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "nbv/core/error.hpp"
#include "nbv/robot/shape_geometry.hpp"
#include "ur_kinematics.hpp"
#include "urdf_chain.hpp"

namespace nbv::robot {

namespace {

constexpr double kTwoPi = 2.0 * M_PI;
constexpr double kInvTwoPi = 1.0 / kTwoPi;

/// Added to the numerically found maximum flange distance before it is used as a bound.
constexpr double kReachMargin_m = 0.01;

/// A solution this close to a joint limit (rounding of an exact limit value) is clamped onto it
/// rather than refused; the FK check runs on the clamped value.
constexpr double kLimitSlack_rad = 1e-10;

/// Solutions whose joints all agree to this are one solution (the camera moves < 0.2 mm between
/// them): KDL restarts converging to one branch differ by up to ~1e-5 rad near singularities, where
/// a 1e-7 m pose error leaves that much joint freedom; distinct branches differ by far more.
constexpr double kSameSolution_rad = 1e-4;

/// The analytic model must reproduce the URDF chain this closely (m and rad); both are exact
/// descriptions of the same arm, so anything above rounding is a wrong DH value or frame.
constexpr double kModelAgreement = 1e-9;
constexpr int kModelCheckConfigurations = 300;

std::string formatJoints(const VectorX& q) {
  std::ostringstream out;
  out.precision(6);
  out << "[";
  for (Eigen::Index i = 0; i < q.size(); ++i) out << (i ? ", " : "") << q(i);
  out << "]";
  return out.str();
}

/// Nearest to the seed first; exact ties (symmetric branches) by joint values, so the order never
/// depends on the order the solver produced them in.
template <typename Vec>
bool nearerToSeed(double da, const Vec& a, double db, const Vec& b) {
  if (da != db) return da < db;
  return std::lexicographical_compare(a.data(), a.data() + a.size(), b.data(), b.data() + b.size());
}

template <typename Vec>
bool sameSolution(const Vec& a, const Vec& b) {
  return ((a - b).cwiseAbs().array() < kSameSolution_rad).all();
}

std::uint64_t nextModelId() {
  static std::atomic<std::uint64_t> counter{0};
  return ++counter;
}

KDL::Frame toKdl(const Isometry3& T) {
  const Mat3& R = T.linear();
  return KDL::Frame(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
                    KDL::Vector(T.translation().x(), T.translation().y(), T.translation().z()));
}

Isometry3 toEigen(const KDL::Frame& F) {
  Isometry3 T = Isometry3::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = F.M(r, c);
    T.translation()(r) = F.p(r);
  }
  return T;
}

/// Rotation angle between two orientations, accurate near zero (unlike acos of the trace).
double rotationAngle(const Mat3& A, const Mat3& B) {
  const Quat q(A.transpose() * B);
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

/// True when the shape occupies the same space at both poses (to 1e-9 m): a sphere's centre, a
/// capsule's two cap centres (in either order), a box's frame.
bool samePlacement(const CollisionShape& s, const Isometry3& T_a, const Isometry3& T_b) {
  constexpr double eps = 1e-9;
  switch (s.type) {
    case CollisionShape::Type::Sphere:
      return (T_a.translation() - T_b.translation()).norm() < eps;
    case CollisionShape::Type::Capsule: {
      const Vec3 h(0, 0, 0.5 * s.length_m);
      const Vec3 a = T_a * (-h), b = T_a * h, a0 = T_b * (-h), b0 = T_b * h;
      return ((a - a0).norm() < eps && (b - b0).norm() < eps) || ((a - b0).norm() < eps && (b - a0).norm() < eps);
    }
    case CollisionShape::Type::Box:
      return (T_a.translation() - T_b.translation()).norm() < eps && (T_a.linear() - T_b.linear()).norm() < eps;
  }
  return false;
}

}  // namespace

CollisionShape CollisionShape::padded(double pad_m) const {
  CollisionShape p = *this;
  p.radius_m = radius_m + pad_m;
  if (type == Type::Box) p.size_m = size_m.array() + 2 * pad_m;
  return p;
}

struct RobotModel::Impl {
  std::uint64_t id = nextModelId();  ///< never reused, keys the per-thread chain copy
  RobotConfig config;
  Isometry3 T_W_B = Isometry3::Identity();
  Isometry3 T_B_W = Isometry3::Identity();
  Isometry3 T_C_F = Isometry3::Identity();
  detail::UrdfChain urdf;
  VectorX max_acceleration;  ///< robot file's joint_limits, +infinity where none
  std::vector<std::string> link_names;       ///< links carrying shapes, chain order
  std::vector<int> link_segment;             ///< segment index of link_names[i]; -1 = base link
  std::vector<int> shape_link;               ///< shape k belongs to link_names[shape_link[k]]
  std::vector<int> moving_shapes;            ///< see RobotModel::movingShapes()
  std::vector<std::pair<int, int>> pairs;
  IkSolver ik_solver = IkSolver::Kdl;
  UrDhParameters dh;                         ///< IkSolver::Ur only
  Isometry3 T_W_D0 = Isometry3::Identity();  ///< DH base frame in the world
  Isometry3 T_D0_W = Isometry3::Identity();
  Isometry3 T_D6_C = Isometry3::Identity();  ///< camera in DH frame 6 (follows setT_F_C)
  Isometry3 T_C_D6 = Isometry3::Identity();
  Vec3 anchor_B = Vec3::Zero();              ///< point fixed in B that every config keeps the flange near
  double flange_reach_from_anchor_m = 0;     ///< |p_flange - anchor| <= this for all q (IK fail-fast)
  double reach_radius_m = 0;

  /// This thread's copy of the chain (one slot per thread; refilled when another model is used).
  const KDL::Chain& threadChain() const {
    thread_local std::uint64_t cached_id = 0;
    thread_local KDL::Chain cached;
    if (cached_id != id) {
      cached = urdf.chain;
      cached_id = id;
    }
    return cached;
  }

  /// World pose of the chain root and of every segment tip (index s+1 = after segment s).
  std::vector<Isometry3> segmentPoses_W(const VectorX& q) const {
    std::vector<Isometry3> out;
    const KDL::Chain& chain = threadChain();
    out.reserve(chain.getNrOfSegments() + 1);
    KDL::Frame F = KDL::Frame::Identity();
    out.push_back(T_W_B);
    int j = 0;
    for (unsigned s = 0; s < chain.getNrOfSegments(); ++s) {
      const KDL::Segment& seg = chain.getSegment(s);
      const bool movable = seg.getJoint().getType() != KDL::Joint::None;
      F = F * seg.pose(movable ? q(j++) : 0.0);
      out.push_back(T_W_B * toEigen(F));
    }
    return out;
  }

  Isometry3 flange_B(const VectorX& q) const {
    KDL::ChainFkSolverPos_recursive fk(threadChain());
    KDL::JntArray jq(static_cast<unsigned>(q.size()));
    jq.data = q;
    KDL::Frame F;
    if (fk.JntToCart(jq, F) < 0) throw std::logic_error("KDL forward kinematics failed");
    return toEigen(F);
  }

  /// Moves each revolute joint by multiples of 2*pi to the equivalent nearest `ref` inside the
  /// limits (for limits wider than 2*pi there are several); false when a joint has none.
  bool wrapIntoLimits(Eigen::Ref<VectorX> q, const Eigen::Ref<const VectorX>& ref) const {
    for (Eigen::Index i = 0; i < q.size(); ++i) {
      if (!std::isfinite(q(i))) return false;
      const double lo = urdf.lower(i), hi = urdf.upper(i);
      if (urdf.revolute[static_cast<std::size_t>(i)]) {
        // |q + 2*pi*k - ref| is convex in k, so the best feasible k is the unconstrained optimum
        // clamped to the range of k that lands inside the limits.
        const double k_lo = std::ceil((lo - kLimitSlack_rad - q(i)) * kInvTwoPi);
        const double k_hi = std::floor((hi + kLimitSlack_rad - q(i)) * kInvTwoPi);
        if (k_lo > k_hi) return false;
        const double k = std::round((ref(i) - q(i)) * kInvTwoPi);
        if (!std::isfinite(k)) return false;
        q(i) += kTwoPi * std::clamp(k, k_lo, k_hi);
      }
      if (q(i) < lo - kLimitSlack_rad || q(i) > hi + kLimitSlack_rad) return false;
      q(i) = std::clamp(q(i), lo, hi);
    }
    return true;
  }

  /// The FK check every returned solution passes: the camera pose itself, within the tolerances.
  /// The rotation test uses |R_a - R_b|_F = 2 sqrt(2) sin(angle / 2), monotone in the angle, so it
  /// is exact without the quaternion conversion (this runs for up to 8 branches per call).
  static bool matches(const Isometry3& achieved, const Isometry3& target, const IkOptions& options) {
    if ((achieved.translation() - target.translation()).norm() > options.position_tolerance_m) return false;
    const double tol = options.orientation_tolerance_rad;
    if (tol >= M_PI) return true;
    if (!(tol >= 0)) return false;
    return (achieved.linear() - target.linear()).norm() <= 2.0 * std::sqrt(2.0) * std::sin(0.5 * tol);
  }

  void updateMount(const Isometry3& T_F_C, const Isometry3& T_dh6_tip) {
    T_C_F = T_F_C.inverse();
    T_D6_C = T_dh6_tip * T_F_C;
    T_C_D6 = T_D6_C.inverse();
  }

  /// Camera pose in the world from the analytic model (equal to the KDL chain's to 1e-9, checked
  /// at construction) — ~10x cheaper than KDL, which matters when verifying 8 branches per call.
  Isometry3 analyticCamera_W(const detail::Joints6& q) const { return T_W_D0 * detail::urForward(dh, q) * T_D6_C; }

  /// Analytic IK: verified, wrapped, deduplicated solutions in `out`, sorted nearest-first;
  /// returns their number, at most `max_solutions`. Candidates are ordered before the FK check so
  /// that asking for the nearest one costs one FK instead of eight; the first `max_solutions`
  /// entries are the same either way. Fixed buffers: the sampler calls this thousands of times
  /// per iteration.
  int analyticSolutions(const Isometry3& T_W_C, const VectorX& seed, const IkOptions& options, int max_solutions,
                        std::array<detail::Joints6, 8>& out) const {
    const detail::Joints6 seed6 = seed;
    detail::UrCandidates cand;
    detail::urInverse(dh, T_D0_W * T_W_C * T_C_D6, seed6, cand);
    std::array<double, 8> dist{};
    std::array<int, 8> order{};
    int n = 0;
    for (int c = 0; c < cand.count; ++c) {
      detail::Joints6& q = cand.q[static_cast<std::size_t>(c)];
      if (!wrapIntoLimits(q, seed6)) continue;
      dist[static_cast<std::size_t>(c)] = (q - seed6).norm();
      order[static_cast<std::size_t>(n++)] = c;
    }
    // Insertion sort: at most 8 entries (and std::sort trips GCC 12's -Warray-bounds here).
    auto before = [&](int a, int b) {
      return nearerToSeed(dist[static_cast<std::size_t>(a)], cand.q[static_cast<std::size_t>(a)],
                          dist[static_cast<std::size_t>(b)], cand.q[static_cast<std::size_t>(b)]);
    };
    for (int i = 1; i < n; ++i) {
      const int c = order[static_cast<std::size_t>(i)];
      int j = i;
      for (; j > 0 && before(c, order[static_cast<std::size_t>(j - 1)]); --j) {
        order[static_cast<std::size_t>(j)] = order[static_cast<std::size_t>(j - 1)];
      }
      order[static_cast<std::size_t>(j)] = c;
    }
    int kept = 0;
    for (int k = 0; k < n && kept < max_solutions; ++k) {
      const detail::Joints6& q = cand.q[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])];
      bool duplicate = false;
      for (int j = 0; j < kept && !duplicate; ++j) duplicate = sameSolution(q, out[static_cast<std::size_t>(j)]);
      if (duplicate || !matches(analyticCamera_W(q), T_W_C, options)) continue;
      out[static_cast<std::size_t>(kept++)] = q;
    }
    return kept;
  }

  /// KDL IK from the seed, then from random restarts, until `stop_after` verified solutions or the
  /// restarts run out; verified, wrapped, deduplicated, sorted nearest-first.
  std::vector<VectorX> kdlSolutions(const Isometry3& T_W_C, const VectorX& seed, Rng& rng, const IkOptions& options,
                                    int stop_after, const RobotModel& model) const {
    const Isometry3 T_B_F = T_B_W * T_W_C * T_C_F;
    // Rotation weight ~ lever arm of the wrist; the stopping threshold is far below the tolerances
    // because the result is verified by FK below and LMA converges quadratically near a solution.
    Eigen::Matrix<double, 6, 1> L;
    L << 1, 1, 1, 0.3, 0.3, 0.3;
    KDL::ChainIkSolverPos_LMA solver(threadChain(), L, 1e-12, options.max_iterations, 1e-15);
    const KDL::Frame goal = toKdl(T_B_F);
    const unsigned n = static_cast<unsigned>(urdf.joint_names.size());
    KDL::JntArray q_init(n), q_out(n);
    std::vector<VectorX> found;
    std::vector<double> dist;
    for (int attempt = 0; attempt <= options.max_restarts && static_cast<int>(found.size()) < stop_after; ++attempt) {
      // Copy from an lvalue of the same size: moving a temporary in would hand our Eigen buffer to
      // liborocos-kdl to free, and under ASan Eigen aligns our allocations by hand (not malloc'd).
      const VectorX start = attempt == 0 ? seed : model.randomConfiguration(rng);
      q_init.data = start;
      solver.CartToJnt(q_init, goal, q_out);  // return code ignored: the FK check below decides
      VectorX q = q_out.data;
      if (!wrapIntoLimits(q, seed)) continue;
      if (!matches(model.cameraPose(q), T_W_C, options)) continue;
      dist.push_back((q - seed).norm());
      found.push_back(std::move(q));
    }
    std::vector<std::size_t> order(found.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return nearerToSeed(dist[a], found[a], dist[b], found[b]); });
    std::vector<VectorX> out;
    for (std::size_t k : order) {
      bool duplicate = false;
      for (std::size_t j = 0; j < out.size() && !duplicate; ++j) duplicate = sameSolution(found[k], out[j]);
      if (!duplicate) out.push_back(found[k]);
    }
    return out;
  }

  /// Fail fast: no configuration puts the flange farther than this from the shoulder.
  bool beyondReach(const Isometry3& T_W_C) const {
    const Vec3 p_B_F = (T_B_W * T_W_C * T_C_F).translation();
    return (p_B_F - anchor_B).norm() > flange_reach_from_anchor_m + 1e-9;
  }

  /// IkSolver::Ur: the analytic model must be the URDF chain, or every IK answer would be wrong
  /// without any sign of it. InputError naming the robot file and the key otherwise.
  void checkAnalyticModel(const RobotConfig& cfg) const {
    const std::string file = cfg.file.empty() ? cfg.urdf_file : cfg.file;
    const int n = static_cast<int>(urdf.joint_names.size());
    const bool all_revolute = std::all_of(urdf.revolute.begin(), urdf.revolute.end(), [](bool r) { return r; });
    if (n != 6 || !all_revolute) {
      throw InputError(file, "kinematics.ik",
                       "ur needs a chain of 6 revolute joints; " + cfg.base_link + ".." + cfg.tip_link + " in " +
                           cfg.urdf_file + " has " + std::to_string(n) + " movable joints" +
                           (all_revolute ? "" : ", not all revolute"));
    }
    const KinematicsConfig& k = cfg.kinematics;
    Rng rng(0x75726b696eULL);  // fixed: the check is a property of the files, not of a run
    double worst = -1, worst_pos = 0, worst_rot = 0;
    VectorX worst_q = VectorX::Zero(n);
    for (int i = 0; i <= kModelCheckConfigurations; ++i) {
      VectorX q = VectorX::Zero(n);
      if (i > 0) {
        for (int j = 0; j < n; ++j) q(j) = rng.uniform(urdf.lower(j), urdf.upper(j));
      }
      const Isometry3 T_an = k.T_base_dh0 * detail::urForward(k.dh, q) * k.T_dh6_tip;
      const Isometry3 T_kdl = flange_B(q);
      const double pos = (T_an.translation() - T_kdl.translation()).norm();
      const double rot = rotationAngle(T_an.linear(), T_kdl.linear());
      // NaN (a non-finite DH value set in code) must count as the worst error, not be skipped.
      const double err = std::isnan(pos) || std::isnan(rot) ? std::numeric_limits<double>::infinity()
                                                            : std::max(pos, rot);
      if (err > worst) {
        worst = err;
        worst_pos = pos;
        worst_rot = rot;
        worst_q = q;
      }
    }
    if (!(worst <= kModelAgreement)) {
      std::ostringstream msg;
      msg << "the analytic UR model (kinematics.dh with base_link_to_dh0 and dh6_to_tip) does not reproduce the "
             "URDF chain "
          << cfg.base_link << ".." << cfg.tip_link << " of " << cfg.urdf_file << ": flange off by "
          << worst_pos << " m and " << worst_rot << " rad at q = " << formatJoints(worst_q)
          << " (allowed 1e-9); check the DH values and signs against the URDF joint origins";
      throw InputError(file, "kinematics.dh", msg.str());
    }
  }

  void checkSize(const VectorX& q, const char* what) const {
    if (q.size() != static_cast<Eigen::Index>(urdf.joint_names.size())) {
      throw std::invalid_argument(std::string(what) + ": joint vector has " + std::to_string(q.size()) +
                                  " entries, robot has " + std::to_string(urdf.joint_names.size()) + " joints");
    }
  }

  /// The exact primitive test (shape_geometry.hpp) on the unpadded shapes of links a and b; FCL
  /// gives the same verdicts (tests/unit/robot: SelfCollisionPairsEqualFcl).
  bool linksCollide(const std::vector<Isometry3>& link_poses_W, int a, int b) const {
    for (std::size_t i = 0; i < urdf.shapes.size(); ++i) {
      if (shape_link[i] != a) continue;
      const geom::WorldShape sa = geom::place(urdf.shapes[i], link_poses_W[static_cast<std::size_t>(a)]);
      for (std::size_t k = 0; k < urdf.shapes.size(); ++k) {
        if (shape_link[k] != b) continue;
        if (geom::shapeShapeOverlap(sa, geom::place(urdf.shapes[k], link_poses_W[static_cast<std::size_t>(b)])))
          return true;
      }
    }
    return false;
  }

  /// Largest flange distance from the anchor over the joint limits, found by sampling and
  /// projected gradient ascent from the best samples. Tight for the UR10e (the stretched arm),
  /// unlike the segment-length sum, which overestimates by the wrist offsets.
  double estimateMaxFlangeDistance() const {
    const int n = static_cast<int>(urdf.joint_names.size());
    auto dist = [&](const VectorX& q) { return (flange_B(q).translation() - anchor_B).norm(); };
    Rng rng(0x726561636855ULL);  // fixed: the estimate is a property of the arm, not of a run
    std::vector<std::pair<double, VectorX>> samples;
    for (int i = 0; i < 4000; ++i) {
      VectorX q(n);
      for (int j = 0; j < n; ++j) q(j) = rng.uniform(urdf.lower(j), urdf.upper(j));
      samples.emplace_back(dist(q), q);
    }
    std::partial_sort(samples.begin(), samples.begin() + 16, samples.end(),
                      [](const auto& a, const auto& b) { return a.first > b.first; });
    KDL::ChainJntToJacSolver jac_solver(threadChain());
    KDL::Jacobian J(static_cast<unsigned>(n));
    KDL::JntArray jq(static_cast<unsigned>(n));
    double best = samples.front().first;
    for (int k = 0; k < 16; ++k) {
      VectorX q = samples[static_cast<std::size_t>(k)].second;
      double d = samples[static_cast<std::size_t>(k)].first;
      double step = 0.1;
      for (int it = 0; it < 300 && step > 1e-10; ++it) {
        jq.data = q;
        jac_solver.JntToJac(jq, J);
        const Vec3 u = (flange_B(q).translation() - anchor_B).normalized();
        VectorX g = J.data.topRows(3).transpose() * u;
        if (g.norm() < 1e-12) break;
        VectorX q_new = (q + step * g.normalized()).cwiseMax(urdf.lower).cwiseMin(urdf.upper);
        const double d_new = dist(q_new);
        if (d_new > d) {
          q = q_new;
          d = d_new;
          step *= 1.5;
        } else {
          step *= 0.5;
        }
      }
      best = std::max(best, d);
    }
    return best;
  }

  std::vector<Isometry3> linkPoses(const VectorX& q) const {
    const std::vector<Isometry3> seg = segmentPoses_W(q);
    std::vector<Isometry3> out;
    out.reserve(link_names.size());
    for (int s : link_segment) out.push_back(seg[static_cast<std::size_t>(s + 1)]);
    return out;
  }

  /// Links with shapes, in chain order, and their segments. @return the number of movable
  /// joints from the root to each segment tip (index s+1 = after segment s; 0 = the root).
  std::vector<int> indexLinks(const std::string& base_link) {
    const KDL::Chain& chain = urdf.chain;
    std::map<std::string, int> segment_of;
    std::vector<int> joints_before_segment_tip;  // index s+1 -> movable joints up to segment s
    joints_before_segment_tip.push_back(0);
    segment_of[base_link] = -1;
    for (unsigned s = 0; s < chain.getNrOfSegments(); ++s) {
      segment_of[chain.getSegment(s).getName()] = static_cast<int>(s);
      joints_before_segment_tip.push_back(joints_before_segment_tip.back() +
                                          (chain.getSegment(s).getJoint().getType() != KDL::Joint::None ? 1 : 0));
    }
    for (const CollisionShape& s : urdf.shapes) {
      if (link_names.empty() || link_names.back() != s.link) {
        link_names.push_back(s.link);
        link_segment.push_back(segment_of.at(s.link));
      }
      shape_link.push_back(static_cast<int>(link_names.size()) - 1);
    }
    return joints_before_segment_tip;
  }

  /// Self-collision rule (docs/ROBOT.md): links separated by 0 or 1 movable joints never count
  /// (rigidly attached or adjacent: their shapes touch by construction at the joint); links two
  /// joints apart count unless their shapes already overlap at q = 0, where the overlap is the
  /// joint housing, not a collision; links three or more joints apart always count.
  void findSelfCollisionPairs(const std::vector<int>& joints_before_segment_tip) {
    const VectorX q0 = VectorX::Zero(static_cast<Eigen::Index>(urdf.joint_names.size()));
    const std::vector<Isometry3> poses0 = linkPoses(q0);
    for (int a = 0; a < static_cast<int>(link_names.size()); ++a) {
      for (int b = a + 1; b < static_cast<int>(link_names.size()); ++b) {
        const int ja = joints_before_segment_tip[static_cast<std::size_t>(link_segment[a] + 1)];
        const int jb = joints_before_segment_tip[static_cast<std::size_t>(link_segment[b] + 1)];
        const int apart = std::abs(ja - jb);
        if (apart <= 1) continue;
        if (apart == 2 && linksCollide(poses0, a, b)) continue;
        pairs.emplace_back(a, b);
      }
    }
  }

  /// Static shapes: placed the same after moving each joint alone from mid-range.
  void findMovingShapes() {
    const VectorX lo = urdf.lower, hi = urdf.upper;
    const VectorX mid = 0.5 * (lo + hi);
    const std::vector<Isometry3> ref = linkPoses(mid);
    std::vector<bool> moves(urdf.shapes.size(), false);
    for (Eigen::Index j = 0; j < mid.size(); ++j) {
      VectorX q = mid;
      q[j] += std::min(1.0, 0.5 * (hi[j] - lo[j]));
      const std::vector<Isometry3> p = linkPoses(q);
      for (std::size_t k = 0; k < urdf.shapes.size(); ++k) {
        const std::size_t l = static_cast<std::size_t>(shape_link[k]);
        const CollisionShape& cs = urdf.shapes[k];
        if (!samePlacement(cs, p[l] * cs.T_L_S, ref[l] * cs.T_L_S)) moves[k] = true;
      }
    }
    for (std::size_t k = 0; k < moves.size(); ++k)
      if (moves[k]) moving_shapes.push_back(static_cast<int>(k));
  }

  /// Reach bound: KDL segments built as in kdl_parser rotate about an axis through their own
  /// translation, so each segment's translation p_s is constant in its parent frame and the tip is
  /// sum_s R_<s(q) p_s. Everything up to the first movable joint is a fixed point (the shoulder);
  /// the rest adds at most |p_s| each (plus the stroke of prismatic joints).
  void computeReach(const std::vector<int>& joints_before_segment_tip, const Isometry3& T_F_C) {
    const KDL::Chain& chain = urdf.chain;
    Mat3 R = Mat3::Identity();
    bool past_first_movable = false;
    for (unsigned s = 0; s < chain.getNrOfSegments(); ++s) {
      const KDL::Segment& seg = chain.getSegment(s);
      const KDL::Frame F = seg.getFrameToTip();
      const Vec3 p(F.p.x(), F.p.y(), F.p.z());
      const bool movable = seg.getJoint().getType() != KDL::Joint::None;
      const bool prismatic = seg.getJoint().getType() == KDL::Joint::TransAxis;
      if (!past_first_movable && !prismatic) {
        anchor_B += R * p;
        R = R * toEigen(F).linear();
      } else {
        flange_reach_from_anchor_m += p.norm();
      }
      if (movable) {
        if (prismatic) {
          const int j = joints_before_segment_tip[s + 1] - 1;
          flange_reach_from_anchor_m += std::max(std::abs(urdf.lower(j)), std::abs(urdf.upper(j)));
        }
        past_first_movable = true;
      }
    }
    // The segment sum is a proof but loose (1.45 m vs ~1.3 m for the UR10e); out-of-reach targets in
    // between cost every IK restart (~6 ms). The numerical maximum plus a margin is tight; targets
    // within the margin of full stretch are singular and useless as views anyway.
    flange_reach_from_anchor_m =
        std::min(flange_reach_from_anchor_m, estimateMaxFlangeDistance() + kReachMargin_m);
    reach_radius_m = anchor_B.norm() + flange_reach_from_anchor_m + T_F_C.translation().norm();
  }

  /// The robot file's joint_limits: an acceleration per joint (none in a URDF), and a velocity
  /// that may only tighten the URDF's. InputError naming the robot file, the URDF file and the
  /// joint for a joint the chain does not move.
  void applyJointLimits(const RobotConfig& cfg) {
    max_acceleration = VectorX::Constant(static_cast<Eigen::Index>(urdf.joint_names.size()),
                                         std::numeric_limits<double>::infinity());
    for (const auto& [joint, va] : cfg.joint_limits) {
      const auto it = std::find(urdf.joint_names.begin(), urdf.joint_names.end(), joint);
      if (it == urdf.joint_names.end())
        throw InputError(cfg.file, "joint_limits." + joint,
                         "the URDF " + cfg.urdf_file + " has no movable joint '" + joint + "' in the chain " +
                             cfg.base_link + ".." + cfg.tip_link);
      const auto j = static_cast<Eigen::Index>(it - urdf.joint_names.begin());
      if (va.first > 0) urdf.max_velocity(j) = std::min(urdf.max_velocity(j), va.first);
      if (va.second > 0) max_acceleration(j) = va.second;
    }
  }
};

RobotModel::RobotModel(const RobotConfig& config, const Isometry3& T_W_B) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.config = config;
  m.T_W_B = T_W_B;
  m.T_B_W = T_W_B.inverse();
  m.urdf = detail::parseUrdfChain(config.urdf_file, config.base_link, config.tip_link);
  m.applyJointLimits(config);
  m.ik_solver = config.kinematics.ik;
  if (m.ik_solver == IkSolver::Ur) {
    m.checkAnalyticModel(config);
    m.dh = config.kinematics.dh;
  }
  m.T_W_D0 = T_W_B * config.kinematics.T_base_dh0;
  m.T_D0_W = m.T_W_D0.inverse();
  m.updateMount(config.T_F_C, config.kinematics.T_dh6_tip);
  const std::vector<int> joints_before_segment_tip = m.indexLinks(config.base_link);
  m.findSelfCollisionPairs(joints_before_segment_tip);
  m.findMovingShapes();
  m.computeReach(joints_before_segment_tip, config.T_F_C);
}

std::vector<std::string> collisionMeshFiles(const RobotConfig& config) {
  std::vector<std::string> out;
  for (const CollisionMesh& m : detail::parseUrdfChain(config.urdf_file, config.base_link, config.tip_link).meshes)
    out.push_back(m.file);
  return out;
}

RobotModel::~RobotModel() = default;
RobotModel::RobotModel(RobotModel&&) noexcept = default;
RobotModel& RobotModel::operator=(RobotModel&&) noexcept = default;

int RobotModel::dof() const { return static_cast<int>(impl_->urdf.joint_names.size()); }
IkSolver RobotModel::ikSolver() const { return impl_->ik_solver; }
const std::vector<std::string>& RobotModel::jointNames() const { return impl_->urdf.joint_names; }
const VectorX& RobotModel::lowerLimits() const { return impl_->urdf.lower; }
const VectorX& RobotModel::upperLimits() const { return impl_->urdf.upper; }
const VectorX& RobotModel::velocityLimits() const { return impl_->urdf.max_velocity; }
const VectorX& RobotModel::accelerationLimits() const { return impl_->max_acceleration; }

bool RobotModel::withinLimits(const VectorX& q) const {
  if (q.size() != dof()) return false;
  return (q.array() >= impl_->urdf.lower.array()).all() && (q.array() <= impl_->urdf.upper.array()).all();
}

VectorX RobotModel::randomConfiguration(Rng& rng) const {
  VectorX q(dof());
  for (int i = 0; i < dof(); ++i) q(i) = rng.uniform(impl_->urdf.lower(i), impl_->urdf.upper(i));
  return q;
}

Isometry3 RobotModel::flangePose(const VectorX& q) const {
  impl_->checkSize(q, "flangePose");
  return impl_->T_W_B * impl_->flange_B(q);
}

Isometry3 RobotModel::cameraPose(const VectorX& q) const { return flangePose(q) * impl_->config.T_F_C; }

std::vector<VectorX> RobotModel::inverseKinematicsAll(const Isometry3& T_W_C, const VectorX& seed, Rng& rng,
                                                      const IkOptions& options) const {
  const Impl& m = *impl_;
  m.checkSize(seed, "inverseKinematicsAll");
  if (m.beyondReach(T_W_C)) return {};
  if (m.ik_solver == IkSolver::Ur) {
    std::array<detail::Joints6, 8> sol;
    const int n = m.analyticSolutions(T_W_C, seed, options, 8, sol);
    std::vector<VectorX> out;
    out.reserve(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) out.emplace_back(sol[static_cast<std::size_t>(i)]);
    return out;
  }
  return m.kdlSolutions(T_W_C, seed, rng, options, std::numeric_limits<int>::max(), *this);
}

std::optional<VectorX> RobotModel::inverseKinematics(const Isometry3& T_W_C, const VectorX& seed, Rng& rng,
                                                     const IkOptions& options) const {
  const Impl& m = *impl_;
  m.checkSize(seed, "inverseKinematics");
  if (m.beyondReach(T_W_C)) return std::nullopt;
  if (m.ik_solver == IkSolver::Ur) {
    std::array<detail::Joints6, 8> sol;
    if (m.analyticSolutions(T_W_C, seed, options, 1, sol) == 0) return std::nullopt;
    return VectorX(sol[0]);
  }
  std::vector<VectorX> found = m.kdlSolutions(T_W_C, seed, rng, options, std::max(1, options.solutions_to_compare), *this);
  if (found.empty()) return std::nullopt;
  return std::move(found.front());
}

std::vector<Isometry3> RobotModel::linkPoses(const VectorX& q) const {
  impl_->checkSize(q, "linkPoses");
  return impl_->linkPoses(q);
}

const std::vector<std::string>& RobotModel::linkNames() const { return impl_->link_names; }
const std::vector<CollisionShape>& RobotModel::collisionShapes() const { return impl_->urdf.shapes; }
const std::vector<CollisionMesh>& RobotModel::collisionMeshes() const { return impl_->urdf.meshes; }
const std::vector<int>& RobotModel::shapeLinks() const { return impl_->shape_link; }
const std::vector<int>& RobotModel::movingShapes() const { return impl_->moving_shapes; }
const std::vector<std::pair<int, int>>& RobotModel::selfCollisionPairs() const { return impl_->pairs; }

double RobotModel::reachRadius() const { return impl_->reach_radius_m; }
const Isometry3& RobotModel::T_W_B() const { return impl_->T_W_B; }
const Isometry3& RobotModel::T_F_C() const { return impl_->config.T_F_C; }

void RobotModel::setT_F_C(const Isometry3& T_F_C) {
  impl_->config.T_F_C = T_F_C;
  impl_->updateMount(T_F_C, impl_->config.kinematics.T_dh6_tip);
  impl_->reach_radius_m = impl_->anchor_B.norm() + impl_->flange_reach_from_anchor_m + T_F_C.translation().norm();
}

}  // namespace nbv::robot
