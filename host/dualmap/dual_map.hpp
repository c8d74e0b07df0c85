#pragma once
// The dual map (Przybylski & Putz §1, §5): plane segments (one entry per physical surface,
// fused over scans) plus the occupancy octree whose leaves hold the ids of the plane segments
// and the indices of the non-planar points that fall in them.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "host/core/plane.hpp"
#include "host/core/scan.hpp"
#include "host/octree/octree.hpp"
#include "host/seg/segmentation.hpp"
#include "kernels/backend.hpp"

namespace dualmap {

struct DualMapOptions {
  OctreeGrid grid{0.05, 16};
  bool free_space = false;       ///< carve free space along each beam (OctoMap's insertPointCloud)
  double max_range = -1.0;       ///< metres; < 0 none. With free_space, no-return beams of a
                                 ///< scan with known beam geometry carve up to it
  double merge_angle_deg = 10.0; ///< planes of two scans merge when their normals are this close
  double merge_offset = 0.05;    ///< ... their offsets d within this (metres, sigma_p) ...
  double merge_gap = 0.25;       ///< ... and their outlines overlap or lie this close on the
                                 ///< plane (metres; host/dualmap/plane_fusion.hpp)
};

/// One plane of the map, in the map frame.
struct MapPlane {
  int id = 0;                     ///< 1-based, the segment id stored in the octree leaves
  Plane plane;
  PlaneMoments moments;           ///< of all its points (world frame)
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  std::vector<int> scans;         ///< indices of the input scans it was seen in
  std::vector<Eigen::Vector3d> polygon;  ///< convex outline of its points on the plane
  std::vector<Eigen::Vector3d> outline_points;  ///< points kept to compute the polygon
  /// Outline (convex hull, map frame) of every scan segment merged into it: a new segment is
  /// fused when its outline overlaps or comes within merge_gap of one of them.
  std::vector<std::vector<Eigen::Vector3d>> parts;
};

/// Counters of one add_scan call.
struct ScanInsertReport {
  size_t planar_points = 0, nonplanar_points = 0, outside = 0, planes_new = 0, planes_merged = 0;
  std::vector<int> plane_ids;  ///< per scan segment k (index k, 0 unused): its map plane id, 0 none
};

class DualMap {
 public:
  explicit DualMap(const DualMapOptions& options = {});

  /// Adds one scan (points in its own frame, placed by scan.viewpoint) with its segmentation
  /// (seg.label per point, 0 = not planar; planes in the scan frame). Planar points go into the
  /// octree as their (fused) plane id, the others as point indices (into nonplanar_points());
  /// occupancy gets one update per cell (with free space when options.free_space).
  /// Throws dualmap::Error(scan.source, ...) when seg does not match the scan.
  ScanInsertReport add_scan(const Exec& exec, const Scan& scan, const Segmentation& seg);

  const Octree& octree() const { return tree_; }
  const std::vector<MapPlane>& planes() const { return planes_; }
  /// Non-planar points, 3 floats each, map frame.
  const std::vector<float>& nonplanar_points() const { return nonplanar_; }
  /// Planar triangles of every scan (map frame): 9 floats per triangle, and its plane id.
  const std::vector<float>& plane_triangles() const { return triangles_; }
  const std::vector<int>& plane_triangle_ids() const { return triangle_ids_; }
  int scan_count() const { return scans_; }
  /// The sensor position (viewpoint translation, map frame) of every scan added.
  const std::vector<Eigen::Vector3d>& scan_origins() const { return origins_; }
  const DualMapOptions& options() const { return options_; }

  /// Recomputes every plane's polygon (convex hull of its points projected on the plane).
  void finish();

 private:
  int match_plane(const Plane& p, const std::vector<Eigen::Vector3d>& hull) const;

  DualMapOptions options_;
  Octree tree_;
  std::vector<MapPlane> planes_;
  std::vector<float> nonplanar_;
  std::vector<float> triangles_;
  std::vector<int> triangle_ids_;
  int scans_ = 0;
  std::vector<Eigen::Vector3d> origins_;
};

}  // namespace dualmap
