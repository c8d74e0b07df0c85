// The PCA row loop's reach words (kernels/normals_pca_rows.hpp, run_pca_reach_row_avx512) in
// AVX-512 lanes, picked at run time on CPUs with AVX-512F: the windows that are not fully
// connected, 8 columns at a time, each lane one packed 64-bit window (byte lr = window row lr,
// as reach_packed in kernels/normals_pca_rows.cpp). The reachable set from the centre is
// unique, so each lane's fixpoint is gpu::pca_reach_from_edges' set to the bit however many
// rounds the 8 lanes run (test NormalsPcaRows.*, with and without this path).
#include "kernels/normals_pca_rows.hpp"
#include "kernels/normals_rows_simd.hpp"

#include <cstdint>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(DUALMAP_NO_AVX512_ROWS)
// GCC 12 warns inside its own avx512fintrin.h (the shift-by-immediate and masked intrinsics
// start from _mm512_undefined_*(), flagged by -Wuninitialized / -Wmaybe-uninitialized once
// inlined: a known false report).
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#define DUALMAP_AVX512_PCA_REACH 1
#endif

#ifdef DUALMAP_AVX512_PCA_REACH
#pragma GCC push_options
#pragma GCC target("avx512f")

namespace dualmap::detail {
namespace {

/// 64 bits of a padded bit row from bit `pos` on (bit 64 + c is column c).
inline uint64_t bits64_at(const uint64_t* row, int pos) {
  const int wi = pos >> 6, off = pos & 63;
  uint64_t v = row[wi] >> off;
  if (off != 0) v |= row[wi + 1] << (64 - off);
  return v;
}

/// Edge bits of the window rows of a span of kSpan columns from s0: chunk[lr][k] bit t =
/// edge direction k of column s0 - half + t in window row lr.
constexpr int kSpan = 56;  // 7 groups of 8: bits up to 48 + 7 + 6 < 64 for w <= 7

/// Lanes j = 0..7: window of column c0 + j = s0 + 8 g + j. e[k]: edge direction k's bits,
/// byte lr = window row lr (bit lc = column c0 + j - half + lc).
void reach8(const PcaLaneRow& a, uint32_t* reach, const uint64_t chunk[][6], int c0, int g,
            uint32_t todo) {
  const int w = a.window, half = w / 2;
  const size_t centre = static_cast<size_t>(a.lrow) * a.stride + a.pad + c0;  // (lrow, c0)
  // A non-finite centre reaches nothing (the scalar loop's all_finite test): its words are 0.
  const __m512 inf = _mm512_set1_ps(__builtin_inff());
  const uint32_t finite =
      _mm512_cmp_ps_mask(_mm512_abs_ps(_mm512_loadu_ps(a.x + centre)), inf, _CMP_LT_OQ) &
      _mm512_cmp_ps_mask(_mm512_abs_ps(_mm512_loadu_ps(a.y + centre)), inf, _CMP_LT_OQ) &
      _mm512_cmp_ps_mask(_mm512_abs_ps(_mm512_loadu_ps(a.z + centre)), inf, _CMP_LT_OQ);
  for (uint32_t none = todo & ~finite; none != 0; none &= none - 1) {
    uint32_t* rc = reach + static_cast<size_t>(c0 + __builtin_ctz(none)) * a.rstride;
    for (int lr = 0; lr < w; ++lr) rc[lr] = 0u;
    rc[a.rstride - 1] = 0u;
  }
  todo &= finite;
  if (todo == 0) return;
  const __m512i lane = _mm512_add_epi64(_mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0),
                                        _mm512_set1_epi64(8 * g));
  const __m512i full = _mm512_set1_epi64((int64_t(1) << w) - 1);
  __m512i e[6];
  for (int k = 0; k < 6; ++k) e[k] = _mm512_setzero_si512();
  uint64_t inside = 0;  // every cell of the window
  for (int lr = 0; lr < w; ++lr) {
    inside |= uint64_t((1u << w) - 1u) << (8 * lr);
    for (int k = 0; k < 6; ++k) {
      const __m512i v = _mm512_and_si512(
          _mm512_srlv_epi64(_mm512_set1_epi64(static_cast<int64_t>(chunk[lr][k])), lane), full);
      e[k] = _mm512_or_si512(e[k], _mm512_slli_epi64(v, static_cast<unsigned>(8 * lr)));
    }
  }
  // reach_packed's dilation: (0,+1) << 1, (0,-1) >> 1, (+1,0) << 8, (+1,+1) << 9,
  // (-1,0) >> 8, (-1,-1) >> 9, until no lane changes.
  const __m512i in = _mm512_set1_epi64(static_cast<int64_t>(inside));
  __m512i r = _mm512_set1_epi64(int64_t(1) << (8 * half + half));
  for (;;) {
    __m512i x = _mm512_or_si512(r, _mm512_slli_epi64(_mm512_and_si512(r, e[0]), 1));
    x = _mm512_or_si512(x, _mm512_srli_epi64(_mm512_and_si512(r, e[3]), 1));
    x = _mm512_or_si512(x, _mm512_slli_epi64(_mm512_and_si512(r, e[2]), 8));
    x = _mm512_or_si512(x, _mm512_slli_epi64(_mm512_and_si512(r, e[1]), 9));
    x = _mm512_or_si512(x, _mm512_srli_epi64(_mm512_and_si512(r, e[5]), 8));
    x = _mm512_or_si512(x, _mm512_srli_epi64(_mm512_and_si512(r, e[4]), 9));
    x = _mm512_and_si512(x, in);
    if (_mm512_cmpneq_epi64_mask(x, r) == 0) break;
    r = x;
  }
  alignas(64) uint64_t out[8];
  _mm512_store_si512(out, r);
  for (; todo != 0; todo &= todo - 1) {
    const int j = __builtin_ctz(todo);
    uint32_t* rc = reach + static_cast<size_t>(c0 + j) * a.rstride;
    for (int lr = 0; lr < w; ++lr) rc[lr] = static_cast<uint32_t>(out[j] >> (8 * lr)) & 0xffu;
    rc[a.rstride - 1] = static_cast<uint32_t>(__builtin_popcountll(out[j]));
  }
}

}  // namespace
}  // namespace dualmap::detail
#pragma GCC pop_options

