// The default backend: a dense float log-odds grid over the point-cloud filter volume that
// reproduces octomap::OcTree::insertPointCloud (discretize off) voxel for voxel.
//
// Per scan: (1) mark every endpoint voxel "occupied this scan"; (2) walk every ray with a copy of
// OcTreeBaseImpl::computeRayKeys's 3D DDA and mark unmarked voxels "free this scan" (idempotent
// byte writes, so rays run on several threads without locks); (3) apply one update per marked voxel
// and clear its mark. That is computeUpdate's set semantics (free keys deduplicated, endpoints
// removed from the free set) without hash sets.
#include <atomic>
#include <cmath>
#include <limits>

#include "internal.hpp"
#include "nbv/core/error.hpp"
#include "nbv/core/parallel.hpp"

namespace nbv::map::detail {
namespace {

constexpr std::uint8_t kMarkFree = 1, kMarkOccupied = 2;
constexpr std::size_t kRaysPerChunk = 2048;

class FastMap final : public MapBackend {
 public:
  FastMap(const MapConfig& config, const Aabb& volume)
      : MapBackend(config, volume),
        lo_(config_),
        n_(filter_grid_.count()),
        log_odds_(n_, std::numeric_limits<float>::quiet_NaN()),
        states_(n_, VoxelState::Unknown),
        marks_(new std::atomic<std::uint8_t>[n_]),
        expl_states_(exploration_grid_.count(), VoxelState::Unknown) {
    for (std::size_t i = 0; i < n_; ++i) marks_[i].store(0, std::memory_order_relaxed);
    dims_ = filter_grid_.dims;
    stride_[0] = 1;
    stride_[1] = dims_.x();
    stride_[2] = std::int64_t(dims_.x()) * dims_.y();
    expl_off_ = exploration_grid_.min_index - filter_grid_.min_index;
    inv_res_ = 1.0 / config_.resolution_m;
  }

  IntegrationStats integrate(const PointCloud& cloud) override;

  VoxelState state(const VoxelIndex& idx) const override {
    if (!filter_grid_.contains(idx)) return VoxelState::Unknown;
    return states_[filter_grid_.linear(idx)];
  }
  std::optional<float> logOdds(const VoxelIndex& idx) const override {
    if (!filter_grid_.contains(idx)) return std::nullopt;
    const float v = log_odds_[filter_grid_.linear(idx)];
    if (std::isnan(v)) return std::nullopt;
    return v;
  }
  const std::vector<VoxelState>& explorationStates() const override { return expl_states_; }
  const VoxelState* denseFilterStates() const override { return states_.data(); }

  void save(const std::string& path) const override {
    isBinaryOctreePath(path);
    std::vector<std::pair<VoxelIndex, float>> known;
    for (std::size_t i = 0; i < n_; ++i)
      if (!std::isnan(log_odds_[i])) known.emplace_back(filter_grid_.fromLinear(i), log_odds_[i]);
    writeVoxelsAsOctree(known, config_, path);
  }
  std::string backendName() const override { return "fast"; }

  void loadVoxel(const VoxelIndex& idx, float value) override {
    if (!filter_grid_.contains(idx)) return;
    const std::size_t i = filter_grid_.linear(idx);
    log_odds_[i] = value;
    states_[i] = lo_.classify(value);
  }
  void finishLoad() override {
    const VoxelGrid& g = exploration_grid_;
    for (std::size_t i = 0; i < g.count(); ++i) expl_states_[i] = states_[filter_grid_.linear(g.fromLinear(i))];
  }

 private:
  /// Relative coordinate of an OctoMap key component along axis a (may lie outside the grid).
  int keyOf(float coord, int a) const {
    return static_cast<int>(std::floor(inv_res_ * static_cast<double>(coord))) - filter_grid_.min_index[a];
  }
  bool inside(const int c[3]) const {
    return c[0] >= 0 && c[1] >= 0 && c[2] >= 0 && c[0] < dims_.x() && c[1] < dims_.y() && c[2] < dims_.z();
  }
  std::int64_t lin(const int c[3]) const { return c[0] + stride_[1] * c[1] + stride_[2] * c[2]; }

  void markFree(std::int64_t i, std::vector<std::uint32_t>& touched) {
    std::atomic<std::uint8_t>& m = marks_[static_cast<std::size_t>(i)];
    if (m.load(std::memory_order_relaxed) == 0) {
      m.store(kMarkFree, std::memory_order_relaxed);
      touched.push_back(static_cast<std::uint32_t>(i));
    }
  }

  /// OcTreeBaseImpl::computeRayKeys from `o` to `e` (float points), marking the keys it would
  /// return that lie in the filter grid. Keys outside are clipped: every coordinate moves
  /// monotonically along the ray, so once the walk leaves the grid it never returns.
  void walkRay(const float o[3], const float e[3], std::vector<std::uint32_t>& touched);

