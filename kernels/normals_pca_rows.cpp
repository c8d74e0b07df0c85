// CPU row loop of the PCA normals; see kernels/normals_pca_rows.hpp.
#include "kernels/normals_pca_rows.hpp"

#include "kernels/mesh.hpp"

#include <cmath>
#include <cstring>
#include <vector>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace dualmap::detail {

#if defined(__SSE2__)
namespace {

using gpu::uint;
using gpu::vec3;

/// Four lanes of floats / of comparison masks (GCC vector extensions, SSE registers). The
/// arithmetic is element-wise IEEE: each lane rounds exactly as the scalar code does.
typedef float F4 __attribute__((vector_size(16)));
typedef int32_t I4 __attribute__((vector_size(16)));
constexpr int kLanes = 4;
constexpr int kPad = DUALMAP_PCA_MAX_WINDOW / 2;  // columns of padding left (and right, plus
                                                  // kLanes: a row's last group reads past it)

inline F4 splat(float x) { return F4{x, x, x, x}; }
inline F4 load4(const float* p) {
  F4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline F4 abs4(F4 a) { return (F4)((I4)a & 0x7fffffff); }
inline F4 max4(F4 a, F4 b) { return a > b ? a : b; }  // max_of, lane by lane
inline F4 sqrt4(F4 a) { return _mm_sqrt_ps(a); }       // correctly rounded, as std::sqrt

/// gpu::pca_eigen (with sym3_eigenvalues and sym3_eigenvector) for four windows at once: the
/// same IEEE operations in the same order, each early return a lane mask; acos and cos are the
/// library's, called per lane.
struct PcaEigen4 {
  F4 nx, ny, nz, e0, e1, e2;
  I4 ok;
};

PcaEigen4 pca_eigen4(F4 sx, F4 sy, F4 sz, F4 a00, F4 a01, F4 a02, F4 a11, F4 a12, F4 a22,
                     F4 count) {
  const F4 inv = splat(1.0f) / count;
  const F4 mx = sx * inv, my = sy * inv, mz = sz * inv;
  a00 = a00 - mx * sx;
  a01 = a01 - mx * sy;
  a02 = a02 - mx * sz;
  a11 = a11 - my * sy;
  a12 = a12 - my * sz;
  a22 = a22 - mz * sz;
  const F4 big = max4(max4(max4(abs4(a00), abs4(a11)), max4(abs4(a22), abs4(a01))),
                      max4(abs4(a02), abs4(a12)));
  I4 ok = (big > splat(0.0f)) & (big < splat(3.0e38f));
  const F4 sc = splat(1.0f) / big;
  a00 = a00 * sc;
  a01 = a01 * sc;
  a02 = a02 * sc;
  a11 = a11 * sc;
  a12 = a12 * sc;
  a22 = a22 * sc;
  // sym3_eigenvalues
  const F4 q = (a00 + a11 + a22) / splat(3.0f);
  const F4 b00 = a00 - q, b11 = a11 - q, b22 = a22 - q;
  const F4 off = a01 * a01 + a02 * a02 + a12 * a12;
  const F4 p2 = b00 * b00 + b11 * b11 + b22 * b22 + splat(2.0f) * off;
  const I4 spread = p2 > splat(0.0f);
  const F4 p = sqrt4(p2 / splat(6.0f));
  const F4 det = b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02) +
                 a02 * (a01 * a12 - b11 * a02);
  F4 r = det / (splat(2.0f) * p * p * p);
  r = r < splat(-1.0f) ? splat(-1.0f) : (r > splat(1.0f) ? splat(1.0f) : r);
  F4 c_max, c_min;
  for (int k = 0; k < 4; ++k) {
    const float phi = std::acos(r[k]) / 3.0f;
    c_max[k] = std::cos(phi);
    c_min[k] = std::cos(phi + 2.0943951023931953f);
  }
  const F4 l_max = q + splat(2.0f) * p * c_max;
  const F4 l_min = q + splat(2.0f) * p * c_min;
  const F4 l_mid = splat(3.0f) * q - l_max - l_min;
  const F4 mid_lo = l_mid > l_min ? l_mid : l_min;
  PcaEigen4 out;
  out.e0 = spread ? l_min : q;
  out.e1 = spread ? (mid_lo < l_max ? mid_lo : l_max) : q;
  out.e2 = spread ? l_max : q;
  ok &= out.e1 > splat(1.0e-5f) * out.e2;
  // sym3_eigenvector(m, e0)
  const F4 lam = out.e0;
  const F4 r0x = a00 - lam, r0y = a01, r0z = a02;
  const F4 r1x = a01, r1y = a11 - lam, r1z = a12;
  const F4 r2x = a02, r2y = a12, r2z = a22 - lam;
  const F4 c01x = r0y * r1z - r0z * r1y, c01y = r0z * r1x - r0x * r1z, c01z = r0x * r1y - r0y * r1x;
  const F4 c02x = r0y * r2z - r0z * r2y, c02y = r0z * r2x - r0x * r2z, c02z = r0x * r2y - r0y * r2x;
  const F4 c12x = r1y * r2z - r1z * r2y, c12y = r1z * r2x - r1x * r2z, c12z = r1x * r2y - r1y * r2x;
  const F4 d01 = c01x * c01x + c01y * c01y + c01z * c01z;
  const F4 d02 = c02x * c02x + c02y * c02y + c02z * c02z;
  const F4 d12 = c12x * c12x + c12y * c12y + c12z * c12z;
  F4 bx = c01x, by = c01y, bz = c01z, db = d01;
  I4 t = d02 > db;
  bx = t ? c02x : bx;
  by = t ? c02y : by;
  bz = t ? c02z : bz;
  db = t ? d02 : db;
  t = d12 > db;
  bx = t ? c12x : bx;
  by = t ? c12y : by;
  bz = t ? c12z : bz;
  db = t ? d12 : db;
  const I4 has = db > splat(0.0f);
  const F4 inv_len = splat(1.0f) / sqrt4(db);
  const F4 zero = splat(0.0f);
  out.nx = has ? bx * inv_len : zero;
  out.ny = has ? by * inv_len : zero;
  out.nz = has ? bz * inv_len : zero;
  ok &= (out.nx * out.nx + out.ny * out.ny + out.nz * out.nz) > zero;
  out.ok = ok;
  return out;
}

/// Per-thread scratch, grown once and reused across calls.
struct Scratch {
  std::vector<float> soa;       // x, y, z planes: rows r0 - half .. r1 + half, padded columns
  std::vector<uint64_t> bits;   // per row: H, V and the six edge directions, `words` each
  std::vector<uint32_t> reach;  // per column of the current row: window reach words, count
};
thread_local Scratch t_scratch;

/// w consecutive bits of a padded bit row starting at bit `pos` (bit 64 + c is column c).
inline uint32_t bits_at(const uint64_t* row, int pos, uint32_t mask) {
  const int wi = pos >> 6, off = pos & 63;
  uint64_t v = row[wi] >> off;
  if (off != 0) v |= row[wi + 1] << (64 - off);
  return static_cast<uint32_t>(v) & mask;
}

constexpr int kPlanes = 8;  // H, V, then edge direction k at 2 + k

}  // namespace

