// Rest-to-rest bump-acceleration timing of straight runs; the method and its proof of the limits
// are in time_parameterisation.hpp.
#include "nbv/trajectory/time_parameterisation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "nbv/core/error.hpp"

namespace nbv::trajectory {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// The path parameter s(t) in [0, 1] of one straight run: bump acceleration phase of length t1
/// with peak a, cruise of length tc at speed v_peak, mirrored deceleration.
struct RunProfile {
  double a = 0, t1 = 0, tc = 0;

  RunProfile(double v_max, double a_max) : a(a_max) {
    // The two ramps cover 2 * a t1^2 / 3 of the run; the ramp that ends at speed v_max is
    // t1 = 1.5 v_max / a. When the ramps alone would overshoot the run, there is no cruise.
    const double ramps_at_v_max = std::isfinite(v_max) ? 1.5 * v_max * v_max / a_max : kInf;
    if (ramps_at_v_max >= 1.0) {
      t1 = std::sqrt(1.5 / a_max);
      tc = 0;
    } else {
      t1 = 1.5 * v_max / a_max;
      tc = (1.0 - ramps_at_v_max) / v_max;
    }
  }
  double duration() const { return 2 * t1 + tc; }
  double peakSpeed() const { return 2.0 / 3.0 * a * t1; }

  /// (s, ds/dt, d2s/dt2) at t in [0, duration()].
  void eval(double t, double& s, double& sd, double& sdd) const {
    auto ramp = [&](double tau, double& rs, double& rsd, double& rsdd) {
      const double u = std::clamp(tau / t1, 0.0, 1.0);
      rsdd = a * 4 * u * (1 - u);
      rsd = a * t1 * (2 * u * u - 4.0 / 3.0 * u * u * u);
      rs = a * t1 * t1 * (2.0 / 3.0 * u * u * u - 1.0 / 3.0 * u * u * u * u);
    };
    if (t <= t1) {
      ramp(t, s, sd, sdd);
    } else if (t <= t1 + tc) {
      s = a * t1 * t1 / 3.0 + peakSpeed() * (t - t1);
      sd = peakSpeed();
      sdd = 0;
    } else {
      ramp(duration() - t, s, sd, sdd);
      s = 1.0 - s;
      sdd = -sdd;
    }
  }

