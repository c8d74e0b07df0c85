// AVX-512 row loop of kernel "normals", Triangle method from given mesh flags
// (RowMode::NormalsFromMesh; see kernels/mesh_rows.hpp). The portable row loop
// (kernels/mesh_rows.cpp) makes one pass over L1 scratch per quantity so that the compiler
// vectorizes each; here one pass per 16 vertices does it all in registers: the two cross
// products of each cell, their triangle_weight, the six-term sum of triangle_six_sum (the
// neighbours at c + 1 and c - 1 by a lane shift across two aligned 16-column chunks, no
// unaligned loads; the previous chunk's weights stay in registers) and normal_from_sums. Only
// the "above" part of triangle_six_sum is stored per cell row, for the next vertex row.
//
// Bit for bit the element functions of kernels/normals_element.hpp: the same IEEE operations
// in the same order (mul, add, sub, div and sqrt are correctly rounded at any width; no FMA:
// -ffp-contract=off), the same sums from +0, the same selects. Tested by MeshRows.* against
// the per-element reference, with and without this path.
#include "kernels/normals_rows_simd.hpp"

#include <cstring>
#include <utility>
#include <vector>

#if defined(__x86_64__) && !defined(DUALMAP_NO_AVX512_ROWS)
// GCC 12 warns inside its own avx512fintrin.h: the masked intrinsics start from
// _mm512_undefined_ps(), which -Wmaybe-uninitialized flags once inlined (a known false report).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>
#define DUALMAP_AVX512_ROWS 1
#endif

namespace dualmap::detail {

namespace {
bool g_force_portable = false;
}

void force_portable_normal_rows(bool on) { g_force_portable = on; }
bool portable_normal_rows_forced() { return g_force_portable; }

#ifdef DUALMAP_AVX512_ROWS

namespace {

#define DUALMAP_AVX512 __attribute__((target("avx512f")))
constexpr size_t kLanes = 16;

/// One triangle's weight (triangle_weight) for 16 cells, or a sum of such: t, area.
struct Weight16 {
  __m512 f[4];  // tx, ty, tz, area
};

/// Scratch rows are chunk-major (16 columns per chunk, the fields of a chunk side by side), so
/// that every access of the loop is one pointer plus a constant offset:
///  - a vertex row: chunk j at v + 48 j holds x, y, z of columns 16 j .. 16 j + 15; one zero
///    chunk after the last (read as the right neighbour of the last column);
///  - an above row: chunk j at w + 64 j holds the above part of triangle_six_sum (t, area)
///    for vertex columns 16 j .. 16 j + 15 of the next vertex row.
constexpr size_t kVertexChunk = 3 * kLanes;
constexpr size_t kCellChunk = 4 * kLanes;

/// Per-thread scratch: two vertex rows, two above rows, a flag row.
struct Scratch16 {
  std::vector<float> store;
  std::vector<uint8_t> flags_store;
  float* top;
  float* bot;
  float* prev;
  float* cur;
  uint8_t* flags;
  size_t chunks;  // ceil(cols / 16)
  size_t flag_bytes;

