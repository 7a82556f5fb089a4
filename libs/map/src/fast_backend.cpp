// The default backend: a float log-odds grid over the point-cloud filter volume (flat arrays, or
// sparse blocks beyond map.dense_budget_mb: VoxelStore) that reproduces
// octomap::OcTree::insertPointCloud voxel for voxel, with map.discretize as its `discretize`.
//
// With discretize on, the scan first becomes computeDiscreteUpdate's: one point per distinct
// endpoint key, at the key's centre, in first-occurrence order; the rest is the same.
// Free-only rays (far points under far_points: carve, no-return ends) are discretized among
// themselves the same way, cut by the shared cutFreeRays, and walked with the points' rays: they
// mark no endpoint, so step (2) frees their voxels only where no endpoint of the scan lies.
//
// Per scan: (1) mark every endpoint voxel "occupied this scan"; (2) walk every ray with
// OcTreeBaseImpl::computeRayKeys's 3D DDA (ray::walkBatch of nbv/map/ray_walker.hpp, started by
// ray::startOctoMap) and mark unmarked voxels "free this scan" (idempotent
// byte writes, so rays run on several threads without locks); (3) apply one update per marked voxel
// and clear its mark. That is computeUpdate's set semantics (free keys deduplicated, endpoints
// removed from the free set) without hash sets.
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <set>

#include "internal.hpp"
#include "nbv/core/error.hpp"
#include "nbv/core/parallel.hpp"
#include "nbv/map/ray_walker.hpp"

namespace nbv::map::detail {
namespace {

constexpr std::uint8_t kMarkFree = 1, kMarkOccupied = 2, kMarkEndpoint = 3;
constexpr std::size_t kRaysPerChunk = 2048;

/// AVX2 lanes unless the CPU lacks them or NBV_MAP_NO_AVX2 is set (tests run both paths).
bool cpuHasAvx2() {
  const char* off = std::getenv("NBV_MAP_NO_AVX2");
  if (off && *off && *off != '0') return false;
  return __builtin_cpu_supports("avx2");
}

/// Log-odds and states of the filter grid, addressed by local coordinates (0 .. dims-1). Dense:
/// two flat arrays over the whole grid. Sparse: blocks of kBlock^3 voxels, allocated on the first
/// write, found through a flat directory with one entry per block of the grid (4 bytes per
/// kBlock^3 voxels), so that memory grows with the part of the filter volume that was seen while
/// a lookup stays two array reads (no hashing: the grid's bounds are known up front).
class VoxelStore {
 public:
  static constexpr int kShift = 3, kBlock = 1 << kShift, kMask = kBlock - 1;
  static constexpr std::size_t kBlockVoxels = std::size_t(kBlock) * kBlock * kBlock;

  VoxelStore(const VoxelIndex& dims, bool sparse) : dims_(dims), sparse_(sparse) {
    for (int a = 0; a < 3; ++a) tdims_[a] = (dims[a] + kMask) >> kShift;
    const std::size_t n = std::size_t(dims.x()) * std::size_t(dims.y()) * std::size_t(dims.z());
    if (!sparse_) {
      log_odds_.assign(n, std::numeric_limits<float>::quiet_NaN());
      states_.assign(n, VoxelState::Unknown);
      return;
    }
    for (int a = 0; a < 3; ++a) bdims_[a] = (dims[a] + kMask) >> kShift;
    dir_.assign(std::size_t(bdims_[0]) * std::size_t(bdims_[1]) * std::size_t(bdims_[2]), -1);
  }

  bool sparse() const { return sparse_; }
  /// The dense state array, nullptr when sparse.
  const VoxelState* denseStates() const { return sparse_ ? nullptr : states_.data(); }

  VoxelState state(std::int64_t x, std::int64_t y, std::int64_t z) const {
    if (!sparse_) return states_[dense(x, y, z)];
    const Block* b = find(x, y, z);
    return b ? b->state[offset(x, y, z)] : VoxelState::Unknown;
  }
  /// NaN when unknown (OctoMap: no node).
  float logOdds(std::int64_t x, std::int64_t y, std::int64_t z) const {
    if (!sparse_) return log_odds_[dense(x, y, z)];
    const Block* b = find(x, y, z);
    return b ? b->log_odds[offset(x, y, z)] : std::numeric_limits<float>::quiet_NaN();
  }
  void set(std::int64_t x, std::int64_t y, std::int64_t z, float log_odds, VoxelState s) {
    if (!sparse_) {
      const std::size_t i = dense(x, y, z);
      log_odds_[i] = log_odds;
      states_[i] = s;
      return;
    }
    Block& b = obtain(x, y, z);
    const std::size_t o = offset(x, y, z);
    b.log_odds[o] = log_odds;
    b.state[o] = s;
  }

