// Stages 2 and 3 of Przybylski & Putz §3: least-squares plane fit with one outlier-removal
// round, and acceptance by size and eq. (1).
#include <Eigen/Eigenvalues>
#include <cmath>
#include <vector>

#include "host/seg/przybylski/segment_points.hpp"
#include "host/seg/przybylski/stages.hpp"
#include "host/seg/przybylski/tasks.hpp"

namespace dualmap::przybylski {
namespace {

Eigen::Vector3d point_d(const Scan& scan, size_t i) { return scan.point(i).cast<double>(); }

/// The world-frame plane of moments m taken relative to point ref, facing the scanner.
PlaneFit fit_world(const PlaneMoments& m, const Eigen::Vector3d& ref,
                   const Eigen::Vector3d& origin) {
  if (m.count < 3) return {};
  PlaneFit f = fit_plane(m, origin - (ref + m.centroid()));
  if (f.ok) f.plane.d += f.plane.n.dot(ref);  // n.(p - ref) = d_local -> n.p = d_local + n.ref
  return f;
}

/// Standard deviation of the points along the second principal axis (the narrower in-plane
/// extent), metres: about the noise level for a one-row "segment" strung along a scan line.
double in_plane_width(const PlaneMoments& m) {
  if (m.count < 3) return 0.0;
  const Eigen::Vector3d c = m.centroid();
  const Eigen::Matrix3d cov = m.outer / static_cast<double>(m.count) - c * c.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, es.eigenvalues()(1)));
}

}  // namespace

double mean_absolute_deviation(const Scan& scan, const std::vector<int32_t>& label, int k,
                               const Plane& plane) {
  double sum = 0.0;
  size_t n = 0;
  for (size_t i = 0; i < label.size(); ++i)
    if (label[i] == k) {
      sum += plane.signed_distance(point_d(scan, i));
      ++n;
    }
  if (n == 0) return 0.0;
  const double mean = sum / static_cast<double>(n);  // d-hat of eq. (1)
  double dev = 0.0;
  for (size_t i = 0; i < label.size(); ++i)
    if (label[i] == k) dev += std::fabs(plane.signed_distance(point_d(scan, i)) - mean);
  return dev / static_cast<double>(n);
}

namespace {

/// Stages 2-3 for the points pts[0..n) of one segment (ascending index): the moments are taken
/// relative to the segment's first point (keeps the covariance exact for coordinates far from
/// the origin); outliers get label 0.
SegmentFit fit_one(const Scan& scan, const uint32_t* pts, size_t n, const Eigen::Vector3d& origin,
                   const PrzybylskiParams& params, int32_t* label) {
  SegmentFit fit;
  if (n == 0) return fit;
  const Eigen::Vector3d ref = point_d(scan, pts[0]);
  // First least-squares fit and the mean point-plane distance.
  PlaneMoments first;
  for (size_t j = 0; j < n; ++j) first.add(point_d(scan, pts[j]) - ref);
  const PlaneFit pf = fit_world(first, ref, origin);
  if (pf.ok) {
    // |d_i| once per point, kept for the outlier test (scratch of this thread, across calls).
    static thread_local std::vector<double> distance;
    if (distance.size() < n) distance.resize(n);
    double sum_abs = 0.0;
    for (size_t j = 0; j < n; ++j) {
      distance[j] = std::fabs(pf.plane.signed_distance(point_d(scan, pts[j])));
      sum_abs += distance[j];
    }
    fit.mean_distance = sum_abs / static_cast<double>(first.count);
    const double limit =
        std::max<double>(params.outlier_min, params.outlier_factor * fit.mean_distance);
    // Points farther than the limit leave the segment ("lie on a different surface", §3).
    for (size_t j = 0; j < n; ++j)
      if (distance[j] > limit) label[pts[j]] = 0;
  }
  // Second fit on the points kept, then eq. (1) with d-hat from the moments.
  PlaneMoments second;
  for (size_t j = 0; j < n; ++j)
    if (label[pts[j]] != 0) second.add(point_d(scan, pts[j]) - ref);
  const PlaneFit f = fit_world(second, ref, origin);
  fit.size = static_cast<int>(second.count);
  fit.ok = f.ok;
  if (!f.ok) return fit;
  fit.plane = f.plane;
  fit.rms = f.rms;
  fit.width = in_plane_width(second);
  const double dhat = f.plane.signed_distance(ref + second.centroid());
  double dev = 0.0;
  for (size_t j = 0; j < n; ++j)
    if (label[pts[j]] != 0) dev += std::fabs(f.plane.signed_distance(point_d(scan, pts[j])) - dhat);
  fit.deviation = dev / static_cast<double>(fit.size);
  return fit;
}

}  // namespace

