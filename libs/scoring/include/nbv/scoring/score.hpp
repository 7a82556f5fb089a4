#pragma once
// Ranking candidate poses (paper 3.6). Each gain is a small strategy chosen by `scoring.type`
// (DESIGN.md example 7).

#include <memory>
#include <string>

#include "nbv/core/yaml.hpp"
#include "nbv/evaluation/view_evaluator.hpp"
#include "nbv/map/clusters.hpp"

namespace nbv::scoring {

/// `scoring:` section.
struct ScoringConfig {
  /// "eq2": Eq. 2; "volume": expected volume over the whole unknown volume, every voxel weighted 1.
  std::string type = "eq2";
  double w = 0.5;  ///< weight of posterior voxels in Eq. 2, in [0, 1]
};

/// Reads a `scoring:` section; unknown keys, unknown types and w outside [0, 1] are InputErrors.
ScoringConfig loadScoringConfig(const YamlReader& section);

/// A gain: maps one evaluation to a comparable score. Thread safety: const, stateless.
class Scorer {
 public:
  virtual ~Scorer();
  virtual double score(const evaluation::ViewEvaluation& e, const map::InnerOuterVolume& v,
                       double resolution_m) const = 0;
  virtual std::string name() const = 0;
};

/// Eq. 2: (n_first + w n_posterior) res^3 / (volume_outer + w volume_inner); 0 when the
/// denominator is 0 (nothing unknown left).
class Eq2Scorer final : public Scorer {
 public:
  explicit Eq2Scorer(double w);
  double score(const evaluation::ViewEvaluation& e, const map::InnerOuterVolume& v, double resolution_m) const override;
  std::string name() const override { return "eq2"; }

 private:
  double w_;
};

/// Plain unknown count: (n_first + n_posterior) res^3 / (volume_outer + volume_inner), the fraction
/// of the unknown volume expected to become known, with no discount for uncertain voxels.
class VolumeScorer final : public Scorer {
 public:
  double score(const evaluation::ViewEvaluation& e, const map::InnerOuterVolume& v, double resolution_m) const override;
  std::string name() const override { return "volume"; }
};

/// Explicit factory; InputError naming the type when it is unknown or w is out of range.
std::unique_ptr<Scorer> makeScorer(const ScoringConfig& config);

/// Convenience: makeScorer(config)->score(...).
double score(const evaluation::ViewEvaluation& e, const map::InnerOuterVolume& v, double resolution_m,
             const ScoringConfig& config);

}  // namespace nbv::scoring