  /// Makes a voxel unknown; allocates nothing.
  void unset(std::int64_t x, std::int64_t y, std::int64_t z) {
    if (!sparse_) {
      const std::size_t i = dense(x, y, z);
      log_odds_[i] = std::numeric_limits<float>::quiet_NaN();
      states_[i] = VoxelState::Unknown;
      return;
    }
    if (dir_[blockOf(x, y, z)] < 0) return;
    Block& b = obtain(x, y, z);
    const std::size_t o = offset(x, y, z);
    b.log_odds[o] = std::numeric_limits<float>::quiet_NaN();
    b.state[o] = VoxelState::Unknown;
  }

  /// Block (tile) index of local coordinates: the same 8^3 cut as OccupancyMap's tiles.
  std::size_t tileOf(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return static_cast<std::size_t>((x >> kShift) + std::int64_t(tdims_[0]) * ((y >> kShift) + std::int64_t(tdims_[1]) * (z >> kShift)));
  }
  /// The log-odds of tile t (kBlockVoxels, NaN unknown): a block's own array when sparse (nullptr
  /// if never written), else gathered into `scratch` (nullptr if all unknown, unless `all_unknown`).
  const float* tile(std::size_t t, float* scratch, bool all_unknown) const {
    if (sparse_) return dir_[t] < 0 ? nullptr : blockAt(static_cast<std::size_t>(dir_[t])).log_odds;
    const int tx = int(t % std::size_t(tdims_[0])), ty = int(t / std::size_t(tdims_[0]) % std::size_t(tdims_[1])),
              tz = int(t / (std::size_t(tdims_[0]) * std::size_t(tdims_[1])));
    bool any = false;
    for (std::size_t o = 0; o < kBlockVoxels; ++o) {
      const int x = (tx << kShift) + int(o & kMask), y = (ty << kShift) + int((o >> kShift) & kMask),
                z = (tz << kShift) + int(o >> (2 * kShift));
      scratch[o] = x < dims_.x() && y < dims_.y() && z < dims_.z() ? log_odds_[dense(x, y, z)]
                                                                   : std::numeric_limits<float>::quiet_NaN();
      any |= !std::isnan(scratch[o]);
    }
    return any || all_unknown ? scratch : nullptr;
  }
  std::size_t tileCount() const { return std::size_t(tdims_[0]) * std::size_t(tdims_[1]) * std::size_t(tdims_[2]); }

  /// Calls f(x, y, z, log_odds) for every known voxel, in an order fixed by the grid.
  template <typename F>
  void forEachKnown(F&& f) const {
    if (!sparse_) {
      std::size_t i = 0;
      for (int z = 0; z < dims_.z(); ++z)
        for (int y = 0; y < dims_.y(); ++y)
          for (int x = 0; x < dims_.x(); ++x, ++i)
            if (!std::isnan(log_odds_[i])) f(x, y, z, log_odds_[i]);
      return;
    }
    std::size_t bi = 0;
    for (int bz = 0; bz < bdims_[2]; ++bz)
      for (int by = 0; by < bdims_[1]; ++by)
        for (int bx = 0; bx < bdims_[0]; ++bx, ++bi) {
          if (dir_[bi] < 0) continue;
          const Block& b = blockAt(static_cast<std::size_t>(dir_[bi]));
          for (std::size_t o = 0; o < kBlockVoxels; ++o) {
            if (std::isnan(b.log_odds[o])) continue;
            const int x = (bx << kShift) + int(o & kMask), y = (by << kShift) + int((o >> kShift) & kMask),
                      z = (bz << kShift) + int(o >> (2 * kShift));
            f(x, y, z, b.log_odds[o]);
          }
        }
  }

  /// All voxels unknown again; allocated blocks are kept (and reused) for the next scans.
  void clear() {
    std::fill(log_odds_.begin(), log_odds_.end(), std::numeric_limits<float>::quiet_NaN());
    std::fill(states_.begin(), states_.end(), VoxelState::Unknown);
    for (std::size_t b = 0; b < n_blocks_; ++b) blockAt(b).reset();
  }

