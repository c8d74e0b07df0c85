// CPU row loop of the PCA normals; see kernels/normals_pca_rows.hpp.
#include "kernels/normals_pca_rows.hpp"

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
      for (int k = 0; k < kLanes; ++k) {
        const vec3 p{px[k], py[k], pz[k]};
        gpu::vec3 n;
        if (!gpu::all_finite(p)) {  // normal_at: an invalid vertex has no normal
          gpu::normal_at(xyz, nullptr, nbr, static_cast<gpu::uint>(r),
                         static_cast<gpu::uint>(c + k), prm, n, a.planarity[row_i + c + k]);
          gpu::store_point(a.normal, static_cast<gpu::uint>(row_i + c + k), n);
          continue;
        }
        const gpu::Sym3 m{m00[k], m01[k], m02[k], m11[k], m12[k], m22[k]};
        gpu::pca_normal_from_sums(vec3{sx[k], sy[k], sz[k]}, m, gpu::uint(w * w), p, prm, n,
                                  a.planarity[row_i + c + k]);
        gpu::store_point(a.normal, static_cast<gpu::uint>(row_i + c + k), n);
      }
      c += kLanes;
    }
  }
}

}  // namespace dualmap::detail
