#pragma once
// Hand-made inputs for the Przybylski & Putz stage tests: analytic scenes cast on a spherical
// grid (rows = elevation, cols = azimuth, sensor at the origin), a mesh built by the paper's
// rule (edge length) and triangle-averaged normals, independent of the kernels under test.
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include "host/core/scan.hpp"
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"

namespace dualmap::testing_fixtures {

/// A bounded plane: points o + a*u + b*v with 0 <= a <= ua, 0 <= b <= vb.
struct Quad {
  Eigen::Vector3d o, u, v;  // u, v orthogonal unit vectors
  double ua, vb;
  int label;
};

/// Nearest hit of the ray origin + t*dir (t > 0) on the quads; t = inf when none.
inline double cast(const std::vector<Quad>& quads, const Eigen::Vector3d& dir, int& label) {
  double best = std::numeric_limits<double>::infinity();
  label = 0;
  for (const Quad& q : quads) {
    const Eigen::Vector3d n = q.u.cross(q.v);
    const double den = n.dot(dir);
    if (std::fabs(den) < 1e-12) continue;
    const double t = n.dot(q.o) / den;
    if (!(t > 0.0) || t >= best) continue;
    const Eigen::Vector3d p = t * dir - q.o;
    const double a = p.dot(q.u), b = p.dot(q.v);
    if (a < 0 || a > q.ua || b < 0 || b > q.vb) continue;
    best = t;
    label = q.label;
  }
  return best;
}

/// Casts a rows x cols grid of rays, azimuth in [az0, az1], elevation in [el0, el1] (radians),
/// with Gaussian range noise sigma (metres). hit(dir, label) returns the range or inf.
inline Scan cast_scan(int rows, int cols, double az0, double az1, double el0, double el1,
                      const std::function<double(const Eigen::Vector3d&, int&)>& hit,
                      double sigma, unsigned seed) {
  Scan s;
  s.resize(rows, cols);
  s.label.assign(s.size(), 0);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const double el = el0 + (el1 - el0) * r / std::max(1, rows - 1);
      const double az = az0 + (az1 - az0) * c / std::max(1, cols - 1);
      const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                std::sin(el));
      int label = 0;
      const double t = hit(dir, label);
      const size_t i = static_cast<size_t>(r) * cols + c;
      if (!std::isfinite(t)) continue;
      const Eigen::Vector3d p = (t + (sigma > 0 ? noise(rng) : 0.0)) * dir;
      for (int k = 0; k < 3; ++k) s.xyz[3 * i + k] = static_cast<float>(p[k]);
      s.label[i] = label;
    }
  return s;
}

/// Inside a 4 x 3 x 2.5 m box seen from (0, 0, 0), off-centre: five faces, labels 2..6.
inline std::vector<Quad> box_room_quads() {
  return {
      {{2.5, -1.2, -1.0}, {0, 1, 0}, {0, 0, 1}, 3.0, 2.5, 2},   // x = 2.5 front
      {{-1.5, 1.8, -1.0}, {1, 0, 0}, {0, 0, 1}, 4.0, 2.5, 3},   // y = 1.8 left
      {{-1.5, -1.2, -1.0}, {1, 0, 0}, {0, 0, 1}, 4.0, 2.5, 4},  // y = -1.2 right
      {{-1.5, -1.2, -1.0}, {1, 0, 0}, {0, 1, 0}, 4.0, 3.0, 5},  // z = -1 floor
      {{-1.5, -1.2, 1.5}, {1, 0, 0}, {0, 1, 0}, 4.0, 3.0, 6},   // z = 1.5 ceiling
  };
}

inline Scan cast_quads(int rows, int cols, double az0, double az1, double el0, double el1,
                       const std::vector<Quad>& quads, double sigma, unsigned seed) {
  return cast_scan(rows, cols, az0, az1, el0, el1,
                   [&](const Eigen::Vector3d& d, int& l) { return cast(quads, d, l); }, sigma,
                   seed);
}