 private:
  struct Block {
    float log_odds[kBlockVoxels];
    VoxelState state[kBlockVoxels];
    Block() { reset(); }
    void reset() {
      std::fill(std::begin(log_odds), std::end(log_odds), std::numeric_limits<float>::quiet_NaN());
      std::fill(std::begin(state), std::end(state), VoxelState::Unknown);
    }
  };

  std::size_t dense(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return static_cast<std::size_t>(x + std::int64_t(dims_.x()) * (y + std::int64_t(dims_.y()) * z));
  }
  std::size_t blockOf(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return static_cast<std::size_t>((x >> kShift) + std::int64_t(bdims_[0]) * ((y >> kShift) + std::int64_t(bdims_[1]) * (z >> kShift)));
  }
  static std::size_t offset(std::int64_t x, std::int64_t y, std::int64_t z) {
    return static_cast<std::size_t>((x & kMask) | ((y & kMask) << kShift) | ((z & kMask) << (2 * kShift)));
  }
  const Block* find(std::int64_t x, std::int64_t y, std::int64_t z) const {
    const std::int32_t b = dir_[blockOf(x, y, z)];
    return b < 0 ? nullptr : &blockAt(static_cast<std::size_t>(b));
  }
  Block& obtain(std::int64_t x, std::int64_t y, std::int64_t z) {
    std::int32_t& b = dir_[blockOf(x, y, z)];
    if (b < 0) {
      if (n_blocks_ % kSlab == 0) slabs_.emplace_back(new Block[kSlab]);
      b = static_cast<std::int32_t>(n_blocks_++);
    }
    return blockAt(static_cast<std::size_t>(b));
  }
  Block& blockAt(std::size_t b) { return slabs_[b / kSlab][b % kSlab]; }
  const Block& blockAt(std::size_t b) const { return slabs_[b / kSlab][b % kSlab]; }

  VoxelIndex dims_;
  bool sparse_;
  std::vector<float> log_odds_;  // dense only
  std::vector<VoxelState> states_;
  int bdims_[3] = {0, 0, 0};     // sparse only
  int tdims_[3] = {0, 0, 0};     // blocks per axis, dense or sparse (the tiles)
  std::vector<std::int32_t> dir_;
  // Blocks are allocated kSlab at a time (160 KiB, above glibc's mmap threshold), so they do not
  // fragment the heap between the evaluations' large short-lived vectors.
  static constexpr std::size_t kSlab = 64;
  std::vector<std::unique_ptr<Block[]>> slabs_;
  std::size_t n_blocks_ = 0;
};

/// True when the dense log-odds and states of `g` would exceed the budget.
bool exceedsBudget(const VoxelGrid& g, double budget_mb) {
  return double(g.count()) * double(sizeof(float) + sizeof(VoxelState)) > budget_mb * 1024.0 * 1024.0;
}

class FastMap final : public MapBackend {
 public:
  FastMap(const MapConfig& config, const Aabb& volume)
      : MapBackend(config, volume),
        lo_(config_),
        n_(filter_grid_.count()),
        store_(filter_grid_.dims, exceedsBudget(filter_grid_, config_.dense_budget_mb)),
        expl_states_(exploration_grid_.count(), VoxelState::Unknown),
        tile_stamps_(store_.tileCount(), 0) {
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
    const VoxelIndex r = idx - filter_grid_.min_index;
    return store_.state(r.x(), r.y(), r.z());
  }
  std::optional<float> logOdds(const VoxelIndex& idx) const override {
    if (!filter_grid_.contains(idx)) return std::nullopt;
    const VoxelIndex r = idx - filter_grid_.min_index;
    const float v = store_.logOdds(r.x(), r.y(), r.z());
    if (std::isnan(v)) return std::nullopt;
    return v;
  }
  const std::vector<VoxelState>& explorationStates() const override { return expl_states_; }
  const VoxelState* denseFilterStates() const override { return store_.denseStates(); }

  void save(const std::string& path) const override {
    isBinaryOctreePath(path);
    writeVoxelsAsOctree(
        [this](const std::function<void(const VoxelIndex&, float)>& f) {
          store_.forEachKnown([&](int x, int y, int z, float v) { f(filter_grid_.min_index + VoxelIndex(x, y, z), v); });
        },
        config_, path);
  }
  std::string backendName() const override { return "fast"; }

