// CPU row loops of kernels "mesh" and "normals" (Triangle); see kernels/mesh_rows.hpp.
#include "kernels/mesh_rows.hpp"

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
/// cell c, index 0 a zero cell (so the vertex loop reads cell c - 1 without a branch).
enum CellField {
  kTux, kTuy, kTuz, kUux, kUuy, kUuz, kCu,  // upper triangle: t, unit, count
  kTlx, kTly, kTlz, kUlx, kUly, kUlz, kCl,  // lower triangle
  kCellFields
};
struct CellRow {
  float* f;
  size_t n;
};

/// Per-thread scratch, grown once and reused across calls.
struct Scratch {
  std::vector<float> f;
  std::vector<uint8_t> b;
  VertexRow v[3];
  CellRow cell[2];
  float* out;
  uint8_t* tri_local;  // cell flags of row r0 - 1 (computed, not written to the mesh)
  uint8_t* tri_zero;   // a row of zero flags

  void prepare(int cols) {
    const size_t n = static_cast<size_t>(cols) + 1;
    const size_t need = (3 * kVertexFields + 2 * kCellFields + 4) * n;
    if (f.size() < need) f.resize(need);
    if (b.size() < 2 * n) b.resize(2 * n);
    float* p = f.data();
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

[[gnu::always_inline]] inline void load_vertex_row(const RowKernelArgs& a, int r, VertexRow v) {
  const float* p = a.xyz + 3 * static_cast<size_t>(r) * static_cast<size_t>(a.cols);
  const size_t cols = static_cast<size_t>(a.cols);
  const vec3 origin = a.origin;
  const gpu::MeshParamsGpu prm = a.mesh;
  float* __restrict f = v.f;
  const size_t n = v.n;
#pragma GCC ivdep  // the scratch row never overlaps the scan's points
  for (size_t c = 0; c < cols; ++c) {
    const vec3 q = {p[3 * c], p[3 * c + 1], p[3 * c + 2]};
    f[kX * n + c] = q.x;
    f[kY * n + c] = q.y;
    f[kZ * n + c] = q.z;
    f[kLim * n + c] = gpu::mesh_vertex_limit(q, origin, prm);
  }
}

inline vec3 at(const float* f, size_t n, size_t c) {
  return {f[kX * n + c], f[kY * n + c], f[kZ * n + c]};
}

void zero_cells(CellRow cr) { std::memset(cr.f, 0, kCellFields * cr.n * sizeof(float)); }

inline void store_weight(float* f, size_t n, size_t j, size_t first, const gpu::TriangleWeight& w) {
  f[(first + 0) * n + j] = w.t.x;
  f[(first + 1) * n + j] = w.t.y;
  f[(first + 2) * n + j] = w.t.z;
  f[(first + 3) * n + j] = w.unit.x;
  f[(first + 4) * n + j] = w.unit.y;
  f[(first + 5) * n + j] = w.unit.z;
  f[(first + 6) * n + j] = w.count;
}

inline gpu::TriangleWeight load_weight(const float* f, size_t n, size_t j, size_t first) {
  gpu::TriangleWeight w;
  w.t = {f[(first + 0) * n + j], f[(first + 1) * n + j], f[(first + 2) * n + j]};
  w.unit = {f[(first + 3) * n + j], f[(first + 4) * n + j], f[(first + 5) * n + j]};
  w.count = f[(first + 6) * n + j];
  return w;
}

/// (flags & (1 << bit)) != 0, spelled so that GCC's vectorizer accepts it: it folds the plain
/// test of bit 0 into a 1-bit conversion it cannot vectorize.
inline bool flag_set(gpu::uint flags, int bit) {
  return static_cast<int32_t>(flags << (31 - bit)) < 0;
}

/// Cell row between vertex rows top and bot. kFlags: compute the flags (mesh_cell_eval) into
/// tri_row; else read them from tri_row. kWeights: store the triangle weights into cr.
template <bool kFlags, bool kWeights>
[[gnu::always_inline]] inline void cell_row(const RowKernelArgs& a, VertexRow top, VertexRow bot, uint8_t* __restrict tri_row,
              CellRow cr) {
  const size_t last = static_cast<size_t>(a.cols) - 1;
  const vec3 origin = a.origin;
  const gpu::MeshParamsGpu prm = a.mesh;
  const float* __restrict t = top.f;
  const float* __restrict b = bot.f;
  const size_t n = top.n;
  float* __restrict w = cr.f;
#pragma GCC ivdep  // outputs never overlap the scratch rows read
  for (size_t c = 0; c < last; ++c) {
    const vec3 p00 = at(t, n, c), p01 = at(t, n, c + 1), p10 = at(b, n, c), p11 = at(b, n, c + 1);
    vec3 n_up, n_lo;
    gpu::uint flags;
    if constexpr (kFlags) {
      flags = gpu::mesh_cell_eval(p00, p01, p10, p11, t[kLim * n + c], t[kLim * n + c + 1],
                                  b[kLim * n + c], b[kLim * n + c + 1], origin, prm, n_up, n_lo);
      tri_row[c] = static_cast<uint8_t>(flags);
    } else {
      flags = tri_row[c];
      n_up = gpu::cross(p01 - p00, p11 - p00);  // = cell_triangle_cross(upper)
      n_lo = gpu::cross(p11 - p00, p10 - p00);  // = cell_triangle_cross(lower)
    }
    if constexpr (kWeights) {
      static_assert(gpu::kMeshTriUpper == 1u && gpu::kMeshTriLower == 2u);
      store_weight(w, n, c + 1, kTux, gpu::triangle_weight(n_up, flag_set(flags, 0)));
      store_weight(w, n, c + 1, kTlx, gpu::triangle_weight(n_lo, flag_set(flags, 1)));
    }
  }
  {
    if constexpr (kFlags) tri_row[last] = 0;
    if constexpr (kWeights) {
      const gpu::TriangleWeight zero = gpu::triangle_weight(vec3{0.0f, 0.0f, 0.0f}, false);
      store_weight(w, n, last + 1, kTux, zero);
      store_weight(w, n, last + 1, kTlx, zero);
    }
  }
}

[[gnu::always_inline]] inline void nbr_row(const uint8_t* prev, const uint8_t* cur, int cols, uint8_t* out) {
  out[0] = static_cast<uint8_t>(gpu::mesh_nbr_bits(cur[0], prev[0], 0u, 0u));
  for (int c = 1; c < cols; ++c)
    out[c] = static_cast<uint8_t>(gpu::mesh_nbr_bits(cur[c], prev[c], cur[c - 1], prev[c - 1]));
}

/// Normals of vertex row v from the cell rows above (prev) and below (cur): the six triangles
/// in normal_triangle's order (cur cell c upper, lower; cur cell c-1 upper; prev cell c lower;
/// prev cell c-1 upper, lower), summed component by component from +0 exactly as
/// triangle_sums_add does, then normal_from_sums.
[[gnu::always_inline]] inline void normal_row(const RowKernelArgs& a, int r, VertexRow v, CellRow prev, CellRow cur,
                float* tmp) {
  const vec3 origin = a.origin;
  const size_t cols = static_cast<size_t>(a.cols);
  const size_t n = v.n;
  const float* __restrict px = v.f + kX * n;
  const float* __restrict py = v.f + kY * n;
  const float* __restrict pz = v.f + kZ * n;
  // The 6 contributions as (array base, offset): field f of contribution k at base[k] + f * n.
  const float* __restrict cu = cur.f + kTux * n;
  const float* __restrict cl = cur.f + kTlx * n;
  const float* __restrict pu = prev.f + kTux * n;
  const float* __restrict pl = prev.f + kTlx * n;
#pragma GCC ivdep  // outputs never overlap the scratch rows read
  for (size_t c = 0; c < cols; ++c) {
    const size_t j = c + 1, jm = c;  // cell c and cell c - 1 (zero cell for c = 0)
    float acc[7];
    for (int f = 0; f < 7; ++f) {
      const size_t o = static_cast<size_t>(f) * n;
      float x = 0.0f;
      x = x + cu[o + j];
      x = x + cl[o + j];
      x = x + cu[o + jm];
      x = x + pl[o + j];
      x = x + pu[o + jm];
      x = x + pl[o + jm];
      acc[f] = x;
    }
    gpu::TriangleSums s;
    s.sum = {acc[0], acc[1], acc[2]};
    s.sum_unit = {acc[3], acc[4], acc[5]};
    s.count = acc[6];
    const vec3 p = {px[c], py[c], pz[c]};
    vec3 nc;
    float plc;
    gpu::normal_from_sums(s, p, gpu::all_finite(p), origin, nc, plc);
    tmp[c] = nc.x;  // SoA first: the compiler does not vectorize 3-strided stores
    tmp[n + c] = nc.y;
    tmp[2 * n + c] = nc.z;
    tmp[3 * n + c] = plc;
  }
  const size_t base = static_cast<size_t>(r) * cols;
  float* out_n = a.normal + 3 * base;
  for (size_t c = 0; c < cols; ++c) {
    out_n[3 * c] = tmp[c];
    out_n[3 * c + 1] = tmp[n + c];
    out_n[3 * c + 2] = tmp[2 * n + c];
  }
  std::memcpy(a.planarity + base, tmp + 3 * n, cols * sizeof(float));
}

template <RowMode kMode>
[[gnu::always_inline]] inline void run_block(const RowKernelArgs& a, int r0, int r1) {
  constexpr bool kFlags = kMode != RowMode::NormalsFromMesh;
  constexpr bool kNormals = kMode != RowMode::Mesh;
  const int cols = a.cols;
  Scratch& s = scratch(cols);
  VertexRow top = s.v[0], bot = s.v[1];
  CellRow prev = s.cell[0], cur = s.cell[1];
  const uint8_t* prev_tri = s.tri_zero;
  load_vertex_row(a, r0, top);
  if (r0 > 0) {
    load_vertex_row(a, r0 - 1, s.v[2]);
    uint8_t* row = kFlags ? s.tri_local : a.tri + static_cast<size_t>(r0 - 1) * cols;
    cell_row<kFlags, kNormals>(a, s.v[2], top, row, prev);
    prev_tri = row;
  } else if constexpr (kNormals) {
    zero_cells(prev);
  }
  for (int r = r0; r < r1; ++r) {
    uint8_t* tri_row = a.tri + static_cast<size_t>(r) * cols;
    if (r + 1 < a.rows) {
      load_vertex_row(a, r + 1, bot);
      cell_row<kFlags, kNormals>(a, top, bot, tri_row, cur);
    } else {
      if constexpr (kFlags) std::memset(tri_row, 0, static_cast<size_t>(cols));
      if constexpr (kNormals) zero_cells(cur);
    }
    if constexpr (kFlags) nbr_row(prev_tri, tri_row, cols, a.nbr + static_cast<size_t>(r) * cols);
    if constexpr (kNormals) normal_row(a, r, top, prev, cur, s.out);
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

// One clone per instruction set, picked at load time (ifunc): AVX2 where the CPU has it. The
// results do not depend on the clone: the same IEEE operations (add, mul, div, sqrt are
// correctly rounded at any vector width; -ffp-contract=off keeps FMA out).
// Not under a sanitizer: the ifunc resolver runs during relocation, before the sanitizer's
// runtime is set up, and its instrumented entry crashes there (seen with clang 14 TSan).
#if defined(__has_feature)
#if __has_feature(thread_sanitizer) || __has_feature(address_sanitizer)
#define DUALMAP_NO_IFUNC 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define DUALMAP_NO_IFUNC 1
#endif
#ifdef DUALMAP_NO_IFUNC
#define DUALMAP_ROW_CLONES
#else
#define DUALMAP_ROW_CLONES [[gnu::target_clones("avx2", "default")]]
#endif

DUALMAP_ROW_CLONES void run_mesh_block(const RowKernelArgs& a, int r0, int r1) {
  run_block<RowMode::Mesh>(a, r0, r1);
}
DUALMAP_ROW_CLONES void run_fused_block(const RowKernelArgs& a, int r0, int r1) {
  run_block<RowMode::MeshAndNormals>(a, r0, r1);
}
DUALMAP_ROW_CLONES void run_normals_block(const RowKernelArgs& a, int r0, int r1) {
  run_block<RowMode::NormalsFromMesh>(a, r0, r1);
}

void run_row_block(RowMode mode, const RowKernelArgs& a, int r0, int r1) {
  if (r0 >= r1 || a.cols <= 0) return;
  switch (mode) {
    case RowMode::Mesh: run_mesh_block(a, r0, r1); break;
    case RowMode::MeshAndNormals: run_fused_block(a, r0, r1); break;
    case RowMode::NormalsFromMesh: run_normals_block(a, r0, r1); break;
  }
}

}  // namespace dualmap::detail