void run_pca_row_block(const PcaRowArgs& a, int r0, int r1) {
  const gpu::NormalParamsGpu prm = a.prm;
  const int rows = static_cast<int>(prm.rows), cols = static_cast<int>(prm.cols);
  const int w = static_cast<int>(prm.window), half = w / 2;
  if (r0 >= r1 || cols <= 0) return;
  // Local rows: grid row gr is local row gr - (r0 - half); rows outside the grid stay zero
  // (never reached: they have no edges). Columns: local column c + kPad.
  const int ra = r0 - half, nr = r1 + half - ra;
  const size_t stride = static_cast<size_t>(cols) + 2 * kPad + kLanes;
  const size_t plane = static_cast<size_t>(nr) * stride;
  const int words = (cols + 63) / 64 + 2;  // a zero word, the columns from bit 64, a zero word
  const size_t row_bits = static_cast<size_t>(kPlanes) * words;
  Scratch& sc = t_scratch;
  if (sc.soa.size() < 3 * plane) sc.soa.resize(3 * plane);
  if (sc.bits.size() < nr * row_bits) sc.bits.resize(nr * row_bits);
  if (sc.reach.size() < static_cast<size_t>(cols + kLanes) * (DUALMAP_PCA_MAX_WINDOW + 1))
    sc.reach.resize(static_cast<size_t>(cols + kLanes) * (DUALMAP_PCA_MAX_WINDOW + 1));
  float* X = sc.soa.data();
  float* Y = X + plane;
  float* Z = Y + plane;
  std::memset(sc.bits.data(), 0, nr * row_bits * sizeof(uint64_t));
  const float* xyz = a.xyz;
  const uint8_t* nbr = a.nbr;
  for (int lr = 0; lr < nr; ++lr) {
    const int gr = ra + lr;
    float* x = X + lr * stride;
    float* y = Y + lr * stride;
    float* z = Z + lr * stride;
    if (gr < 0 || gr >= rows) {
      std::memset(x, 0, stride * sizeof(float));
      std::memset(y, 0, stride * sizeof(float));
      std::memset(z, 0, stride * sizeof(float));
      continue;
    }
    for (size_t k = 0; k < stride; ++k)
      if (k < kPad || k >= kPad + static_cast<size_t>(cols)) x[k] = y[k] = z[k] = 0.0f;
    const size_t src = static_cast<size_t>(gr) * cols;
    for (int c = 0; c < cols; ++c) {
      x[kPad + c] = xyz[3 * (src + c)];
      y[kPad + c] = xyz[3 * (src + c) + 1];
      z[kPad + c] = xyz[3 * (src + c) + 2];
    }
    // H bit c: edges (0,+1) at c and (0,-1) at c+1; V bit c: edges (+1,0) at c and (-1,0) at
    // (gr+1, c) (bit order of kNeighbourOffsets: 0 (0,+1), 2 (+1,0), 3 (0,-1), 5 (-1,0)).
    // Planes 2..7: bit c = edge k of vertex c, for the edges that stay in the grid (a mesh
    // from build_mesh has no others).
    uint64_t* b = sc.bits.data() + lr * row_bits;
    for (int c = 0; c < cols; ++c) {
      const uint32_t m = nbr[src + c];
      const bool right = c + 1 < cols && (m & 1u) && (nbr[src + c + 1] >> 3 & 1u);
      const bool down = gr + 1 < rows && (m >> 2 & 1u) && (nbr[src + cols + c] >> 5 & 1u);
      const int wi = (64 + c) >> 6;
      const int bit = (64 + c) & 63;
      b[wi] |= uint64_t(right) << bit;
      b[words + wi] |= uint64_t(down) << bit;
      for (int k = 0; k < 6; ++k) {
        const int rr = gr + kNeighbourOffsets[k][0], cc = c + kNeighbourOffsets[k][1];
        const bool in = rr >= 0 && rr < rows && cc >= 0 && cc < cols;
        b[(2 + k) * words + wi] |= uint64_t((m >> k & 1u) && in) << bit;
      }
    }
  }
  const uint32_t full = (1u << w) - 1u;
  const uint32_t hmask = (1u << (w - 1)) - 1u;  // the w - 1 edges along a window row
  const size_t rstride = DUALMAP_PCA_MAX_WINDOW + 1;  // reach words of a column, then count
  uint32_t* reach = sc.reach.data();
  for (int c = cols; c < cols + kLanes; ++c)  // lanes past the row's end: nothing reached
    for (size_t j = 0; j < rstride; ++j) reach[c * rstride + j] = 0u;
  for (int r = r0; r < r1; ++r) {
    const int lrow = r - ra;  // local row of r
    const bool rows_in = r - half >= 0 && r + half < rows;
    // Per column: the window cells reached from the centre (pca_window_reach's set), and
    // their count; an invalid centre reaches nothing.
    for (int c = 0; c < cols; ++c) {
      uint32_t* rc = reach + c * rstride;
      const vec3 p{X[lrow * stride + kPad + c], Y[lrow * stride + kPad + c], Z[lrow * stride + kPad + c]};
      if (!gpu::all_finite(p)) {
        for (int lr = 0; lr < w; ++lr) rc[lr] = 0u;
        rc[rstride - 1] = 0u;
        continue;
      }
      // Fully connected window: every window row is one horizontal chain and the centre
      // column one vertical chain, so every cell is reachable from the centre.
      bool fast = rows_in && c - half >= 0 && c + half < cols;
      for (int lr = 0; lr < w && fast; ++lr) {
        const uint64_t* b = sc.bits.data() + static_cast<size_t>(lrow + lr - half) * row_bits;
        fast = bits_at(b, 64 + c - half, hmask) == hmask;
        if (fast && lr + 1 < w) fast = (b[words + ((64 + c) >> 6)] >> ((64 + c) & 63)) & 1u;
      }
      if (fast) {
        for (int lr = 0; lr < w; ++lr) rc[lr] = full;
        rc[rstride - 1] = static_cast<uint32_t>(w * w);
        continue;
      }
      uint e[6][DUALMAP_PCA_MAX_WINDOW];
      for (int lr = 0; lr < w; ++lr) {
        const uint64_t* b = sc.bits.data() + static_cast<size_t>(lrow + lr - half) * row_bits;
        for (int k = 0; k < 6; ++k) e[k][lr] = bits_at(b + (2 + k) * words, 64 + c - half, full);
      }
      uint rw[DUALMAP_PCA_MAX_WINDOW];
      gpu::pca_reach_from_edges(e, w, rw);
      uint32_t count = 0;
      for (int lr = 0; lr < w; ++lr) {
        rc[lr] = rw[lr];
        count += static_cast<uint32_t>(gpu::bit_count(rw[lr]));
      }
      rc[rstride - 1] = count;
    }
    const size_t row_i = static_cast<size_t>(r) * cols;
    for (int c = 0; c < cols; c += kLanes) {
      // normal_pca's sums for the lanes c .. c + 3, each over its reached cells in row-major
      // order; an unreached cell adds +0 (bit-identical to skipping it: the sums start at +0
      // and never become -0).
      bool all_full = true;
      I4 count_i;
      for (int k = 0; k < kLanes; ++k) {
        count_i[k] = static_cast<int32_t>(reach[(c + k) * rstride + rstride - 1]);
        all_full = all_full && count_i[k] == w * w;
      }
      const size_t o0 = static_cast<size_t>(lrow) * stride + kPad + c;
      const F4 px = load4(X + o0), py = load4(Y + o0), pz = load4(Z + o0);
      const F4 zero = splat(0.0f);
      F4 sx = zero, sy = zero, sz = zero;
      F4 m00 = zero, m01 = zero, m02 = zero, m11 = zero, m12 = zero, m22 = zero;
      // One window point's offsets into the sums and second moments (same order as the
      // element function's, so the results stay bit-identical).
      const auto add = [&](const F4& dx, const F4& dy, const F4& dz) {
        sx = sx + dx;
        sy = sy + dy;
        sz = sz + dz;
        m00 = m00 + dx * dx;
        m01 = m01 + dx * dy;
        m02 = m02 + dx * dz;
        m11 = m11 + dy * dy;
        m12 = m12 + dy * dz;
        m22 = m22 + dz * dz;
      };
      if (all_full) {
        for (int lr = 0; lr < w; ++lr) {
          const size_t o = static_cast<size_t>(lrow + lr - half) * stride + kPad + c - half;
          for (int lc = 0; lc < w; ++lc) {
            const F4 dx = load4(X + o + lc) - px;
            const F4 dy = load4(Y + o + lc) - py;
            const F4 dz = load4(Z + o + lc) - pz;
            add(dx, dy, dz);
          }
        }
      } else {
        for (int lr = 0; lr < w; ++lr) {
          I4 words_lr;
          for (int k = 0; k < kLanes; ++k)
            words_lr[k] = static_cast<int32_t>(reach[(c + k) * rstride + lr]);
          if ((words_lr[0] | words_lr[1] | words_lr[2] | words_lr[3]) == 0) continue;
          const size_t o = static_cast<size_t>(lrow + lr - half) * stride + kPad + c - half;
          for (int lc = 0; lc < w; ++lc) {
            const I4 in = ((words_lr >> lc) & 1) != 0;
            const F4 dx = in ? load4(X + o + lc) - px : zero;
            const F4 dy = in ? load4(Y + o + lc) - py : zero;
            const F4 dz = in ? load4(Z + o + lc) - pz : zero;
            add(dx, dy, dz);
          }
        }
      }
      F4 count_f;
      for (int k = 0; k < kLanes; ++k) count_f[k] = static_cast<float>(count_i[k]);
      // The end of normal_pca (pca_eigen in lanes, then pca_finish per lane).
      const PcaEigen4 e = pca_eigen4(sx, sy, sz, m00, m01, m02, m11, m12, m22, count_f);
      for (int k = 0; k < kLanes && c + k < cols; ++k) {
        const size_t i = row_i + c + k;
        vec3 n = {gpu::nan_value(), gpu::nan_value(), gpu::nan_value()};
        float pl = gpu::nan_value();
        // Invalid centre: count 0, NaN as normal_at; too few points: NaN as normal_pca.
        if (static_cast<uint>(count_i[k]) >= prm.min_points && count_i[k] > 0 && e.ok[k])
          gpu::pca_finish(vec3{e.nx[k], e.ny[k], e.nz[k]}, vec3{e.e0[k], e.e1[k], e.e2[k]},
                          vec3{px[k], py[k], pz[k]}, prm, n, pl);
        a.planarity[i] = pl;
        gpu::store_point(a.normal, static_cast<uint>(i), n);
      }
    }
  }
}

#else  // no SSE2: the element function per vertex

void run_pca_row_block(const PcaRowArgs& a, int r0, int r1) {
  for (int r = r0; r < r1; ++r)
    for (int c = 0; c < static_cast<int>(a.prm.cols); ++c) {
      const size_t i = static_cast<size_t>(r) * a.prm.cols + c;
      gpu::vec3 n;
      gpu::normal_at(a.xyz, nullptr, a.nbr, gpu::uint(r), gpu::uint(c), a.prm, n, a.planarity[i]);
      gpu::store_point(a.normal, gpu::uint(i), n);
    }
}

#endif

}  // namespace dualmap::detail