  std::uint64_t changeCount() const override { return changes_; }
  bool tracksChanges() const override { return true; }
  void tiles(std::uint64_t since, const std::function<void(std::uint32_t, const float*)>& f) const override {
    float scratch[VoxelStore::kBlockVoxels];
    for (std::size_t t = 0; t < tile_stamps_.size(); ++t)
      if (tile_stamps_[t] > since)
        // A snapshot (since 0) leaves out what is all unknown; a change set keeps it (clear()).
        if (const float* lo = store_.tile(t, scratch, since > 0)) f(static_cast<std::uint32_t>(t), lo);
  }

  void clear() override {
    ++changes_;
    std::fill(tile_stamps_.begin(), tile_stamps_.end(), changes_);
    store_.clear();
    std::fill(expl_states_.begin(), expl_states_.end(), VoxelState::Unknown);
  }

  void loadVoxel(const VoxelIndex& idx, float value) override {
    if (!filter_grid_.contains(idx)) return;
    const VoxelIndex r = idx - filter_grid_.min_index;
    store_.set(r.x(), r.y(), r.z(), value, lo_.classify(value));
    tile_stamps_[store_.tileOf(r.x(), r.y(), r.z())] = changes_ + 1;
  }
  void unloadVoxel(const VoxelIndex& idx) override {
    if (!filter_grid_.contains(idx)) return;
    const VoxelIndex r = idx - filter_grid_.min_index;
    store_.unset(r.x(), r.y(), r.z());
    tile_stamps_[store_.tileOf(r.x(), r.y(), r.z())] = changes_ + 1;
  }
  void finishLoad() override {
    ++changes_;
    const VoxelGrid& g = exploration_grid_;
    for (std::size_t i = 0; i < g.count(); ++i) expl_states_[i] = state(g.fromLinear(i));
  }

 private:
  // Marks live on the filter grid padded by kPad voxels per side. Every point lies in the filter
  // volume (an origin outside it is walked on 3D keys, see startRay), so their voxels are inside the filter
  // grid or one layer beyond it, and
  // OctoMap's walk between them strays at most one voxel from the segment: the padded box holds
  // every key it produces without a per-step bounds test. (The walk still checks its linear
  // index against the padded array, so memory stays safe whatever the input.)
  static constexpr int kPad = 2;

  /// OctoMap key component (coordToKey: floor(resolution_factor * coord)) as a voxel index.
  int keyOf(float coord) const { return ray::keyOf(coord, inv_res_); }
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

  /// computeRayKeys's initialisation from `o` to `e` (float points) into `r`; marks the origin's
  /// key (the first free key). A ray whose origin lies outside the padded grid is walked here on
  /// 3D keys. False when the ray has no (further) keys for the batch walk.
  bool startRay(const float o[3], const float e[3], ray::LinearRay& r, std::vector<std::uint32_t>& touched);
  /// The rays end[b..e) from o (or their max-range ends), marking every key they return:
  /// ray::walkBatch with `lanes` lanes (4 in the AVX2 build of walkRaysAvx2, 2 with SSE2).
  template <int lanes>
  void walkRays(const float o[3], const float* ends, std::size_t b, std::size_t e,
                std::vector<std::uint32_t>& touched);
  /// walkRays<4> compiled for AVX2; used when the CPU has it (checked at run time; the build
  /// targets baseline x86-64).
  void walkRaysAvx2(const float o[3], const float* ends, std::size_t b, std::size_t e,
                    std::vector<std::uint32_t>& touched);

  /// computeDiscreteUpdate's point cloud, in place: the first point of each endpoint key, moved
  /// to keyToCoord of that key (double, then float as point3d stores it).
  void discretize(PreparedScan& scan);
  /// The same rule on the free-only rays, among themselves: the first end of each key, moved to
  /// that key's centre. Their keys lie mostly far outside the padded grid, so they are
  /// deduplicated in an open-addressing table of exact keys instead of the marks.
  void discretizeFree(PreparedScan& scan);

