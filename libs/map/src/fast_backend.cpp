// The default backend: a dense float log-odds grid over the point-cloud filter volume that
// reproduces octomap::OcTree::insertPointCloud (discretize off) voxel for voxel.
//
// Per scan: (1) mark every endpoint voxel "occupied this scan"; (2) walk every ray with a copy of
// OcTreeBaseImpl::computeRayKeys's 3D DDA and mark unmarked voxels "free this scan" (idempotent
// byte writes, so rays run on several threads without locks); (3) apply one update per marked voxel
// and clear its mark. That is computeUpdate's set semantics (free keys deduplicated, endpoints
// removed from the free set) without hash sets.
#include <immintrin.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "internal.hpp"
#include "nbv/core/error.hpp"
#include "nbv/core/parallel.hpp"

namespace nbv::map::detail {
namespace {

constexpr std::uint8_t kMarkFree = 1, kMarkOccupied = 2;
constexpr std::size_t kRaysPerChunk = 2048;

/// AVX2 lanes unless the CPU lacks them or NBV_MAP_NO_AVX2 is set (tests run both paths).
bool cpuHasAvx2() {
  const char* off = std::getenv("NBV_MAP_NO_AVX2");
  if (off && *off && *off != '0') return false;
  return __builtin_cpu_supports("avx2");
}

class FastMap final : public MapBackend {
 public:
  FastMap(const MapConfig& config, const Aabb& volume)
      : MapBackend(config, volume),
        lo_(config_),
        n_(filter_grid_.count()),
        log_odds_(n_, std::numeric_limits<float>::quiet_NaN()),
        states_(n_, VoxelState::Unknown),
        expl_states_(exploration_grid_.count(), VoxelState::Unknown) {
    dims_ = filter_grid_.dims;
    pmin_ = filter_grid_.min_index - VoxelIndex::Constant(kPad);
    pdims_ = dims_ + VoxelIndex::Constant(2 * kPad);
    pstride_[0] = 1;
    pstride_[1] = pdims_.x();
    pstride_[2] = std::int64_t(pdims_.x()) * pdims_.y();
    pn_ = static_cast<std::size_t>(pstride_[2]) * static_cast<std::size_t>(pdims_.z());
    marks_.reset(new std::atomic<std::uint8_t>[pn_]);
    for (std::size_t i = 0; i < pn_; ++i) marks_[i].store(0, std::memory_order_relaxed);
    inv_res_ = 1.0 / config_.resolution_m;
    inv_px_ = 1.0 / double(pstride_[1]);
    inv_pxy_ = 1.0 / double(pstride_[2]);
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

  void clear() override {
    std::fill(log_odds_.begin(), log_odds_.end(), std::numeric_limits<float>::quiet_NaN());
    std::fill(states_.begin(), states_.end(), VoxelState::Unknown);
    std::fill(expl_states_.begin(), expl_states_.end(), VoxelState::Unknown);
  }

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
  // Marks live on the filter grid padded by kPad voxels per side. Every point lies in the filter
  // volume (an origin outside it takes walkFromOutside), so their voxels are inside the filter
  // grid or one layer beyond it, and
  // OctoMap's walk between them strays at most one voxel from the segment: the padded box holds
  // every key it produces without a per-step bounds test. (The walk still checks its linear
  // index against the padded array, so memory stays safe whatever the input.)
  static constexpr int kPad = 2;

  /// OctoMap key component (coordToKey: floor(resolution_factor * coord)) as a voxel index.
  int keyOf(float coord) const { return static_cast<int>(std::floor(inv_res_ * static_cast<double>(coord))); }
  bool insidePadded(const int p[3]) const {
    return p[0] >= 0 && p[1] >= 0 && p[2] >= 0 && p[0] < pdims_.x() && p[1] < pdims_.y() && p[2] < pdims_.z();
  }
  std::int64_t plin(const int p[3]) const { return p[0] + pstride_[1] * p[1] + pstride_[2] * p[2]; }

  void mark(std::int64_t i, std::vector<std::uint32_t>& touched) {
    std::atomic<std::uint8_t>& m = marks_[static_cast<std::size_t>(i)];
    if (m.load(std::memory_order_relaxed) == 0) {
      m.store(kMarkFree, std::memory_order_relaxed);
      touched.push_back(static_cast<std::uint32_t>(i));
    }
  }

  /// State of one ray of OcTreeBaseImpl::computeRayKeys's DDA after its initialisation phase.
  struct RayState {
    double t[3], d[3], len;
    std::int64_t li, end_li;
    std::int64_t dsel[4];  // linear step by selector: 1 -> x, 2 -> y, 0 -> z
  };
  /// computeRayKeys's initialisation from `o` to `e` (float points); marks the origin's key (the
  /// first free key). False when the ray has no further keys.
  bool initRay(const float o[3], const float e[3], RayState& r, std::vector<std::uint32_t>& touched);
  /// computeRayKeys's incremental phase on 3D keys for a ray whose origin lies outside the padded
  /// grid; marks the keys inside it.
  void walkFromOutside(const int cur[3], const int end[3], const int step[3], double t[3], const double d[3],
                       double len, std::vector<std::uint32_t>& touched);
  /// computeRayKeys's incremental phase for one ray, marking every key it returns.
  void walkScalar(RayState& r, std::vector<std::uint32_t>& touched);
  /// The rays end[b..e) from o (or their max-range ends), two at a time in the lanes of SSE2
  /// registers: each lane runs exactly the scalar operations, the two dependency chains overlap.
  void walkRays(const float o[3], const float* ends, std::size_t b, std::size_t e,
                std::vector<std::uint32_t>& touched);
  /// Four rays at a time in AVX2 lanes, everything but the marks in vector registers. Used when
  /// the CPU has AVX2 (checked at run time; the build targets baseline x86-64).
  void walkRaysAvx2(const float o[3], const float* ends, std::size_t b, std::size_t e,
                    std::vector<std::uint32_t>& touched);

  LogOddsParams lo_;
  std::size_t n_;
  std::vector<float> log_odds_;  // NaN = unknown (OctoMap: no node)
  std::vector<VoxelState> states_;
  std::unique_ptr<std::atomic<std::uint8_t>[]> marks_;
  std::vector<VoxelState> expl_states_;
  VoxelIndex dims_, pmin_, pdims_;
  std::int64_t pstride_[3];
  std::size_t pn_ = 0;
  double inv_res_ = 25.0, inv_px_ = 1.0, inv_pxy_ = 1.0;
  std::vector<std::vector<std::uint32_t>> chunk_touched_;
  std::vector<std::uint32_t> occupied_;
  std::vector<std::uint8_t> is_full_;
  PreparedScan scan_;
  bool use_avx2_ = cpuHasAvx2();
};

bool FastMap::initRay(const float o[3], const float e[3], RayState& r, std::vector<std::uint32_t>& touched) {
  const double res = config_.resolution_m;
  int cur[3], end[3];
  for (int a = 0; a < 3; ++a) {
    cur[a] = keyOf(o[a]);
    end[a] = keyOf(e[a]);
  }
  if (cur[0] == end[0] && cur[1] == end[1] && cur[2] == end[2]) return false;  // same cell: empty ray

  // Initialisation exactly as OctoMap: float direction and length, double tMax/tDelta.
  float dir[3] = {e[0] - o[0], e[1] - o[1], e[2] - o[2]};
  const float length = static_cast<float>(octoNorm(dir[0], dir[1], dir[2]));
  for (float& d : dir) d /= length;
  int step[3];
  for (int a = 0; a < 3; ++a) {
    step[a] = dir[a] > 0.0f ? 1 : (dir[a] < 0.0f ? -1 : 0);
    if (step[a] != 0) {
      double border = (static_cast<double>(cur[a]) + 0.5) * res;  // keyToCoord
      border += static_cast<float>(step[a] * res * 0.5);
      r.t[a] = (border - static_cast<double>(o[a])) / static_cast<double>(dir[a]);
      r.d[a] = res / static_cast<double>(std::fabs(dir[a]));
    } else {
      r.t[a] = std::numeric_limits<double>::max();
      r.d[a] = std::numeric_limits<double>::max();
    }
  }
  r.len = static_cast<double>(length);
  int pc[3], pe[3];
  for (int a = 0; a < 3; ++a) {
    pc[a] = cur[a] - pmin_[a];
    pe[a] = end[a] - pmin_[a];
  }
  if (!insidePadded(pc)) {
    // The camera is outside the filter volume (an arm moving behind its base): the linear-index
    // walks assume a start inside the padded grid, so this ray takes the exact 3D-key walk.
    walkFromOutside(cur, end, step, r.t, r.d, r.len, touched);
    return false;
  }
  r.li = plin(pc);
  r.end_li = insidePadded(pe) ? plin(pe) : -1;
  r.dsel[0] = step[2] * pstride_[2];
  r.dsel[1] = step[0] * pstride_[0];
  r.dsel[2] = step[1] * pstride_[1];
  r.dsel[3] = 0;
  mark(r.li, touched);  // the origin's key is the first free key
  return true;
}

void FastMap::walkFromOutside(const int cur_in[3], const int end[3], const int step[3], double t[3],
                              const double d[3], double len, std::vector<std::uint32_t>& touched) {
  // OcTreeBaseImpl::computeRayKeys's incremental phase on 3D keys, marking only the keys that fall
  // in the padded grid (those outside are not stored; OctoMap would create nodes there that no
  // query of ours reads).
  int cur[3] = {cur_in[0], cur_in[1], cur_in[2]};
  for (;;) {
    int dim;
    if (t[0] < t[1]) dim = t[0] < t[2] ? 0 : 2;
    else dim = t[1] < t[2] ? 1 : 2;
    cur[dim] += step[dim];
    t[dim] += d[dim];
    if (cur[0] == end[0] && cur[1] == end[1] && cur[2] == end[2]) return;
    if (std::min(std::min(t[0], t[1]), t[2]) > len) return;
    const int p[3] = {cur[0] - pmin_[0], cur[1] - pmin_[1], cur[2] - pmin_[2]};
    if (insidePadded(p)) mark(plin(p), touched);
  }
}

// OctoMap's "find minimum tMax" without branches (same comparisons, same tie-breaking): x if
// t0 < t1 && t0 < t2, y if !(t0 < t1) && t1 < t2, else z. As a branch it mispredicts.
void FastMap::walkScalar(RayState& r, std::vector<std::uint32_t>& touched) {
  const std::uint64_t pn = pn_;
  __m128d T0 = _mm_set_sd(r.t[0]), T1 = _mm_set_sd(r.t[1]), T2 = _mm_set_sd(r.t[2]);
  const __m128d D0 = _mm_set_sd(r.d[0]), D1 = _mm_set_sd(r.d[1]), D2 = _mm_set_sd(r.d[2]);
  const __m128d L = _mm_set_sd(r.len);
  const __m128d ones = _mm_castsi128_pd(_mm_set1_epi32(-1));
  std::int64_t li = r.li;
  for (;;) {
    const __m128d lt01 = _mm_cmplt_sd(T0, T1), lt02 = _mm_cmplt_sd(T0, T2), lt12 = _mm_cmplt_sd(T1, T2);
    const __m128d m0 = _mm_and_pd(lt01, lt02);
    const __m128d m1 = _mm_andnot_pd(lt01, lt12);
    const __m128d m2 = _mm_andnot_pd(_mm_or_pd(m0, m1), ones);
    const int bits = (_mm_movemask_pd(m0) & 1) | ((_mm_movemask_pd(m1) & 1) << 1);
    T0 = _mm_add_sd(T0, _mm_and_pd(m0, D0));
    T1 = _mm_add_sd(T1, _mm_and_pd(m1, D1));
    T2 = _mm_add_sd(T2, _mm_and_pd(m2, D2));
    li += r.dsel[bits];
    if (static_cast<std::uint64_t>(li) >= pn) return;
    if (li == r.end_li) return;  // reached the endpoint's key
    // Border distance beyond the ray length: OctoMap's guard against discretisation error.
    if (_mm_comigt_sd(_mm_min_sd(_mm_min_sd(T0, T1), T2), L)) return;
    mark(li, touched);
  }
}

void FastMap::walkRays(const float o[3], const float* ends, std::size_t b, std::size_t e,
                       std::vector<std::uint32_t>& touched) {
  std::size_t next = b;
  auto fetch = [&](RayState& r) {
    while (next < e) {
      if (initRay(o, ends + 3 * next++, r, touched)) return true;
    }
    return false;
  };
  RayState ra, rb;
  if (!fetch(ra)) return;
  if (!fetch(rb)) {
    walkScalar(ra, touched);
    return;
  }
  const std::uint64_t pn = pn_;
  const __m128d ones = _mm_castsi128_pd(_mm_set1_epi32(-1));
  // Lane 0 holds ray a, lane 1 ray b.
  __m128d T0 = _mm_set_pd(rb.t[0], ra.t[0]), T1 = _mm_set_pd(rb.t[1], ra.t[1]), T2 = _mm_set_pd(rb.t[2], ra.t[2]);
  __m128d D0 = _mm_set_pd(rb.d[0], ra.d[0]), D1 = _mm_set_pd(rb.d[1], ra.d[1]), D2 = _mm_set_pd(rb.d[2], ra.d[2]);
  __m128d L = _mm_set_pd(rb.len, ra.len);
  std::int64_t la = ra.li, lb = rb.li;
  for (;;) {
    const __m128d lt01 = _mm_cmplt_pd(T0, T1), lt02 = _mm_cmplt_pd(T0, T2), lt12 = _mm_cmplt_pd(T1, T2);
    const __m128d m0 = _mm_and_pd(lt01, lt02);
    const __m128d m1 = _mm_andnot_pd(lt01, lt12);
    const __m128d m2 = _mm_andnot_pd(_mm_or_pd(m0, m1), ones);
    const int b0 = _mm_movemask_pd(m0), b1 = _mm_movemask_pd(m1);
    T0 = _mm_add_pd(T0, _mm_and_pd(m0, D0));
    T1 = _mm_add_pd(T1, _mm_and_pd(m1, D1));
    T2 = _mm_add_pd(T2, _mm_and_pd(m2, D2));
    la += ra.dsel[(b0 & 1) | ((b1 & 1) << 1)];
    lb += rb.dsel[((b0 >> 1) & 1) | (b1 & 2)];
    const int over = _mm_movemask_pd(_mm_cmpgt_pd(_mm_min_pd(_mm_min_pd(T0, T1), T2), L));
    // Same exit tests as the scalar walk, in the same order; a lane that exits gets the next ray.
    const bool end_a = static_cast<std::uint64_t>(la) >= pn || la == ra.end_li || (over & 1);
    const bool end_b = static_cast<std::uint64_t>(lb) >= pn || lb == rb.end_li || (over & 2);
    if (!(end_a | end_b)) {
      mark(la, touched);
      mark(lb, touched);
      continue;
    }
    if (!end_a) mark(la, touched);
    if (!end_b) mark(lb, touched);
    double t0[2], t1[2], t2[2];
    _mm_storeu_pd(t0, T0);
    _mm_storeu_pd(t1, T1);
    _mm_storeu_pd(t2, T2);
    if (end_a) {
      if (!fetch(ra)) {  // no rays left: finish b alone
        if (!end_b) {
          rb.t[0] = t0[1], rb.t[1] = t1[1], rb.t[2] = t2[1], rb.li = lb;
          walkScalar(rb, touched);
        }
        return;
      }
      t0[0] = ra.t[0], t1[0] = ra.t[1], t2[0] = ra.t[2];
      la = ra.li;
    }
    if (end_b) {
      if (!fetch(rb)) {
        ra.t[0] = t0[0], ra.t[1] = t1[0], ra.t[2] = t2[0], ra.li = la;
        walkScalar(ra, touched);
        return;
      }
      t0[1] = rb.t[0], t1[1] = rb.t[1], t2[1] = rb.t[2];
      lb = rb.li;
    }
    T0 = _mm_loadu_pd(t0);
    T1 = _mm_loadu_pd(t1);
    T2 = _mm_loadu_pd(t2);
    D0 = _mm_set_pd(rb.d[0], ra.d[0]);
    D1 = _mm_set_pd(rb.d[1], ra.d[1]);
    D2 = _mm_set_pd(rb.d[2], ra.d[2]);
    L = _mm_set_pd(rb.len, ra.len);
  }
}

__attribute__((target("avx2"))) void FastMap::walkRaysAvx2(const float o[3], const float* ends, std::size_t b,
                                                             std::size_t e, std::vector<std::uint32_t>& touched) {
  std::size_t next = b;
  // Lane state in memory for refills; the loop keeps it in registers.
  alignas(32) double t0[4], t1[4], t2[4], d0[4], d1[4], d2[4], len[4];
  alignas(32) std::int64_t li[4], end_li[4], sx[4], sy[4], sz[4];
  auto load = [&](int k, const RayState& r) {
    t0[k] = r.t[0], t1[k] = r.t[1], t2[k] = r.t[2];
    d0[k] = r.d[0], d1[k] = r.d[1], d2[k] = r.d[2];
    len[k] = r.len;
    li[k] = r.li, end_li[k] = r.end_li;
    sx[k] = r.dsel[1], sy[k] = r.dsel[2], sz[k] = r.dsel[0];
  };
  int alive = 0;
  RayState r;
  auto fetch = [&](int k) {
    while (next < e) {
      if (initRay(o, ends + 3 * next++, r, touched)) {
        load(k, r);
        alive |= 1 << k;
        return;
      }
    }
    alive &= ~(1 << k);
    // A dead lane keeps harmless finite values and is never marked.
    t0[k] = t1[k] = t2[k] = 0.0;
    d0[k] = d1[k] = d2[k] = 1.0;
    len[k] = 0.0;
    li[k] = 0, end_li[k] = -1, sx[k] = sy[k] = sz[k] = 0;
  };
  for (int k = 0; k < 4; ++k) fetch(k);
  if (!alive) return;
  const __m256d ones = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  const __m256i pn_minus_1 = _mm256_set1_epi64x(static_cast<std::int64_t>(pn_) - 1), zero = _mm256_setzero_si256();
  for (;;) {
    __m256d T0 = _mm256_load_pd(t0), T1 = _mm256_load_pd(t1), T2 = _mm256_load_pd(t2);
    const __m256d D0 = _mm256_load_pd(d0), D1 = _mm256_load_pd(d1), D2 = _mm256_load_pd(d2);
    const __m256d L = _mm256_load_pd(len);
    __m256i LI = _mm256_load_si256(reinterpret_cast<const __m256i*>(li));
    const __m256i END = _mm256_load_si256(reinterpret_cast<const __m256i*>(end_li));
    const __m256i SX = _mm256_load_si256(reinterpret_cast<const __m256i*>(sx));
    const __m256i SY = _mm256_load_si256(reinterpret_cast<const __m256i*>(sy));
    const __m256i SZ = _mm256_load_si256(reinterpret_cast<const __m256i*>(sz));
    int exits;
    for (;;) {
      const __m256d lt01 = _mm256_cmp_pd(T0, T1, _CMP_LT_OQ), lt02 = _mm256_cmp_pd(T0, T2, _CMP_LT_OQ),
                    lt12 = _mm256_cmp_pd(T1, T2, _CMP_LT_OQ);
      const __m256d m0 = _mm256_and_pd(lt01, lt02);
      const __m256d m1 = _mm256_andnot_pd(lt01, lt12);
      const __m256d m2 = _mm256_andnot_pd(_mm256_or_pd(m0, m1), ones);
      T0 = _mm256_add_pd(T0, _mm256_and_pd(m0, D0));
      T1 = _mm256_add_pd(T1, _mm256_and_pd(m1, D1));
      T2 = _mm256_add_pd(T2, _mm256_and_pd(m2, D2));
      const __m256i dl = _mm256_or_si256(
          _mm256_or_si256(_mm256_and_si256(_mm256_castpd_si256(m0), SX), _mm256_and_si256(_mm256_castpd_si256(m1), SY)),
          _mm256_and_si256(_mm256_castpd_si256(m2), SZ));
      LI = _mm256_add_epi64(LI, dl);
      const __m256d over = _mm256_cmp_pd(_mm256_min_pd(_mm256_min_pd(T0, T1), T2), L, _CMP_GT_OQ);
      const __m256i stop = _mm256_or_si256(
          _mm256_or_si256(_mm256_cmpeq_epi64(LI, END), _mm256_castpd_si256(over)),
          _mm256_or_si256(_mm256_cmpgt_epi64(LI, pn_minus_1), _mm256_cmpgt_epi64(zero, LI)));
      exits = _mm256_movemask_pd(_mm256_castsi256_pd(stop)) & alive;
      _mm256_store_si256(reinterpret_cast<__m256i*>(li), LI);
      const int markable = alive & ~exits;
      for (int k = 0; k < 4; ++k)
        if (markable & (1 << k)) mark(li[k], touched);
      if (exits) break;
    }
    _mm256_store_pd(t0, T0);
    _mm256_store_pd(t1, T1);
    _mm256_store_pd(t2, T2);
    for (int k = 0; k < 4; ++k)
      if (exits & (1 << k)) fetch(k);
    if (!alive) return;
  }
}

IntegrationStats FastMap::integrate(const PointCloud& cloud) {
  if (cloud.empty()) return IntegrationStats{};
  prepareScan(cloud, config_, filter_volume_, scan_);
  PreparedScan& scan = scan_;
  const std::size_t np = scan.size();
  if (np == 0) return scan.stats;
  const float* o = scan.origin;
  const double maxr = config_.max_range_m ? *config_.max_range_m : -1.0;

  // (1) endpoints, serially: cheap, and it must finish before any ray runs.
  // Scratch buffers are members: their capacity survives between scans (page faults on fresh
  // memory cost more than the work on this VM).
  std::vector<std::uint32_t>& occupied = occupied_;
  occupied.clear();
  std::vector<std::uint8_t>& is_full = is_full_;
  is_full.assign(np, 1);  // 0: ray truncated at max range (no endpoint)
  for (std::size_t i = 0; i < np; ++i) {
    const float* p = &scan.xyz[3 * i];
    if (maxr >= 0.0 && octoNorm(p[0] - o[0], p[1] - o[1], p[2] - o[2]) > maxr) {
      is_full[i] = 0;
      continue;
    }
    int c[3] = {keyOf(p[0]) - pmin_.x(), keyOf(p[1]) - pmin_.y(), keyOf(p[2]) - pmin_.z()};
    if (!insidePadded(c)) continue;
    const std::int64_t li = plin(c);
    if (marks_[li].load(std::memory_order_relaxed) != kMarkOccupied) {
      marks_[li].store(kMarkOccupied, std::memory_order_relaxed);
      occupied.push_back(static_cast<std::uint32_t>(li));
    }
  }

  // (2) rays in chunks; each chunk records the voxels it marked first. Rays beyond max range
  // get computeUpdate's max-range branch: a free ray of length maxrange, no endpoint.
  if (maxr >= 0.0) {
    const float mr = static_cast<float>(maxr);
    for (std::size_t i = 0; i < np; ++i) {
      if (is_full[i]) continue;
      float* p = &scan.xyz[3 * i];
      float d[3] = {p[0] - o[0], p[1] - o[1], p[2] - o[2]};
      const double l = octoNorm(d[0], d[1], d[2]);
      if (l > 0)
        for (float& x : d) x /= static_cast<float>(l);
      for (int a = 0; a < 3; ++a) p[a] = o[a] + d[a] * mr;
    }
  }
  const std::size_t chunks = (np + kRaysPerChunk - 1) / kRaysPerChunk;
  chunk_touched_.resize(chunks);
  parallelFor(chunks, config_.threads, [&](std::size_t c) {
    std::vector<std::uint32_t>& touched = chunk_touched_[c];
    touched.clear();
    const std::size_t b = c * kRaysPerChunk, e = std::min(np, (c + 1) * kRaysPerChunk);
    if (use_avx2_) walkRaysAvx2(o, scan.xyz.data(), b, e, touched);
    else walkRays(o, scan.xyz.data(), b, e, touched);
  });

  // (3) one update per marked voxel; a duplicate entry finds its mark already cleared. Entries in
  // the padding (outside the filter grid) only clear their mark.
  const VoxelIndex eoff = exploration_grid_.min_index - pmin_, foff = filter_grid_.min_index - pmin_;
  const VoxelIndex edims = exploration_grid_.dims;
  const std::int64_t px = pstride_[1], pxy = pstride_[2];
  auto apply = [&](std::uint32_t li) {
    const std::uint8_t m = marks_[li].load(std::memory_order_relaxed);
    if (m == 0) return;
    marks_[li].store(0, std::memory_order_relaxed);
    // Padded coordinates without integer division (quotients corrected by at most one).
    std::int64_t z = static_cast<std::int64_t>(double(li) * inv_pxy_), r = std::int64_t(li) - z * pxy;
    if (r < 0) --z, r += pxy;
    else if (r >= pxy) ++z, r -= pxy;
    std::int64_t y = static_cast<std::int64_t>(double(r) * inv_px_), x = r - y * px;
    if (x < 0) --y, x += px;
    else if (x >= px) ++y, x -= px;
    const std::int64_t fx = x - foff.x(), fy = y - foff.y(), fz = z - foff.z();
    if (fx < 0 || fy < 0 || fz < 0 || fx >= dims_.x() || fy >= dims_.y() || fz >= dims_.z()) return;
    const std::size_t fi = static_cast<std::size_t>(fx + std::int64_t(dims_.x()) * (fy + std::int64_t(dims_.y()) * fz));
    float v = log_odds_[fi];
    if (std::isnan(v)) v = 0.0f;  // a new OctoMap node starts at log-odds 0
    v = lo_.update(v, m == kMarkOccupied ? lo_.hit : lo_.miss);
    log_odds_[fi] = v;
    const VoxelState s = lo_.classify(v);
    states_[fi] = s;
    const std::int64_t ex = x - eoff.x(), ey = y - eoff.y(), ez = z - eoff.z();
    if (ex >= 0 && ey >= 0 && ez >= 0 && ex < edims.x() && ey < edims.y() && ez < edims.z())
      expl_states_[static_cast<std::size_t>(ex + std::int64_t(edims.x()) * (ey + std::int64_t(edims.y()) * ez))] = s;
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
