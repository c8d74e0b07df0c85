#pragma once
// CPU-only ray walk of kernel "octree_keys" into a byte map (cell_bitmap::ByteMap): the cells of
// octree_keys::walk_segment (OctoMap's computeRayKeys), two rays at a time in the two lanes of
// SSE2 registers. The DDA step is a chain of dependent compare -> select -> add operations; in
// vector registers the compare gives the select mask directly and the two rays' chains run
// side by side, with no data-dependent branch. Per lane the state is the three ray parameters
// t (double, as OctoMap), the remaining steps to the end cell per axis, and the byte index of
// the current cell, which a step moves by a constant stride. Every operation is the IEEE one
// of the scalar walk (compare, add, min), so the cells are the same bit for bit (tested against
// walk_segment). Without SSE2 the scalar walk fills the same map.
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

/// Walks the segments seg[begin, end) (those with `walk` set) into the byte map: the cells
/// walk_segment gives, each marked, or handed to spill(x, y, z) when outside the map's box.
/// origin_of(i) is ray i's origin. Returns the number of cells (duplicates counted).
template <bool Shared, class OriginOf, class Spill>
inline uint64_t walk_segments_bytes(const OctreeKeyParams& p, const RaySegment* seg, size_t begin,
                                    size_t end, OriginOf&& origin_of, const ByteMapView& m,
                                    Spill&& spill) {
  size_t next_ray = begin;
  // Starts the next ray with cells into w; false when none is left.
  auto start_next = [&](SegmentWalk& w) {
    while (next_ray < end) {
      const size_t i = next_ray++;
      if (seg[i].walk && w.start(p, origin_of(i), seg[i])) return true;
    }
    return false;
  };
  uint64_t count = 0;
#if defined(__SSE2__)
  // Lane state, spilled to memory only when a lane changes ray.
  struct Lanes {
    alignas(16) double t[3][2], d[3][2], len[2];
    alignas(16) int64_t e[3][2], idx[2], ss[3][2], g[3][2];
    SegmentWalk w[2];  // the ray of each lane (its start state; e, s and size for rebuilding)
  } L;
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
      // The step that takes axis a out of the box leaves e[a][k] below g[a][k].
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
  bool live[2];
  for (int k = 0; k < 2; ++k) live[k] = start_lane(k);
  while (live[0] & live[1]) {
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
    uint8_t* const bytes = m.bytes;  // locals: a byte store may alias anything in memory
    uint64_t marked = 0;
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
      // Stop tests: the end cell reached (no step left on any axis), past the length, or out of
      // the map's box (then the scalar walk decides: out of the cube, or spill).
      const __m128i rest = _mm_or_si128(e0, _mm_or_si128(e1, e2));
      __m128i at_end = _mm_cmpeq_epi32(rest, _mm_setzero_si128());
      at_end = _mm_and_si128(at_end, _mm_shuffle_epi32(at_end, 0xB1));  // both halves zero
      __m128i out = _mm_or_si128(_mm_cmpgt_epi32(g0, e0),
                                 _mm_or_si128(_mm_cmpgt_epi32(g1, e1), _mm_cmpgt_epi32(g2, e2)));
      out = _mm_shuffle_epi32(out, 0xA0);  // the low half's test decides (small values)
      const __m128d dist = _mm_min_pd(_mm_min_pd(t0, t1), t2);
      const __m128d past = _mm_cmpgt_pd(dist, len);
      stop = _mm_movemask_pd(_mm_or_pd(past, _mm_castsi128_pd(_mm_or_si128(at_end, out))));
      if (stop != 0) [[unlikely]]
        break;
      mark_byte<Shared>(bytes + _mm_cvtsi128_si64(idx));
      mark_byte<Shared>(bytes + _mm_cvtsi128_si64(_mm_unpackhi_epi64(idx, idx)));
      marked += 2;
    }
    count += marked;
    _mm_store_pd(L.t[0], t0);
    _mm_store_pd(L.t[1], t1);
    _mm_store_pd(L.t[2], t2);
    _mm_store_si128(reinterpret_cast<__m128i*>(L.e[0]), e0);
    _mm_store_si128(reinterpret_cast<__m128i*>(L.e[1]), e1);
    _mm_store_si128(reinterpret_cast<__m128i*>(L.e[2]), e2);
    _mm_store_si128(reinterpret_cast<__m128i*>(L.idx), idx);
    for (int k = 0; k < 2; ++k) {
      if (!(stop & (1 << k))) {  // this lane goes on: mark its cell
        mark_byte<Shared>(m.bytes + L.idx[k]);
        ++count;
        continue;
      }
      SegmentWalk& w = L.w[k];
      const int32_t c[3] = {w.e0 - w.s0 * static_cast<int32_t>(L.e[0][k]),
                            w.e1 - w.s1 * static_cast<int32_t>(L.e[1][k]),
                            w.e2 - w.s2 * static_cast<int32_t>(L.e[2][k])};
      const bool in_cube = (static_cast<uint32_t>(c[0]) < m.size) &
                           (static_cast<uint32_t>(c[1]) < m.size) &
                           (static_cast<uint32_t>(c[2]) < m.size);
      const bool at_end = (c[0] == w.e0) & (c[1] == w.e1) & (c[2] == w.e2);
      double dist = L.t[0][k] < L.t[1][k] ? L.t[0][k] : L.t[1][k];
      dist = dist < L.t[2][k] ? dist : L.t[2][k];
      if (in_cube && !at_end && !(dist > w.len)) {
        // Out of the map's box only: the rest of this ray, cell by cell, from this state.
        w.c0 = c[0];
        w.c1 = c[1];
        w.c2 = c[2];
        w.t0 = L.t[0][k];
        w.t1 = L.t[1][k];
        w.t2 = L.t[2][k];
        count += walk_rest_scalar<Shared>(w, m, spill);
      }
      live[k] = start_lane(k);
    }
  }
  // At most one lane is left: finish it with the scalar walk from its current state.
  for (int k = 0; k < 2; ++k) {
    if (!live[k]) continue;
    SegmentWalk& w = L.w[k];
    w.c0 = w.e0 - w.s0 * static_cast<int32_t>(L.e[0][k]);
    w.c1 = w.e1 - w.s1 * static_cast<int32_t>(L.e[1][k]);
    w.c2 = w.e2 - w.s2 * static_cast<int32_t>(L.e[2][k]);
    w.t0 = L.t[0][k];
    w.t1 = L.t[1][k];
    w.t2 = L.t[2][k];
    --count;  // its current cell was marked already; walk_rest_scalar counts it again
    count += walk_rest_scalar<Shared>(w, m, spill);
  }
#else
  SegmentWalk w;
  while (start_next(w)) count += walk_rest_scalar<Shared>(w, m, spill);
#endif
  return count;
}

}  // namespace dualmap::octree_keys
