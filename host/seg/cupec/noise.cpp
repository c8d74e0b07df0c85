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
#include "host/seg/cupec/noise.hpp"
#include "kernels/cpu_clones.hpp"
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

// Eight lanes of floats (GCC vector extension: one AVX register, or two SSE ones). Passing
// them by value between these internal, inlined functions has no ABI to keep stable (GCC
// warns at the end of the file, so the warning stays off to the end).
#pragma GCC diagnostic ignored "-Wpsabi"
typedef float F8 __attribute__((vector_size(32)));
typedef int32_t I8 __attribute__((vector_size(32)));

inline F8 load8(const float* p) {
  F8 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline F8 splat8(float x) { return F8{} + x; }

/// One grid row's points and normals as separate x, y, z rows (the residual row below reads
/// each neighbour's coordinates for eight consecutive columns with one load).
struct SoaRow {
  std::vector<float> x, y, z;
  void fill(const float* xyz, int cols) {
    x.resize(static_cast<size_t>(cols));
    y.resize(static_cast<size_t>(cols));
    z.resize(static_cast<size_t>(cols));
    for (int c = 0; c < cols; ++c) {
      x[c] = xyz[3 * c];
      y[c] = xyz[3 * c + 1];
      z[c] = xyz[3 * c + 2];
    }
  }
};

/// vertex_residual for columns [c0, c1) of an interior row (1 <= c0, c1 <= cols - 1, so every
/// neighbour cell lies in the grid), eight columns at a time: the same operations per lane as
/// the element function (residual = nx*dx + ny*dy + nz*dz in that order, |.|, +inf for a missing
/// neighbour, the same 12-comparator network of min/max, the same median), so the same bits.
/// `up`, `mid`, `down`: rows r-1, r, r+1; `n`: row r's normals; nbr: row r's neighbour bits.
/// Returns the first column not done (the caller finishes the tail with vertex_residual).
DUALMAP_CPU_CLONES
int residual_row8(const SoaRow& up, const SoaRow& mid, const SoaRow& down, const SoaRow& n,
                  const uint8_t* nbr, int c0, int c1, float* out) {
  const F8 inf = splat8(INFINITY);
  int c = c0;
  for (; c + 8 <= c1; c += 8) {
    const F8 nx = load8(&n.x[c]), ny = load8(&n.y[c]), nz = load8(&n.z[c]);
    const F8 px = load8(&mid.x[c]), py = load8(&mid.y[c]), pz = load8(&mid.z[c]);
    I8 bits;
    for (int l = 0; l < 8; ++l) bits[l] = nbr[c + l];
    // Neighbour k of column c (kNeighbourOffsets): (0,+1) (1,+1) (1,0) (0,-1) (-1,-1) (-1,0).
    const SoaRow* row_of[6] = {&mid, &down, &down, &mid, &up, &up};
    const int dc[6] = {1, 1, 0, -1, -1, 0};
    F8 res[6];
    I8 count = I8{} + 0;
    for (int k = 0; k < 6; ++k) {
      const SoaRow& q = *row_of[k];
      const F8 e = nx * (load8(&q.x[c + dc[k]]) - px) + ny * (load8(&q.y[c + dc[k]]) - py) +
                   nz * (load8(&q.z[c + dc[k]]) - pz);
      const F8 a = e < F8{} ? -e : e;  // |e| (e = -0 gives +0 either way below: 0 < 0 fails)
      const I8 ok = ((bits >> k) & 1) != 0 && a < inf;  // has the neighbour, finite residual
      res[k] = ok ? a : inf;
      count -= ok;  // ok lanes are -1
    }
    auto order2 = [](F8& a, F8& b) {
      const F8 lo = a < b ? a : b, hi = a < b ? b : a;
      a = lo;
      b = hi;
    };
    order2(res[1], res[2]); order2(res[4], res[5]); order2(res[0], res[2]);
    order2(res[3], res[5]); order2(res[0], res[1]); order2(res[3], res[4]);
    order2(res[1], res[4]); order2(res[0], res[3]); order2(res[2], res[5]);
    order2(res[1], res[3]); order2(res[2], res[4]); order2(res[2], res[3]);
    const F8 half = splat8(0.5f);
    const F8 med = count == 3 ? res[1]
                   : count == 4 ? half * (res[1] + res[2])
                   : count == 5 ? res[2]
                                : half * (res[2] + res[3]);
    const I8 normal_ok = (nx < F8{} ? -nx : nx) < inf && (ny < F8{} ? -ny : ny) < inf &&
                         (nz < F8{} ? -nz : nz) < inf;
    const F8 r = normal_ok && count >= 3 ? med : splat8(NAN);
    std::memcpy(out + c, &r, sizeof r);
  }
  return c;
}

/// The k-th smallest (0-based) of the finite floats among res[0, n) (all non-negative), by
/// radix selection on their bit patterns (for non-negative floats the unsigned order is the
/// numeric order): exactly std::nth_element's element, in three counting passes of 11, 11 and
/// 10 bits. The first pass also gathers the finite values into `bits` (returning their count
/// in `m`), and each later pass keeps only the values of the chosen bucket at the front of
/// `bits`, so it reads those alone. Returns the (m / 2)-th, the median.
float median_of_finite(const float* res, size_t n, std::vector<uint32_t>& bits, size_t& m) {
  uint32_t hist[2048];
  std::memset(hist, 0, sizeof hist);
  m = 0;
  for (size_t v = 0; v < n; ++v) {
    if (!std::isfinite(res[v])) continue;
    uint32_t b;
    std::memcpy(&b, &res[v], sizeof b);
    bits[m++] = b;
    ++hist[b >> 21];
  }
  if (m < 10) return 0.0f;
  size_t k = m / 2;
  uint32_t d = 0;
  while (k >= hist[d]) k -= hist[d++];
  uint32_t prefix = d << 21;
  // Second digit (bits 10-20) over the values whose top 11 bits are `prefix`'s.
  std::memset(hist, 0, sizeof hist);
  size_t kept = 0;
  for (size_t i = 0; i < m; ++i) {
    const uint32_t b = bits[i];
    if ((b >> 21) != (prefix >> 21)) continue;
    bits[kept++] = b;
    ++hist[(b >> 10) & 2047u];
  }
  d = 0;
  while (k >= hist[d]) k -= hist[d++];
  prefix |= d << 10;
  // Last digit (bits 0-9).
  std::memset(hist, 0, 1024 * sizeof hist[0]);
  for (size_t i = 0; i < kept; ++i)
    if ((bits[i] >> 10) == (prefix >> 10)) ++hist[bits[i] & 1023u];
  d = 0;
  while (k >= hist[d]) k -= hist[d++];
  prefix |= d;
  float out;
  std::memcpy(&out, &prefix, sizeof out);
  return out;
}

}  // namespace