  LogOddsParams lo_;
  std::size_t n_;
  VoxelStore store_;
  std::unique_ptr<std::atomic<std::uint8_t>[]> marks_;
  std::vector<VoxelState> expl_states_;
  // changeCount() when each tile last changed: what a checkpoint since an earlier count writes.
  std::vector<std::uint64_t> tile_stamps_;
  std::uint64_t changes_ = 0;
  VoxelIndex dims_, pmin_, pdims_;
  std::int64_t pstride_[3];
  std::size_t pn_ = 0;
  double inv_res_ = 25.0, inv_px_ = 1.0, inv_pxy_ = 1.0;
  std::vector<std::vector<std::uint32_t>> chunk_touched_;
  std::vector<std::uint32_t> occupied_;
  std::vector<std::uint8_t> is_full_;
  std::vector<std::uint32_t> endpoint_marks_;
  std::vector<std::array<int, 3>> free_keys_;  // discretizeFree's table (reused between scans)
  std::vector<std::uint8_t> free_keys_used_;
  PreparedScan scan_;
  bool use_avx2_ = cpuHasAvx2();
};

bool FastMap::startRay(const float o[3], const float e[3], ray::LinearRay& r, std::vector<std::uint32_t>& touched) {
  ray::OctoMapRay om;
  if (!ray::startOctoMap(o, e, config_.resolution_m, inv_res_, om)) return false;  // same cell: empty ray
  int pc[3], pe[3];
  for (int a = 0; a < 3; ++a) {
    pc[a] = om.key[a] - pmin_[a];
    pe[a] = om.end[a] - pmin_[a];
  }
  if (!insidePadded(pc)) {
    // The camera is outside the filter volume (an arm moving behind its base): the linear index
    // assumes a start inside the padded grid, so this ray walks on 3D keys, marking only the keys
    // that fall in the padded grid (OctoMap would create nodes outside that no query of ours reads).
    ray::KeyCursor c(VoxelIndex(om.key[0], om.key[1], om.key[2]), om.ray);
    ray::walk<ray::Bound::Exit>(om.ray, om.length, c, [&](const ray::KeyCursor& k) {
      if (k.key[0] == om.end[0] && k.key[1] == om.end[1] && k.key[2] == om.end[2]) return false;
      const int p[3] = {k.key[0] - pmin_[0], k.key[1] - pmin_[1], k.key[2] - pmin_[2]};
      if (insidePadded(p)) mark(plin(p), touched);
      return true;
    });
    return false;
  }
  r.ray = om.ray;
  r.length = om.length;
  r.cursor = ray::LinearCursor(plin(pc), om.ray, pstride_[1], pstride_[2]);
  r.end_li = insidePadded(pe) ? plin(pe) : -1;
  mark(r.cursor.li, touched);  // the origin's key is the first free key
  return true;
}

template <int lanes>
inline __attribute__((always_inline)) void FastMap::walkRays(const float o[3], const float* ends, std::size_t b,
                                                             std::size_t e, std::vector<std::uint32_t>& touched) {
  std::size_t next = b;
  ray::walkBatch<lanes>(
      [&](ray::LinearRay& r) {
        while (next < e)
          if (startRay(o, ends + 3 * next++, r, touched)) return true;
        return false;
      },
      static_cast<std::int64_t>(pn_), [&](std::int64_t li) { mark(li, touched); });
}

__attribute__((target("avx2"))) void FastMap::walkRaysAvx2(const float o[3], const float* ends, std::size_t b,
                                                             std::size_t e, std::vector<std::uint32_t>& touched) {
  walkRays<4>(o, ends, b, e, touched);
}

void FastMap::discretize(PreparedScan& scan) {
  const std::size_t np = scan.size();
  float* xyz = scan.xyz.data();
  const double res = config_.resolution_m;
  std::vector<std::uint32_t>& marked = endpoint_marks_;
  marked.clear();
  // Keys outside the padded grid cannot be marked there; the filter keeps every point inside the
  // filter volume, so this set stays empty unless rounding puts a point on the far face.
  std::set<std::array<int, 3>> outside;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < np; ++i) {
    const float* p = xyz + 3 * i;
    const std::array<int, 3> k = {keyOf(p[0]), keyOf(p[1]), keyOf(p[2])};
    const int c[3] = {k[0] - pmin_.x(), k[1] - pmin_.y(), k[2] - pmin_.z()};
    if (insidePadded(c)) {
      const std::int64_t li = plin(c);
      if (marks_[li].load(std::memory_order_relaxed) == kMarkEndpoint) continue;
      marks_[li].store(kMarkEndpoint, std::memory_order_relaxed);
      marked.push_back(static_cast<std::uint32_t>(li));
    } else {
      if (!outside.insert(k).second) continue;
    }
    for (int a = 0; a < 3; ++a) xyz[3 * kept + a] = static_cast<float>((static_cast<double>(k[a]) + 0.5) * res);
    ++kept;
  }
  for (std::uint32_t li : marked) marks_[li].store(0, std::memory_order_relaxed);
  scan.xyz.resize(3 * kept);
}

void FastMap::discretizeFree(PreparedScan& scan) {
  const std::size_t nf = scan.freeSize();
  if (nf == 0) return;
  std::size_t cap = 16;
  while (cap < 2 * nf) cap <<= 1;
  free_keys_.resize(cap);
  free_keys_used_.assign(cap, 0);
  const std::size_t mask = cap - 1;
  const double res = config_.resolution_m;
  float* xyz = scan.free_xyz.data();
  std::size_t kept = 0;
  // Neighbouring pixels mostly share a key: the previous key is tested before the table.
  std::array<int, 3> last = {0, 0, 0};
  bool have_last = false;
  for (std::size_t i = 0; i < nf; ++i) {
    const float* p = xyz + 3 * i;
    const std::array<int, 3> k = {keyOf(p[0]), keyOf(p[1]), keyOf(p[2])};
    if (have_last && k == last) continue;
    last = k;
    have_last = true;
    std::uint64_t h = std::uint64_t(std::uint32_t(k[0])) * 0x9E3779B97F4A7C15ull ^
                      std::uint64_t(std::uint32_t(k[1])) * 0xC2B2AE3D27D4EB4Full ^
                      std::uint64_t(std::uint32_t(k[2])) * 0x165667B19E3779F9ull;
    std::size_t slot = static_cast<std::size_t>(h ^ (h >> 29)) & mask;
    bool seen = false;
    while (free_keys_used_[slot]) {
      if (free_keys_[slot] == k) {
        seen = true;
        break;
      }
      slot = (slot + 1) & mask;
    }
    if (seen) continue;
    free_keys_used_[slot] = 1;
    free_keys_[slot] = k;
    for (int a = 0; a < 3; ++a) xyz[3 * kept + a] = static_cast<float>((static_cast<double>(k[a]) + 0.5) * res);
    ++kept;
  }
  scan.free_xyz.resize(3 * kept);
}

IntegrationStats FastMap::integrate(const PointCloud& cloud) {
  if (!cloud.hasRays()) return IntegrationStats{};
  prepareScan(cloud, config_, filter_volume_, scan_);
  PreparedScan& scan = scan_;
  if (config_.discretize) {
    discretize(scan);
    discretizeFree(scan);
  }
  // The free-only rays' ends lie on the filter volume's boundary or inside it once cut, so the
  // padded-grid invariant of the walk holds for them too.
  cutFreeRays(scan, config_, freeRayBox(filter_grid_));
  const std::size_t np = scan.size(), nf = scan.freeSize();
  if (np + nf == 0) return scan.stats;
  ++changes_;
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
  // The free-only rays follow the points in one array: the walk treats every end alike, and
  // their voxels are marked free only where step (1) left no endpoint mark.
  scan.xyz.insert(scan.xyz.end(), scan.free_xyz.begin(), scan.free_xyz.end());
  const std::size_t nr = np + nf;
  const std::size_t chunks = (nr + kRaysPerChunk - 1) / kRaysPerChunk;
  chunk_touched_.resize(chunks);
  parallelFor(chunks, config_.threads, [&](std::size_t c) {
    std::vector<std::uint32_t>& touched = chunk_touched_[c];
    touched.clear();
    const std::size_t b = c * kRaysPerChunk, e = std::min(nr, (c + 1) * kRaysPerChunk);
    if (use_avx2_) walkRaysAvx2(o, scan.xyz.data(), b, e, touched);
    else walkRays<2>(o, scan.xyz.data(), b, e, touched);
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
    float v = store_.logOdds(fx, fy, fz);
    if (std::isnan(v)) v = 0.0f;  // a new OctoMap node starts at log-odds 0
    v = lo_.update(v, m == kMarkOccupied ? lo_.hit : lo_.miss);
    const VoxelState s = lo_.classify(v);
    store_.set(fx, fy, fz, v, s);
    tile_stamps_[store_.tileOf(fx, fy, fz)] = changes_;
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