  /// The time at which s(t) = sigma (s is strictly increasing on the open run).
  double timeAt(double sigma) const {
    if (sigma <= 0) return 0;
    if (sigma >= 1) return duration();
    double lo = 0, hi = duration();
    for (int i = 0; i < 100 && hi - lo > 1e-12 * duration(); ++i) {
      const double mid = 0.5 * (lo + hi);
      double s, sd, sdd;
      eval(mid, s, sd, sdd);
      (s < sigma ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
};

void validate(const std::vector<VectorX>& path, const JointLimits& limits) {
  if (path.empty()) throw InputError("joint path", "", "is empty");
  const Eigen::Index dof = path.front().size();
  if (limits.max_velocity.size() != dof || limits.max_acceleration.size() != dof)
    throw InputError("joint limits", "", "need one velocity and one acceleration limit per joint (" +
                                             std::to_string(dof) + " joints)");
  for (Eigen::Index j = 0; j < dof; ++j) {
    const double v = limits.max_velocity(j), a = limits.max_acceleration(j);
    if (!(v > 0)) throw InputError("joint limits", "joint " + std::to_string(j), "velocity limit must be > 0, got " + std::to_string(v));
    if (!(a > 0) || !std::isfinite(a))
      throw InputError("joint limits", "joint " + std::to_string(j),
                       "acceleration limit must be finite and > 0, got " + std::to_string(a));
  }
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (path[i].size() != dof)
      throw InputError("joint path", "waypoint " + std::to_string(i),
                       "has " + std::to_string(path[i].size()) + " values for " + std::to_string(dof) + " joints");
    if (!path[i].allFinite()) throw InputError("joint path", "waypoint " + std::to_string(i), "is not finite");
  }
}

double angleBetween(const VectorX& a, const VectorX& b) {
  const double c = a.dot(b) / (a.norm() * b.norm());
  return std::acos(std::clamp(c, -1.0, 1.0));
}

}  // namespace

Trajectory parameterise(const std::vector<VectorX>& path, const JointLimits& limits, const ParameteriseOptions& options) {
  validate(path, limits);
  const Eigen::Index dof = path.front().size();
  const VectorX zero = VectorX::Zero(dof);
  Trajectory traj;
  traj.waypoint_point.assign(path.size(), 0);
  traj.points.push_back({0.0, path.front(), zero, zero});

  // Distinct consecutive waypoints (a repeated one is passed at the same time as its original).
  std::vector<std::size_t> distinct{0};
  for (std::size_t i = 1; i < path.size(); ++i)
    if ((path[i] - path[distinct.back()]).cwiseAbs().maxCoeff() > 1e-12) distinct.push_back(i);

  double t_run = 0;
  std::size_t k = 0;  // index into distinct of the current run's start
  while (k + 1 < distinct.size()) {
    // The run: as many following segments as point the same way as its first one.
    const VectorX first_dir = path[distinct[k + 1]] - path[distinct[k]];
    std::size_t end = k + 1;
    while (end + 1 < distinct.size()) {
      const VectorX next_dir = path[distinct[end + 1]] - path[distinct[end]];
      if (angleBetween(first_dir, next_dir) >= options.collinear_angle_rad) break;
      ++end;
    }
    const VectorX& P = path[distinct[k]];
    const VectorX D = path[distinct[end]] - P;
    double v_s = kInf, a_s = kInf;
    for (Eigen::Index j = 0; j < dof; ++j) {
      const double d = std::abs(D(j));
      if (d == 0) continue;
      v_s = std::min(v_s, limits.max_velocity(j) / d);
      a_s = std::min(a_s, limits.max_acceleration(j) / d);
    }
    const RunProfile prof(v_s, a_s);

    // Point times on this run: the phase boundaries, every waypoint, then fill to the spacing.
    std::vector<double> times{prof.t1, prof.t1 + prof.tc, prof.duration()};
    std::vector<std::pair<std::size_t, double>> waypoint_times;  // (path index, time on the run)
    for (std::size_t m = distinct[k] + 1; m <= distinct[end]; ++m) {
      const double sigma = (path[m] - P).dot(D) / D.squaredNorm();
      const double t = m == distinct[end] ? prof.duration() : prof.timeAt(sigma);
      waypoint_times.emplace_back(m, t);
      times.push_back(t);
    }
    std::sort(times.begin(), times.end());
    const double merge = 1e-9 * std::max(1.0, prof.duration());
    std::vector<double> unique{0.0};
    for (double t : times)
      if (t - unique.back() > merge) unique.push_back(t);
    unique.back() = prof.duration();
    if (options.max_point_spacing_s > 0) {
      std::vector<double> filled{0.0};
      for (std::size_t i = 1; i < unique.size(); ++i) {
        const double gap = unique[i] - unique[i - 1];
        const int n = static_cast<int>(std::ceil(gap / options.max_point_spacing_s - 1e-9));
        for (int f = 1; f < n; ++f) filled.push_back(unique[i - 1] + gap * f / n);
        filled.push_back(unique[i]);
      }
      unique = std::move(filled);
    }
    const std::size_t first_point = traj.points.size();
    for (std::size_t i = 1; i < unique.size(); ++i) {
      double s, sd, sdd;
      prof.eval(unique[i], s, sd, sdd);
      const bool last = i + 1 == unique.size();
      traj.points.push_back({t_run + unique[i], last ? VectorX(path[distinct[end]]) : VectorX(P + s * D),
                             last ? zero : VectorX(sd * D), last ? zero : VectorX(sdd * D)});
    }
    // Each waypoint goes to the point nearest its time (it is one of the points, up to `merge`).
    for (const auto& [m, t] : waypoint_times) {
      const auto it = std::lower_bound(unique.begin(), unique.end(), t - merge);
      const std::size_t idx = static_cast<std::size_t>(it - unique.begin());
      traj.waypoint_point[m] = idx == 0 ? first_point - 1 : first_point + idx - 1;
    }
    t_run += prof.duration();
    k = end;
  }
  // Repeated waypoints share their original's point.
  for (std::size_t i = 1; i < path.size(); ++i)
    if ((path[i] - path[i - 1]).cwiseAbs().maxCoeff() <= 1e-12) traj.waypoint_point[i] = traj.waypoint_point[i - 1];
  return traj;
}

TrajectoryPoint sampleQuintic(const Trajectory& traj, double t) {
  const auto& pts = traj.points;
  if (t <= pts.front().t) return pts.front();
  if (t >= pts.back().t) return pts.back();
  const auto it = std::upper_bound(pts.begin(), pts.end(), t, [](double x, const TrajectoryPoint& p) { return x < p.t; });
  const TrajectoryPoint& b = *it;
  const TrajectoryPoint& a = *(it - 1);
  // The quintic through both ends' position, velocity and acceleration (ros_control's
  // QuinticSplineSegment coefficients).
  const double h = b.t - a.t, x = t - a.t;
  const VectorX dp = b.q - a.q;
  const VectorX c3 = (20 * dp - (8 * b.qd + 12 * a.qd) * h - (3 * a.qdd - b.qdd) * h * h) / (2 * h * h * h);
  const VectorX c4 = (-30 * dp + (14 * b.qd + 16 * a.qd) * h + (3 * a.qdd - 2 * b.qdd) * h * h) / (2 * h * h * h * h);
  const VectorX c5 = (12 * dp - 6 * (b.qd + a.qd) * h + (b.qdd - a.qdd) * h * h) / (2 * h * h * h * h * h);
  TrajectoryPoint s;
  s.t = t;
  s.q = a.q + a.qd * x + 0.5 * a.qdd * x * x + c3 * x * x * x + c4 * x * x * x * x + c5 * x * x * x * x * x;
  s.qd = a.qd + a.qdd * x + 3 * c3 * x * x + 4 * c4 * x * x * x + 5 * c5 * x * x * x * x;
  s.qdd = a.qdd + 6 * c3 * x + 12 * c4 * x * x + 20 * c5 * x * x * x;
  return s;
}

}  // namespace nbv::trajectory
