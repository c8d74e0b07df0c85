// CPU row loops of kernels "mesh" and "normals" (Triangle); see kernels/mesh_rows.hpp.
#include "kernels/mesh_rows.hpp"

#include "kernels/cpu_clones.hpp"
#include "kernels/normals_rows_simd.hpp"

#include <cstring>

#include "host/core/scan.hpp"
#include <utility>

namespace dualmap::detail {
namespace {

using gpu::vec3;

/// One vertex row in SoA form: arrays x, y, z and lim (mesh_vertex_limit) of n floats each at
/// f + k * n. (Base pointer and stride, not four pointers: the loops keep both in registers,
/// which lets the compiler vectorize them.)
enum VertexField { kX, kY, kZ, kLim, kVertexFields };
struct VertexRow {
  float* f;
  size_t n;
};

/// Triangle weights of one cell row, arrays of n floats at f + k * n; index j = c + 1 holds
/// cell c, index 0 a zero cell (so the vertex loop reads cell c - 1 without a branch). The
/// last four fields, indexed by vertex column c, hold the "above" part of
/// gpu::triangle_six_sum for vertex c of the next vertex row: lower(c) + (upper + lower)(c - 1).
enum CellField {
  kTux, kTuy, kTuz, kAu,  // upper triangle: t, area (gpu::TriangleWeight)
  kTlx, kTly, kTlz, kAl,  // lower triangle
  kZx, kZy, kZz, kZa,     // the above part, per vertex column
  kCellFields
};
struct CellRow {
  float* f;
  size_t n;
};

/// Floats between consecutive fields of the scratch rows: at least cols + 1, a
/// whole number of 64-byte lines, and never a multiple of 4 KiB, so that the fields one loop
/// streams through do not share their low 12 address bits (a store to one would then stall the
/// loads of the others: 4K aliasing; at 2048 columns this cost a quarter of the kernel's time).
inline size_t row_field_stride(int cols) {
  size_t n = (static_cast<size_t>(cols) + 1 + 15) / 16 * 16 + 16;
  if (n % 1024 == 0) n += 16;
  return n;
}

/// Per-thread scratch, grown once and reused across calls.
struct Scratch {
  std::vector<float> f;
  std::vector<uint8_t> b;
  VertexRow v[3];
  CellRow cell[2];
  float* out;
  float* acc;
  uint8_t* tri_local;  // cell flags of row r0 - 1 (computed, not written to the mesh)
  uint8_t* tri_zero;   // a row of zero flags