  void prepare(int cols) {
    chunks = (static_cast<size_t>(cols) + kLanes - 1) / kLanes;
    const size_t vertex_row = (chunks + 1) * kVertexChunk, cell_row = chunks * kCellChunk;
    const size_t need = 2 * vertex_row + 2 * cell_row + kLanes;
    if (store.size() < need) store.resize(need);
    flag_bytes = chunks * kLanes + kLanes;
    if (flags_store.size() < flag_bytes) flags_store.resize(flag_bytes);
    float* p = store.data();
    while (reinterpret_cast<uintptr_t>(p) % 64 != 0) ++p;
    top = p, p += vertex_row;
    bot = p, p += vertex_row;
    prev = p, p += cell_row;
    cur = p, p += cell_row;
    flags = flags_store.data();
    // Lanes past the row end are read (never stored): zeros, so every lane stays finite.
    std::memset(top, 0, 2 * vertex_row * sizeof(float));
  }
};

Scratch16& scratch16(int cols) {
  static thread_local Scratch16 s;
  s.prepare(cols);
  return s;
}

/// The flags of cell row r: the mesh's, with the last column and the padding zero (no cell:
/// normal_triangle never counts it); all zero for the last row (no row below).
void load_flags(const RowKernelArgs& a, int r, uint8_t* flags, size_t n) {  // n = flag_bytes
  const size_t cols = static_cast<size_t>(a.cols);
  const size_t used = r + 1 < a.rows && cols > 1 ? cols - 1 : 0;
  std::memcpy(flags, a.tri + static_cast<size_t>(r) * cols, used);
  std::memset(flags + used, 0, n - used);
}

DUALMAP_AVX512 inline __m512 add(__m512 a, __m512 b) { return _mm512_add_ps(a, b); }
DUALMAP_AVX512 inline __m512 sub(__m512 a, __m512 b) { return _mm512_sub_ps(a, b); }
DUALMAP_AVX512 inline __m512 mul(__m512 a, __m512 b) { return _mm512_mul_ps(a, b); }

/// gpu::dot: (a.x b.x + a.y b.y) + a.z b.z.
DUALMAP_AVX512 inline __m512 dot3(__m512 ax, __m512 ay, __m512 az, __m512 bx, __m512 by,
                                  __m512 bz) {
  return add(add(mul(ax, bx), mul(ay, by)), mul(az, bz));
}

/// gpu::triangle_weight of the cross product (tx, ty, tz), already zero where the flag is
/// clear: t and |t|.
DUALMAP_AVX512 inline Weight16 weight(__m512 tx, __m512 ty, __m512 tz) {
  Weight16 w;
  w.f[0] = tx;
  w.f[1] = ty;
  w.f[2] = tz;
  w.f[3] = _mm512_sqrt_ps(dot3(tx, ty, tz, tx, ty, tz));
  return w;
}

/// -v where `flip` is set (the sign bit, as gpu's unary minus).
DUALMAP_AVX512 inline __m512 negate_where(__mmask16 flip, __m512 v) {
  const __m512i bits = _mm512_castps_si512(v);
  return _mm512_castsi512_ps(
      _mm512_mask_xor_epi32(bits, flip, bits, _mm512_set1_epi32(static_cast<int>(0x80000000u))));
}

/// Permutation tables for 16 xyz points <-> three 16-lane vectors (AoS floats 16k..16k+15 of
/// 48; SoA lanes 0..15): two-source permutes, x and y first, then z.
struct Shuffles {
  alignas(64) int32_t aos_xy[3][16], aos_z[3][16];  // SoA -> AoS vector k
  alignas(64) int32_t soa_01[3][16], soa_2[3][16];  // AoS -> SoA component k
  Shuffles() {
    for (int k = 0; k < 3; ++k)
      for (int p = 0; p < 16; ++p) {
        const int g = 16 * k + p, point = g / 3, comp = g % 3;
        aos_xy[k][p] = comp == 0 ? point : comp == 1 ? 16 + point : 0;
        aos_z[k][p] = comp == 2 ? 16 + point : p;
        const int h = 3 * p + k;  // AoS index of component k of point p
        soa_01[k][p] = h < 32 ? h : 0;
        soa_2[k][p] = h < 32 ? p : 16 + (h - 32);
      }
  }
};
const Shuffles kShuffles;

/// Points c .. c + 15 of an AoS row (all 48 floats readable) as x, y, z lanes.
DUALMAP_AVX512 inline void deinterleave(const float* p, __m512& x, __m512& y, __m512& z) {
  const __m512 v0 = _mm512_loadu_ps(p), v1 = _mm512_loadu_ps(p + 16), v2 = _mm512_loadu_ps(p + 32);
  __m512* out[3] = {&x, &y, &z};
  for (int k = 0; k < 3; ++k) {
    const __m512 a = _mm512_permutex2var_ps(v0, _mm512_load_si512(kShuffles.soa_01[k]), v1);
    *out[k] = _mm512_permutex2var_ps(a, _mm512_load_si512(kShuffles.soa_2[k]), v2);
  }
}

/// Lanes x, y, z as 48 AoS floats at p, of which the first `floats` are stored.
DUALMAP_AVX512 inline void interleave_store(float* p, __m512 x, __m512 y, __m512 z, int floats) {
  for (int k = 0; k < 3; ++k) {
    const __m512 a = _mm512_permutex2var_ps(x, _mm512_load_si512(kShuffles.aos_xy[k]), y);
    const __m512 v = _mm512_permutex2var_ps(a, _mm512_load_si512(kShuffles.aos_z[k]), z);
    const int left = floats - 16 * k;
    if (left >= 16)
      _mm512_storeu_ps(p + 16 * k, v);
    else if (left > 0)
      _mm512_mask_storeu_ps(p + 16 * k, static_cast<__mmask16>((1u << left) - 1u), v);
  }
}

/// Vertex row r of the scan into the chunk-major vertex row v; lanes past the row end zero.
DUALMAP_AVX512 void load_row(const RowKernelArgs& a, int r, float* v) {
  const size_t cols = static_cast<size_t>(a.cols);
  const float* p = a.xyz + 3 * static_cast<size_t>(r) * cols;
  size_t c = 0;
  for (; c + kLanes <= cols; c += kLanes, v += kVertexChunk) {
    __m512 x, y, z;
    deinterleave(p + 3 * c, x, y, z);
    _mm512_store_ps(v, x);
    _mm512_store_ps(v + kLanes, y);
    _mm512_store_ps(v + 2 * kLanes, z);
  }
  if (c < cols) {
    std::memset(v, 0, kVertexChunk * sizeof(float));
    for (size_t l = 0; c + l < cols; ++l)
      for (size_t k = 0; k < 3; ++k) v[k * kLanes + l] = p[3 * (c + l) + k];
  }
}

/// A zero vertex row (below the last row).
void zero_row(float* v, size_t chunks) { std::memset(v, 0, chunks * kVertexChunk * sizeof(float)); }

/// Lanes 1..15 of v, then lane 0 of next: the right neighbours of v's 16 columns.
DUALMAP_AVX512 inline __m512 right_of(__m512 v, __m512 next) {
  return _mm512_castsi512_ps(_mm512_alignr_epi32(_mm512_castps_si512(next), _mm512_castps_si512(v), 1));
}

/// Lane 15 of before, then lanes 0..14 of v: the left neighbours of v's 16 columns.
DUALMAP_AVX512 inline __m512 left_of(__m512 v, __m512 before) {
  return _mm512_castsi512_ps(_mm512_alignr_epi32(_mm512_castps_si512(v), _mm512_castps_si512(before), 15));
}

/// The cell row between vertex rows top and bot: the above parts of its vertex columns into
/// `cur`, and with kNormals the normals and planarity of vertex row r (= top) from the cell row
/// above (its above parts in s.prev), stored straight into the outputs.
template <bool kNormals>
DUALMAP_AVX512 void row_pass(const RowKernelArgs& a, int r, Scratch16& s) {
  const size_t cols = static_cast<size_t>(a.cols);
  const __m512 zero = _mm512_setzero_ps(), one = _mm512_set1_ps(1.0f);
  const __m512 nan = _mm512_set1_ps(__builtin_nanf(""));
  const __m512 ox = _mm512_set1_ps(a.origin.x), oy = _mm512_set1_ps(a.origin.y),
               oz = _mm512_set1_ps(a.origin.z);
  const float* top = s.top;
  const float* bot = s.bot;
  const float* prev = s.prev;
  float* cur = s.cur;
  // The previous chunk's upper weights and pair sums (upper + lower): lane 15 is cell c - 1 of
  // this chunk's lane 0; zeros before column 0 (no cell there).
  __m512 left_up[4] = {zero, zero, zero, zero}, left_pair[4] = {zero, zero, zero, zero};
  for (size_t c = 0; c < cols; c += kLanes, top += kVertexChunk, bot += kVertexChunk,
              prev += kCellChunk, cur += kCellChunk) {
    if (r + 2 < a.rows) prefetch_row_points(a, r + 2, c, c + kLanes);  // loaded 2 rows later
    // Cell c of each lane: corners p00 = top c, p01 = top c + 1, p10 = bot c, p11 = bot c + 1.
    const __m512 x00 = _mm512_load_ps(top), y00 = _mm512_load_ps(top + kLanes),
                 z00 = _mm512_load_ps(top + 2 * kLanes);
    const __m512 x01 = right_of(x00, _mm512_load_ps(top + kVertexChunk)),
                 y01 = right_of(y00, _mm512_load_ps(top + kVertexChunk + kLanes)),
                 z01 = right_of(z00, _mm512_load_ps(top + kVertexChunk + 2 * kLanes));
    const __m512 x10 = _mm512_load_ps(bot), y10 = _mm512_load_ps(bot + kLanes),
                 z10 = _mm512_load_ps(bot + 2 * kLanes);
    const __m512 x11 = right_of(x10, _mm512_load_ps(bot + kVertexChunk)),
                 y11 = right_of(y10, _mm512_load_ps(bot + kVertexChunk + kLanes)),
                 z11 = right_of(z10, _mm512_load_ps(bot + kVertexChunk + 2 * kLanes));
    const __m512i fl =
        _mm512_cvtepu8_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(s.flags + c)));
    const __mmask16 up_ok = _mm512_test_epi32_mask(fl, _mm512_set1_epi32(int(gpu::kMeshTriUpper)));
    const __mmask16 lo_ok = _mm512_test_epi32_mask(fl, _mm512_set1_epi32(int(gpu::kMeshTriLower)));
    // cell_triangle_cross: upper cross(p01 - p00, p11 - p00), lower cross(p11 - p00, p10 - p00),
    // each component's last subtraction zeroing the lanes whose flag is clear.
    const __m512 ax = sub(x01, x00), ay = sub(y01, y00), az = sub(z01, z00);
    const __m512 dx = sub(x11, x00), dy = sub(y11, y00), dz = sub(z11, z00);
    const __m512 bx = sub(x10, x00), by = sub(y10, y00), bz = sub(z10, z00);
    const Weight16 up = weight(_mm512_maskz_sub_ps(up_ok, mul(ay, dz), mul(az, dy)),
                               _mm512_maskz_sub_ps(up_ok, mul(az, dx), mul(ax, dz)),
                               _mm512_maskz_sub_ps(up_ok, mul(ax, dy), mul(ay, dx)));
    const Weight16 lo = weight(_mm512_maskz_sub_ps(lo_ok, mul(dy, bz), mul(dz, by)),
                               _mm512_maskz_sub_ps(lo_ok, mul(dz, bx), mul(dx, bz)),
                               _mm512_maskz_sub_ps(lo_ok, mul(dx, by), mul(dy, bx)));
    // triangle_six_sum: below = (upper + lower)(c) + upper(c - 1) from this cell row;
    // above = lower(c) + (upper + lower)(c - 1), stored for the next vertex row.
    Weight16 sum;
    for (size_t k = 0; k < 4; ++k) {
      const __m512 pair = add(up.f[k], lo.f[k]);
      _mm512_store_ps(cur + k * kLanes, add(lo.f[k], left_of(pair, left_pair[k])));
      if constexpr (kNormals)
        sum.f[k] = add(add(pair, left_of(up.f[k], left_up[k])), _mm512_load_ps(prev + k * kLanes));
      left_up[k] = up.f[k];
      left_pair[k] = pair;
    }
    if constexpr (kNormals) {
      // normal_from_sums at p = p00: q = 1 / (|t| area), the flip applied to area q (the
      // same bits as to t: negation commutes with rounding), the NaN of !ok by the masked ops.
      const __m512 ss = dot3(sum.f[0], sum.f[1], sum.f[2], sum.f[0], sum.f[1], sum.f[2]);
      const __m512 q = _mm512_div_ps(one, mul(_mm512_sqrt_ps(ss), sum.f[3]));
      const __mmask16 ok = _mm512_cmp_ps_mask(q, zero, _CMP_GT_OQ) &
                           _mm512_cmp_ps_mask(q, _mm512_set1_ps(gpu::kFloatMax), _CMP_LE_OQ);
      const __m512 toward =
          dot3(sum.f[0], sum.f[1], sum.f[2], sub(ox, x00), sub(oy, y00), sub(oz, z00));
      const __mmask16 flip = _mm512_cmp_ps_mask(toward, zero, _CMP_LT_OQ);
      const __m512 scale = negate_where(flip, mul(sum.f[3], q));
      const __m512 nx = _mm512_mask_mul_ps(nan, ok, sum.f[0], scale),
                   ny = _mm512_mask_mul_ps(nan, ok, sum.f[1], scale),
                   nz = _mm512_mask_mul_ps(nan, ok, sum.f[2], scale);
      // max_of(1 - ss q, 0): vmaxps(a, b) is a > b ? a : b, as max_of.
      const __m512 pl = _mm512_mask_max_ps(nan, ok, sub(one, mul(ss, q)), zero);
      const size_t i = static_cast<size_t>(r) * cols + c;  // first vertex of the 16
      const int lanes = cols - c < kLanes ? static_cast<int>(cols - c) : static_cast<int>(kLanes);
      interleave_store(a.normal + 3 * i, nx, ny, nz, 3 * lanes);
      _mm512_mask_storeu_ps(a.planarity + i, static_cast<__mmask16>((1u << lanes) - 1u), pl);
    }
  }
}