namespace dualmap::detail {

bool run_pca_reach_row_avx512(const PcaLaneRow& row, const uint64_t* bits, size_t row_bits,
                              int words, uint32_t* reach) {
  static const bool has = __builtin_cpu_supports("avx512f");
  if (!has || portable_normal_rows_forced() || row.window > 7) return false;
  const int w = row.window, half = w / 2;
  uint64_t chunk[7][6];
  for (int s0 = 0; s0 < row.cols; s0 += kSpan) {
    bool have = false;  // chunk filled for this span
    for (int g = 0; g < kSpan / 8 && s0 + 8 * g < row.cols; ++g) {
      const int c0 = s0 + 8 * g, pos = 64 + c0;  // a multiple of 8: its 8 bits sit in one word
      uint32_t todo = static_cast<uint32_t>(~(row.fast[pos >> 6] >> (pos & 63))) & 0xffu;
      if (row.cols - c0 < 8) todo &= (1u << (row.cols - c0)) - 1u;
      if (todo == 0) continue;
      if (!have) {
        for (int lr = 0; lr < w; ++lr) {
          const uint64_t* b = bits + static_cast<size_t>(row.lrow + lr - half) * row_bits;
          for (int k = 0; k < 6; ++k)
            chunk[lr][k] = bits64_at(b + (2 + k) * words, 64 + s0 - half);
        }
        have = true;
      }
      reach8(row, reach, chunk, c0, g, todo);
    }
  }
  return true;
}

}  // namespace dualmap::detail

#else

namespace dualmap::detail {
bool run_pca_reach_row_avx512(const PcaLaneRow&, const uint64_t*, size_t, int, uint32_t*) {
  return false;
}
}  // namespace dualmap::detail

#endif
