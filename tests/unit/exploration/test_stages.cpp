// Each stage of the loop alone, on hand-built inputs with hand-computed expectations.
#include <gtest/gtest.h>

#include <cmath>

#include "nbv/core/error.hpp"
#include "nbv/core/rng.hpp"
#include "nbv/exploration/stages.hpp"

namespace nbv::exploration {
namespace {

// A scorer whose value is the first count, so the expected ranking can be read off the inputs.
class FirstCountScorer final : public scoring::Scorer {
 public:
  using Scorer::score;
  double score(const scoring::Gain& g, const map::InnerOuterVolume&, double) const override { return g.first; }
  std::string name() const override { return "first"; }
};

views::Candidate candidateAt(double x) {
  views::Candidate c;
  c.T_W_C.translation() = Vec3(x, 0, 0);
  return c;
}

evaluation::ViewEvaluation evalWith(std::size_t n_first, std::size_t n_posterior = 0) {
  evaluation::ViewEvaluation e;
  e.n_first = n_first;
  e.n_posterior = n_posterior;
  for (std::size_t i = 0; i < n_first + n_posterior; ++i) {
    e.expected_voxels.push_back(map::VoxelIndex(int(i), 0, 0));
    e.expected_posterior.push_back(i >= n_first ? 1 : 0);
  }
  return e;
}

struct RankFixture : ::testing::Test {
  map::VoxelGrid grid = map::VoxelGrid::covering(Aabb{Vec3::Zero(), Vec3::Constant(1.0)}, 0.1);
  scoring::VisibilityWeights weights{grid, scoring::VisibilityLearningConfig{}};
  FirstCountScorer scorer;
};

TEST_F(RankFixture, OrdersByScoreAndKeepsSamplingOrderOnTies) {
  const std::vector<views::Candidate> cands = {candidateAt(0), candidateAt(1), candidateAt(2), candidateAt(3)};
  const std::vector<evaluation::ViewEvaluation> evals = {evalWith(5), evalWith(9), evalWith(5), evalWith(1)};
  IterationRecord rec;
  const RankInputs in{scorer, weights, {}, 0.1, Vec3::Zero(), 0.0};
  const std::vector<std::size_t> order = rankCandidates(rec, cands, evals, in);
  EXPECT_EQ(order, (std::vector<std::size_t>{1, 0, 2, 3}));
  EXPECT_EQ(rec.best_score, 9.0);
  ASSERT_EQ(rec.candidates.size(), 4u);
  EXPECT_EQ(rec.candidates[2].n_first, 5u);
  EXPECT_DOUBLE_EQ(rec.candidates[3].travel_m, 3.0);
  EXPECT_EQ(rec.candidates[3].utility, rec.candidates[3].score);  // no travel cost: utility = score
}

TEST_F(RankFixture, TravelCostReordersUtilityButNotTheStopValue) {
  // Scores 10 at 4 m and 8 at 0 m; with 0.5 /m the near one wins: 8 > 10 e^-2 = 1.35.
  const std::vector<views::Candidate> cands = {candidateAt(4), candidateAt(0)};
  const std::vector<evaluation::ViewEvaluation> evals = {evalWith(10), evalWith(8)};
  IterationRecord rec;
  const RankInputs in{scorer, weights, {}, 0.1, Vec3::Zero(), 0.5};
  const std::vector<std::size_t> order = rankCandidates(rec, cands, evals, in);
  EXPECT_EQ(order, (std::vector<std::size_t>{1, 0}));
  EXPECT_NEAR(rec.candidates[0].utility, 10 * std::exp(-2.0), 1e-12);
  EXPECT_EQ(rec.best_score, 10.0);  // the stop rule sees the score, never the discounted utility
}

// Coarse-to-fine: estimates (exact 0) rank after every exact evaluation whatever their score, and
// the stop value is the exact ones' best.
TEST_F(RankFixture, EstimatesRankAfterTheExactEvaluations) {
  const std::vector<views::Candidate> cands = {candidateAt(0), candidateAt(1), candidateAt(2), candidateAt(3)};
  const std::vector<evaluation::ViewEvaluation> evals = {evalWith(5), evalWith(9), evalWith(4), evalWith(7)};
  std::vector<scoring::Gain> gains;
  for (const auto& e : evals) gains.push_back(scoring::countGain(e));
  IterationRecord rec;
  const RankInputs in{scorer, weights, {}, 0.1, Vec3::Zero(), 0.0};
  const std::vector<std::size_t> order = rankCandidates(rec, cands, evals, gains, in, {1, 0, 1, 0});
  EXPECT_EQ(order, (std::vector<std::size_t>{0, 2, 1, 3}));
  EXPECT_EQ(rec.best_score, 5.0);
  EXPECT_EQ(rec.exact_candidates, 2u);
  EXPECT_EQ(rec.candidates[1].score, 9.0);  // the estimate is still recorded
  EXPECT_THROW(rankCandidates(rec, cands, evals, gains, in, {1, 0}), InputError);
}

TEST_F(RankFixture, MismatchedInputsAreAnError) {
  IterationRecord rec;
  const RankInputs in{scorer, weights, {}, 0.1, Vec3::Zero(), 0.0};
  EXPECT_THROW(rankCandidates(rec, {candidateAt(0)}, {}, in), InputError);
}

// The loop's form: gains taken while the lists existed, then evaluations without lists. It ranks
// exactly as the lists' own form, and a gain per candidate is required.
TEST_F(RankFixture, GivenGainsRankAsTheEvaluationsListsDo) {
  const std::vector<views::Candidate> cands = {candidateAt(0), candidateAt(1), candidateAt(2), candidateAt(3)};
  const std::vector<evaluation::ViewEvaluation> evals = {evalWith(5, 2), evalWith(9), evalWith(5), evalWith(1, 7)};
  const RankInputs in{scorer, weights, {}, 0.1, Vec3::Zero(), 0.0};
  IterationRecord from_lists, from_gains;
  const auto order = rankCandidates(from_lists, cands, evals, in);
  std::vector<scoring::Gain> gains;
  std::vector<evaluation::ViewEvaluation> counts_only;
  for (std::size_t i = 0; i < evals.size(); ++i) {
    gains.push_back(weights.gain(evals[i], cands[i].T_W_C.translation()));
    evaluation::ViewEvaluation e = evals[i];
    e.expected_voxels.clear();
    e.expected_posterior.clear();
    counts_only.push_back(e);
  }
  EXPECT_EQ(rankCandidates(from_gains, cands, counts_only, gains, in), order);
  ASSERT_EQ(from_gains.candidates.size(), from_lists.candidates.size());
  for (std::size_t i = 0; i < cands.size(); ++i) EXPECT_EQ(from_gains.candidates[i].score, from_lists.candidates[i].score);
  EXPECT_EQ(from_gains.best_score, 9.0);
  gains.pop_back();
  EXPECT_THROW(rankCandidates(from_gains, cands, counts_only, gains, in), InputError);
}

evaluation::ViewEvaluation withMetric(std::size_t n_first, double metric) {
  evaluation::ViewEvaluation e = evalWith(n_first);
  e.metric = metric;
  return e;
}

TEST_F(RankFixture, MetricRanksButTheStopValueStaysTheScore) {
  // Scores (first counts) 9, 5, 1; metrics 0.1, 3.0, 2.0: the metric decides the order.
  const std::vector<views::Candidate> cands = {candidateAt(0), candidateAt(1), candidateAt(2)};
  const std::vector<evaluation::ViewEvaluation> evals = {withMetric(9, 0.1), withMetric(5, 3.0), withMetric(1, 2.0)};
  IterationRecord rec;
  RankInputs in{scorer, weights, {}, 0.1, Vec3::Zero(), 0.0};
  in.ranking = scoring::Ranking::Metric;
  EXPECT_EQ(rankCandidates(rec, cands, evals, in), (std::vector<std::size_t>{1, 2, 0}));
  EXPECT_EQ(rec.best_score, 9.0);
  EXPECT_EQ(rec.candidates[1].metric.value_or(-1), 3.0);
  EXPECT_EQ(rec.candidates[1].utility, 3.0);
  // The travel discount applies to the metric: 3 e^-1 = 1.10, 2 e^-2 = 0.27, 0.1 e^0 = 0.1.
  in.travel_cost_per_m = 1.0;
  EXPECT_EQ(rankCandidates(rec, cands, evals, in), (std::vector<std::size_t>{1, 2, 0}));
  EXPECT_NEAR(rec.candidates[2].utility, 2.0 * std::exp(-2.0), 1e-12);
  // An evaluation without a metric cannot be ranked by it.
  EXPECT_THROW(rankCandidates(rec, {candidateAt(0)}, {evalWith(1)}, in), InputError);
}

TEST_F(RankFixture, RandomRankingIsReproducibleAndUniform) {
  const int n = 5;
  std::vector<views::Candidate> cands;
  std::vector<evaluation::ViewEvaluation> evals;
  for (int i = 0; i < n; ++i) {
    cands.push_back(candidateAt(i));
    evals.push_back(evalWith(static_cast<std::size_t>(10 * (i + 1))));  // scores must not matter
  }
  RankInputs in{scorer, weights, {}, 0.1, Vec3::Zero(), 0.0};
  in.ranking = scoring::Ranking::Random;
  auto orderFor = [&](std::uint64_t seed) {
    IterationRecord rec;
    in.random_seed = seed;
    const auto order = rankCandidates(rec, cands, evals, in);
    EXPECT_EQ(rec.best_score, 50.0);  // the stop value is still the best score
    return order;
  };
  EXPECT_EQ(orderFor(7), orderFor(7));
  const Rng root(42);
  std::vector<int> first(n, 0);
  const int draws = 5000;
  bool any_differs = false;
  for (int k = 0; k < draws; ++k) {
    const auto order = orderFor(root.fork(static_cast<std::uint64_t>(k)).seed());
    ++first[order[0]];
    any_differs |= order != orderFor(root.fork(static_cast<std::uint64_t>(k + 1)).seed());
  }
  EXPECT_TRUE(any_differs);
  // Chi-square of the first choice against uniform, 4 degrees of freedom: 18.5 is p = 0.001.
  double chi2 = 0;
  const double expected = static_cast<double>(draws) / n;
  for (int c : first) chi2 += (c - expected) * (c - expected) / expected;
  EXPECT_LT(chi2, 18.5) << "first choices " << first[0] << " " << first[1] << " " << first[2] << " " << first[3]
                        << " " << first[4];
}

IterationRecord withScore(double best, std::size_t realised = 0) {
  IterationRecord rec;
  rec.best_score = best;
  rec.realized_voxels.assign(realised, map::VoxelIndex(0, 0, 0));
  return rec;
}

TEST(StopRule, ThresholdBeforeTheMoveOnlyWhenTheFinalViewIsNotVisited) {
  StopConfig c;
  c.score_threshold = 0.01;
  c.visit_final_view = false;
  EXPECT_EQ(StopRule(c, 1000).beforeMove(withScore(0.005)), StopReason::ScoreBelowThreshold);
  EXPECT_EQ(StopRule(c, 1000).beforeMove(withScore(0.01)), StopReason::None);  // "under" is strict
  c.visit_final_view = true;
  EXPECT_EQ(StopRule(c, 1000).beforeMove(withScore(0.005)), StopReason::None);
  StopRule after(c, 1000);
  EXPECT_EQ(after.afterMove(withScore(0.005, 50)), StopReason::ScoreBelowThreshold);
}

TEST(StopRule, StallNeedsTheLastNViewsTogetherUnderTheFraction) {
  StopConfig c;
  c.score_threshold = 0.0;
  c.stall_iterations = 3;
  c.stall_fraction = 0.01;  // of 1000 voxels: fewer than 10 revealed by the last 3 views stalls
  StopRule rule(c, 1000);
  EXPECT_EQ(rule.afterMove(withScore(1, 2)), StopReason::None);  // fewer than 3 views so far
  EXPECT_EQ(rule.afterMove(withScore(1, 3)), StopReason::None);
  EXPECT_EQ(rule.afterMove(withScore(1, 5)), StopReason::None);  // 2 + 3 + 5 = 10, not < 10
  EXPECT_EQ(rule.afterMove(withScore(1, 1)), StopReason::NoProgress);  // 3 + 5 + 1 = 9
  EXPECT_EQ(rule.revealed(), (std::vector<std::size_t>{2, 3, 5, 1}));
  c.stall_iterations = 0;  // disabled
  StopRule off(c, 1000);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(off.afterMove(withScore(1, 0)), StopReason::None);
}

TEST(StopRule, RestoredMemoryContinuesTheStallWindow) {
  StopConfig c;
  c.score_threshold = 0.0;
  c.stall_iterations = 2;
  c.stall_fraction = 0.01;
  StopRule rule(c, 1000);
  rule.restoreRevealed({100, 4});
  EXPECT_EQ(rule.afterMove(withScore(1, 5)), StopReason::NoProgress);  // 4 + 5 < 10
}

// A visited view that expected `expected` voxels of which `realised` became known.
IterationRecord visitedView(double best, std::size_t expected, std::size_t realised) {
  IterationRecord rec = withScore(best, realised);
  rec.expected_voxels.assign(expected, map::VoxelIndex(0, 0, 0));
  rec.expected_realized = realised;
  return rec;
}

TEST(StopRule, CalibratedStopWeighsTheScoreByTheLastViewsPrecision) {
  StopConfig c;
  c.score_threshold = 0.001;
  c.stall_iterations = 0;
  c.calibrated_views = 2;
  StopRule rule(c, 1000);
  EXPECT_DOUBLE_EQ(rule.precision(), 1.0);  // no view yet: the score as predicted
  EXPECT_EQ(rule.beforeMove(withScore(0.002)), StopReason::None);
  EXPECT_EQ(rule.afterMove(visitedView(0.5, 100, 60)), StopReason::None);
  EXPECT_DOUBLE_EQ(rule.precision(), 0.6);
  EXPECT_EQ(rule.afterMove(visitedView(0.1, 100, 2)), StopReason::None);  // decided on 0.6 x 0.1
  EXPECT_DOUBLE_EQ(rule.precision(), 62.0 / 200.0);
  EXPECT_EQ(rule.afterMove(visitedView(0.05, 100, 0)), StopReason::None);  // 0.05 x 0.31 > 0.001
  // The window is the last 2 views: 2 + 0 of 200 expected came true.
  EXPECT_DOUBLE_EQ(rule.precision(), 0.01);
  // 0.05 predicts 5x the threshold, but this run realises 1 % of its predictions: 0.0005.
  EXPECT_EQ(rule.beforeMove(withScore(0.05)), StopReason::ScoreBelowThreshold);
  EXPECT_NEAR(rule.stopValue(withScore(0.05)), 0.0005, 1e-15);
  EXPECT_EQ(rule.beforeMove(withScore(0.2)), StopReason::None);  // 0.002
  // More revealed than expected never inflates the score.
  StopRule over(c, 1000);
  over.restoreOutcomes({{10, 30}});
  EXPECT_DOUBLE_EQ(over.precision(), 1.0);
  EXPECT_EQ(over.outcomes().size(), 1u);
  // calibrated_views 0 (the paper): the score alone, whatever the history.
  c.calibrated_views = 0;
  StopRule paper(c, 1000);
  paper.restoreOutcomes({{100, 0}});
  EXPECT_DOUBLE_EQ(paper.precision(), 1.0);
  EXPECT_EQ(paper.beforeMove(withScore(0.002)), StopReason::None);
}

TEST(Tour, ShortestOpenTourFromTheStart) {
  // On a line: start at 0, points at 3, 1, 2 -> visit 1, 2, 3 (indices 1, 2, 0).
  const std::vector<Vec3> line = {Vec3(3, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)};
  EXPECT_EQ(shortestTour(Vec3::Zero(), line), (std::vector<std::size_t>{1, 2, 0}));
  // Start in the middle of -1 and +3: going to -1 first (1 + 4 = 5) beats +3 first (3 + 4 = 7).
  const std::vector<Vec3> two = {Vec3(3, 0, 0), Vec3(-1, 0, 0)};
  EXPECT_EQ(shortestTour(Vec3::Zero(), two), (std::vector<std::size_t>{1, 0}));
  // Not the nearest first: nearest neighbour from 0 goes to 1 (0.9 away on the left), then
  // across; the shortest tour takes the right cluster first when the left one is on the way on.
  const std::vector<Vec3> zig = {Vec3(-0.9, 0, 0), Vec3(1, 0, 0), Vec3(-3, 0, 0)};
  // 0 -> -0.9 -> -3 -> 1: 0.9 + 2.1 + 4 = 7; 0 -> 1 -> -0.9 -> -3: 1 + 1.9 + 2.1 = 5.
  EXPECT_EQ(shortestTour(Vec3::Zero(), zig), (std::vector<std::size_t>{1, 0, 2}));
  EXPECT_TRUE(shortestTour(Vec3::Zero(), {}).empty());
  EXPECT_THROW(shortestTour(Vec3::Zero(), std::vector<Vec3>(9, Vec3::Zero())), InputError);
}

TEST_F(RankFixture, TourPlansFirstTheFirstViewOfAShortTourOverTheBest) {
  // Scores 10 at x = -2, 9 at x = 1, 8 at x = 3, 2 at x = 0.5; the camera at 2.5. Greedy goes to
  // -2 first, then back across the scene to 1 and 3 (4.5 + 3 + 2 = 9.5 m).
  const std::vector<views::Candidate> cands = {candidateAt(-2), candidateAt(1), candidateAt(3), candidateAt(0.5)};
  const std::vector<evaluation::ViewEvaluation> evals = {evalWith(10), evalWith(9), evalWith(8), evalWith(2)};
  IterationRecord rec;
  RankInputs in{scorer, weights, {}, 0.1, Vec3(2.5, 0, 0), 0.0};
  EXPECT_EQ(rankCandidates(rec, cands, evals, in), (std::vector<std::size_t>{0, 1, 2, 3}));  // tour off
  in.tour_size = 3;
  // From 2.5: 3 -> 1 -> -2 = 0.5 + 2 + 3 = 5.5 is the shortest; the rest keep their order.
  EXPECT_EQ(rankCandidates(rec, cands, evals, in), (std::vector<std::size_t>{2, 0, 1, 3}));
  EXPECT_EQ(rec.best_score, 10.0);  // the stop value is untouched
  // Candidate 3 (score 2 < 0.5 x 10) never joins the tour, although it is the nearest to 0.5.
  in.camera_now_W = Vec3(0.5, 0, 0);
  in.tour_size = 4;
  const std::vector<std::size_t> o = rankCandidates(rec, cands, evals, in);
  EXPECT_NE(o.front(), 3u);
  // From 0.5: 1 -> 3 -> -2 = 0.5 + 2 + 5 = 7.5; -2 -> 1 -> 3 = 2.5 + 3 + 2 = 7.5 (tie: the
  // first in permutation order of the members, -2); 1 -> -2 -> 3 = 0.5 + 3 + 5.
  EXPECT_EQ(o, (std::vector<std::size_t>{0, 1, 2, 3}));
  // A higher ratio leaves only the best: unchanged.
  in.camera_now_W = Vec3(2.5, 0, 0);
  in.tour_size = 3;
  in.tour_min_ratio = 0.95;
  EXPECT_EQ(rankCandidates(rec, cands, evals, in), (std::vector<std::size_t>{0, 1, 2, 3}));
}

TEST(StopRule, UnknownSetAndBudgetBeforeAnIteration) {
  StopConfig c;
  c.max_iterations = 3;
  const StopRule rule(c, 1000);
  EXPECT_EQ(rule.beforeIteration(0, 0), StopReason::NoUnknownVoxels);
  EXPECT_EQ(rule.beforeIteration(10, 3), StopReason::MaxIterations);
  EXPECT_EQ(rule.beforeIteration(10, 2), StopReason::None);
}

Isometry3 poseAt(double x, double yaw_deg = 0) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Vec3::UnitZ()).toRotationMatrix();
  T.translation() = Vec3(x, 0, 0);
  return T;
}

