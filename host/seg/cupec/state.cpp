#include "host/seg/cupec/state.hpp"

#include <cmath>

#include "host/core/error.hpp"

namespace dualmap::cupec {

PlaneFit State::fit(const std::vector<int32_t>& vertices) const {
  // Moments relative to the first point keep the covariance exact for far-away coordinates.
  PlaneMoments m;
  if (vertices.empty()) return {};
  const Eigen::Vector3d origin = point(vertices[0]);
  for (int32_t v : vertices) m.add(point(v) - origin);
  PlaneFit f = fit_plane(m, viewpoint - origin - m.centroid());
  if (f.ok) f.plane.d += f.plane.n.dot(origin);
  return f;
}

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
      p.refits < 0 || p.expand_min_size < 0 || p.expand_passes < 1 || p.expand_passes > 2 || !(p.parallel_tol > 0) || !(p.regrow_normal_agreement >= 0))
    throw Error("cupec", "parameter out of range (sigma_p >= 0, noise_factor > 0, sigma_p_min > 0, sigma_p_per_m >= 0, sigma_n > 0, "
                         "min_size >= 1, refits >= 0, expand_min_size >= 0, expand_passes 1 or 2, parallel_tol > 0, "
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
  s.usable.assign(s.n, 0);
  s.tol.assign(s.n, 0.0f);
  s.nbr.assign(s.n, 0);
  const float* xyz = s.xyz;
  const float* nrm = s.nrm;
  const Eigen::Vector3f vp = s.viewpoint.cast<float>();
  // Per-vertex precomputation on exec's back-end: each item writes only its own entries.
  parallel_for(exec, s.n, [&](size_t v) {
    const bool ok = std::isfinite(xyz[3 * v]) && std::isfinite(xyz[3 * v + 1]) &&
                    std::isfinite(xyz[3 * v + 2]) && std::isfinite(nrm[3 * v]) &&
                    std::isfinite(nrm[3 * v + 1]) && std::isfinite(nrm[3 * v + 2]);
    s.usable[v] = ok;
    if (ok) {
      const float dx = xyz[3 * v] - vp.x(), dy = xyz[3 * v + 1] - vp.y(), dz = xyz[3 * v + 2] - vp.z();
      const float range = std::sqrt(dx * dx + dy * dy + dz * dz);
      s.tol[v] = static_cast<float>(p.sigma_p + p.sigma_p_per_m * range);
    }
  });
  // Adjacency: keep bit k of v only when the neighbour is in the grid, usable, and has the
  // reverse bit, so every traversal below sees an undirected graph of usable vertices.
  const uint8_t* nb = mesh.nbr.data();
  const int rows = s.rows, cols = s.cols;
  parallel_for(exec, s.n, [&](size_t vi) {
    const int v = static_cast<int>(vi);
    if (!s.usable[v]) return;
    const int r = v / cols, c = v % cols;
    uint8_t m = 0;
    for (int k = 0; k < 6; ++k) {
      if (!(nb[v] >> k & 1)) continue;
      const int rr = r + kNeighbourOffsets[k][0], cc = c + kNeighbourOffsets[k][1];
      if (rr < 0 || rr >= rows || cc < 0 || cc >= cols) continue;
      const int u = rr * cols + cc;
      const int back = (k + 3) % 6;
      if (!(nb[u] >> back & 1)) continue;
      const bool u_ok = std::isfinite(xyz[3 * u]) && std::isfinite(xyz[3 * u + 1]) &&
                        std::isfinite(xyz[3 * u + 2]) && std::isfinite(nrm[3 * u]) &&
                        std::isfinite(nrm[3 * u + 1]) && std::isfinite(nrm[3 * u + 2]);
      if (u_ok) m |= static_cast<uint8_t>(1u << k);
    }
    s.nbr[v] = m;
  });
  s.seg.assign(s.n, 0);
  s.planes.assign(1, Plane{});
  s.size.assign(1, 0);
  s.queue.clear();
  s.visited.resize(s.n);
  s.in_g.resize(s.n);
  s.queued_seg.resize(s.n + 1);  // segment ids are at most n
  s.link_head.resize(s.n + 1);
  s.link_tail.resize(s.n + 1);
  s.comp.resize(s.n);
  s.dist.resize(s.n);
  s.parent.resize(s.n);
  s.tri_dist.resize(2 * s.n);
  s.tri_parent.resize(2 * s.n);
  s.cut_mask.assign(s.n, 0);
  s.he_seen.assign(s.n, 0);
  s.flow.assign(6 * s.n, 0);
}

}  // namespace dualmap::cupec
