#include "host/seg/cupec/state.hpp"

#include <atomic>
#include <cfloat>
#include <cmath>

#include "host/core/error.hpp"
#include "kernels/grid_loop.hpp"

namespace dualmap::cupec {

namespace {

/// State::fit's plane from its sums (`origin`: the first point; `viewpoint`: State::viewpoint).
inline PlaneFit fit_moments(const Eigen::Vector3d& viewpoint, const Eigen::Vector3d& origin,
                            size_t count, const MomentSums& sums) {
  const double* m9 = sums.s;
  PlaneMoments m;
  m.count = count;
  m.sum = Eigen::Vector3d(m9[0], m9[1], m9[2]);
  m.outer << m9[3], m9[4], m9[5], m9[4], m9[6], m9[7], m9[5], m9[7], m9[8];
  PlaneFit f = fit_plane(m, viewpoint - origin - m.centroid());
  if (f.ok) f.plane.d += f.plane.n.dot(origin);
  return f;
}

}  // namespace

PlaneFit State::fit(const int32_t* vertices, size_t count) const {
  // Moments relative to the first point keep the covariance exact for far-away coordinates
  // (MomentSums::add: PlaneMoments::add's sums, so the fit is the same to the last bit).
  if (count == 0) return {};
  const double ox = xyz[3 * vertices[0]], oy = xyz[3 * vertices[0] + 1],
               oz = xyz[3 * vertices[0] + 2];
  MomentSums m;
  for (size_t i = 0; i < count; ++i) {
    const float* q = xyz + 3 * static_cast<size_t>(vertices[i]);
    m.add(static_cast<double>(q[0]) - ox, static_cast<double>(q[1]) - oy,
          static_cast<double>(q[2]) - oz);
  }
  return fit_moments(viewpoint, Eigen::Vector3d(ox, oy, oz), count, m);
}

PlaneFit State::fit_sums(const Eigen::Vector3d& origin, size_t count, const MomentSums& sums) const {
  return fit_moments(viewpoint, origin, count, sums);
}

namespace {

/// usable[v] (point and normal finite) and tol[v] (criterion (2) threshold, metres; 0 when not
/// usable) for v in [v0, v1). Branch-free so that it runs several vertices at a time. Returns
/// whether every usable vertex's tol equals `uniform`. kRange false (per_m == 0): the range
/// term per_m * range is 0 for a finite range and NaN for an infinite one (a squared distance
/// over FLT_MAX), so t is sigma_p or NaN, told by the squared distance alone: the same
/// thresholds without the square root, which keeps GCC from vectorising the loop (errno).
template <bool kRange>
bool usable_and_tol(const float* xyz, const float* nrm, const Eigen::Vector3f& vp, double sigma_p,
                    double per_m, float uniform, size_t v0, size_t v1, uint8_t* __restrict usable,
                    float* __restrict tol) {
  unsigned all_uniform = 1;
  const float t_flat = static_cast<float>(sigma_p);
  for (size_t v = v0; v < v1; ++v) {
    const float* q = xyz + 3 * v;
    const float* nv = nrm + 3 * v;
    const float x = q[0], y = q[1], z = q[2], a = nv[0], b = nv[1], c = nv[2];
    // Finite: |value| <= FLT_MAX (false for inf and NaN), as std::isfinite.
    const unsigned ok = (std::fabs(x) <= FLT_MAX) & (std::fabs(y) <= FLT_MAX) & (std::fabs(z) <= FLT_MAX) &
                        (std::fabs(a) <= FLT_MAX) & (std::fabs(b) <= FLT_MAX) & (std::fabs(c) <= FLT_MAX);
    usable[v] = static_cast<uint8_t>(ok);
    const float dx = x - vp.x(), dy = y - vp.y(), dz = z - vp.z();
    const float range2 = dx * dx + dy * dy + dz * dz;
    float t;
    if constexpr (kRange) {
      t = static_cast<float>(sigma_p + per_m * std::sqrt(range2));
    } else {
      t = range2 <= FLT_MAX ? t_flat : NAN;  // NaN range2 only where !ok (tol 0 below)
    }
    tol[v] = ok ? t : 0.0f;
    all_uniform &= (ok ^ 1u) | static_cast<unsigned>(t == uniform);
  }
  return all_uniform != 0;
}

}  // namespace

void init_state(State& s, const Exec& exec, const Scan& scan, const Mesh& mesh,
                const Normals& normals, const CupecParams& p) {
  const std::string who = scan.source.empty() ? std::string("segment_cupec") : scan.source;
  if (scan.rows < 0 || scan.cols < 0 || scan.xyz.size() != 3 * scan.size())
    throw Error(who, "scan grid and point array disagree");
  if (mesh.rows != scan.rows || mesh.cols != scan.cols || mesh.nbr.size() != scan.size() ||
      mesh.tri.size() != scan.size())
    throw Error(who, "mesh does not match the scan grid");
  if (normals.n.size() != 3 * scan.size()) throw Error(who, "normals do not match the scan grid");
  if (!(p.sigma_p > 0) || !(p.noise_factor > 0) || !(p.sigma_p_min > 0) || !(p.sigma_p_per_m >= 0) || !(p.sigma_n > 0) || p.min_size < 1 ||
      p.refits < 0 || p.expand_min_size < 0 || p.expand_passes < 1 || p.expand_passes > 2 || p.expand_depth < 0 || !(p.parallel_tol > 0) || !(p.regrow_normal_agreement >= 0))
    throw Error("cupec", "parameter out of range (sigma_p >= 0, noise_factor > 0, sigma_p_min > 0, sigma_p_per_m >= 0, sigma_n > 0, "
                         "min_size >= 1, refits >= 0, expand_min_size >= 0, expand_passes 1 or 2, expand_depth >= 0, parallel_tol > 0, "
                         "regrow_normal_agreement >= 0)");
  s.rows = scan.rows;
  s.cols = scan.cols;
  s.n = scan.size();
  s.params = p;
  s.xyz = scan.xyz.data();
  s.nrm = normals.n.data();
  s.tri = mesh.tri.data();
  s.viewpoint = sensor_origin(scan).cast<double>();  // the normals face it too
  for (int k = 0; k < 6; ++k) s.delta[k] = kNeighbourOffsets[k][0] * s.cols + kNeighbourOffsets[k][1];
  // Every entry of usable, tol and nbr is written below: no fill first.
  s.usable.resize(s.n);
  s.tol.resize(s.n);
  s.nbr.resize(s.n);
  const float* xyz = s.xyz;
  const float* nrm = s.nrm;
  const Eigen::Vector3f vp = s.viewpoint.cast<float>();
  // Per-vertex precomputation on exec's back-end: each block writes only its own entries.
  // tol_uniform: the threshold of every usable vertex when they are all the same (no
  // range-proportional term), so that the criterion (2) tests need not load tol[v].
  const float uniform = static_cast<float>(p.sigma_p);
  std::atomic<bool> all_uniform{p.sigma_p_per_m == 0};
  detail::for_each_row_block(exec, s.rows, s.cols, [&](int r0, int r1) {
    const size_t v0 = static_cast<size_t>(r0) * s.cols, v1 = static_cast<size_t>(r1) * s.cols;
    const bool flat = p.sigma_p_per_m == 0;
    if (!(flat ? usable_and_tol<false> : usable_and_tol<true>)(
            xyz, nrm, vp, p.sigma_p, p.sigma_p_per_m, uniform, v0, v1, s.usable.data(), s.tol.data()))
      all_uniform.store(false, std::memory_order_relaxed);
  });
  s.tol_uniform = all_uniform.load() ? uniform : NAN;
  // Adjacency: keep bit k of v only when the neighbour is in the grid, usable, and has the
  // reverse bit, so every traversal below sees an undirected graph of usable vertices.
  const uint8_t* nb = mesh.nbr.data();
  const uint8_t* usable = s.usable.data();
  const int rows = s.rows, cols = s.cols;
  auto checked = [&](int r, int c) {  // any vertex, with the bounds tests
    const int v = r * cols + c;
    uint8_t m = 0;
    for (int k = 0; k < 6; ++k) {
      if (!(nb[v] >> k & 1)) continue;
      const int rr = r + kNeighbourOffsets[k][0], cc = c + kNeighbourOffsets[k][1];
      if (rr < 0 || rr >= rows || cc < 0 || cc >= cols) continue;
      const int u = rr * cols + cc;
      const int back = (k + 3) % 6;
      if ((nb[u] >> back & 1) && usable[u]) m |= static_cast<uint8_t>(1u << k);
    }
    return usable[v] ? m : uint8_t{0};
  };
  detail::for_each_row_block(exec, rows, cols, [&](int r0, int r1) {
    for (int r = r0; r < r1; ++r) {
      const int row = r * cols;
      if (r == 0 || r + 1 >= rows || cols < 3) {
        for (int c = 0; c < cols; ++c) s.nbr[row + c] = checked(r, c);
        continue;
      }
      s.nbr[row] = checked(r, 0);
      // Inside the grid every neighbour cell exists: the same bits, without a branch (bit k
      // of v and bit (k + 3) % 6 of neighbour k, kNeighbourOffsets order).
      const uint8_t *up = nb + row - cols, *mid = nb + row, *down = nb + row + cols;
      const uint8_t *us_up = usable + row - cols, *us_mid = usable + row,
                    *us_down = usable + row + cols;
      uint8_t* __restrict out = s.nbr.data() + row;
      const int c_end = cols - 1;
      for (int c = 1; c < c_end; ++c) {
        const unsigned m = mid[c];
        const unsigned bits = (m & mid[c + 1] >> 3 & us_mid[c + 1] & 1u) |           // (0, +1)
                              ((m >> 1 & down[c + 1] >> 4 & us_down[c + 1] & 1u) << 1) |  // (1, +1)
                              ((m >> 2 & down[c] >> 5 & us_down[c] & 1u) << 2) |      // (1, 0)
                              ((m >> 3 & mid[c - 1] & us_mid[c - 1] & 1u) << 3) |     // (0, -1)
                              ((m >> 4 & up[c - 1] >> 1 & us_up[c - 1] & 1u) << 4) |  // (-1, -1)
                              ((m >> 5 & up[c] >> 2 & us_up[c] & 1u) << 5);           // (-1, 0)
        out[c] = static_cast<uint8_t>(bits & (0u - us_mid[c]));
      }
      s.nbr[row + cols - 1] = checked(r, cols - 1);
    }
  });
  s.seg.assign(s.n, 0);
  s.planes.assign(1, Plane{});
  s.size.assign(1, 0);
  s.last_fit.clear();
  s.queue.clear();
  for (auto* list : {&s.grow_members[0], &s.grow_members[1], &s.grow_frontier[0], &s.grow_frontier[1],
                     &s.grow_rejected, &s.grow_rejected_other, &s.grow_known})
    list->reserve(s.n);
  s.grow_status.assign(s.n, State::kGrowFree);  // s.seg is all 0 (in A)
  s.grow_counters = {};
  s.visited.resize(s.n);
  s.queued_seg.resize(s.n + 1);  // segment ids are at most n
  s.link_head.resize(s.n + 1);
  s.link_tail.resize(s.n + 1);
  s.comp.resize(s.n);
  s.reach.resize(s.n);
  s.reach_packed.resize(s.n);
  // Wedge k of (r, c) is the triangle upper(r,c), lower(r,c), upper(r,c-1), lower(r-1,c-1),
  // upper(r-1,c-1), lower(r-1,c) for k = 0..5 (wave_cut.cpp); its cell must lie inside the
  // grid (rows - 1 x cols - 1 cells).
  s.wedges.resize(s.n);
  const uint8_t* tri = s.tri;
  detail::for_each_row_block(exec, rows, cols, [&](int r0, int r1) {
    constexpr int kCell[6][2] = {{0, 0}, {0, 0}, {0, -1}, {-1, -1}, {-1, -1}, {-1, 0}};
    constexpr uint8_t kFlag[6] = {kTriUpper, kTriLower, kTriUpper, kTriLower, kTriUpper, kTriLower};
    auto checked = [&](int r, int c) {  // any vertex, with the bounds tests
      uint8_t m = 0;
      for (int k = 0; k < 6; ++k) {
        const int rr = r + kCell[k][0], cc = c + kCell[k][1];
        if (rr < 0 || cc < 0 || rr >= rows - 1 || cc >= cols - 1) continue;
        if (tri[rr * cols + cc] & kFlag[k]) m |= static_cast<uint8_t>(1u << k);
      }
      if (c == 0) m |= State::kFirstColumn;
      if (c >= cols - 2) m |= State::kLastCellColumn;
      return m;
    };
    for (int r = r0; r < r1; ++r) {
      uint8_t* out = s.wedges.data() + static_cast<size_t>(r) * cols;
      if (r == 0 || r + 1 >= rows || cols < 3) {
        for (int c = 0; c < cols; ++c) out[c] = checked(r, c);
        continue;
      }
      // 1 <= r <= rows - 2, 1 <= c <= cols - 2: all four cells lie in the grid, the same bits
      // without a branch (kTriUpper = 1, kTriLower = 2).
      out[0] = checked(r, 0);
      const uint8_t* here = tri + static_cast<size_t>(r) * cols;  // cells (r, c)
      const uint8_t* above = here - cols;                           // cells (r - 1, c)
      uint8_t* __restrict row_out = out;
      const int c_end = cols - 1;
      for (int c = 1; c < c_end; ++c) {
        const unsigned m = (here[c] & 3u) |                 // wedges 0, 1: upper, lower (r, c)
                           (here[c - 1] & 1u) << 2 |        // 2: upper (r, c - 1)
                           (above[c - 1] >> 1 & 1u) << 3 |  // 3: lower (r - 1, c - 1)
                           (above[c - 1] & 1u) << 4 |       // 4: upper (r - 1, c - 1)
                           (above[c] >> 1 & 1u) << 5;       // 5: lower (r - 1, c)
        row_out[c] = static_cast<uint8_t>(m);
      }
      out[cols - 2] |= State::kLastCellColumn;
      out[cols - 1] = checked(r, cols - 1);
    }
  });
  // Scratch every stage returns to its rest state (all 0 or empty) before it
  // returns: filled only when the size changes or the last segmentation did not finish.
  if (!s.scratch_at_rest || s.in_g.size() != s.n || s.failed2.size() != s.n) {
    s.in_g.reset(s.n);
    s.failed2.reset(s.n);
  }
  s.interior.resize(s.n);  // set by expand_again before it is read
  s.scratch_at_rest = false;  // segment_cupec sets it again when it finishes
}

}  // namespace dualmap::cupec
