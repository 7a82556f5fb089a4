#pragma once
// The project's one voxel ray walker: the 3D DDA of Amanatides & Woo (1987) on the world-aligned
// grid of voxel_grid.hpp, with OctoMap's step rule (OcTreeBaseImpl::computeRayKeys: x if
// t0 < t1 && t0 < t2, y if !(t0 < t1) && t1 < t2, else z). Map integration and view evaluation
// both walk with it; they differ only in policies:
//  - how a ray starts: startOctoMap (computeRayKeys's float initialisation, so the map reproduces
//    insertPointCloud key for key) or startAt (double, from a point on a unit-direction ray);
//  - where the walk ends: Bound::Exit (stop before a voxel whose exit lies beyond the bound,
//    OctoMap's guard) or Bound::Entry (stop before a voxel whose entry lies beyond it, a segment);
//  - what the walk carries along: a cursor (linear index, 3D key, ...) advanced by the step's
//    axis selector;
//  - what to do per voxel and when to stop early: the visitor, inlined, returning false to stop.
// walk() is the scalar form (SSE2 scalar lanes, branchless axis choice). walkBatch() is the SIMD
// form for many independent rays on one linear index: N lanes in GCC vector types, compiled for
// the caller's target, so a function marked target("avx2") gets 4-lane AVX2 code and any other
// 2-lane SSE2 code from the same source.
// Header-only so the loops inline; no OctoMap type appears here.

#include <emmintrin.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>

#include "nbv/core/types.hpp"
#include "nbv/map/voxel_grid.hpp"

namespace nbv::map::ray {

/// Axis selector of one step, as the walk computes it without branches: 1 = x, 2 = y, 0 = z (3
/// never occurs). Cursors index small tables with it.
constexpr int kAxisOfSelector[4] = {2, 0, 1, 2};

/// Traversal state of one ray, independent of what the walk carries along.
struct Ray {
  double t[3];  ///< ray parameter at which the walk leaves the current voxel through a face of axis a
  double d[3];  ///< parameter between two faces of axis a (huge or infinite when the ray is parallel)
  int step[3];  ///< -1, 0 or +1 per axis
};

/// Ray between two float points as OctoMap's computeRayKeys starts it: float direction and
/// length, double border distances, DBL_MAX on axes the ray does not move along.
struct OctoMapRay {
  Ray ray;
  double length = 0;  ///< |end - origin| in float, as a double
  int key[3];         ///< voxel of the origin (coordToKey, without OctoMap's 32768 offset)
  int end[3];         ///< voxel of the end point
};

/// OctoMap's coordToKey as a voxel index: floor(inv_res * coord) with the double product.
inline int keyOf(float coord, double inv_res) { return static_cast<int>(std::floor(inv_res * static_cast<double>(coord))); }

/// computeRayKeys's initialisation from `o` to `e`. False when both lie in one voxel (the ray has
/// no key: OctoMap returns an empty ray).
inline bool startOctoMap(const float o[3], const float e[3], double res, double inv_res, OctoMapRay& r) {
  for (int a = 0; a < 3; ++a) {
    r.key[a] = keyOf(o[a], inv_res);
    r.end[a] = keyOf(e[a], inv_res);
  }
  if (r.key[0] == r.end[0] && r.key[1] == r.end[1] && r.key[2] == r.end[2]) return false;
  float dir[3] = {e[0] - o[0], e[1] - o[1], e[2] - o[2]};
  const float sq = dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2];  // point3d::norm() in float
  const float length = static_cast<float>(std::sqrt(static_cast<double>(sq)));
  for (float& d : dir) d /= length;
  for (int a = 0; a < 3; ++a) {
    Ray& w = r.ray;
    w.step[a] = dir[a] > 0.0f ? 1 : (dir[a] < 0.0f ? -1 : 0);
    if (w.step[a] != 0) {
      double border = (static_cast<double>(r.key[a]) + 0.5) * res;  // keyToCoord
      border += static_cast<float>(w.step[a] * res * 0.5);
      w.t[a] = (border - static_cast<double>(o[a])) / static_cast<double>(dir[a]);
      w.d[a] = res / static_cast<double>(std::fabs(dir[a]));
    } else {
      w.t[a] = std::numeric_limits<double>::max();
      w.d[a] = std::numeric_limits<double>::max();
    }
  }
  r.length = static_cast<double>(length);
  return true;
}

