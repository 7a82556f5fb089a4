#pragma once
// Ranking candidate poses (paper 3.6). Each gain is a small strategy chosen by `scoring.type`
// (DESIGN.md example 7).

#include <functional>
#include <memory>
#include <string>

#include "nbv/core/config.hpp"
#include "nbv/core/registry.hpp"
#include "nbv/evaluation/view_evaluator.hpp"
#include "nbv/map/clusters.hpp"

namespace nbv::scoring {

class Scorer;
/// What candidates are ranked by: their score, the evaluator's metric, or a uniform random draw.
enum class Ranking { Score, Metric, Random };

/// One `scoring.type`: its name, written only here (the table in score.cpp), the score it gives a
/// view (what the stop rule compares with stop.score_threshold) and the ranking it plans by.
struct ScoringEntry {
  std::string name;
  std::string description;  ///< one line, for listings and docs/STRATEGIES.md
  Ranking ranking = Ranking::Score;
  std::function<std::unique_ptr<Scorer>(double w)> make;  ///< the scorer, from scoring.w
};
/// Every scoring type, in listing order. The allowed values of `scoring.type`, makeScorer's error
/// and the docs are read from it.
const Registry<ScoringEntry>& scoringTypes();

/// `scoring:` section.
struct ScoringConfig {
  /// A name of scoringTypes(). Rankings other than Ranking::Score keep Eq. 2 with `w` of the
  /// view's unknown counts as the score (what the stop rule compares with stop.score_threshold, and
  /// best_score), so the loop stops as it does for Eq. 2; only the order the candidates are planned
  /// to changes (docs/STRATEGIES.md).
  std::string type = "eq2";
  double w = 0.5;  ///< weight of posterior voxels in Eq. 2, in [0, 1]
  /// Beyond the paper: candidates are ranked by score x exp(-travel_cost_per_m x d), d the
  /// straight-line distance from the current camera position to the candidate's (nbvplanner's
  /// gain x exp(-lambda x distance), with Table 1's distance). 0 ranks by score alone, as the
  /// paper does. The stop rule always uses the score, never the discounted utility.
  double travel_cost_per_m = 0.0;
  /// Beyond the paper: the tour lever. 1 (the paper): the best candidate is planned to first.
  /// n > 1: of the best n candidates whose utility is at least tour_min_ratio x the best's, the one
  /// a shortest open tour from the camera through all of them visits first (straight camera
  /// distances; exploration::tourFirst), so that the views worth taking are visited in an order
  /// that does not cross the scene back and forth. Re-decided every iteration (a rolling tour).
  int tour_size = 1;
  double tour_min_ratio = 0.5;

  /// Throws InputError "<where>: <key>: ..." for the first value its declaration rejects.
  void validate(const std::string& where) const;
};

/// The `scoring:` section, one line per field (nbv/core/config.hpp).
template <class V>
void declare(V& v, ScoringConfig& c) {
  using config::Check;
  v("type", c.type, "the score and ranking of candidates: paper Eq. 2 or an alternative (docs/STRATEGIES.md)",
    Check::oneOf(scoringTypes().names()));
  v("w", c.w, "weight of posterior voxels in Eq. 2", Check::range(0, 1));
  v("travel_cost_per_m", c.travel_cost_per_m,
    "rank by score x exp(-this x distance to the candidate); 0 = by score alone (paper)",
    Check::atLeast(0).finite());
  v("tour_size", c.tour_size,
    "plan first to the first view of a shortest tour through the best this many candidates; 1 = the best (paper)",
    Check::range(1, 8));
  v("tour_min_ratio", c.tour_min_ratio, "a candidate joins the tour when its utility is at least this x the best's",
    Check::range(0, 1));
}
/// Errors in a file name the key path ("scoring.w").
constexpr config::ErrorStyle errorStyle(const ScoringConfig*) { return config::ErrorStyle::KeyPath; }

/// scoringTypes().get(config.type).ranking.
Ranking rankingOf(const ScoringConfig& config);

/// exp(-travel_cost_per_m x distance_m): the factor a candidate's score is ranked with.
double travelDiscount(double distance_m, double travel_cost_per_m);

/// Reads a `scoring:` section; unknown keys, unknown types and w outside [0, 1] are InputErrors.
ScoringConfig loadScoringConfig(const YamlReader& section);

/// Voxel counts of one view, possibly weighted per voxel (VisibilityWeights): `first` and
/// `posterior` are the n_first / n_posterior of Eq. 2 when every weight is 1.
struct Gain {
  double first = 0, posterior = 0;
};

/// The plain counts of an evaluation (every voxel weighted 1, as in the paper).
Gain countGain(const evaluation::ViewEvaluation& e);

/// A gain: maps one view's (weighted) counts to a comparable score. Thread safety: const, stateless.
class Scorer {
 public:
  virtual ~Scorer();
  virtual double score(const Gain& g, const map::InnerOuterVolume& v, double resolution_m) const = 0;
  /// score(countGain(e), v, resolution_m).
  double score(const evaluation::ViewEvaluation& e, const map::InnerOuterVolume& v, double resolution_m) const {
    return score(countGain(e), v, resolution_m);
  }
  virtual std::string name() const = 0;
};

/// Eq. 2: (n_first + w n_posterior) res^3 / (volume_outer + w volume_inner); 0 when the
/// denominator is 0 (nothing unknown left).
class Eq2Scorer final : public Scorer {
 public:
  explicit Eq2Scorer(double w);
  using Scorer::score;
  double score(const Gain& g, const map::InnerOuterVolume& v, double resolution_m) const override;
  static constexpr const char* kType = "eq2";  ///< its scoring.type
  std::string name() const override { return kType; }

 private:
  double w_;
};

/// Plain unknown count: (n_first + n_posterior) res^3 / (volume_outer + volume_inner), the fraction
/// of the unknown volume expected to become known, with no discount for uncertain voxels.
class VolumeScorer final : public Scorer {
 public:
  using Scorer::score;
  double score(const Gain& g, const map::InnerOuterVolume& v, double resolution_m) const override;
  static constexpr const char* kType = "volume";  ///< its scoring.type
  std::string name() const override { return kType; }
};

/// scoringTypes().get(config.type).make(config.w); InputError naming the type when it is unknown or
/// w is out of range. For the rankings by metric and at random it is the Eq. 2 scorer (their score).
std::unique_ptr<Scorer> makeScorer(const ScoringConfig& config);

/// Convenience: makeScorer(config)->score(...).
double score(const evaluation::ViewEvaluation& e, const map::InnerOuterVolume& v, double resolution_m,
             const ScoringConfig& config);

}  // namespace nbv::scoring
