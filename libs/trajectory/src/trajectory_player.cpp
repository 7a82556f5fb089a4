#include "nbv/trajectory/trajectory_player.hpp"

#include <cmath>

namespace nbv::trajectory {

std::string TrajectoryPlayer::start(double t_now, const VectorX& q_now, const VectorX& qd_now,
                                    std::vector<TrajectoryKnot> knots) {
  std::vector<TrajectoryKnot> future;
  bool all_velocities = true, all_accelerations = true;
  for (std::size_t i = 0; i < knots.size(); ++i) {
    const TrajectoryKnot& k = knots[i];
    if (k.q.size() != q_now.size()) return "point " + std::to_string(i) + " has the wrong number of positions";
    if (k.qd.size() != 0 && k.qd.size() != q_now.size())
      return "point " + std::to_string(i) + " has the wrong number of velocities";
    if (k.qdd.size() != 0 && k.qdd.size() != q_now.size())
      return "point " + std::to_string(i) + " has the wrong number of accelerations";
    if (!k.q.allFinite() || !k.qd.allFinite() || !k.qdd.allFinite()) return "point " + std::to_string(i) + " is not finite";
    if (i > 0 && !(k.t > knots[i - 1].t)) return "time_from_start must increase (point " + std::to_string(i) + ")";
    if (k.t <= t_now) continue;
    all_velocities = all_velocities && k.qd.size() != 0;
    all_accelerations = all_accelerations && k.qdd.size() != 0;
    future.push_back(k);
  }
  if (future.empty()) return knots.empty() ? "no points" : "every point lies in the past";
  knots_.clear();
  const VectorX zero = VectorX::Zero(q_now.size());
  knots_.push_back({t_now, q_now, qd_now.size() ? qd_now : zero, zero});
  for (auto& k : future) knots_.push_back(std::move(k));
  interpolation_ = !all_velocities ? Interpolation::Linear
                   : all_accelerations ? Interpolation::Quintic
                                       : Interpolation::Cubic;
  quintic_.points.clear();
  if (interpolation_ == Interpolation::Quintic)
    for (const TrajectoryKnot& k : knots_) quintic_.points.push_back({k.t, k.q, k.qd, k.qdd});
  return {};
}

TrajectorySample TrajectoryPlayer::sample(double t) const {
  TrajectorySample s;
  const TrajectoryKnot& last = knots_.back();
  if (t >= last.t) {
    s.q = last.q;
    s.qd = VectorX::Zero(last.q.size());
    s.qdd = VectorX::Zero(last.q.size());
    s.done = true;
    return s;
  }
  if (interpolation_ == Interpolation::Quintic) {
    const trajectory::TrajectoryPoint p = trajectory::sampleQuintic(quintic_, t);
    s.q = p.q;
    s.qd = p.qd;
    s.qdd = p.qdd;
    return s;
  }
  s.qdd = VectorX::Zero(last.q.size());
  std::size_t i = 0;
  while (i + 2 < knots_.size() && t >= knots_[i + 1].t) ++i;
  const TrajectoryKnot& a = knots_[i];
  const TrajectoryKnot& b = knots_[i + 1];
  const double h = b.t - a.t;
  const double u = std::max(0.0, (t - a.t) / h);
  if (interpolation_ == Interpolation::Linear) {
    s.q = a.q + u * (b.q - a.q);
    s.qd = (b.q - a.q) / h;
    return s;
  }
  // Cubic Hermite on [a, b] with the knots' positions and velocities.
  const double u2 = u * u, u3 = u2 * u;
  const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
  s.q = h00 * a.q + h10 * h * a.qd + h01 * b.q + h11 * h * b.qd;
  const double d00 = 6 * u2 - 6 * u, d10 = 3 * u2 - 4 * u + 1, d01 = -6 * u2 + 6 * u, d11 = 3 * u2 - 2 * u;
  s.qd = (d00 * a.q + d01 * b.q) / h + d10 * a.qd + d11 * b.qd;
  return s;
}

}  // namespace nbv::trajectory
