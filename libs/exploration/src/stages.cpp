#include "nbv/exploration/stages.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "nbv/core/error.hpp"
#include "nbv/core/rng.hpp"

namespace nbv::exploration {

CandidateRecord scoreCandidate(const views::Candidate& candidate, const evaluation::ViewEvaluation& eval,
                               const scoring::Gain& gain, const RankInputs& in, Rng& random) {
  CandidateRecord c;
  c.candidate = candidate;
  c.n_first = eval.n_first;
  c.n_posterior = eval.n_posterior;
  const Vec3 p_W = c.candidate.T_W_C.translation();
  c.score = in.scorer.score(gain, in.inner_outer, in.resolution_m);
  c.travel_m = (p_W - in.camera_now_W).norm();
  c.metric = eval.metric;
  switch (in.ranking) {
    case scoring::Ranking::Score:
      c.utility = c.score * scoring::travelDiscount(c.travel_m, in.travel_cost_per_m);
      break;
    case scoring::Ranking::Metric:
      if (!c.metric)
        throw InputError("", "scoring.type", "metric ranks by the evaluation's metric, and this evaluation has none");
      c.utility = *c.metric * scoring::travelDiscount(c.travel_m, in.travel_cost_per_m);
      break;
    case scoring::Ranking::Random:
      c.utility = random.uniform();
      break;
  }
  return c;
}

std::vector<std::size_t> rankCandidates(IterationRecord& rec, const std::vector<views::Candidate>& candidates,
                                        const std::vector<evaluation::ViewEvaluation>& evals,
                                        const RankInputs& in) {
  if (evals.size() != candidates.size())
    throw InputError("rankCandidates: " + std::to_string(evals.size()) + " evaluations for " +
                     std::to_string(candidates.size()) + " candidates");
  std::vector<scoring::Gain> gains(evals.size());
  for (std::size_t i = 0; i < evals.size(); ++i) gains[i] = in.visibility.gain(evals[i], candidates[i].T_W_C.translation());
  return rankCandidates(rec, candidates, evals, gains, in);
}

std::vector<std::size_t> rankCandidates(IterationRecord& rec, const std::vector<views::Candidate>& candidates,
                                        const std::vector<evaluation::ViewEvaluation>& evals,
                                        const std::vector<scoring::Gain>& gains, const RankInputs& in,
                                        const std::vector<std::uint8_t>& exact) {
  if (evals.size() != candidates.size() || gains.size() != candidates.size() ||
      (!exact.empty() && exact.size() != candidates.size()))
    throw InputError("rankCandidates: " + std::to_string(evals.size()) + " evaluations and " +
                     std::to_string(gains.size()) + " gains for " + std::to_string(candidates.size()) + " candidates");
  auto isExact = [&](std::size_t i) { return exact.empty() || exact[i] != 0; };
  rec.exact_candidates = 0;
  rec.candidates.resize(evals.size());
  rec.best_score = 0;
  Rng random(in.random_seed);
  for (std::size_t i = 0; i < evals.size(); ++i) {
    rec.candidates[i] = scoreCandidate(candidates[i], evals[i], gains[i], in, random);
    if (!isExact(i)) continue;
    ++rec.exact_candidates;
    rec.best_score = std::max(rec.best_score, rec.candidates[i].score);
  }
  std::vector<std::size_t> order(rec.candidates.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (isExact(a) != isExact(b)) return isExact(a);
    return rec.candidates[a].utility > rec.candidates[b].utility;
  });
  tourFirst(order, rec.candidates, in.camera_now_W, in.tour_size, in.tour_min_ratio);
  return order;
}

