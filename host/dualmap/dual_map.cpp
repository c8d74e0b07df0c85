#include "host/dualmap/dual_map.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "host/core/error.hpp"
#include "host/dualmap/plane_fusion.hpp"
#include "host/octree/insert.hpp"
#include "host/sim/scanner.hpp"
#include "kernels/mesh.hpp"

namespace dualmap {

DualMap::DualMap(const DualMapOptions& options) : options_(options), tree_(options.grid) {}

int DualMap::match_plane(const Plane& p, const std::vector<Eigen::Vector3d>& hull) const {
  const double cos_max = std::cos(options_.merge_angle_deg * M_PI / 180.0);
  int best = -1;
  double best_dd = 1e300;
  for (size_t i = 0; i < planes_.size(); ++i) {
    const MapPlane& m = planes_[i];
    if (m.plane.n.dot(p.n) < cos_max) continue;
    const double dd = std::abs(m.plane.d - p.d);
    if (dd > options_.merge_offset) continue;
    if (outline_gap(m.plane, hull, m.parts) > options_.merge_gap) continue;
    if (dd < best_dd) {
      best_dd = dd;
      best = static_cast<int>(i);
    }
  }
  return best;
}

ScanInsertReport DualMap::add_scan(const Exec& exec, const Scan& scan, const Segmentation& seg) {
  const size_t n = scan.size();
  if (seg.label.size() != n)
    throw Error(scan.source, "segmentation has " + std::to_string(seg.label.size()) +
                                 " labels for " + std::to_string(n) + " points");
  const int K = seg.segment_count();
  for (int32_t l : seg.label)
    if (l < 0 || l > K) throw Error(scan.source, "segment label " + std::to_string(l) + " out of range");
  const int scan_index = scans_++;
  ScanInsertReport rep;
  const Eigen::Isometry3d T = scan.viewpoint.matrix();
  origins_.push_back(T.translation());
  std::vector<float> world(3 * n, std::nanf(""));
  for (size_t i = 0; i < n; ++i) {
    if (!scan.valid(i)) continue;
    const Eigen::Vector3d p = T * scan.point(i).cast<double>();
    for (int a = 0; a < 3; ++a) world[3 * i + a] = static_cast<float>(p[a]);
  }
  // Plane segments -> map planes (new or fused with one seen before).
  std::vector<PlaneMoments> moments(K + 1);
  std::vector<Eigen::Vector3d> lo(K + 1, Eigen::Vector3d::Constant(1e300)),
      hi(K + 1, Eigen::Vector3d::Constant(-1e300));
  std::vector<std::vector<Eigen::Vector3d>> pts(K + 1);
  for (size_t i = 0; i < n; ++i) {
    const int l = seg.label[i];
    if (l == 0 || !scan.valid(i)) continue;
    const Eigen::Vector3d p(world[3 * i], world[3 * i + 1], world[3 * i + 2]);
    moments[l].add(p);
    lo[l] = lo[l].cwiseMin(p);
    hi[l] = hi[l].cwiseMax(p);
    pts[l].push_back(p);
  }
  std::vector<int> global(K + 1, 0);
  for (int k = 1; k <= K; ++k) {
    if (moments[k].count < 3) continue;
    Plane p;
    p.n = T.linear() * seg.planes[k - 1].n;
    p.d = seg.planes[k - 1].d + p.n.dot(T.translation());
    const std::vector<Eigen::Vector3d> hull = plane_hull(p, pts[k]);
    int m = match_plane(p, hull);
    if (m < 0) {
      MapPlane mp;
      mp.id = static_cast<int>(planes_.size()) + 1;
      mp.plane = p;
      planes_.push_back(mp);
      m = static_cast<int>(planes_.size()) - 1;
      ++rep.planes_new;
    } else {
      ++rep.planes_merged;
    }
    MapPlane& mp = planes_[m];
    mp.moments.merge(moments[k]);
    const PlaneFit fit = fit_plane(mp.moments, mp.plane.n);
    if (fit.ok) mp.plane = fit.plane;
    mp.lo = mp.lo.cwiseMin(lo[k]);
    mp.hi = mp.hi.cwiseMax(hi[k]);
    if (std::find(mp.scans.begin(), mp.scans.end(), scan_index) == mp.scans.end())
      mp.scans.push_back(scan_index);
    mp.outline_points.insert(mp.outline_points.end(), hull.begin(), hull.end());
    mp.parts.push_back(hull);
    global[k] = mp.id;
  }
  rep.plane_ids = global;
  // Occupancy: one update per cell, with free space along each beam when asked.
  std::vector<uint8_t> beyond_range(n, 0);  // measured points past max_range: not hits
  if (options_.free_space) {
    std::vector<float> origins(3 * n), ends = world;
    const bool beams = scan.beams.known() && static_cast<int>(scan.beams.tilt_angle.size()) == scan.rows &&
                       static_cast<int>(scan.beams.beam_angle.size()) == scan.cols;
    for (size_t i = 0; i < n; ++i) {
      Eigen::Vector3d o = T.translation();
      if (beams) {
        double bo[3], bd[3];
        sim::beam_ray(scan.beams, static_cast<int>(i / scan.cols), static_cast<int>(i % scan.cols), bo, bd);
        o = T * Eigen::Vector3d(bo[0], bo[1], bo[2]);
        if (!scan.valid(i) && options_.max_range > 0) {  // no return: carve up to max range
          const Eigen::Vector3d e = o + T.linear() * Eigen::Vector3d(bd[0], bd[1], bd[2]) * (2 * options_.max_range);
          for (int a = 0; a < 3; ++a) ends[3 * i + a] = static_cast<float>(e[a]);
        }
      }
      for (int a = 0; a < 3; ++a) origins[3 * i + a] = static_cast<float>(o[a]);
      if (scan.valid(i) && options_.max_range >= 0.0 &&
          (Eigen::Vector3d(world[3 * i], world[3 * i + 1], world[3 * i + 2]) - o).norm() > options_.max_range)
        beyond_range[i] = 1;
    }
    Rays rays;
    rays.ends = ends.data();
    rays.count = n;
    rays.origins = origins.data();
    rep.outside = insert_rays(exec, tree_, rays, options_.max_range).outside;
  } else {
    rep.outside = insert_points(exec, tree_, world.data(), n).outside;
  }
  // Payload: plane ids of planar points, indices of non-planar points, in the cells they hit.
  const PointKeys keys = point_keys(exec, tree_.grid(), world.data(), n);
  for (size_t i = 0; i < n; ++i) {
    if (keys.code[i] == octree_keys::kNoKey) continue;
    // Cells the occupancy update did not hit (points beyond max range) hold no payload either.
    if (beyond_range[i]) continue;
    const uint32_t leaf = tree_.insert_code(keys.code[i]);
    const int g = seg.label[i] > 0 ? global[seg.label[i]] : 0;
    if (g > 0) {
      bool present = false;
      tree_.for_each_payload(leaf, [&](bool is_seg, uint32_t v) {
        present = present || (is_seg && v == static_cast<uint32_t>(g));
      });
      if (!present) tree_.add_segment(leaf, static_cast<uint32_t>(g));
      ++rep.planar_points;
    } else {
      tree_.add_point(leaf, static_cast<uint32_t>(nonplanar_.size() / 3));
      nonplanar_.insert(nonplanar_.end(), &world[3 * i], &world[3 * i] + 3);
      ++rep.nonplanar_points;
    }
  }
  // Planar triangles: the scan mesh's valid triangles whose three vertices share a plane.
  if (scan.rows >= 2 && scan.cols >= 2) {
    const Mesh mesh = build_mesh(exec, scan);
    const size_t cols = static_cast<size_t>(scan.cols);
    auto add_tri = [&](size_t a, size_t b, size_t c) {
      const int l = seg.label[a];
      if (l == 0 || seg.label[b] != l || seg.label[c] != l || global[l] == 0) return;
      for (size_t v : {a, b, c}) triangles_.insert(triangles_.end(), &world[3 * v], &world[3 * v] + 3);
      triangle_ids_.push_back(global[l]);
    };
    for (size_t r = 0; r + 1 < static_cast<size_t>(scan.rows); ++r)
      for (size_t c = 0; c + 1 < cols; ++c) {
        const size_t i = r * cols + c;
        if (mesh.tri[i] & kTriUpper) add_tri(i, i + 1, i + cols + 1);
        if (mesh.tri[i] & kTriLower) add_tri(i, i + cols, i + cols + 1);
      }
  }
  return rep;
}

void DualMap::finish() {
  for (MapPlane& mp : planes_) {
    mp.polygon = plane_hull(mp.plane, mp.outline_points);
    mp.outline_points = mp.polygon;
  }
}

}  // namespace dualmap
