// estimate_noise: the scan's range noise along the normals, for Cupec's default sigma_p.
#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "host/core/error.hpp"
#include "host/seg/cupec/cupec.hpp"
#include "kernels/grid_loop.hpp"

namespace dualmap {
namespace {

/// (a, b) <- (min, max) of two non-NaN floats, without a branch (minss/maxss; equal values are
/// the same value, so which one each returns does not matter).
inline void order2(float& a, float& b) {
#if defined(__SSE2__)
  const __m128 x = _mm_set_ss(a), y = _mm_set_ss(b);
  a = _mm_cvtss_f32(_mm_min_ss(x, y));
  b = _mm_cvtss_f32(_mm_max_ss(x, y));
#else
  const float lo = a < b ? a : b, hi = a < b ? b : a;
  a = lo;
  b = hi;
#endif
}

/// Element function: median of |n_v . (p_u - p_v)| over v's mesh neighbours u (those with a
/// finite residual), or NaN when v has no normal or fewer than 3 of them. Branch-free: a
/// missing neighbour's residual is +inf, and a 6-input sorting network puts those last, so the
/// first n entries are the n residuals in order, as a sort of those alone would give.
/// `inside` says that all six neighbour cells lie in the grid.
float vertex_residual(size_t v, int r, int c, int rows, int cols, const int* delta,
                      const float* xyz, const float* nrm, const uint8_t* nbr) {
  const float nx = nrm[3 * v], ny = nrm[3 * v + 1], nz = nrm[3 * v + 2];
  if (!std::isfinite(nx) || !std::isfinite(ny) || !std::isfinite(nz)) return NAN;
  const bool inside = r > 0 && c > 0 && r + 1 < rows && c + 1 < cols;
  float res[6];
  int n = 0;
  const float px = xyz[3 * v], py = xyz[3 * v + 1], pz = xyz[3 * v + 2];
  for (int k = 0; k < 6; ++k) {
    bool has = (nbr[v] >> k & 1) != 0;
    if (!inside) {
      const int rr = r + kNeighbourOffsets[k][0], cc = c + kNeighbourOffsets[k][1];
      has = has && rr >= 0 && cc >= 0 && rr < rows && cc < cols;
    }
    const size_t u = has ? static_cast<size_t>(static_cast<ptrdiff_t>(v) + delta[k]) : v;
    const float e = nx * (xyz[3 * u] - px) + ny * (xyz[3 * u + 1] - py) +
                    nz * (xyz[3 * u + 2] - pz);
    const bool ok = has && std::isfinite(e);
    res[k] = ok ? std::abs(e) : INFINITY;
    n += ok;
  }
  if (n < 3) return NAN;
  // Sorting network for 6 inputs (12 comparators).
  order2(res[1], res[2]); order2(res[4], res[5]); order2(res[0], res[2]);
  order2(res[3], res[5]); order2(res[0], res[1]); order2(res[3], res[4]);
  order2(res[1], res[4]); order2(res[0], res[3]); order2(res[2], res[5]);
  order2(res[1], res[3]); order2(res[2], res[4]); order2(res[2], res[3]);
  return (n & 1) ? res[n / 2] : 0.5f * (res[n / 2 - 1] + res[n / 2]);
}

/// The k-th smallest (0-based) of m non-negative finite floats, by radix selection on their
/// bit patterns (for non-negative floats the unsigned order is the numeric order): exactly
/// std::nth_element's element, in three counting passes.
float kth_smallest(std::vector<uint32_t>& bits, size_t m, size_t k) {
  uint32_t prefix = 0, prefix_mask = 0;
  const int digit_bits[3] = {11, 11, 10};
  int shift = 32;
  uint32_t hist[2048];
  for (int pass = 0; pass < 3; ++pass) {
    shift -= digit_bits[pass];
    const uint32_t digits = 1u << digit_bits[pass];
    std::memset(hist, 0, sizeof hist);
    for (size_t i = 0; i < m; ++i)
      if ((bits[i] & prefix_mask) == prefix) ++hist[(bits[i] >> shift) & (digits - 1)];
    uint32_t d = 0;
    while (k >= hist[d]) k -= hist[d++];
    prefix |= d << shift;
    prefix_mask |= (digits - 1) << shift;
  }
  float out;
  std::memcpy(&out, &prefix, sizeof out);
  return out;
}

}  // namespace

double estimate_noise(const Exec& exec, const Scan& scan, const Mesh& mesh,
                      const Normals& normals) {
  const size_t n = scan.size();
  if (mesh.nbr.size() != n || normals.n.size() != 3 * n || scan.xyz.size() != 3 * n)
    throw Error(scan.source.empty() ? "estimate_noise" : scan.source,
                "mesh or normals do not match the scan grid");
  // Kept per calling thread from call to call (fresh pages cost more than the work here).
  static thread_local std::vector<float> res;
  static thread_local std::vector<uint32_t> bits;
  if (res.size() < n) res.resize(n);
  const int rows = scan.rows, cols = scan.cols;
  const float* xyz = scan.xyz.data();
  const float* nrm = normals.n.data();
  const uint8_t* nbr = mesh.nbr.data();
  float* out = res.data();
  int delta[6];
  for (int k = 0; k < 6; ++k) delta[k] = kNeighbourOffsets[k][0] * cols + kNeighbourOffsets[k][1];
  detail::for_each_row_block(exec, rows, cols, [&](int r0, int r1) {
    for (int r = r0; r < r1; ++r)
      for (int c = 0; c < cols; ++c) {
        const size_t v = static_cast<size_t>(r) * cols + c;
        out[v] = vertex_residual(v, r, c, rows, cols, delta, xyz, nrm, nbr);
      }
  });
  // Compaction and the median are serial: identical on every back-end.
  if (bits.size() < n) bits.resize(n);
  size_t m = 0;
  for (size_t v = 0; v < n; ++v)
    if (std::isfinite(out[v])) std::memcpy(&bits[m++], &out[v], sizeof(float));
  if (m < 10) return 0.0;
  return kth_smallest(bits, m, m / 2) / 0.954;
}

}  // namespace dualmap
