#include "nbv/scoring/score.hpp"

#include <cmath>

#include "nbv/core/error.hpp"

namespace nbv::scoring {

Scorer::~Scorer() = default;

namespace {
void checkW(double w) {
  if (!(w >= 0.0 && w <= 1.0)) throw InputError("", "scoring.w", "must be in [0, 1], got " + std::to_string(w));
}
}  // namespace

Eq2Scorer::Eq2Scorer(double w) : w_(w) { checkW(w); }

Gain countGain(const evaluation::ViewEvaluation& e) {
  return {static_cast<double>(e.n_first), static_cast<double>(e.n_posterior)};
}

double Eq2Scorer::score(const Gain& g, const map::InnerOuterVolume& v, double resolution_m) const {
  const double den = v.outer_m3 + w_ * v.inner_m3;
  if (den <= 0.0) return 0.0;
  const double res3 = resolution_m * resolution_m * resolution_m;
  return (g.first + w_ * g.posterior) * res3 / den;
}

double VolumeScorer::score(const Gain& g, const map::InnerOuterVolume& v, double resolution_m) const {
  const double den = v.outer_m3 + v.inner_m3;
  if (den <= 0.0) return 0.0;
  const double res3 = resolution_m * resolution_m * resolution_m;
  return (g.first + g.posterior) * res3 / den;
}

const Registry<ScoringEntry>& scoringTypes() {
  static const Registry<ScoringEntry> registry(
      "scoring.type", "scoring type",
      {
          {Eq2Scorer::kType, "paper Eq. 2 of the expected first and posterior unknown voxels", Ranking::Score,
           [](double w) -> std::unique_ptr<Scorer> { return std::make_unique<Eq2Scorer>(w); }},
          {VolumeScorer::kType, "expected unknown volume, every voxel weighted 1", Ranking::Score,
           [](double) -> std::unique_ptr<Scorer> { return std::make_unique<VolumeScorer>(); }},
          {"metric", "rank by the evaluation's metric (a metric evaluation.type); the score stays Eq. 2", Ranking::Metric,
           [](double w) -> std::unique_ptr<Scorer> { return std::make_unique<Eq2Scorer>(w); }},
          {"random", "rank uniformly at random (the run's seeded stream); the score stays Eq. 2", Ranking::Random,
           [](double w) -> std::unique_ptr<Scorer> { return std::make_unique<Eq2Scorer>(w); }},
      });
  return registry;
}

std::unique_ptr<Scorer> makeScorer(const ScoringConfig& c) { return scoringTypes().get(c.type).make(c.w); }

Ranking rankingOf(const ScoringConfig& c) { return scoringTypes().get(c.type).ranking; }

double score(const evaluation::ViewEvaluation& e, const map::InnerOuterVolume& v, double resolution_m,
             const ScoringConfig& config) {
  return makeScorer(config)->score(e, v, resolution_m);
}

double travelDiscount(double distance_m, double travel_cost_per_m) {
  return travel_cost_per_m > 0 ? std::exp(-travel_cost_per_m * distance_m) : 1.0;
}

void ScoringConfig::validate(const std::string& where) const { config::validate(*this, where); }

ScoringConfig loadScoringConfig(const YamlReader& r) { return config::load<ScoringConfig>(r); }

}  // namespace nbv::scoring
