#include "nbv/scoring/visibility.hpp"

#include <cmath>

#include "nbv/core/error.hpp"

namespace nbv::scoring {

void VisibilityLearningConfig::validate(const std::string& where) const { config::validate(*this, where); }

VisibilityLearningConfig loadVisibilityLearningConfig(const YamlReader& r) {
  return config::load<VisibilityLearningConfig>(r);
}

VisibilityWeights::VisibilityWeights(const map::VoxelGrid& exploration_grid, VisibilityLearningConfig config)
    : grid_(exploration_grid), cfg_(config) {
  cfg_.validate("learning");
  cos_cone_ = std::cos(cfg_.miss_cone_deg * M_PI / 180.0);
}

namespace {
Vec3f direction(const map::VoxelGrid& g, const map::VoxelIndex& v, const Vec3& camera_W) {
  const Vec3 d = g.center(v) - camera_W;
  const double n = d.norm();
  return n > 0 ? Vec3f((d / n).cast<float>()) : Vec3f(0, 0, 1);
}
}  // namespace

std::size_t VisibilityWeights::recordVisit(const std::vector<map::VoxelIndex>& expected, const map::OccupancyMap& map,
                                           const Vec3& camera_W) {
  if (!cfg_.enabled) return 0;
  std::size_t n = 0;
  for (const map::VoxelIndex& v : expected) {
    if (!grid_.contains(v) || map.state(v) != map::VoxelState::Unknown) continue;
    std::vector<Vec3f>& dirs = misses_[static_cast<std::uint32_t>(grid_.linear(v))];
    if (dirs.empty()) ++discounted_;
    // Beyond a handful of misses the weight is ~0 anyway; the cap bounds memory and time.
    if (dirs.size() < 16) dirs.push_back(direction(grid_, v, camera_W));
    ++n;
  }
  return n;
}

double VisibilityWeights::weight(const map::VoxelIndex& idx, const Vec3& camera_W) const {
  if (!cfg_.enabled || misses_.empty() || !grid_.contains(idx)) return 1.0;
  const auto it = misses_.find(static_cast<std::uint32_t>(grid_.linear(idx)));
  if (it == misses_.end()) return 1.0;
  const Vec3f d = direction(grid_, idx, camera_W);
  double w = 1.0;
  for (const Vec3f& m : it->second)
    if (static_cast<double>(m.dot(d)) >= cos_cone_) w *= cfg_.miss_discount;
  return w;
}

int VisibilityWeights::misses(const map::VoxelIndex& idx) const {
  if (!cfg_.enabled || !grid_.contains(idx)) return 0;
  const auto it = misses_.find(static_cast<std::uint32_t>(grid_.linear(idx)));
  return it == misses_.end() ? 0 : static_cast<int>(it->second.size());
}

Gain VisibilityWeights::gain(const evaluation::ViewEvaluation& e, const Vec3& camera_W) const {
  if (!cfg_.enabled || misses_.empty()) return countGain(e);
  if (e.expected_posterior.size() != e.expected_voxels.size())
    throw std::logic_error("VisibilityWeights::gain: evaluation without expected_posterior flags");
  Gain g;
  for (std::size_t i = 0; i < e.expected_voxels.size(); ++i)
    (e.expected_posterior[i] ? g.posterior : g.first) += weight(e.expected_voxels[i], camera_W);
  return g;
}

void VisibilityWeights::restoreMisses(MissMap misses) {
  for (const auto& [linear, dirs] : misses) {
    if (linear >= grid_.count()) throw InputError("visibility misses: voxel " + std::to_string(linear) + " outside the grid");
    if (dirs.empty()) throw InputError("visibility misses: voxel " + std::to_string(linear) + " has no direction");
  }
  misses_ = std::move(misses);
  discounted_ = misses_.size();
}

}  // namespace nbv::scoring
