// CPU row loop of the PCA normals; see kernels/normals_pca_rows.hpp.
#include "kernels/normals_pca_rows.hpp"

#include <immintrin.h>

#include <cmath>
#include <cstring>
#include <vector>

namespace dualmap::detail {
namespace {

using gpu::vec3;

/// Lanes of the moment sums: 8 consecutive vertices of a row (GCC vector extension; without
/// AVX the compiler splits it into two SSE halves). Element-wise IEEE arithmetic: each lane
/// rounds exactly as the scalar code does.
constexpr int kLanes = 8;
typedef float Lanes __attribute__((vector_size(kLanes * sizeof(float))));

// (A macro, not a function: passing or returning 32-byte vectors changes the ABI without AVX.)
#define DUALMAP_LOAD_LANES(p) \
  ({                          \
    Lanes v_;                 \
    std::memcpy(&v_, (p), sizeof v_); \
    v_;                       \
  })

/// Four lanes of floats / of comparison masks (GCC vector extensions, SSE2 registers).
typedef float F4 __attribute__((vector_size(16)));
typedef int32_t I4 __attribute__((vector_size(16)));

inline F4 splat(float x) { return F4{x, x, x, x}; }
inline F4 abs4(F4 a) { return (F4)((I4)a & 0x7fffffff); }
inline F4 max4(F4 a, F4 b) { return a > b ? a : b; }  // max_of, lane by lane
inline F4 sqrt4(F4 a) { return _mm_sqrt_ps(a); }       // correctly rounded, as std::sqrt

/// gpu::pca_eigen (with sym3_eigenvalues and sym3_eigenvector) for four windows at once: the same IEEE operations in the same order, each
/// early return a lane mask; acos and cos are the library's, called per lane.
struct PcaEigen4 {
  F4 nx, ny, nz, e0, e1, e2;
  I4 ok;
};

inline PcaEigen4 pca_eigen4(F4 sx, F4 sy, F4 sz, F4 a00, F4 a01, F4 a02, F4 a11, F4 a12,
                            F4 a22, float count) {
  const F4 inv = splat(1.0f / count);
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
  std::vector<float> soa;       // x, y, z planes of rows [ra, rb), cols each
  std::vector<uint64_t> bits;   // H and V bit rows of rows [ra, rb), `words` each
  std::vector<uint8_t> fast;    // per column of the current row: window fully connected
};
thread_local Scratch t_scratch;

/// w consecutive bits of a padded bit row starting at bit `pos` (bit 64 + c is column c).
inline uint32_t bits_at(const uint64_t* row, int pos, uint32_t mask) {
  const int wi = pos >> 6, off = pos & 63;
  uint64_t v = row[wi] >> off;
  if (off != 0) v |= row[wi + 1] << (64 - off);
  return static_cast<uint32_t>(v) & mask;
}

}  // namespace

void run_pca_row_block(const PcaRowArgs& a, int r0, int r1) {
  const gpu::NormalParamsGpu prm = a.prm;
  const int rows = static_cast<int>(prm.rows), cols = static_cast<int>(prm.cols);
  const int w = static_cast<int>(prm.window), half = w / 2;
  if (r0 >= r1 || cols <= 0) return;
  const int ra = r0 - half < 0 ? 0 : r0 - half;
  const int rb = r1 + half > rows ? rows : r1 + half;
  const int nr = rb - ra;
  const size_t plane = static_cast<size_t>(nr) * static_cast<size_t>(cols);
  // Bit rows: one zero word, the columns from bit 64 on, then at least one zero word.
  const int words = (cols + 63) / 64 + 2;
  Scratch& sc = t_scratch;
  if (sc.soa.size() < 3 * plane) sc.soa.resize(3 * plane);
  if (sc.bits.size() < 2 * static_cast<size_t>(nr) * words) sc.bits.resize(2 * static_cast<size_t>(nr) * words);
  if (sc.fast.size() < static_cast<size_t>(cols)) sc.fast.resize(static_cast<size_t>(cols));
  float* X = sc.soa.data();
  float* Y = X + plane;
  float* Z = Y + plane;
  const float* xyz = a.xyz;
  const uint8_t* nbr = a.nbr;
  for (int gr = ra; gr < rb; ++gr) {
    const size_t src = static_cast<size_t>(gr) * cols, dst = static_cast<size_t>(gr - ra) * cols;
    for (int c = 0; c < cols; ++c) {
      X[dst + c] = xyz[3 * (src + c)];
      Y[dst + c] = xyz[3 * (src + c) + 1];
      Z[dst + c] = xyz[3 * (src + c) + 2];
    }
    // H bit c: edges (0,+1) at c and (0,-1) at c+1; V bit c: edges (+1,0) at c and (-1,0) at
    // (gr+1, c) (bit order of kNeighbourOffsets: 0 (0,+1), 2 (+1,0), 3 (0,-1), 5 (-1,0)).
    uint64_t* h = sc.bits.data() + static_cast<size_t>(gr - ra) * 2 * words;
    uint64_t* v = h + words;
    std::memset(h, 0, 2 * words * sizeof(uint64_t));
    for (int c = 0; c < cols; ++c) {
      const uint32_t b = nbr[src + c];
      const bool right = c + 1 < cols && (b & 1u) && (nbr[src + c + 1] >> 3 & 1u);
      const bool down = gr + 1 < rows && (b >> 2 & 1u) && (nbr[src + cols + c] >> 5 & 1u);
      h[(64 + c) >> 6] |= uint64_t(right) << ((64 + c) & 63);
      v[(64 + c) >> 6] |= uint64_t(down) << ((64 + c) & 63);
    }
  }
  const uint32_t hmask = (1u << (w - 1)) - 1u;  // the w - 1 edges along a window row
  uint8_t* fast = sc.fast.data();
  // A full window has w * w points; with fewer than min_points the element function says NaN.
  const bool full_window_suffices = static_cast<gpu::uint>(w * w) >= prm.min_points;
  for (int r = r0; r < r1; ++r) {
    // Fully connected window: every window row is one horizontal chain and the centre column
    // one vertical chain, so every cell is reachable from the centre (pca_window_reach's set
    // is the whole window, count = w * w). Needs the window inside the grid.
    const bool rows_in = r - half >= 0 && r + half < rows;
    for (int c = 0; c < cols; ++c) {
      bool ok = full_window_suffices && rows_in && c - half >= 0 && c + half < cols;
      if (ok) {
        for (int lr = 0; lr < w && ok; ++lr) {
          const uint64_t* h = sc.bits.data() + static_cast<size_t>(r + lr - half - ra) * 2 * words;
          ok = bits_at(h, 64 + c - half, hmask) == hmask;
          if (ok && lr + 1 < w) ok = (h[words + ((64 + c) >> 6)] >> ((64 + c) & 63)) & 1u;
        }
      }
      fast[c] = ok;
    }
    const size_t row_i = static_cast<size_t>(r) * cols;
    const size_t row_l = static_cast<size_t>(r - ra) * cols;
    int c = 0;
    while (c < cols) {
      bool group = c + kLanes <= cols;
      for (int k = 0; k < kLanes && group; ++k) group = fast[c + k];
      if (!group) {
        gpu::vec3 n;
        gpu::normal_at(xyz, nullptr, nbr, static_cast<gpu::uint>(r), static_cast<gpu::uint>(c),
                       prm, n, a.planarity[row_i + c]);
        gpu::store_point(a.normal, static_cast<gpu::uint>(row_i + c), n);
        ++c;
        continue;
      }
      // normal_pca's sums for lanes c .. c + kLanes - 1, all windows full.
      const Lanes px = DUALMAP_LOAD_LANES(X + row_l + c), py = DUALMAP_LOAD_LANES(Y + row_l + c),
                  pz = DUALMAP_LOAD_LANES(Z + row_l + c);
      const Lanes zero = px - px;  // GCC: no splat constructor; px - px is 0 (fast => finite)
      Lanes sx = zero, sy = zero, sz = zero;
      Lanes m00 = zero, m01 = zero, m02 = zero, m11 = zero, m12 = zero, m22 = zero;
      for (int lr = 0; lr < w; ++lr) {
        const size_t o = static_cast<size_t>(r + lr - half - ra) * cols + (c - half);
        for (int lc = 0; lc < w; ++lc) {
          const Lanes dx = DUALMAP_LOAD_LANES(X + o + lc) - px;
          const Lanes dy = DUALMAP_LOAD_LANES(Y + o + lc) - py;
          const Lanes dz = DUALMAP_LOAD_LANES(Z + o + lc) - pz;
          sx = sx + dx;
          sy = sy + dy;
          sz = sz + dz;
          m00 = m00 + dx * dx;
          m01 = m01 + dx * dy;
          m02 = m02 + dx * dz;
          m11 = m11 + dy * dy;
          m12 = m12 + dy * dz;
          m22 = m22 + dz * dz;
        }
      }
      // The end of normal_pca in two groups of four lanes (pca_eigen4), then pca_finish per lane.
      float acc[12][kLanes];
      std::memcpy(acc[0], &sx, sizeof sx);
      std::memcpy(acc[1], &sy, sizeof sy);
      std::memcpy(acc[2], &sz, sizeof sz);
      std::memcpy(acc[3], &m00, sizeof m00);
      std::memcpy(acc[4], &m01, sizeof m01);
      std::memcpy(acc[5], &m02, sizeof m02);
      std::memcpy(acc[6], &m11, sizeof m11);
      std::memcpy(acc[7], &m12, sizeof m12);
      std::memcpy(acc[8], &m22, sizeof m22);
      std::memcpy(acc[9], &px, sizeof px);
      std::memcpy(acc[10], &py, sizeof py);
      std::memcpy(acc[11], &pz, sizeof pz);
      for (int g = 0; g < kLanes; g += 4) {
        F4 v[9];
        for (int j = 0; j < 9; ++j) std::memcpy(&v[j], acc[j] + g, sizeof(F4));
        const PcaEigen4 e = pca_eigen4(v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8],
                                       float(w * w));
        for (int k = 0; k < 4; ++k) {
          const size_t i = row_i + c + g + k;
          const vec3 p{acc[9][g + k], acc[10][g + k], acc[11][g + k]};
          gpu::vec3 n = {gpu::nan_value(), gpu::nan_value(), gpu::nan_value()};
          float pl = gpu::nan_value();
          if (!gpu::all_finite(p)) {  // normal_at: an invalid vertex has no normal
            gpu::normal_at(xyz, nullptr, nbr, static_cast<gpu::uint>(r),
                           static_cast<gpu::uint>(c + g + k), prm, n, pl);
          } else if (e.ok[k]) {
            gpu::pca_finish(vec3{e.nx[k], e.ny[k], e.nz[k]}, vec3{e.e0[k], e.e1[k], e.e2[k]}, p,
                            prm, n, pl);
          }
          a.planarity[i] = pl;
          gpu::store_point(a.normal, static_cast<gpu::uint>(i), n);
        }
      }
      c += kLanes;
    }
  }
}

}  // namespace dualmap::detail
