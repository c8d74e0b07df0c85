// CPU row loop of the PCA normals; see kernels/normals_pca_rows.hpp.
#include "kernels/normals_pca_rows.hpp"

#include "kernels/mesh.hpp"
#include "kernels/normals_pca_lanes.hpp"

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

/// Four SSE lanes (GCC vector extensions) for kernels/normals_pca_lanes.hpp.
struct Lanes4 {
  static constexpr int kLanes = 4;
  typedef float F __attribute__((vector_size(16)));
  typedef int32_t I __attribute__((vector_size(16)));
  static F sqrt(F a) { return _mm_sqrt_ps(a); }  // correctly rounded, as std::sqrt
};
constexpr int kPad = DUALMAP_PCA_MAX_WINDOW / 2;  // columns of padding left (and right, plus
                                                  // kPcaMaxLanes: a row's last group reads past it)

/// Per-thread scratch, grown once and reused across calls.
struct Scratch {
  std::vector<float> soa;       // x, y, z planes: rows r0 - half .. r1 + half, padded columns
  std::vector<uint64_t> bits;   // per row: H, V and the six edge directions, `words` each
  std::vector<uint32_t> reach;  // per column of the current row: window reach words, count
  std::vector<uint64_t> fast;   // per word of the current row: fully connected windows
};
thread_local Scratch t_scratch;

/// w consecutive bits of a padded bit row starting at bit `pos` (bit 64 + c is column c).
inline uint32_t bits_at(const uint64_t* row, int pos, uint32_t mask) {
  const int wi = pos >> 6, off = pos & 63;
  uint64_t v = row[wi] >> off;
  if (off != 0) v |= row[wi + 1] << (64 - off);
  return static_cast<uint32_t>(v) & mask;
}

/// Word i of a padded bit row shifted by t bits (bit j of the result = bit j + t of the row,
/// |t| < 64; the row's first and last words are zero).
inline uint64_t shifted_word(const uint64_t* row, int i, int t) {
  if (t > 0) return (row[i] >> t) | (row[i + 1] << (64 - t));
  if (t < 0) return (row[i] << -t) | (row[i - 1] >> (64 + t));
  return row[i];
}

/// Bit k of each of the 8 bytes of `bytes` (byte j = column j) as bits 0..7: the masked bits
/// sit 8 apart, and the multiplication moves byte j's to bit 56 + j without overlap or carry.
inline uint64_t byte_bits(uint64_t bytes, int k) {
  return (((bytes >> k) & 0x0101010101010101ull) * 0x0102040810204080ull) >> 56;
}

constexpr int kPlanes = 8;  // H, V, then edge direction k at 2 + k

/// Largest window whose cells fit one word in reach_packed (a byte per window row).
constexpr int kPackedWindowMax = 7;

/// gpu::pca_reach_from_edges (the same arguments) for w <= kPackedWindowMax with the whole
/// window in one word: window row lr is byte lr (bit lc = column lc, bit 7 always clear), each
/// edge direction one word, so a dilation step is six shifts: (0,+1) << 1, (0,-1) >> 1,
/// (+1,0) << 8, (+1,+1) << 9, (-1,0) >> 8, (-1,-1) >> 9 (the element function's row moves).
/// The reachable set is unique, so it is the element function's to the bit, however the
/// fixpoint is reached.
inline void reach_packed(const uint e_rows[6][DUALMAP_PCA_MAX_WINDOW], int w,
                         uint32_t reach[DUALMAP_PCA_MAX_WINDOW]) {
  const int half = w / 2;
  uint64_t inside = 0;  // every cell of the window
  uint64_t e[6] = {0, 0, 0, 0, 0, 0};
  for (int lr = 0; lr < w; ++lr) {
    inside |= uint64_t((1u << w) - 1u) << (8 * lr);
    for (int k = 0; k < 6; ++k) e[k] |= uint64_t(e_rows[k][lr]) << (8 * lr);
  }
  uint64_t r = uint64_t(1) << (8 * half + half);
  for (;;) {
    const uint64_t x = (r | ((r & e[0]) << 1) | ((r & e[3]) >> 1) | ((r & e[2]) << 8) |
                        ((r & e[1]) << 9) | ((r & e[5]) >> 8) | ((r & e[4]) >> 9)) & inside;
    if (x == r) break;
    r = x;
  }
  for (int lr = 0; lr < w; ++lr) reach[lr] = static_cast<uint32_t>(r >> (8 * lr)) & 0xffu;
}

}  // namespace

