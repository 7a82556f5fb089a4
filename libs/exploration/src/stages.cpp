#include "nbv/exploration/stages.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "nbv/core/error.hpp"
#include "nbv/core/rng.hpp"

namespace nbv::exploration {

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
                                        const std::vector<scoring::Gain>& gains, const RankInputs& in) {
  if (evals.size() != candidates.size() || gains.size() != candidates.size())
    throw InputError("rankCandidates: " + std::to_string(evals.size()) + " evaluations and " +
                     std::to_string(gains.size()) + " gains for " + std::to_string(candidates.size()) + " candidates");
  rec.candidates.resize(evals.size());
  rec.best_score = 0;
  Rng random(in.random_seed);
  for (std::size_t i = 0; i < evals.size(); ++i) {
    CandidateRecord& c = rec.candidates[i];
    c.candidate = candidates[i];
    c.n_first = evals[i].n_first;
    c.n_posterior = evals[i].n_posterior;
    const Vec3 p_W = c.candidate.T_W_C.translation();
    c.score = in.scorer.score(gains[i], in.inner_outer, in.resolution_m);
    c.travel_m = (p_W - in.camera_now_W).norm();
    c.metric = evals[i].metric;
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
    rec.best_score = std::max(rec.best_score, c.score);
  }
  std::vector<std::size_t> order(rec.candidates.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return rec.candidates[a].utility > rec.candidates[b].utility;
  });
  return order;
}

StopRule::StopRule(StopConfig config, std::size_t exploration_voxels)
    : cfg_(std::move(config)), exploration_voxels_(exploration_voxels) {}

StopReason StopRule::beforeIteration(std::size_t unknown_voxels, int iterations_done) const {
  if (unknown_voxels == 0) return StopReason::NoUnknownVoxels;
  if (iterations_done >= cfg_.max_iterations) return StopReason::MaxIterations;
  return StopReason::None;
}

StopReason StopRule::beforeMove(const IterationRecord& rec) const {
  const bool below = rec.best_score < cfg_.score_threshold;
  return below && !cfg_.visit_final_view ? StopReason::ScoreBelowThreshold : StopReason::None;
}

StopReason StopRule::afterMove(const IterationRecord& rec) {
  if (rec.best_score < cfg_.score_threshold) return StopReason::ScoreBelowThreshold;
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