std::vector<SegmentFit> fit_segments(const Scan& scan, std::vector<int32_t>& label, int count,
                                     const PrzybylskiParams& params) {
  return fit_segments(Exec{Backend::Serial, 1}, scan, label, count, params);
}

std::vector<SegmentFit> fit_segments(const Exec& exec, const Scan& scan,
                                     std::vector<int32_t>& label, int count,
                                     const PrzybylskiParams& params) {
  std::vector<SegmentFit> fits;
  fit_segments(exec, scan, label, count, params, fits);
  return fits;
}

void fit_segments(const Exec& exec, const Scan& scan, std::vector<int32_t>& label, int count,
                  const PrzybylskiParams& params, std::vector<SegmentFit>& fits) {
  fits.assign(count > 0 ? count : 0, SegmentFit{});
  if (count <= 0) return;
  const Eigen::Vector3d origin = sensor_origin(scan).cast<double>();
  static thread_local SegmentPoints members_buffer;
  SegmentPoints& members = members_buffer;  // the tasks read this thread's buffer
  group_by_label(exec, label.data(), label.size(), count, members);
  // One task per segment: each reads and writes only its own points' labels.
  parallel_for_tasks(exec, static_cast<size_t>(count), [&](size_t k) {
    fits[k] = fit_one(scan, members.index.data() + members.offset[k], members.size(int(k) + 1),
                      origin, params, label.data());
  });
}

std::vector<Plane> accept_segments(std::vector<int32_t>& label,
                                   const std::vector<SegmentFit>& fits,
                                   const PrzybylskiParams& params) {
  const int count = static_cast<int>(fits.size());
  std::vector<int32_t> remap(count + 1, 0);
  std::vector<Plane> planes;
  for (int k = 0; k < count; ++k) {
    const SegmentFit& f = fits[k];
    // §3 acceptance: more than min_points points, and D of eq. (1) below D_max.
    // Added to §3: a segment narrower than min_width (points strung along one scan line, whose
    // "plane" is the sweep plane of the scanner) is no plane of the scene.
    // Added to §3 as well: a segment whose kept points fit their plane with an RMS above
    // sigma_p (grow_distance, the secondary growth's bound) is no plane at the user's
    // tolerance. Eq. (1)'s mean |deviation| lets heavy-tailed sets through (mixed pixels: the
    // 1000-scan stress run's seed 425 kept a segment with D < 8 mm but RMS 17.5 mm > 15 mm).
    if (f.ok && f.size > params.min_points && f.deviation < params.d_max &&
        f.width >= params.min_width && f.rms <= params.grow_distance) {
      planes.push_back(f.plane);
      remap[k + 1] = static_cast<int32_t>(planes.size());
    }
  }
  for (auto& l : label) l = (l > 0 && l <= count) ? remap[l] : 0;
  return planes;
}

int compact_labels(std::vector<int32_t>& label, std::vector<Plane>& planes) {
  const int count = static_cast<int>(planes.size());
  std::vector<char> used(count + 1, 0);
  for (int32_t l : label)
    if (l > 0 && l <= count) used[l] = 1;
  std::vector<int32_t> remap(count + 1, 0);
  std::vector<Plane> kept;
  for (int k = 1; k <= count; ++k)
    if (used[k]) {
      kept.push_back(planes[k - 1]);
      remap[k] = static_cast<int32_t>(kept.size());
    }
  for (auto& l : label) l = (l > 0 && l <= count) ? remap[l] : 0;
  planes = std::move(kept);
  return static_cast<int>(planes.size());
}

}  // namespace dualmap::przybylski