void run_pca_row_block(const PcaRowArgs& a, int r0, int r1) {
  const gpu::NormalParamsGpu prm = a.prm;
  const int rows = static_cast<int>(prm.rows), cols = static_cast<int>(prm.cols);
  const int w = static_cast<int>(prm.window), half = w / 2;
  if (r0 >= r1 || cols <= 0) return;
  // Local rows: grid row gr is local row gr - (r0 - half); rows outside the grid stay zero
  // (never reached: they have no edges). Columns: local column c + kPad.
  const int ra = r0 - half, nr = r1 + half - ra;
  const size_t stride = static_cast<size_t>(cols) + 2 * kPad + kPcaMaxLanes;
  const size_t plane = static_cast<size_t>(nr) * stride;
  const int words = (cols + 63) / 64 + 2;  // a zero word, the columns from bit 64, a zero word
  const size_t row_bits = static_cast<size_t>(kPlanes) * words;
  Scratch& sc = t_scratch;
  if (sc.soa.size() < 3 * plane) sc.soa.resize(3 * plane);
  if (sc.bits.size() < nr * row_bits) sc.bits.resize(nr * row_bits);
  if (sc.reach.size() < static_cast<size_t>(cols + kPcaMaxLanes) * (DUALMAP_PCA_MAX_WINDOW + 1))
    sc.reach.resize(static_cast<size_t>(cols + kPcaMaxLanes) * (DUALMAP_PCA_MAX_WINDOW + 1));
  if (sc.fast.size() < static_cast<size_t>(words)) sc.fast.resize(words);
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
    for (int k = 0; k < kPad; ++k) x[k] = y[k] = z[k] = 0.0f;
    for (size_t k = kPad + static_cast<size_t>(cols); k < stride; ++k) x[k] = y[k] = z[k] = 0.0f;
    const size_t src = static_cast<size_t>(gr) * cols;
    for (int c = 0; c < cols; ++c) {
      x[kPad + c] = xyz[3 * (src + c)];
      y[kPad + c] = xyz[3 * (src + c) + 1];
      z[kPad + c] = xyz[3 * (src + c) + 2];
    }
    // Planes 2..7: bit c = edge k of vertex c, for the edges that stay in the grid (a mesh
    // from build_mesh has no others), 8 columns at a time (byte_bits).
    uint64_t* b = sc.bits.data() + lr * row_bits;
    for (int c = 0; c < cols; c += 8) {
      uint64_t bytes = 0;
      std::memcpy(&bytes, nbr + src + c, static_cast<size_t>(cols - c < 8 ? cols - c : 8));
      const int wi = (64 + c) >> 6, bit = (64 + c) & 63;
      for (int k = 0; k < 6; ++k) b[(2 + k) * words + wi] |= byte_bits(bytes, k) << bit;
    }
    for (int k = 0; k < 6; ++k) {
      uint64_t* plane_k = b + (2 + k) * words;
      const int rr = gr + kNeighbourOffsets[k][0], dc = kNeighbourOffsets[k][1];
      if (rr < 0 || rr >= rows) {
        std::memset(plane_k, 0, words * sizeof(uint64_t));
        continue;
      }
      const int edge_col = dc > 0 ? cols - 1 : 0;  // its edge leaves the grid
      if (dc != 0) plane_k[(64 + edge_col) >> 6] &= ~(uint64_t(1) << ((64 + edge_col) & 63));
    }
  }
  // H bit c: edges (0,+1) at c and (0,-1) at c+1; V bit c: edges (+1,0) at c and (-1,0) at
  // (gr+1, c) (bit order of kNeighbourOffsets: 0 (0,+1), 2 (+1,0), 3 (0,-1), 5 (-1,0)). V of
  // the last local row stays 0: no window row below it is ever asked for.
  for (int lr = 0; lr < nr; ++lr) {
    uint64_t* b = sc.bits.data() + lr * row_bits;
    const uint64_t* e0 = b + 2 * words;
    const uint64_t* e3 = b + 5 * words;
    for (int i = 0; i + 1 < words; ++i) b[i] = e0[i] & ((e3[i] >> 1) | (e3[i + 1] << 63));
    if (lr + 1 < nr) {
      const uint64_t* e2 = b + 4 * words;
      const uint64_t* e5_below = b + row_bits + 7 * words;
      for (int i = 0; i < words; ++i) b[words + i] = e2[i] & e5_below[i];
    }
  }
  const uint32_t full = (1u << w) - 1u;
  const size_t rstride = DUALMAP_PCA_MAX_WINDOW + 1;  // reach words of a column, then count
  uint32_t* reach = sc.reach.data();
  for (int c = cols; c < cols + kPcaMaxLanes; ++c)  // lanes past the row's end: nothing reached
    for (size_t j = 0; j < rstride; ++j) reach[c * rstride + j] = 0u;
  for (int r = r0; r < r1; ++r) {
    const int lrow = r - ra;  // local row of r
    // Per column: the window cells reached from the centre (pca_window_reach's set), and
    // their count.
    // Fully connected windows, 64 columns per word: every window row is one horizontal chain
    // (its w - 1 H bits) and the centre column one vertical chain (V of the rows above the
    // last), so every cell is reachable from the centre. Windows over the grid's border fail
    // the test by themselves (out-of-grid rows and columns have no bits). Such a window's
    // centre has edges, so its point is finite.
    uint64_t* fast_words = sc.fast.data();
    for (int i = 1; i + 1 < words; ++i) {
      uint64_t acc = ~uint64_t(0);
      for (int lr = 0; lr < w; ++lr) {
        const uint64_t* b = sc.bits.data() + static_cast<size_t>(lrow + lr - half) * row_bits;
        for (int t = -half; t < half; ++t) acc &= shifted_word(b, i, t);
        if (lr + 1 < w) acc &= b[words + i];
      }
      fast_words[i] = acc;
    }
    fast_words[0] = 0;
    fast_words[words - 1] = 0;
    // The row as the lane loop reads it (its reach words are filled next).
    const PcaLaneRow row{.x = X, .y = Y, .z = Z, .stride = stride, .pad = kPad, .lrow = lrow,
                         .half = half, .window = w, .cols = cols, .fast = fast_words,
                         .reach = reach, .rstride = rstride,
                         .row_i = static_cast<size_t>(r) * cols, .prm = prm,
                         .normal = a.normal, .planarity = a.planarity};
    // The other columns, found by their clear fast bits (a fully connected column needs no
    // reach words: the lane loop reads its fast bit): 8 at a time in AVX-512 lanes where the
    // CPU has them, else one by one.
    const bool reach_done = run_pca_reach_row_avx512(row, sc.bits.data(), row_bits, words, reach);
    for (int i = 1; i + 1 < words && !reach_done; ++i) {
      const int c0 = 64 * (i - 1);
      uint64_t other = ~fast_words[i];
      if (cols - c0 < 64) other &= (uint64_t(1) << (cols - c0)) - 1u;
      for (; other != 0; other &= other - 1) {
        const int c = c0 + __builtin_ctzll(other);
        uint32_t* rc = reach + c * rstride;
        const vec3 p{X[lrow * stride + kPad + c], Y[lrow * stride + kPad + c],
                     Z[lrow * stride + kPad + c]};
        if (!gpu::all_finite(p)) {  // an invalid centre reaches nothing
          for (int lr = 0; lr < w; ++lr) rc[lr] = 0u;
          rc[rstride - 1] = 0u;
          continue;
        }
        uint e[6][DUALMAP_PCA_MAX_WINDOW];
        for (int lr = 0; lr < w; ++lr) {
          const uint64_t* b = sc.bits.data() + static_cast<size_t>(lrow + lr - half) * row_bits;
          for (int k = 0; k < 6; ++k) e[k][lr] = bits_at(b + (2 + k) * words, 64 + c - half, full);
        }
        uint rw[DUALMAP_PCA_MAX_WINDOW];
        if (w <= kPackedWindowMax)
          reach_packed(e, w, rw);
        else
          gpu::pca_reach_from_edges(e, w, rw);
        uint32_t count = 0;
        for (int lr = 0; lr < w; ++lr) {
          rc[lr] = rw[lr];
          count += static_cast<uint32_t>(gpu::bit_count(rw[lr]));
        }
        rc[rstride - 1] = count;
      }
    }
    if (!run_pca_lane_row_avx512(row)) pca_lane_row<Lanes4>(row);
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
