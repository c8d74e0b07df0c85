// The vectorized ray walk's inner loop with four lanes in AVX2 registers (declared in
// kernels/octree_ray_walk_simd.hpp): steps_sse2's operations, four rays at a time. Compiled for
// AVX2 by a function attribute, called only when the CPU has it (cpu_has_avx2), so the library
// still runs on any x86-64. The operations are the IEEE ones of the scalar walk (compare, add,
// min; no fused multiply-add), so the cells are the same bit for bit (tested).
#include "kernels/octree_ray_walk_simd.hpp"

#if defined(__x86_64__)
#include <immintrin.h>

namespace dualmap::octree_keys {

bool cpu_has_avx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}

namespace {

__attribute__((target("avx2"))) inline __m256i load_i(const int64_t* p) {
  return _mm256_load_si256(reinterpret_cast<const __m256i*>(p));
}

template <bool Shared>
__attribute__((target("avx2"))) int steps4(WalkLanes<4>& L, uint8_t* const bytes,
                                           uint64_t& marked) {
  __m256d t0 = _mm256_load_pd(L.t[0]), t1 = _mm256_load_pd(L.t[1]), t2 = _mm256_load_pd(L.t[2]);
  __m256i e0 = load_i(L.e[0]), e1 = load_i(L.e[1]), e2 = load_i(L.e[2]), idx = load_i(L.idx);
  const __m256d d0 = _mm256_load_pd(L.d[0]), d1 = _mm256_load_pd(L.d[1]);
  const __m256d d2 = _mm256_load_pd(L.d[2]), len = _mm256_load_pd(L.len);
  const __m256i ss0 = load_i(L.ss[0]), ss1 = load_i(L.ss[1]), ss2 = load_i(L.ss[2]);
  const __m256i g0 = load_i(L.g[0]), g1 = load_i(L.g[1]), g2 = load_i(L.g[2]);
  const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  uint64_t count = 0;
  int stop;
  for (;;) {
    // SegmentWalk::next: axis 0 if t0 < t1 and t0 < t2, axis 1 if !(t0 < t1) and t1 < t2,
    // else axis 2 (ties go to the higher axis).
    const __m256d lt01 = _mm256_cmp_pd(t0, t1, _CMP_LT_OQ);
    const __m256d lt02 = _mm256_cmp_pd(t0, t2, _CMP_LT_OQ);
    const __m256d lt12 = _mm256_cmp_pd(t1, t2, _CMP_LT_OQ);
    const __m256d m0 = _mm256_and_pd(lt01, lt02), m1 = _mm256_andnot_pd(lt01, lt12);
    const __m256d m2 = _mm256_xor_pd(_mm256_or_pd(m0, m1), all);
    t0 = _mm256_add_pd(t0, _mm256_and_pd(m0, d0));  // t + 0.0 == t on the other axes
    t1 = _mm256_add_pd(t1, _mm256_and_pd(m1, d1));
    t2 = _mm256_add_pd(t2, _mm256_and_pd(m2, d2));
    const __m256i i0 = _mm256_castpd_si256(m0), i1 = _mm256_castpd_si256(m1),
                  i2 = _mm256_castpd_si256(m2);
    e0 = _mm256_add_epi64(e0, i0);  // the mask is -1: one step less to the end cell
    e1 = _mm256_add_epi64(e1, i1);
    e2 = _mm256_add_epi64(e2, i2);
    idx = _mm256_add_epi64(idx, _mm256_and_si256(i0, ss0));
    idx = _mm256_add_epi64(idx, _mm256_and_si256(i1, ss1));
    idx = _mm256_add_epi64(idx, _mm256_and_si256(i2, ss2));
    const __m256i rest = _mm256_or_si256(e0, _mm256_or_si256(e1, e2));
    const __m256i at_end = _mm256_cmpeq_epi64(rest, _mm256_setzero_si256());
    const __m256i out = _mm256_or_si256(
        _mm256_cmpgt_epi64(g0, e0),
        _mm256_or_si256(_mm256_cmpgt_epi64(g1, e1), _mm256_cmpgt_epi64(g2, e2)));
    const __m256d dist = _mm256_min_pd(_mm256_min_pd(t0, t1), t2);
    const __m256d past = _mm256_cmp_pd(dist, len, _CMP_GT_OQ);
    stop = _mm256_movemask_pd(
        _mm256_or_pd(past, _mm256_castsi256_pd(_mm256_or_si256(at_end, out))));
    if (stop != 0) [[unlikely]]
      break;
    const __m128i lo = _mm256_castsi256_si128(idx), hi = _mm256_extracti128_si256(idx, 1);
    mark_byte<Shared>(bytes + _mm_cvtsi128_si64(lo));
    mark_byte<Shared>(bytes + _mm_extract_epi64(lo, 1));
    mark_byte<Shared>(bytes + _mm_cvtsi128_si64(hi));
    mark_byte<Shared>(bytes + _mm_extract_epi64(hi, 1));
    count += 4;
  }
  marked += count;
  _mm256_store_pd(L.t[0], t0);
  _mm256_store_pd(L.t[1], t1);
  _mm256_store_pd(L.t[2], t2);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.e[0]), e0);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.e[1]), e1);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.e[2]), e2);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.idx), idx);
  return stop;
}

}  // namespace

int steps_avx2(WalkLanes<4>& L, uint8_t* bytes, uint64_t& marked, bool shared) {
  return shared ? steps4<true>(L, bytes, marked) : steps4<false>(L, bytes, marked);
}

}  // namespace dualmap::octree_keys
#endif