/// The paper's mesh: triangles (r,c)(r,c+1)(r+1,c+1) and (r,c)(r+1,c)(r+1,c+1) of valid
/// vertices with every edge shorter than max_edge; neighbour bits follow their edges.
inline Mesh grid_mesh(const Scan& s, float max_edge) {
  Mesh m;
  m.rows = s.rows;
  m.cols = s.cols;
  m.tri.assign(s.size(), 0);
  m.nbr.assign(s.size(), 0);
  auto idx = [&](int r, int c) { return static_cast<size_t>(r) * s.cols + c; };
  auto edge_ok = [&](size_t a, size_t b) { return (s.point(a) - s.point(b)).norm() < max_edge; };
  auto link = [&](int r0, int c0, int r1, int c1) {
    for (int k = 0; k < 6; ++k) {
      if (r0 + kNeighbourOffsets[k][0] == r1 && c0 + kNeighbourOffsets[k][1] == c1)
        m.nbr[idx(r0, c0)] |= static_cast<uint8_t>(1u << k);
      if (r1 + kNeighbourOffsets[k][0] == r0 && c1 + kNeighbourOffsets[k][1] == c0)
        m.nbr[idx(r1, c1)] |= static_cast<uint8_t>(1u << k);
    }
  };
  for (int r = 0; r + 1 < s.rows; ++r)
    for (int c = 0; c + 1 < s.cols; ++c) {
      const size_t a = idx(r, c), b = idx(r, c + 1), d = idx(r + 1, c), e = idx(r + 1, c + 1);
      const bool va = s.valid(a), vb = s.valid(b), vd = s.valid(d), ve = s.valid(e);
      if (va && vb && ve && edge_ok(a, b) && edge_ok(b, e) && edge_ok(a, e)) {
        m.tri[a] |= kTriUpper;
        link(r, c, r, c + 1);
        link(r, c + 1, r + 1, c + 1);
        link(r, c, r + 1, c + 1);
      }
      if (va && vd && ve && edge_ok(a, d) && edge_ok(d, e) && edge_ok(a, e)) {
        m.tri[a] |= kTriLower;
        link(r, c, r + 1, c);
        link(r + 1, c, r + 1, c + 1);
        link(r, c, r + 1, c + 1);
      }
    }
  return m;
}

/// PCA normals over the mesh-connected vertices of a (2h+1)^2 window, facing the sensor at the
/// origin; planarity = lambda0 / trace. NaN where fewer than 3 points.
inline Normals window_normals(const Scan& s, const Mesh& m, int h = 2) {
  Normals out;
  out.n.assign(3 * s.size(), std::nanf(""));
  out.planarity.assign(s.size(), std::nanf(""));
  for (int r = 0; r < s.rows; ++r)
    for (int c = 0; c < s.cols; ++c) {
      const size_t i = static_cast<size_t>(r) * s.cols + c;
      if (!s.valid(i) || m.nbr[i] == 0) continue;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
      int n = 0;
      const Eigen::Vector3d pi = s.point(i).cast<double>();
      for (int dr = -h; dr <= h; ++dr)
        for (int dc = -h; dc <= h; ++dc) {
          const int rr = r + dr, cc = c + dc;
          if (rr < 0 || cc < 0 || rr >= s.rows || cc >= s.cols) continue;
          const size_t j = static_cast<size_t>(rr) * s.cols + cc;
          if (!s.valid(j) || m.nbr[j] == 0) continue;
          const Eigen::Vector3d p = s.point(j).cast<double>() - pi;
          if (p.norm() > 0.2) continue;
          sum += p;
          outer += p * p.transpose();
          ++n;
        }
      if (n < 3) continue;
      const Eigen::Vector3d mean = sum / n;
      const Eigen::Matrix3d cov = outer / n - mean * mean.transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
      Eigen::Vector3d nv = es.eigenvectors().col(0);
      if (nv.dot(-pi) < 0) nv = -nv;
      for (int k = 0; k < 3; ++k) out.n[3 * i + k] = static_cast<float>(nv[k]);
      const double tr = es.eigenvalues().sum();
      out.planarity[i] = tr > 0 ? static_cast<float>(es.eigenvalues()(0) / tr) : 0.0f;
    }
  return out;
}

/// Per-vertex normals as the sum of the unit normals of the valid incident triangles (the
/// kernel's Triangle method), facing the sensor at the origin; planarity = 1 - |mean normal|.
inline Normals triangle_normals(const Scan& s, const Mesh& m) {
  std::vector<Eigen::Vector3d> sum(s.size(), Eigen::Vector3d::Zero());
  std::vector<int> cnt(s.size(), 0);
  auto add = [&](size_t a, size_t b, size_t c) {
    Eigen::Vector3d n = (s.point(b) - s.point(a)).cast<double>().cross(
        (s.point(c) - s.point(a)).cast<double>());
    if (!(n.norm() > 0)) return;
    n.normalize();
    if (n.dot(-s.point(a).cast<double>()) < 0) n = -n;
    for (size_t v : {a, b, c}) {
      sum[v] += n;
      ++cnt[v];
    }
  };
  for (int r = 0; r + 1 < s.rows; ++r)
    for (int c = 0; c + 1 < s.cols; ++c) {
      const size_t a = static_cast<size_t>(r) * s.cols + c, b = a + 1, d = a + s.cols, e = d + 1;
      if (m.tri[a] & kTriUpper) add(a, b, e);
      if (m.tri[a] & kTriLower) add(a, d, e);
    }
  Normals out;
  out.n.assign(3 * s.size(), std::nanf(""));
  out.planarity.assign(s.size(), std::nanf(""));
  for (size_t i = 0; i < s.size(); ++i) {
    if (cnt[i] == 0 || !(sum[i].norm() > 0)) continue;
    const Eigen::Vector3d n = sum[i].normalized();
    for (int k = 0; k < 3; ++k) out.n[3 * i + k] = static_cast<float>(n[k]);
    out.planarity[i] = static_cast<float>(1.0 - sum[i].norm() / cnt[i]);
  }
  return out;
}

}  // namespace dualmap::testing_fixtures