TEST(SensingSchedule, FramesAtTheDistanceAndAngleStepsAndAlwaysAtTheGoal) {
  SensingConfig c;
  c.step_distance_m = 0.1;
  c.step_angle_deg = 10;
  SensingSchedule s(c, poseAt(0));
  EXPECT_FALSE(s.due(poseAt(0.09), false));
  EXPECT_TRUE(s.due(poseAt(0.1), false));
  EXPECT_FALSE(s.due(poseAt(0, 9.9), false));
  EXPECT_TRUE(s.due(poseAt(0, 10.1), false));
  EXPECT_TRUE(s.due(poseAt(0), true));
  s.sensed(poseAt(0.1));
  EXPECT_FALSE(s.due(poseAt(0.15), false));  // measured from the last frame, not the start
  c.sense_while_moving = false;
  const SensingSchedule goal_only(c, poseAt(0));
  EXPECT_FALSE(goal_only.due(poseAt(5, 90), false));
  EXPECT_TRUE(goal_only.due(poseAt(5, 90), true));
}

TEST(PathMeter, SumsTranslationRotationAndJointSteps) {
  IterationRecord rec;
  VectorX q0 = VectorX::Zero(2), q1(2), q2(2);
  q1 << 3, 4;
  q2 << 3, 5;
  PathMeter m(rec, q0, poseAt(0));
  m.add(q1, poseAt(0.3, 90));
  m.add(q2, poseAt(0.1, 90));
  EXPECT_NEAR(rec.camera_path_m, 0.5, 1e-12);
  EXPECT_NEAR(rec.camera_rotation_rad, M_PI / 2, 1e-12);
  EXPECT_NEAR(rec.joint_distance_rad, 6.0, 1e-12);
  ASSERT_EQ(rec.camera_path.size(), 3u);
  EXPECT_NEAR(rec.camera_path[1].x(), 0.3, 1e-12);
}

TEST(RetreatPath, WalksBackToTheLatestValidState) {
  std::vector<VectorX> path;
  for (int i = 0; i < 5; ++i) path.push_back(VectorX::Constant(1, double(i)));
  const VectorX q_now = VectorX::Constant(1, 4.01);  // reported a little off the goal
  auto valid_below_2 = [](const VectorX& q) { return q[0] < 2.5; };
  const std::vector<VectorX> back = retreatPath(path, q_now, valid_below_2);
  ASSERT_EQ(back.size(), 3u);  // q_now, path[3], path[2]
  EXPECT_EQ(back[0][0], 4.01);
  EXPECT_EQ(back[1][0], 3.0);
  EXPECT_EQ(back[2][0], 2.0);
  EXPECT_TRUE(retreatPath(path, q_now, [](const VectorX&) { return true; }).empty());   // start valid
  EXPECT_TRUE(retreatPath(path, q_now, [](const VectorX&) { return false; }).empty());  // none valid
  EXPECT_TRUE(retreatPath({}, q_now, valid_below_2).empty());                           // first move
}

}  // namespace
}  // namespace nbv::exploration
