#pragma once
// CPU-only ray walk of kernel "octree_keys" into a byte map (cell_bitmap::ByteMap): the cells of
// octree_keys::walk_segment (OctoMap's computeRayKeys), two rays at a time in the two lanes of
// SSE2 registers, or four in AVX2 registers when the CPU has them
// (kernels/octree_ray_walk_avx2.cpp). The DDA step is a chain of dependent compare -> select ->
// add operations; in vector registers the compare gives the select mask directly and the rays'
// chains run side by side, with no data-dependent branch. Per lane the state is the three ray
// parameters t (double, as OctoMap), the remaining steps to the end cell per axis, and the byte
// index of the current cell, which a step moves by a constant stride. Every operation is the
// IEEE one of the scalar walk (compare, add, min), so the cells are the same bit for bit (tested
// against walk_segment, for every width). Without SSE2 the scalar walk fills the same map.
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "kernels/cell_bitmap.hpp"
#include "kernels/octree_ray_walk.hpp"

namespace dualmap::octree_keys {

/// The byte map a walk marks, as plain values (one copy per thread).
struct ByteMapView {
  uint8_t* bytes;
  uint32_t lo[3], extent[3];
  int64_t stride[3];
  uint32_t size;  ///< cube side in cells (2^L)

  static ByteMapView of(cell_bitmap::ByteMap& map, const OctreeKeyParams& p) {
    ByteMapView v{};
    v.bytes = map.data();
    for (int a = 0; a < 3; ++a) {
      v.lo[a] = map.lo(a);
      v.extent[a] = map.extent(a);
      v.stride[a] = map.stride(a);
    }
    v.size = 2u * p.half_size;
    return v;
  }
  /// Byte index of a cell, or -1 when it is outside the map's box.
  int64_t index(int32_t x, int32_t y, int32_t z) const {
    const uint32_t u[3] = {static_cast<uint32_t>(x) - lo[0], static_cast<uint32_t>(y) - lo[1],
                           static_cast<uint32_t>(z) - lo[2]};
    if ((u[0] >= extent[0]) | (u[1] >= extent[1]) | (u[2] >= extent[2])) return -1;
    return u[0] * stride[0] + u[1] * stride[1] + u[2] * stride[2];
  }
};

/// Marks one byte; Shared: other threads mark the same map (a relaxed atomic store of the same
/// value: no locked instruction, no lost update).
template <bool Shared>
inline void mark_byte(uint8_t* b) {
  if constexpr (Shared) std::atomic_ref<uint8_t>(*b).store(1, std::memory_order_relaxed);
  else *b = 1;
}

/// The scalar walk from w's current cell on: marks the cells inside the map, hands the others
/// to spill(x, y, z) (inside the cube: the walk stops where it would leave the cube). Returns
/// the number of cells.
template <bool Shared, class Spill>
inline uint64_t walk_rest_scalar(SegmentWalk& w, const ByteMapView& m, Spill& spill) {
  uint64_t count = 0;
  do {
    const int64_t i = m.index(w.c0, w.c1, w.c2);
    if (i >= 0) [[likely]]
      mark_byte<Shared>(m.bytes + i);
    else
      spill(w.c0, w.c1, w.c2);
    ++count;
  } while (w.next());
  return count;
}

/// State of W rays walked side by side, one per vector lane: the three ray parameters t, the
/// steps left to the end cell per axis (e), the byte index of the current cell (idx), and per
/// ray constants (t deltas d, length, index strides ss of a step on each axis, and g: e[a]
/// falls below g[a] when the step takes axis a out of the map's box).
template <int W>
struct WalkLanes {
  alignas(32) double t[3][W], d[3][W], len[W];
  alignas(32) int64_t e[3][W], idx[W], ss[3][W], g[3][W];
  SegmentWalk w[W];  ///< the ray of each lane (its start state: e, s, size for rebuilding)
};

#if defined(__SSE2__)
/// Steps both lanes until one stops (end cell, past the length, out of the box), marking the
/// cells of the steps before. Returns the stop mask (bit k: lane k stopped at its current
/// cell, not marked); the state goes back to L. The operations are SegmentWalk::next's.
template <bool Shared>
inline int steps_sse2(WalkLanes<2>& L, uint8_t* const bytes, uint64_t& marked) {
  __m128d t0 = _mm_load_pd(L.t[0]), t1 = _mm_load_pd(L.t[1]), t2 = _mm_load_pd(L.t[2]);
  __m128i e0 = _mm_load_si128(reinterpret_cast<const __m128i*>(L.e[0]));
  __m128i e1 = _mm_load_si128(reinterpret_cast<const __m128i*>(L.e[1]));
  __m128i e2 = _mm_load_si128(reinterpret_cast<const __m128i*>(L.e[2]));
  __m128i idx = _mm_load_si128(reinterpret_cast<const __m128i*>(L.idx));
  const __m128d d0 = _mm_load_pd(L.d[0]), d1 = _mm_load_pd(L.d[1]), d2 = _mm_load_pd(L.d[2]);
  const __m128d len = _mm_load_pd(L.len);
  const __m128i ss0 = _mm_load_si128(reinterpret_cast<const __m128i*>(L.ss[0]));
  const __m128i ss1 = _mm_load_si128(reinterpret_cast<const __m128i*>(L.ss[1]));
  const __m128i ss2 = _mm_load_si128(reinterpret_cast<const __m128i*>(L.ss[2]));
  const __m128i g0 = _mm_load_si128(reinterpret_cast<const __m128i*>(L.g[0]));
  const __m128i g1 = _mm_load_si128(reinterpret_cast<const __m128i*>(L.g[1]));
  const __m128i g2 = _mm_load_si128(reinterpret_cast<const __m128i*>(L.g[2]));
  const __m128d all = _mm_castsi128_pd(_mm_set1_epi32(-1));
  uint64_t count = 0;
  int stop;
  for (;;) {
    // SegmentWalk::next: axis 0 if t0 < t1 and t0 < t2, axis 1 if !(t0 < t1) and t1 < t2,
    // else axis 2 (ties go to the higher axis).
    const __m128d lt01 = _mm_cmplt_pd(t0, t1), lt02 = _mm_cmplt_pd(t0, t2);
    const __m128d lt12 = _mm_cmplt_pd(t1, t2);
    const __m128d m0 = _mm_and_pd(lt01, lt02), m1 = _mm_andnot_pd(lt01, lt12);
    const __m128d m2 = _mm_xor_pd(_mm_or_pd(m0, m1), all);
    t0 = _mm_add_pd(t0, _mm_and_pd(m0, d0));  // t + 0.0 == t on the other axes
    t1 = _mm_add_pd(t1, _mm_and_pd(m1, d1));
    t2 = _mm_add_pd(t2, _mm_and_pd(m2, d2));
    const __m128i i0 = _mm_castpd_si128(m0), i1 = _mm_castpd_si128(m1),
                  i2 = _mm_castpd_si128(m2);
    e0 = _mm_add_epi64(e0, i0);  // the mask is -1: one step less to the end cell
    e1 = _mm_add_epi64(e1, i1);
    e2 = _mm_add_epi64(e2, i2);
    idx = _mm_add_epi64(idx, _mm_and_si128(i0, ss0));
    idx = _mm_add_epi64(idx, _mm_and_si128(i1, ss1));
    idx = _mm_add_epi64(idx, _mm_and_si128(i2, ss2));
    // The end cell reached (no step left on any axis: both 32-bit halves zero), out of the box
    // (the values are small: the low halves' signed test decides), past the length.
    const __m128i rest = _mm_or_si128(e0, _mm_or_si128(e1, e2));
    __m128i at_end = _mm_cmpeq_epi32(rest, _mm_setzero_si128());
    at_end = _mm_and_si128(at_end, _mm_shuffle_epi32(at_end, 0xB1));
    __m128i out = _mm_or_si128(_mm_cmpgt_epi32(g0, e0),
                               _mm_or_si128(_mm_cmpgt_epi32(g1, e1), _mm_cmpgt_epi32(g2, e2)));
    out = _mm_shuffle_epi32(out, 0xA0);
    const __m128d dist = _mm_min_pd(_mm_min_pd(t0, t1), t2);
    const __m128d past = _mm_cmpgt_pd(dist, len);
    stop = _mm_movemask_pd(_mm_or_pd(past, _mm_castsi128_pd(_mm_or_si128(at_end, out))));
    if (stop != 0) [[unlikely]]
      break;
    mark_byte<Shared>(bytes + _mm_cvtsi128_si64(idx));
    mark_byte<Shared>(bytes + _mm_cvtsi128_si64(_mm_unpackhi_epi64(idx, idx)));
    count += 2;
  }
  marked += count;
  _mm_store_pd(L.t[0], t0);
  _mm_store_pd(L.t[1], t1);
  _mm_store_pd(L.t[2], t2);
  _mm_store_si128(reinterpret_cast<__m128i*>(L.e[0]), e0);
  _mm_store_si128(reinterpret_cast<__m128i*>(L.e[1]), e1);
  _mm_store_si128(reinterpret_cast<__m128i*>(L.e[2]), e2);
  _mm_store_si128(reinterpret_cast<__m128i*>(L.idx), idx);
  return stop;
}
#endif

#if defined(__x86_64__)
/// True when the CPU runs AVX2 (checked once).
bool cpu_has_avx2();
/// steps_sse2 with four lanes in AVX2 registers (kernels/octree_ray_walk_avx2.cpp; call only
/// when cpu_has_avx2()).
int steps_avx2(WalkLanes<4>& L, uint8_t* bytes, uint64_t& marked, bool shared);
#endif

/// The lane bookkeeping of the vectorized walk, for W lanes stepped by steps(L, bytes, marked):
/// starting rays in lanes, marking the cells of lanes that go on after a stop, finishing a ray
/// that leaves the box with the scalar walk, and the last rays with the scalar walk.
template <int W, bool Shared, class NextRay, class Spill, class Steps>
inline uint64_t walk_lanes(const ByteMapView& m, NextRay& start_next, Spill& spill,
                           Steps&& steps) {
  WalkLanes<W> L;
  uint64_t count = 0;
  // Loads a started walk into lane k: marks its first cell (the origin's, inside the map) and
  // sets the lane's registers.
  auto load_lane = [&](int k) {
    const SegmentWalk& w = L.w[k];
    const int32_t c[3] = {w.c0, w.c1, w.c2}, e[3] = {w.e0, w.e1, w.e2}, s[3] = {w.s0, w.s1, w.s2};
    const double t[3] = {w.t0, w.t1, w.t2}, d[3] = {w.d0, w.d1, w.d2};
    const int64_t i0 = m.index(c[0], c[1], c[2]);
    mark_byte<Shared>(m.bytes + i0);
    ++count;
    L.idx[k] = i0;
    L.len[k] = w.len;
    for (int a = 0; a < 3; ++a) {
      L.t[a][k] = t[a];
      L.d[a][k] = d[a];
      L.e[a][k] = static_cast<int64_t>(s[a]) * (e[a] - c[a]);  // steps left to the end cell
      L.ss[a][k] = s[a] * m.stride[a];
      const int64_t e_rel = static_cast<int64_t>(e[a]) - m.lo[a];
      L.g[a][k] = s[a] > 0 ? e_rel - m.extent[a] + 1 : (s[a] < 0 ? -e_rel : INT32_MIN);
    }
  };
  // A lane needs its ray to start inside the map (always so for a map over the key box of the
  // segments) and every axis without a step to stay in the end cell's plane (always so, except
  // for a direction component that underflowed to zero): other rays take the scalar walk.
  auto start_lane = [&](int k) {
    SegmentWalk& w = L.w[k];
    while (start_next(w)) {
      if ((w.s0 != 0 || w.c0 == w.e0) && (w.s1 != 0 || w.c1 == w.e1) &&
          (w.s2 != 0 || w.c2 == w.e2) && m.index(w.c0, w.c1, w.c2) >= 0) [[likely]] {
        load_lane(k);
        return true;
      }
      count += walk_rest_scalar<Shared>(w, m, spill);
    }
    return false;
  };
  // Lane k's state as a SegmentWalk at its current cell.
  auto rebuild = [&](int k) -> SegmentWalk& {
    SegmentWalk& w = L.w[k];
    w.c0 = w.e0 - w.s0 * static_cast<int32_t>(L.e[0][k]);
    w.c1 = w.e1 - w.s1 * static_cast<int32_t>(L.e[1][k]);
    w.c2 = w.e2 - w.s2 * static_cast<int32_t>(L.e[2][k]);
    w.t0 = L.t[0][k];
    w.t1 = L.t[1][k];
    w.t2 = L.t[2][k];
    return w;
  };
  bool all_live = true;
  bool live[W];
  for (int k = 0; k < W; ++k) all_live &= (live[k] = start_lane(k));
  while (all_live) {
    const int stop = steps(L, m.bytes, count);
    for (int k = 0; k < W; ++k) {
      if (!(stop & (1 << k))) {  // this lane goes on: mark its cell
        mark_byte<Shared>(m.bytes + L.idx[k]);
        ++count;
        continue;
      }
      SegmentWalk& w = rebuild(k);
      const bool in_cube = (static_cast<uint32_t>(w.c0) < m.size) &
                           (static_cast<uint32_t>(w.c1) < m.size) &
                           (static_cast<uint32_t>(w.c2) < m.size);
      const bool at_end = (w.c0 == w.e0) & (w.c1 == w.e1) & (w.c2 == w.e2);
      double dist = w.t0 < w.t1 ? w.t0 : w.t1;
      dist = dist < w.t2 ? dist : w.t2;
      // Out of the map's box only (the step stays in the cube, the ray goes on): the rest of
      // this ray, cell by cell, from this state.
      if (in_cube && !at_end && !(dist > w.len)) count += walk_rest_scalar<Shared>(w, m, spill);
      all_live &= (live[k] = start_lane(k));
    }
  }
  // No ray is left for some lane: finish the others with the scalar walk from their state.
  for (int k = 0; k < W; ++k) {
    if (!live[k]) continue;
    --count;  // its current cell was marked already; walk_rest_scalar counts it again
    count += walk_rest_scalar<Shared>(rebuild(k), m, spill);
  }
  return count;
}

/// Walks the segments seg[begin, end) (those with `walk` set) into the byte map: the cells
/// walk_segment gives, each marked, or handed to spill(x, y, z) when outside the map's box.
/// origin_of(i) is ray i's origin. lanes: 4 (AVX2), 2 (SSE2), 1 (scalar), 0 = the widest the
/// CPU runs (a width it cannot run falls back to a narrower one). Returns the number of cells
/// (duplicates counted); the cells and the count are the same for every width.
template <bool Shared, class OriginOf, class Spill>
inline uint64_t walk_segments_bytes(const OctreeKeyParams& p, const RaySegment* seg, size_t begin,
                                    size_t end, OriginOf&& origin_of, const ByteMapView& m,
                                    Spill&& spill, int lanes = 0) {
  size_t next_ray = begin;
  // Starts the next ray with cells into w; false when none is left.
  auto start_next = [&](SegmentWalk& w) {
    while (next_ray < end) {
      const size_t i = next_ray++;
      if (seg[i].walk && w.start(p, origin_of(i), seg[i])) return true;
    }
    return false;
  };
#if defined(__x86_64__)
  if ((lanes == 0 || lanes >= 4) && cpu_has_avx2())
    return walk_lanes<4, Shared>(m, start_next, spill,
                                 [](WalkLanes<4>& L, uint8_t* bytes, uint64_t& marked) {
                                   return steps_avx2(L, bytes, marked, Shared);
                                 });
#endif
#if defined(__SSE2__)
  if (lanes == 0 || lanes >= 2)
    return walk_lanes<2, Shared>(m, start_next, spill, steps_sse2<Shared>);
#endif
  uint64_t count = 0;
  SegmentWalk w;
  while (start_next(w)) count += walk_rest_scalar<Shared>(w, m, spill);
  return count;
}

}  // namespace dualmap::octree_keys