/// Starts a ray origin + t dir (dir a unit vector) at parameter t_start: `key` receives the voxel
/// of that point (same rounding as VoxelGrid::indexOf), infinity on axes the ray does not move along.
inline Ray startAt(const Vec3& origin, const Vec3& dir, double t_start, double res, VoxelIndex& key) {
  Ray r;
  const Vec3 p = origin + t_start * dir;
  constexpr double inf = std::numeric_limits<double>::infinity();
  const double inv = 1.0 / res;
  for (int a = 0; a < 3; ++a) {
    key[a] = static_cast<int>(std::floor(inv * p[a]));
    if (dir[a] > 0) {
      r.step[a] = 1;
      r.d[a] = res / dir[a];
      r.t[a] = t_start + ((key[a] + 1) * res - p[a]) / dir[a];
    } else if (dir[a] < 0) {
      r.step[a] = -1;
      r.d[a] = -res / dir[a];
      r.t[a] = t_start + (key[a] * res - p[a]) / dir[a];
    } else {
      r.step[a] = 0;
      r.d[a] = inf;
      r.t[a] = inf;
    }
  }
  return r;
}

/// Where a walk ends (see the file comment).
enum class Bound { Entry, Exit };

/// Cursor on the 3D voxel index.
struct KeyCursor {
  VoxelIndex key;
  int step[3];
  KeyCursor(const VoxelIndex& k, const Ray& r) : key(k), step{r.step[0], r.step[1], r.step[2]} {}
  void advance(int sel) {
    const int a = kAxisOfSelector[sel];
    key[a] += step[a];
  }
};

/// Cursor on a linear index with strides (1, sx, sxy) of some grid.
struct LinearCursor {
  std::int64_t li = 0;
  std::int64_t by_sel[4] = {0, 0, 0, 0};
  LinearCursor() = default;
  LinearCursor(std::int64_t start, const Ray& r, std::int64_t sx, std::int64_t sxy)
      : li(start), by_sel{r.step[2] * sxy, r.step[0], r.step[1] * sx, 0} {}
  void advance(int sel) { li += by_sel[sel]; }
};

namespace detail {

/// The DDA step on SSE2 scalar lanes: picks the axis without branches (as a branch it
/// mispredicts), moves its border parameter, advances the cursor. With Bound::Entry it first
/// checks the entry of the next voxel (the smallest border parameter) against `bound`; with
/// Bound::Exit it checks the exit of the new voxel afterwards. False: the walk ends here. Always
/// inlined, as walk() is: in a large caller (the metrics' one function over eleven visitors) GCC's
/// inliner otherwise gives up and a call per step cost the metric walks about a third.
template <Bound B, typename Cursor>
__attribute__((always_inline)) inline bool step(__m128d& T0, __m128d& T1, __m128d& T2, const __m128d D[3], __m128d bound, Cursor& c) {
  if (B == Bound::Entry && _mm_comigt_sd(_mm_min_sd(_mm_min_sd(T0, T1), T2), bound)) return false;
  const __m128d ones = _mm_castsi128_pd(_mm_set1_epi32(-1));
  const __m128d lt01 = _mm_cmplt_sd(T0, T1), lt02 = _mm_cmplt_sd(T0, T2), lt12 = _mm_cmplt_sd(T1, T2);
  const __m128d m0 = _mm_and_pd(lt01, lt02);
  const __m128d m1 = _mm_andnot_pd(lt01, lt12);
  const __m128d m2 = _mm_andnot_pd(_mm_or_pd(m0, m1), ones);
  T0 = _mm_add_sd(T0, _mm_and_pd(m0, D[0]));
  T1 = _mm_add_sd(T1, _mm_and_pd(m1, D[1]));
  T2 = _mm_add_sd(T2, _mm_and_pd(m2, D[2]));
  c.advance((_mm_movemask_pd(m0) & 1) | ((_mm_movemask_pd(m1) & 1) << 1));
  if (B == Bound::Exit && _mm_comigt_sd(_mm_min_sd(_mm_min_sd(T0, T1), T2), bound)) return false;
  return true;
}

}  // namespace detail