  void prepare(int cols) {
    const size_t n = row_field_stride(cols);
    const size_t need = (3 * kVertexFields + 2 * kCellFields + 4 + 4) * n + 16;
    if (f.size() < need) f.resize(need);
    if (b.size() < 2 * n) b.resize(2 * n);
    float* p = f.data();
    while (reinterpret_cast<uintptr_t>(p) % 64 != 0) ++p;  // every field starts on a cache line
    for (VertexRow& r : v) {
      r = {p, n};
      p += kVertexFields * n;
    }
    for (CellRow& c : cell) {
      c = {p, n};
      for (int k = 0; k < kCellFields; ++k) p[k * n] = 0.0f;  // the zero cell at index 0
      p += kCellFields * n;
    }
    out = p;  // 4 rows: nx, ny, nz, planarity of one vertex row before interleaving
    acc = p + 4 * n;  // 4 rows: the Triangle sums of one vertex row
    tri_local = b.data();
    tri_zero = b.data() + n;
    std::memset(tri_zero, 0, n);
  }
};

Scratch& scratch(int cols) {
  static thread_local Scratch s;
  s.prepare(cols);
  return s;
}

/// Columns [c0, c1) of vertex row r into v: x, y, z, and (kLimit) the mesh_vertex_limit of each vertex, which only
/// the flag computation reads (NormalsFromMesh skips it: one sqrt per vertex less).
template <bool kLimit>
[[gnu::always_inline]] inline void load_vertex_row(const RowKernelArgs& a, int r, VertexRow v,
                                                   size_t c0, size_t c1) {
  const float* p = a.xyz + 3 * static_cast<size_t>(r) * static_cast<size_t>(a.cols);
  const vec3 origin = a.origin;
  const gpu::MeshParamsGpu prm = a.mesh;
  float* __restrict f = v.f;
  const size_t n = v.n;
#pragma GCC ivdep  // the scratch row never overlaps the scan's points
  for (size_t c = c0; c < c1; ++c) {
    const vec3 q = {p[3 * c], p[3 * c + 1], p[3 * c + 2]};
    f[kX * n + c] = q.x;
    f[kY * n + c] = q.y;
    f[kZ * n + c] = q.z;
    if constexpr (kLimit) f[kLim * n + c] = gpu::mesh_vertex_limit(q, origin, prm);
  }
}

inline vec3 at(const float* f, size_t n, size_t c) {
  return {f[kX * n + c], f[kY * n + c], f[kZ * n + c]};
}

void zero_cells(CellRow cr) { std::memset(cr.f, 0, kCellFields * cr.n * sizeof(float)); }

/// (flags & (1 << bit)) != 0, spelled so that GCC's vectorizer accepts it: it folds the plain
/// test of bit 0 into a 1-bit conversion it cannot vectorize.
inline bool flag_set(gpu::uint flags, int bit) {
  return static_cast<int32_t>(flags << (31 - bit)) < 0;
}

/// Turns the cross products t (fields first..first+2 of cr) of the triangles with flag bit
/// kBit of cells [c0, c1) of one cell row into their triangle_weight, in place: t or 0, and
/// |t| (field first+3). One triangle at a time keeps the loop at 5 streams.
template <int kBit>
[[gnu::always_inline]] inline void weights_in_place(const uint8_t* __restrict tri_row, size_t c0,
                                                    size_t c1, CellRow cr, size_t first) {
  const size_t n = cr.n;
  float* __restrict tx = cr.f + (first + 0) * n + 1;  // index c + 1 holds cell c
  float* __restrict ty = cr.f + (first + 1) * n + 1;
  float* __restrict tz = cr.f + (first + 2) * n + 1;
  float* __restrict area = cr.f + (first + 3) * n + 1;
#pragma GCC ivdep  // the four fields are disjoint
  for (size_t c = c0; c < c1; ++c) {
    // gpu::triangle_weight spelled per component (the same operations; GCC if-converts
    // float selects, not the struct selects of the element function).
    const bool ok = flag_set(tri_row[c], kBit);
    const vec3 t = {ok ? tx[c] : 0.0f, ok ? ty[c] : 0.0f, ok ? tz[c] : 0.0f};
    tx[c] = t.x;
    ty[c] = t.y;
    tz[c] = t.z;
    area[c] = gpu::length(t);
  }
}

/// Cells [c0, c1) (c1 <= cols - 1) of the cell row between vertex rows top and bot. kFlags: compute the flags (mesh_cell_eval) into
/// tri_row; else read them from tri_row. kWeights: store the triangle weights into cr (the
/// cross products first, then weights_in_place per triangle: fewer live streams per loop, so
/// the vectorized loops keep their pointers in registers).
template <bool kFlags, bool kWeights>
[[gnu::always_inline]] inline void cell_row(const RowKernelArgs& a, VertexRow top, VertexRow bot,
                                            uint8_t* __restrict tri_row, CellRow cr, size_t c0,
                                            size_t c1) {
  const vec3 origin = a.origin;
  const gpu::MeshParamsGpu prm = a.mesh;
  const float* __restrict t = top.f;
  const float* __restrict b = bot.f;
  const size_t n = top.n;
  const size_t m = cr.n;
  float* __restrict ux = cr.f + kTux * m + 1;
  float* __restrict uy = cr.f + kTuy * m + 1;
  float* __restrict uz = cr.f + kTuz * m + 1;
  float* __restrict lx = cr.f + kTlx * m + 1;
  float* __restrict ly = cr.f + kTly * m + 1;
  float* __restrict lz = cr.f + kTlz * m + 1;
#pragma GCC ivdep  // outputs never overlap the scratch rows read
  for (size_t c = c0; c < c1; ++c) {
    const vec3 p00 = at(t, n, c), p01 = at(t, n, c + 1), p10 = at(b, n, c), p11 = at(b, n, c + 1);
    vec3 n_up, n_lo;
    if constexpr (kFlags) {
      tri_row[c] = static_cast<uint8_t>(
          gpu::mesh_cell_eval(p00, p01, p10, p11, t[kLim * n + c], t[kLim * n + c + 1],
                              b[kLim * n + c], b[kLim * n + c + 1], origin, prm, n_up, n_lo));
    } else {
      n_up = gpu::cross(p01 - p00, p11 - p00);  // = cell_triangle_cross(upper)
      n_lo = gpu::cross(p11 - p00, p10 - p00);  // = cell_triangle_cross(lower)
    }
    if constexpr (kWeights) {
      ux[c] = n_up.x;
      uy[c] = n_up.y;
      uz[c] = n_up.z;
      lx[c] = n_lo.x;
      ly[c] = n_lo.y;
      lz[c] = n_lo.z;
    }
  }
  if constexpr (kWeights) {
    static_assert(gpu::kMeshTriUpper == 1u && gpu::kMeshTriLower == 2u);
    weights_in_place<0>(tri_row, c0, c1, cr, kTux);
    weights_in_place<1>(tri_row, c0, c1, cr, kTlx);
  }
}

/// The last column of a cell row (no cell): flag 0, zero weights.
template <bool kFlags, bool kWeights>
[[gnu::always_inline]] inline void finish_cell_row(size_t last, uint8_t* tri_row, CellRow cr) {
  if constexpr (kFlags) tri_row[last] = 0;
  if constexpr (kWeights)
    for (size_t k = kTux; k < kZx; ++k) cr.f[k * cr.n + 1 + last] = 0.0f;
}

/// The above parts (fields kZx..kZa) of vertex columns [c0, c1) from the weights of cell row
/// cr: gpu::triangle_six_sum's w3 + (w4 + w5) for the vertex row below it.
[[gnu::always_inline]] inline void above_parts(CellRow cr, size_t c0, size_t c1) {
  const size_t n = cr.n;
  for (size_t f = 0; f < 4; ++f) {
    const float* __restrict u = cr.f + (kTux + f) * n;  // index c: cell c - 1; c + 1: cell c
    const float* __restrict l = cr.f + (kTlx + f) * n;
    float* __restrict z = cr.f + (kZx + f) * n;
#pragma GCC ivdep  // z is its own field
    for (size_t c = c0; c < c1; ++c) z[c] = l[c + 1] + (u[c] + l[c]);
  }
}

[[gnu::always_inline]] inline void nbr_row(const uint8_t* prev, const uint8_t* cur, int cols, uint8_t* out) {
  out[0] = static_cast<uint8_t>(gpu::mesh_nbr_bits(cur[0], prev[0], 0u, 0u));
  for (int c = 1; c < cols; ++c)
    out[c] = static_cast<uint8_t>(gpu::mesh_nbr_bits(cur[c], prev[c], cur[c - 1], prev[c - 1]));
}

/// Normals of columns [c0, c1) of vertex row v from the cell rows above (prev) and below (cur):
/// the six triangles summed as gpu::triangle_six_sum does, the below part (cur cell c upper +
/// lower, + cur cell c-1 upper) plus the above part prev stores (above_parts), then
/// normal_from_sums. Also the above parts of cur for the next row. One loop per summed field
/// (the pointers stay in registers), then one loop for normal_from_sums.
[[gnu::always_inline]] inline void normal_row(const RowKernelArgs& a, int r, VertexRow v,
                                              CellRow prev, CellRow cur, float* tmp, float* acc,
                                              size_t c0, size_t c1) {
  const vec3 origin = a.origin;
  const size_t cols = static_cast<size_t>(a.cols);
  const size_t n = v.n;
  above_parts(cur, c0, c1);
  for (size_t f = 0; f < 4; ++f) {
    const size_t o = f * n;
    // Index j = c + 1 holds cell c, j = c cell c - 1 (the zero cell for c = 0).
    const float* __restrict cu = cur.f + kTux * n + o;
    const float* __restrict cl = cur.f + kTlx * n + o;
    const float* __restrict above = prev.f + kZx * n + o;
    float* __restrict s = acc + o;
#pragma GCC ivdep  // acc never overlaps the cell rows
    for (size_t c = c0; c < c1; ++c) s[c] = ((cu[c + 1] + cl[c + 1]) + cu[c]) + above[c];
  }
  const float* __restrict px = v.f + kX * n;
  const float* __restrict py = v.f + kY * n;
  const float* __restrict pz = v.f + kZ * n;
  const float* __restrict sx = acc, *__restrict sy = acc + n, *__restrict sz = acc + 2 * n;
  const float* __restrict sa = acc + 3 * n;
  float* __restrict ox = tmp, *__restrict oy = tmp + n, *__restrict oz = tmp + 2 * n;
  float* __restrict opl = tmp + 3 * n;
#pragma GCC ivdep  // outputs never overlap the scratch rows read
  for (size_t c = c0; c < c1; ++c) {
    gpu::TriangleWeight s;
    s.t = {sx[c], sy[c], sz[c]};
    s.area = sa[c];
    const vec3 p = {px[c], py[c], pz[c]};
    vec3 nc;
    float plc;
    gpu::normal_from_sums(s, p, origin, nc, plc);
    ox[c] = nc.x;  // SoA first: the compiler does not vectorize 3-strided stores
    oy[c] = nc.y;
    oz[c] = nc.z;
    opl[c] = plc;
  }
  const size_t base = static_cast<size_t>(r) * cols;
  float* __restrict out_n = a.normal + 3 * base;
  for (size_t c = c0; c < c1; ++c) {
    out_n[3 * c] = ox[c];
    out_n[3 * c + 1] = oy[c];
    out_n[3 * c + 2] = oz[c];
  }
  std::memcpy(a.planarity + base + c0, opl + c0, (c1 - c0) * sizeof(float));
}

/// Columns per tile of a row: the cells, weights and sums of one tile (about 22 KB) stay in
/// L1 between the loops that write and read them; only the previous cell row comes from L2.
constexpr size_t kTile = 128;

template <RowMode kMode>
[[gnu::always_inline]] inline void run_block(const RowKernelArgs& a, int r0, int r1) {
  constexpr bool kFlags = kMode != RowMode::NormalsFromMesh;
  constexpr bool kNormals = kMode != RowMode::Mesh;
  const int cols = a.cols;
  const size_t ucols = static_cast<size_t>(cols), last = ucols - 1;
  Scratch& s = scratch(cols);
  VertexRow top = s.v[0], bot = s.v[1];
  CellRow prev = s.cell[0], cur = s.cell[1];
  const uint8_t* prev_tri = s.tri_zero;
  load_vertex_row<kFlags>(a, r0, top, 0, ucols);
  if (r0 > 0) {
    load_vertex_row<kFlags>(a, r0 - 1, s.v[2], 0, ucols);
    uint8_t* row = kFlags ? s.tri_local : a.tri + static_cast<size_t>(r0 - 1) * cols;
    cell_row<kFlags, kNormals>(a, s.v[2], top, row, prev, 0, last);
    finish_cell_row<kFlags, kNormals>(last, row, prev);
    if constexpr (kNormals) above_parts(prev, 0, ucols);
    prev_tri = row;
  } else if constexpr (kNormals) {
    zero_cells(prev);
  }
  for (int r = r0; r < r1; ++r) {
    uint8_t* tri_row = a.tri + static_cast<size_t>(r) * cols;
    const bool below = r + 1 < a.rows;
    if (!below) {
      if constexpr (kFlags) std::memset(tri_row, 0, ucols);
      if constexpr (kNormals) zero_cells(cur);
    }
    // Tile [c0, c1): vertices of row r + 1 up to c1 (cell c1 - 1 needs vertex c1), cells
    // [c0, min(c1, last)), then the normals of vertices [c0, c1), which read cells c0 - 1 .. c1 - 1.
    for (size_t c0 = 0; c0 < ucols; c0 += kTile) {
      const size_t c1 = c0 + kTile < ucols ? c0 + kTile : ucols;
      if (r + 2 < a.rows) prefetch_row_points(a, r + 2, c0, c1);
      if (below) {
        load_vertex_row<kFlags>(a, r + 1, bot, c0 == 0 ? 0 : c0 + 1, c1 < ucols ? c1 + 1 : ucols);
        cell_row<kFlags, kNormals>(a, top, bot, tri_row, cur, c0, c1 < last ? c1 : last);
        if (c1 == ucols) finish_cell_row<kFlags, kNormals>(last, tri_row, cur);
      }
      if constexpr (kNormals) normal_row(a, r, top, prev, cur, s.out, s.acc, c0, c1);
    }
    if constexpr (kFlags) nbr_row(prev_tri, tri_row, cols, a.nbr + static_cast<size_t>(r) * cols);
    prev_tri = tri_row;
    std::swap(prev, cur);
    std::swap(top, bot);
  }
}

}  // namespace

RowKernelArgs row_kernel_args(const Scan& scan, const gpu::MeshParamsGpu& prm) {
  RowKernelArgs a;
  a.xyz = scan.xyz.data();
  a.rows = scan.rows;
  a.cols = scan.cols;
  a.mesh = prm;
  a.origin = {prm.origin_x, prm.origin_y, prm.origin_z};
  return a;
}

// One clone per instruction set (kernels/cpu_clones.hpp).
DUALMAP_CPU_CLONES void run_mesh_block(const RowKernelArgs& a, int r0, int r1) {
  run_block<RowMode::Mesh>(a, r0, r1);
}
DUALMAP_CPU_CLONES void run_fused_block(const RowKernelArgs& a, int r0, int r1) {
  run_block<RowMode::MeshAndNormals>(a, r0, r1);
}
DUALMAP_CPU_CLONES void run_normals_block(const RowKernelArgs& a, int r0, int r1) {
  run_block<RowMode::NormalsFromMesh>(a, r0, r1);
}

void run_row_block(RowMode mode, const RowKernelArgs& a, int r0, int r1) {
  if (r0 >= r1 || a.cols <= 0) return;
  switch (mode) {
    case RowMode::Mesh: run_mesh_block(a, r0, r1); break;
    case RowMode::MeshAndNormals: run_fused_block(a, r0, r1); break;
    case RowMode::NormalsFromMesh:
      if (!run_normals_block_avx512(a, r0, r1)) run_normals_block(a, r0, r1);
      break;
  }
}

}  // namespace dualmap::detail