void noise_residuals(const Exec& exec, const Scan& scan, const Mesh& mesh,
                     const Normals& normals, float* out) {
  const int rows = scan.rows, cols = scan.cols;
  const float* xyz = scan.xyz.data();
  const float* nrm = normals.n.data();
  const uint8_t* nbr = mesh.nbr.data();
  int delta[6];
  for (int k = 0; k < 6; ++k) delta[k] = kNeighbourOffsets[k][0] * cols + kNeighbourOffsets[k][1];
  detail::for_each_row_block(exec, rows, cols, [&](int r0, int r1) {
    // Rows r-1, r, r+1 as x/y/z rows, rolled down the block; row r's normals likewise.
    SoaRow rows3[3], n;
    int window = -1;  // the row rows3 is centred on
    for (int r = r0; r < r1; ++r) {
      const size_t row_start = static_cast<size_t>(r) * cols;
      int c = 0;
      if (r > 0 && r + 1 < rows && cols > 2) {
        if (window != r - 1) {
          rows3[0].fill(xyz + 3 * (row_start - cols), cols);
          rows3[1].fill(xyz + 3 * row_start, cols);
        } else {
          std::swap(rows3[0], rows3[1]);
          std::swap(rows3[1], rows3[2]);
        }
        rows3[2].fill(xyz + 3 * (row_start + cols), cols);
        window = r;
        n.fill(nrm + 3 * row_start, cols);
        out[row_start] = vertex_residual(row_start, r, 0, rows, cols, delta, xyz, nrm, nbr);
        c = residual_row8(rows3[0], rows3[1], rows3[2], n, nbr + row_start, 1, cols - 1,
                          out + row_start);
      }
      for (; c < cols; ++c) {
        const size_t v = row_start + c;
        out[v] = vertex_residual(v, r, c, rows, cols, delta, xyz, nrm, nbr);
      }
    }
  });
}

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
  float* out = res.data();
  noise_residuals(exec, scan, mesh, normals, out);
  // Compaction and the median are serial: identical on every back-end.
  if (bits.size() < n) bits.resize(n);
  size_t m = 0;
  const float median = median_of_finite(out, n, bits, m);
  if (m < 10) return 0.0;
  return median / 0.954;
}

}  // namespace dualmap