/// Walks `r` voxel by voxel from the cursor's current voxel (not visited here: the caller decides
/// what the start voxel means), calling visit(cursor) for each voxel entered until `bound` (see
/// Bound) or until visit returns false. Leaves r.t where it stopped, so a walk can be resumed with
/// other policies.
template <Bound B, typename Cursor, typename Visit>
__attribute__((always_inline)) inline void walk(Ray& r, double bound, Cursor& c, Visit&& visit) {
  __m128d T0 = _mm_set_sd(r.t[0]), T1 = _mm_set_sd(r.t[1]), T2 = _mm_set_sd(r.t[2]);
  const __m128d D[3] = {_mm_set_sd(r.d[0]), _mm_set_sd(r.d[1]), _mm_set_sd(r.d[2])};
  const __m128d L = _mm_set_sd(bound);
  while (detail::step<B>(T0, T1, T2, D, L, c) && visit(static_cast<const Cursor&>(c))) {
  }
  r.t[0] = _mm_cvtsd_f64(T0);
  r.t[1] = _mm_cvtsd_f64(T1);
  r.t[2] = _mm_cvtsd_f64(T2);
}

/// One step of walk() (for step-at-a-time callers such as evaluation::detail::Dda).
template <Bound B, typename Cursor>
inline bool stepOnce(Ray& r, double bound, Cursor& c) {
  bool more = true;
  walk<B>(r, bound, c, [&](const Cursor&) { return more = false; });
  return !more;
}

/// A ray of walkBatch: an OctoMap-started ray on a linear index, ending at end_li (exclusive,
/// -1: none) or when the index leaves [0, n), or by Bound::Exit at `length`.
struct LinearRay {
  Ray ray;
  double length = 0;
  LinearCursor cursor;
  std::int64_t end_li = -1;
};

namespace detail {
/// GCC vector types of `lanes` doubles and 64-bit integers (2: one SSE2 register, 4: one AVX2 one).
template <int lanes>
struct Lanes;
template <>
struct Lanes<2> {
  typedef double D __attribute__((vector_size(16)));
  typedef std::int64_t I __attribute__((vector_size(16)));
  /// Bit k set when lane k of the mask is set (movmskpd).
  static __attribute__((always_inline)) int bits(I m) { return __builtin_ia32_movmskpd(reinterpret_cast<D>(m)); }
};
template <>
struct Lanes<4> {
  typedef double D __attribute__((vector_size(32)));
  typedef std::int64_t I __attribute__((vector_size(32)));
  /// Same, from the two halves (one vextractf128 and two vmovmskpd under AVX).
  static __attribute__((always_inline)) int bits(I m) {
    const D d = reinterpret_cast<D>(m);
    return __builtin_ia32_movmskpd(__builtin_shufflevector(d, d, 0, 1)) |
           (__builtin_ia32_movmskpd(__builtin_shufflevector(d, d, 2, 3)) << 2);
  }
};
}  // namespace detail

