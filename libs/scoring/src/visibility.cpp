#include "nbv/scoring/visibility.hpp"

#include <cmath>

#include "nbv/core/error.hpp"
#include "nbv/evaluation/no_return_space.hpp"
#include "nbv/map/ray_walker.hpp"

namespace nbv::scoring {

void VisibilityLearningConfig::validate(const std::string& where) const { config::validate(*this, where); }

VisibilityLearningConfig loadVisibilityLearningConfig(const YamlReader& r) {
  return config::load<VisibilityLearningConfig>(r);
}

VisibilityWeights::VisibilityWeights(const map::VoxelGrid& exploration_grid, VisibilityLearningConfig config)
    : grid_(exploration_grid), cfg_(config) {
  cfg_.validate("learning");
  cos_cone_ = std::cos(cfg_.miss_cone_deg * M_PI / 180.0);
  cos_no_return_cone_ = std::cos(cfg_.no_return_cone_deg * M_PI / 180.0);
  cos_half_no_return_cone_ = std::cos(0.5 * cfg_.no_return_cone_deg * M_PI / 180.0);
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
    const auto li = static_cast<std::uint32_t>(grid_.linear(v));
    std::vector<Vec3f>& dirs = misses_[li];
    if (dirs.empty() && no_return_.find(li) == no_return_.end()) ++discounted_;
    // Beyond a handful of misses the weight is ~0 anyway; the cap bounds memory and time.
    if (dirs.size() < kMaxDirections) dirs.push_back(direction(grid_, v, camera_W));
    ++n;
  }
  return n;
}

std::size_t VisibilityWeights::recordNoReturn(const Vec3& origin_W, const std::vector<Vec3f>& ends_W,
                                             const map::OccupancyMap& map) {
  if (!cfg_.enabled || !cfg_.no_return || ends_W.empty()) return 0;
  if (frame_mark_.size() != grid_.count()) frame_mark_.assign(grid_.count(), 0);
  if (++frame_ == 0) {  // the counter wrapped: forget every mark
    std::fill(frame_mark_.begin(), frame_mark_.end(), 0);
    frame_ = 1;
  }
  std::size_t n = 0;
  // Only the exploration grid: only there can a voxel learn.
  evaluation::walkNoReturnRays(origin_W, ends_W, kNoReturnRaysPerFrame, grid_.bounds(), grid_.resolution_m,
                               [&](const Vec3& dir, const map::VoxelIndex& v) {
    if (!grid_.contains(v)) return;
    const std::size_t li = grid_.linear(v);
    if (frame_mark_[li] == frame_) return;
    frame_mark_[li] = frame_;
    if (map.state(v) != map::VoxelState::Unknown) return;
    const Vec3f dir_f = dir.cast<float>();
    std::vector<Vec3f>& dirs = no_return_[static_cast<std::uint32_t>(li)];
    if (dirs.empty() && misses_.find(static_cast<std::uint32_t>(li)) == misses_.end()) ++discounted_;
    for (const Vec3f& m : dirs)
      if (static_cast<double>(m.dot(dir_f)) >= cos_half_no_return_cone_) return;
    if (dirs.size() >= kMaxDirections) return;
    dirs.push_back(dir_f);
    ++n;
  });
  return n;
}

double VisibilityWeights::weight(const map::VoxelIndex& idx, const Vec3& camera_W) const {
  if (!cfg_.enabled || (misses_.empty() && no_return_.empty()) || !grid_.contains(idx)) return 1.0;
  const auto li = static_cast<std::uint32_t>(grid_.linear(idx));
  const auto it = misses_.find(li);
  const auto nr = no_return_.find(li);
  if (it == misses_.end() && nr == no_return_.end()) return 1.0;
  const Vec3f d = direction(grid_, idx, camera_W);
  double w = 1.0;
  if (it != misses_.end())
    for (const Vec3f& m : it->second)
      if (static_cast<double>(m.dot(d)) >= cos_cone_) w *= cfg_.miss_discount;
  if (nr != no_return_.end())
    for (const Vec3f& m : nr->second)
      if (static_cast<double>(m.dot(d)) >= cos_no_return_cone_) w *= cfg_.miss_discount;
  return w;
}

namespace {
int countIn(const VisibilityWeights::MissMap& m, std::uint32_t li) {
  const auto it = m.find(li);
  return it == m.end() ? 0 : static_cast<int>(it->second.size());
}
}  // namespace

int VisibilityWeights::misses(const map::VoxelIndex& idx) const {
  if (!cfg_.enabled || !grid_.contains(idx)) return 0;
  const auto li = static_cast<std::uint32_t>(grid_.linear(idx));
  return countIn(misses_, li) + countIn(no_return_, li);
}

int VisibilityWeights::noReturnMisses(const map::VoxelIndex& idx) const {
  if (!cfg_.enabled || !grid_.contains(idx)) return 0;
  return countIn(no_return_, static_cast<std::uint32_t>(grid_.linear(idx)));
}

Gain VisibilityWeights::gain(const evaluation::ViewEvaluation& e, const Vec3& camera_W) const {
  if (!cfg_.enabled || (misses_.empty() && no_return_.empty())) return countGain(e);
  if (e.expected_posterior.size() != e.expected_voxels.size())
    throw std::logic_error("VisibilityWeights::gain: evaluation without expected_posterior flags");
  Gain g;
  for (std::size_t i = 0; i < e.expected_voxels.size(); ++i)
    (e.expected_posterior[i] ? g.posterior : g.first) += weight(e.expected_voxels[i], camera_W);
  return g;
}

void VisibilityWeights::restoreMisses(MissMap misses, MissMap no_return) {
  for (const MissMap* m : {&misses, &no_return})
    for (const auto& [linear, dirs] : *m) {
      const std::string what = m == &misses ? "visibility misses" : "visibility no-return misses";
      if (linear >= grid_.count()) throw InputError(what + ": voxel " + std::to_string(linear) + " outside the grid");
      if (dirs.empty()) throw InputError(what + ": voxel " + std::to_string(linear) + " has no direction");
    }
  misses_ = std::move(misses);
  no_return_ = std::move(no_return);
  discounted_ = misses_.size();
  for (const auto& entry : no_return_) discounted_ += misses_.find(entry.first) == misses_.end();
}

}  // namespace nbv::scoring
