// Stage 6 (§4): smoothing onto the segment planes and edge improvement between segments.
#include "host/simplify/refine.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "host/core/error.hpp"
#include "host/seg/przybylski/edges.hpp"
#include "host/seg/przybylski/neighbours.hpp"
#include "host/seg/przybylski/tasks.hpp"

namespace dualmap {
namespace {

/// Closest point to p on the line {x : n_a.x = d_a, n_b.x = d_b}; false for near-parallel planes.
bool closest_on_line(const Plane& a, const Plane& b, const Eigen::Vector3d& p, double min_sine,
                     Eigen::Vector3d& out) {
  const double c = a.n.dot(b.n);
  const double det = 1.0 - c * c;  // |n_a x n_b|^2
  if (det < min_sine * min_sine) return false;
  // x = p - alpha n_a - beta n_b with the two plane equations holding.
  const double ra = a.signed_distance(p), rb = b.signed_distance(p);
  const double alpha = (ra - c * rb) / det, beta = (rb - c * ra) / det;
  out = p - alpha * a.n - beta * b.n;
  return true;
}

/// The point where three planes meet; false when they do not meet in one point.
bool corner_point(const Plane& a, const Plane& b, const Plane& c, Eigen::Vector3d& out) {
  Eigen::Matrix3d m;
  m.row(0) = a.n.transpose();
  m.row(1) = b.n.transpose();
  m.row(2) = c.n.transpose();
  if (std::fabs(m.determinant()) < 0.05) return false;
  out = m.partialPivLu().solve(Eigen::Vector3d(a.d, b.d, c.d));
  return true;
}

}  // namespace

std::vector<float> refine_segments(const Exec& exec, const Scan& scan, const Mesh& mesh,
                                   const Segmentation& seg, const RefineParams& params) {
  std::vector<float> out;
  refine_segments(exec, scan, mesh, seg, params, out);
  return out;
}

void refine_segments(const Exec& exec, const Scan& scan, const Mesh& mesh, const Segmentation& seg,
                     const RefineParams& params, std::vector<float>& out) {
  const size_t n = scan.size();
  if (seg.label.size() != n || mesh.nbr.size() != n || scan.xyz.size() != 3 * n ||
      mesh.rows < 0 || mesh.cols < 0 ||
      static_cast<size_t>(mesh.rows) * static_cast<size_t>(mesh.cols) != n)
    throw Error("refine", "segmentation, mesh and scan sizes disagree");
  const int count = seg.segment_count();
  for (int32_t l : seg.label)
    if (l < 0 || l > count) throw Error("refine", "label " + std::to_string(l) + " has no plane");
  // Smoothing: each segment point onto its plane along the plane normal, by d_i; then edge
  // improvement of that smoothed point. A vertex reads only its own position and its
  // neighbours' labels, so one pass writes the output (order-free, any back-end).
  // One row per task (a row knows its vertices' grid positions: no division per vertex).
  out.assign(scan.xyz.begin(), scan.xyz.end());
  const int cols = mesh.cols;
  const przybylski::NeighbourSteps steps(mesh);
  auto refine_vertex = [&](size_t i, int r, int c) {
    const int a = seg.label[i];
    if (a <= 0 || !scan.valid(i)) return;
    const Plane& pa = seg.planes[a - 1];
    const Eigen::Vector3d raw = scan.point(i).cast<double>();
    const Eigen::Vector3d q = raw - pa.signed_distance(raw) * pa.n;
    // The smoothed position, rounded to float as stored.
    const Eigen::Vector3d p = q.cast<float>().cast<double>();
    for (int j = 0; j < 3; ++j) out[3 * i + j] = static_cast<float>(p[j]);
    int others[6], m = 0;
    auto note = [&](size_t j) {
      const int b = seg.label[j];
      if (b <= 0 || b == a) return;
      for (int t = 0; t < m; ++t)
        if (others[t] == b) return;
      others[m++] = b;
    };
    // Away from the border every neighbour is in the grid: the walk by index steps, without
    // the row and column checks the border needs (the same neighbours in the same order).
    if (r > 0 && c > 0 && r + 1 < mesh.rows && c + 1 < cols)
      przybylski::for_each_masked(steps, i, mesh.nbr[i], note);
    else
      przybylski::for_each_neighbour(mesh, i, r, c, note);
    if (m == 0) return;
    double best = params.sigma_p;
    Eigen::Vector3d target = p;
    bool moved = false;
    if (m >= 2) {  // a corner of three segments: try the common point of the first three
      Eigen::Vector3d x;
      if (corner_point(pa, seg.planes[others[0] - 1], seg.planes[others[1] - 1], x) &&
          (x - p).norm() <= best) {
        target = x;
        moved = true;
      }
    }
    if (!moved)
      for (int t = 0; t < m; ++t) {
        Eigen::Vector3d x;
        if (!closest_on_line(pa, seg.planes[others[t] - 1], p, params.min_line_sine, x)) continue;
        const double dist = (x - p).norm();
        if (dist <= best) {
          best = dist;
          target = x;
          moved = true;
        }
      }
    if (!moved) return;
    for (int j = 0; j < 3; ++j) out[3 * i + j] = static_cast<float>(target[j]);
  };
  przybylski::parallel_for_tasks(exec, static_cast<size_t>(std::max(mesh.rows, 0)), [&](size_t rr) {
    const int r = static_cast<int>(rr);
    for (int c = 0; c < cols; ++c) refine_vertex(rr * static_cast<size_t>(cols) + c, r, c);
  });
}

}  // namespace dualmap