/// The SIMD batch form of walk<Bound::Exit> with a LinearCursor: `lanes` rays at a time, all but
/// the visit in vector registers, each lane doing exactly the scalar operations. next(LinearRay&)
/// starts the next ray (false: none left); visit(li) is called for each voxel entered. The rays
/// are independent: visits of different lanes interleave. Compile the caller with the target it
/// should use (target("avx2") for 4 lanes); lanes = 2 needs only SSE2.
template <int lanes, typename Next, typename Visit>
__attribute__((always_inline)) inline void walkBatch(Next&& next, std::int64_t n, Visit&& visit) {
  using D = typename detail::Lanes<lanes>::D;
  using I = typename detail::Lanes<lanes>::I;
  // Lane state in memory for refills; the inner loop keeps it in registers.
  alignas(8 * lanes) double t0[lanes], t1[lanes], t2[lanes], d0[lanes], d1[lanes], d2[lanes], len[lanes];
  alignas(8 * lanes) std::int64_t li[lanes], end_li[lanes], sx[lanes], sy[lanes], sz[lanes];
  unsigned alive = 0;
  LinearRay r;
  auto fetch = [&](int k) {
    if (next(r)) {
      t0[k] = r.ray.t[0], t1[k] = r.ray.t[1], t2[k] = r.ray.t[2];
      d0[k] = r.ray.d[0], d1[k] = r.ray.d[1], d2[k] = r.ray.d[2];
      len[k] = r.length;
      li[k] = r.cursor.li, end_li[k] = r.end_li;
      sx[k] = r.cursor.by_sel[1], sy[k] = r.cursor.by_sel[2], sz[k] = r.cursor.by_sel[0];
      alive |= 1u << k;
      return;
    }
    alive &= ~(1u << k);
    // A dead lane keeps harmless finite values and is never visited.
    t0[k] = t1[k] = t2[k] = 0.0;
    d0[k] = d1[k] = d2[k] = 1.0;
    len[k] = 0.0;
    li[k] = 0, end_li[k] = -1, sx[k] = sy[k] = sz[k] = 0;
  };
  auto load = [](auto& v, const auto* p) { v = *reinterpret_cast<const std::remove_reference_t<decltype(v)>*>(p); };
  for (int k = 0; k < lanes; ++k) fetch(k);
  if (!alive) return;
  const std::int64_t n_minus_1 = n - 1;
  for (;;) {
    D T0, T1, T2, D0, D1, D2, L;
    I LI, END, SX, SY, SZ;
    load(T0, t0), load(T1, t1), load(T2, t2), load(D0, d0), load(D1, d1), load(D2, d2), load(L, len);
    load(LI, li), load(END, end_li), load(SX, sx), load(SY, sy), load(SZ, sz);
    unsigned exits;
    for (;;) {
      const I lt01 = T0 < T1, lt02 = T0 < T2, lt12 = T1 < T2;
      const I m0 = lt01 & lt02, m1 = ~lt01 & lt12, m2 = ~(m0 | m1);
      T0 += reinterpret_cast<D>(m0 & reinterpret_cast<I>(D0));
      T1 += reinterpret_cast<D>(m1 & reinterpret_cast<I>(D1));
      T2 += reinterpret_cast<D>(m2 & reinterpret_cast<I>(D2));
      LI += (m0 & SX) | (m1 & SY) | (m2 & SZ);
      const D m01 = T0 < T1 ? T0 : T1;
      const D tmin = m01 < T2 ? m01 : T2;
      const I stop = (LI == END) | (tmin > L) | (LI > n_minus_1) | (LI < 0);
      exits = static_cast<unsigned>(detail::Lanes<lanes>::bits(stop)) & alive;
      *reinterpret_cast<I*>(li) = LI;
      const unsigned visitable = alive & ~exits;
      for (int k = 0; k < lanes; ++k)
        if (visitable & (1u << k)) visit(li[k]);
      if (exits) break;
    }
    *reinterpret_cast<D*>(t0) = T0;
    *reinterpret_cast<D*>(t1) = T1;
    *reinterpret_cast<D*>(t2) = T2;
    for (int k = 0; k < lanes; ++k)
      if (exits & (1u << k)) fetch(k);
    if (!alive) return;
  }
}

}  // namespace nbv::map::ray