std::vector<std::size_t> shortestTour(const Vec3& start, const std::vector<Vec3>& points) {
  if (points.size() > 8)
    throw InputError("shortestTour: " + std::to_string(points.size()) + " points, at most 8 (exhaustive search)");
  std::vector<std::size_t> perm(points.size()), best;
  std::iota(perm.begin(), perm.end(), 0);
  double best_len = std::numeric_limits<double>::infinity();
  do {
    double len = 0;
    Vec3 at = start;
    for (std::size_t i : perm) {
      len += (points[i] - at).norm();
      at = points[i];
    }
    // Strictly shorter only: the first (lexicographically smallest) of equal tours is kept.
    if (len < best_len - 1e-12) {
      best_len = len;
      best = perm;
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

void tourFirst(std::vector<std::size_t>& order, const std::vector<CandidateRecord>& candidates,
               const Vec3& camera_now_W, int tour_size, double tour_min_ratio) {
  if (tour_size <= 1 || order.size() < 2) return;
  const double best = candidates[order.front()].utility;
  if (!(best > 0)) return;
  std::vector<std::size_t> members;  // positions in `order`
  std::vector<Vec3> points;
  for (std::size_t k = 0; k < order.size() && members.size() < static_cast<std::size_t>(tour_size); ++k) {
    if (candidates[order[k]].utility < tour_min_ratio * best) break;  // order is descending
    members.push_back(k);
    points.push_back(candidates[order[k]].candidate.T_W_C.translation());
  }
  if (members.size() < 2) return;
  const std::size_t first = members[shortestTour(camera_now_W, points).front()];
  std::rotate(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(first),
              order.begin() + static_cast<std::ptrdiff_t>(first) + 1);
}

StopRule::StopRule(StopConfig config, std::size_t exploration_voxels)
    : cfg_(std::move(config)), exploration_voxels_(exploration_voxels) {}

StopReason StopRule::beforeIteration(std::size_t unknown_voxels, int iterations_done) const {
  if (unknown_voxels == 0) return StopReason::NoUnknownVoxels;
  if (iterations_done >= cfg_.max_iterations) return StopReason::MaxIterations;
  return StopReason::None;
}

double StopRule::precision() const {
  if (cfg_.calibrated_views <= 0 || outcomes_.empty()) return 1.0;
  const std::size_t k = std::min(outcomes_.size(), static_cast<std::size_t>(cfg_.calibrated_views));
  std::size_t expected = 0, realised = 0;
  for (auto it = outcomes_.end() - static_cast<std::ptrdiff_t>(k); it != outcomes_.end(); ++it) {
    expected += it->first;
    realised += it->second;
  }
  return expected == 0 ? 1.0 : std::min(1.0, double(realised) / double(expected));
}

StopReason StopRule::beforeMove(const IterationRecord& rec) const {
  const bool below = stopValue(rec) < cfg_.score_threshold;
  return below && !cfg_.visit_final_view ? StopReason::ScoreBelowThreshold : StopReason::None;
}

StopReason StopRule::afterMove(const IterationRecord& rec) {
  // The decision uses the calibration the view was chosen under, before its own outcome.
  if (stopValue(rec) < cfg_.score_threshold) return StopReason::ScoreBelowThreshold;
  outcomes_.emplace_back(rec.expected_voxels.size(), rec.expected_realized);
  revealed_.push_back(rec.realized_voxels.size());
  const auto n = static_cast<std::size_t>(cfg_.stall_iterations);
  if (n > 0 && revealed_.size() >= n) {
    const std::size_t recent =
        std::accumulate(revealed_.end() - static_cast<std::ptrdiff_t>(n), revealed_.end(), std::size_t{0});
    if (double(recent) < cfg_.stall_fraction * double(exploration_voxels_)) return StopReason::NoProgress;
  }
  return StopReason::None;
}

double rotationAngle(const Isometry3& a, const Isometry3& b) {
  return Eigen::AngleAxisd(a.rotation().transpose() * b.rotation()).angle();
}

SensingSchedule::SensingSchedule(SensingConfig config, const Isometry3& T_W_C_last_frame)
    : cfg_(std::move(config)), step_angle_rad_(cfg_.step_angle_deg * M_PI / 180.0), last_(T_W_C_last_frame) {}

bool SensingSchedule::due(const Isometry3& T, bool at_goal) const {
  if (at_goal) return true;
  return cfg_.sense_while_moving && ((T.translation() - last_.translation()).norm() >= cfg_.step_distance_m ||
                                     rotationAngle(last_, T) >= step_angle_rad_);
}

PathMeter::PathMeter(IterationRecord& rec, const VectorX& q_first, const Isometry3& T_first)
    : rec_(rec), prev_q_(q_first), prev_T_(T_first) {
  rec_.camera_path.push_back(T_first.translation());
}

void PathMeter::add(const VectorX& q, const Isometry3& T) {
  rec_.camera_path_m += (T.translation() - prev_T_.translation()).norm();
  rec_.camera_rotation_rad += rotationAngle(prev_T_, T);
  rec_.joint_distance_rad += (q - prev_q_).norm();
  rec_.camera_path.push_back(T.translation());
  prev_T_ = T;
  prev_q_ = q;
}

std::vector<VectorX> retreatPath(const std::vector<VectorX>& last_path, const VectorX& q_now,
                                 const std::function<bool(const VectorX&)>& is_valid) {
  if (last_path.empty() || is_valid(q_now)) return {};
  for (std::size_t i = last_path.size() - 1; i-- > 0;) {
    if (!is_valid(last_path[i])) continue;
    std::vector<VectorX> back(last_path.rbegin(),
                              last_path.rbegin() + static_cast<std::ptrdiff_t>(last_path.size() - i));
    back.front() = q_now;  // the arm's reported configuration, which the path starts from
    return back;
  }
  return {};
}

}  // namespace nbv::exploration
