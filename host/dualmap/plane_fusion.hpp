#pragma once
// Fusion test for plane segments of different scans (issue 6, "Planes of different scans that
// are one surface are merged"): normals within an angle, offsets within sigma_p, and outlines
// that overlap or lie within a gap on the plane. Outlines are the convex hulls of the segments'
// points; a map plane keeps the outline of every segment merged into it (its parts), so a
// surface seen in pieces is tested piece by piece, not by its bounding box.
#include <Eigen/Core>
#include <vector>

#include "host/core/plane.hpp"

namespace dualmap {

/// Distance (metres) between two convex polygons in the plane (vertices in order, either
/// orientation; 1 or 2 vertices: a point or a segment); 0 when they overlap or touch, +inf when
/// either is empty.
double convex_polygon_gap(const std::vector<Eigen::Vector2d>& a,
                          const std::vector<Eigen::Vector2d>& b);

/// Orthonormal basis (u, v) of the plane with unit normal n.
void plane_basis(const Eigen::Vector3d& n, Eigen::Vector3d& u, Eigen::Vector3d& v);

/// Convex hull (Andrew's monotone chain) of points projected on the plane, back in 3D on it.
std::vector<Eigen::Vector3d> plane_hull(const Plane& plane, const std::vector<Eigen::Vector3d>& pts);

/// Smallest gap (metres) on `plane` between the outline `hull` and any of `parts` (outlines,
/// 3D points near the plane), all projected on the plane's basis; +inf when parts is empty.
double outline_gap(const Plane& plane, const std::vector<Eigen::Vector3d>& hull,
                   const std::vector<std::vector<Eigen::Vector3d>>& parts);

}  // namespace dualmap