  LogOddsParams lo_;
  std::size_t n_;
  std::vector<float> log_odds_;  // NaN = unknown (OctoMap: no node)
  std::vector<VoxelState> states_;
  std::unique_ptr<std::atomic<std::uint8_t>[]> marks_;
  std::vector<VoxelState> expl_states_;
  VoxelIndex dims_, expl_off_;
  std::int64_t stride_[3];
  double inv_res_ = 25.0;
  std::vector<std::vector<std::uint32_t>> chunk_touched_;
};

void FastMap::walkRay(const float o[3], const float e[3], std::vector<std::uint32_t>& touched) {
  const double res = config_.resolution_m;
  int cur[3], end[3];
  for (int a = 0; a < 3; ++a) {
    cur[a] = keyOf(o[a], a);
    end[a] = keyOf(e[a], a);
  }
  if (cur[0] == end[0] && cur[1] == end[1] && cur[2] == end[2]) return;  // same cell: empty ray

  // Initialisation exactly as OctoMap: float direction and length, double tMax/tDelta.
  float dir[3] = {e[0] - o[0], e[1] - o[1], e[2] - o[2]};
  const float length = static_cast<float>(octoNorm(dir[0], dir[1], dir[2]));
  for (float& d : dir) d /= length;
  int step[3];
  double tmax[3], tdelta[3];
  for (int a = 0; a < 3; ++a) {
    step[a] = dir[a] > 0.0f ? 1 : (dir[a] < 0.0f ? -1 : 0);
    if (step[a] != 0) {
      // keyToCoord of the absolute key = (index + 0.5) * res
      double border = (static_cast<double>(cur[a] + filter_grid_.min_index[a]) + 0.5) * res;
      border += static_cast<float>(step[a] * res * 0.5);
      tmax[a] = (border - static_cast<double>(o[a])) / static_cast<double>(dir[a]);
      tdelta[a] = res / static_cast<double>(std::fabs(dir[a]));
    } else {
      tmax[a] = std::numeric_limits<double>::max();
      tdelta[a] = std::numeric_limits<double>::max();
    }
  }
  const double len = static_cast<double>(length);

  if (!inside(cur)) {
    // Origin voxel outside the grid (origin within half a voxel of the filter volume's face):
    // rare, so a fully checked walk.
    for (;;) {
      int dim;
      if (tmax[0] < tmax[1]) dim = tmax[0] < tmax[2] ? 0 : 2;
      else dim = tmax[1] < tmax[2] ? 1 : 2;
      cur[dim] += step[dim];
      tmax[dim] += tdelta[dim];
      if (cur[0] == end[0] && cur[1] == end[1] && cur[2] == end[2]) return;
      if (std::min(std::min(tmax[0], tmax[1]), tmax[2]) > len) return;
      if (inside(cur)) markFree(lin(cur), touched);
      // Leaving in a stepped direction is final; bail out once beyond the grid on any axis that
      // moves away from it.
      for (int a = 0; a < 3; ++a)
        if ((step[a] > 0 && cur[a] >= dims_[a]) || (step[a] < 0 && cur[a] < 0)) return;
    }
  }

  markFree(lin(cur), touched);  // the origin's key is the first free key
  const std::int64_t end_lin = inside(end) ? lin(end) : -1;
  std::int64_t li = lin(cur);
  const std::int64_t dl[3] = {step[0] * stride_[0], step[1] * stride_[1], step[2] * stride_[2]};
  // bound[a]: the coordinate at which the walk has left the grid along a.
  const int bound[3] = {step[0] > 0 ? dims_.x() : -1, step[1] > 0 ? dims_.y() : -1,
                        step[2] > 0 ? dims_.z() : -1};
  double t0 = tmax[0], t1 = tmax[1], t2 = tmax[2];
  int c0 = cur[0], c1 = cur[1], c2 = cur[2];
  for (;;) {
    // Same argmin and tie-breaking as OctoMap.
    if (t0 < t1 ? t0 < t2 : false) {
      c0 += step[0];
      t0 += tdelta[0];
      li += dl[0];
      if (c0 == bound[0]) return;
    } else if (!(t0 < t1) && t1 < t2) {
      c1 += step[1];
      t1 += tdelta[1];
      li += dl[1];
      if (c1 == bound[1]) return;
    } else {
      c2 += step[2];
      t2 += tdelta[2];
      li += dl[2];
      if (c2 == bound[2]) return;
    }
    if (li == end_lin) return;
    if (std::min(std::min(t0, t1), t2) > len) return;
    std::atomic<std::uint8_t>& m = marks_[static_cast<std::size_t>(li)];
    if (m.load(std::memory_order_relaxed) == 0) {
      m.store(kMarkFree, std::memory_order_relaxed);
      touched.push_back(static_cast<std::uint32_t>(li));
    }
  }
}

IntegrationStats FastMap::integrate(const PointCloud& cloud) {
  if (cloud.empty()) return IntegrationStats{};
  PreparedScan scan = prepareScan(cloud, config_, filter_volume_);
  const std::size_t np = scan.size();
  if (np == 0) return scan.stats;
  const float* o = scan.origin;
  const double maxr = config_.max_range_m ? *config_.max_range_m : -1.0;

  // (1) endpoints, serially: cheap, and it must finish before any ray runs.
  std::vector<std::uint32_t> occupied;
  occupied.reserve(np);
  std::vector<std::uint8_t> is_full(np, 1);  // 0: ray truncated at max range (no endpoint)
  for (std::size_t i = 0; i < np; ++i) {
    const float* p = &scan.xyz[3 * i];
    if (maxr >= 0.0 && octoNorm(p[0] - o[0], p[1] - o[1], p[2] - o[2]) > maxr) {
      is_full[i] = 0;
      continue;
    }
    int c[3] = {keyOf(p[0], 0), keyOf(p[1], 1), keyOf(p[2], 2)};
    if (!inside(c)) continue;
    const std::int64_t li = lin(c);
    if (marks_[li].load(std::memory_order_relaxed) != kMarkOccupied) {
      marks_[li].store(kMarkOccupied, std::memory_order_relaxed);
      occupied.push_back(static_cast<std::uint32_t>(li));
    }
  }

  // (2) rays in chunks; each chunk records the voxels it marked first.
  const std::size_t chunks = (np + kRaysPerChunk - 1) / kRaysPerChunk;
  chunk_touched_.resize(chunks);
  parallelFor(chunks, config_.threads, [&](std::size_t c) {
    std::vector<std::uint32_t>& touched = chunk_touched_[c];
    touched.clear();
    const std::size_t b = c * kRaysPerChunk, e = std::min(np, b + kRaysPerChunk);
    for (std::size_t i = b; i < e; ++i) {
      const float* p = &scan.xyz[3 * i];
      if (is_full[i]) {
        walkRay(o, p, touched);
      } else {
        // computeUpdate's max-range branch: a free ray of length maxrange, no endpoint.
        float d[3] = {p[0] - o[0], p[1] - o[1], p[2] - o[2]};
        const double l = octoNorm(d[0], d[1], d[2]);
        if (l > 0) for (float& x : d) x /= static_cast<float>(l);
        const float mr = static_cast<float>(maxr);
        const float ne[3] = {o[0] + d[0] * mr, o[1] + d[1] * mr, o[2] + d[2] * mr};
        walkRay(o, ne, touched);
      }
    }
  });

  // (3) one update per marked voxel; a duplicate entry finds its mark already cleared.
  const std::int64_t ex0 = expl_off_.x(), ey0 = expl_off_.y(), ez0 = expl_off_.z();
  const std::int64_t edx = exploration_grid_.dims.x(), edy = exploration_grid_.dims.y(),
                     edz = exploration_grid_.dims.z();
  const std::uint32_t dx = static_cast<std::uint32_t>(dims_.x()), dxy = static_cast<std::uint32_t>(stride_[2]);
  auto apply = [&](std::uint32_t li) {
    const std::uint8_t m = marks_[li].load(std::memory_order_relaxed);
    if (m == 0) return;
    marks_[li].store(0, std::memory_order_relaxed);
    float v = log_odds_[li];
    if (std::isnan(v)) v = 0.0f;  // a new OctoMap node starts at log-odds 0
    v = lo_.update(v, m == kMarkOccupied ? lo_.hit : lo_.miss);
    log_odds_[li] = v;
    const VoxelState s = lo_.classify(v);
    states_[li] = s;
    const std::int64_t z = li / dxy, rem = li - z * dxy, y = rem / dx, x = rem - y * dx;
    const std::int64_t ex = x - ex0, ey = y - ey0, ez = z - ez0;
    if (ex >= 0 && ey >= 0 && ez >= 0 && ex < edx && ey < edy && ez < edz)
      expl_states_[static_cast<std::size_t>(ex + edx * (ey + edy * ez))] = s;
  };
  for (std::uint32_t li : occupied) apply(li);
  for (const auto& t : chunk_touched_)
    for (std::uint32_t li : t) apply(li);
  return scan.stats;
}

}  // namespace

std::unique_ptr<MapBackend> makeFastBackend(const MapConfig& config, const Aabb& exploration_volume) {
  return std::make_unique<FastMap>(config, exploration_volume);
}

}  // namespace nbv::map::detail