DUALMAP_AVX512 void normals_block(const RowKernelArgs& a, int r0, int r1) {
  Scratch16& s = scratch16(a.cols);
  if (r0 > 0) {  // cell row r0 - 1 (read by vertex row r0) into prev, as cur then swapped
    load_row(a, r0 - 1, s.top);
    load_row(a, r0, s.bot);
    load_flags(a, r0 - 1, s.flags, s.flag_bytes);
    row_pass<false>(a, r0 - 1, s);
    std::swap(s.prev, s.cur);
    std::swap(s.top, s.bot);
  } else {
    std::memset(s.prev, 0, s.chunks * kCellChunk * sizeof(float));
    load_row(a, r0, s.top);
  }
  for (int r = r0; r < r1; ++r) {
    if (r + 1 < a.rows)
      load_row(a, r + 1, s.bot);
    else
      zero_row(s.bot, s.chunks);
    load_flags(a, r, s.flags, s.flag_bytes);
    row_pass<true>(a, r, s);
    std::swap(s.prev, s.cur);
    std::swap(s.top, s.bot);
  }
}

}  // namespace

bool run_normals_block_avx512(const RowKernelArgs& a, int r0, int r1) {
  static const bool has = __builtin_cpu_supports("avx512f");
  if (!has || g_force_portable) return false;
  normals_block(a, r0, r1);
  return true;
}

#else

bool run_normals_block_avx512(const RowKernelArgs&, int, int) { return false; }

#endif

}  // namespace dualmap::detail
