// The PCA row loop's lane loop (kernels/normals_pca_lanes.hpp) in 16 AVX-512 lanes, picked at
// run time on CPUs with AVX-512F: the window moments of 16 columns per pass instead of 4. The
// same template as the 4-lane loop of kernels/normals_pca_rows.cpp, so the same bits (test
// NormalsPcaRows.*, with and without this path).
#include "kernels/normals_pca_rows.hpp"
#include "kernels/normals_rows_simd.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(DUALMAP_NO_AVX512_ROWS)
// GCC 12 warns inside its own avx512fintrin.h (masked intrinsics start from
// _mm512_undefined_ps(), flagged by -Wmaybe-uninitialized once inlined: a known false report).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#define DUALMAP_AVX512_PCA 1
#endif

#ifdef DUALMAP_AVX512_PCA
// Everything from here on is compiled for AVX-512F. The headers above (the element functions,
// the standard library) were compiled before this point for the default target, so no inline
// function the linker may share with other files is built for AVX-512; the lane template has
// internal linkage.
#pragma GCC push_options
#pragma GCC target("avx512f")
#include "kernels/normals_pca_lanes.hpp"

namespace dualmap::detail {
namespace {

struct Lanes16 {
  static constexpr int kLanes = 16;
  typedef float F __attribute__((vector_size(64)));
  typedef int32_t I __attribute__((vector_size(64)));
  static F sqrt(F a) {  // correctly rounded, as std::sqrt
    __m512 v;
    std::memcpy(&v, &a, sizeof v);
    v = _mm512_sqrt_ps(v);
    std::memcpy(&a, &v, sizeof v);
    return a;
  }
};

void lane_row_16(const PcaLaneRow& row) { pca_lane_row<Lanes16>(row); }

}  // namespace
}  // namespace dualmap::detail
#pragma GCC pop_options

namespace dualmap::detail {

bool run_pca_lane_row_avx512(const PcaLaneRow& row) {
  static const bool has = __builtin_cpu_supports("avx512f");
  if (!has || portable_normal_rows_forced()) return false;
  lane_row_16(row);
  return true;
}

}  // namespace dualmap::detail

#else

namespace dualmap::detail {
bool run_pca_lane_row_avx512(const PcaLaneRow&) { return false; }
}  // namespace dualmap::detail

#endif
