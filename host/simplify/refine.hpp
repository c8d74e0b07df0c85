#pragma once
// Stage 6 of Przybylski & Putz (§4 "3D model refinement"), for any Segmentation: every segment
// point is moved onto its segment's plane, then the edges between neighbouring segments are
// improved by moving their boundary vertices onto the planes' intersection line.
#include <vector>

#include "host/core/scan.hpp"
#include "host/seg/segmentation.hpp"
#include "kernels/backend.hpp"
#include "kernels/mesh.hpp"

namespace dualmap {

struct RefineParams {
  /// sigma_p, metres: a boundary vertex moves to the intersection line of its plane and a
  /// neighbouring segment's plane (or to the corner point of three planes) only when that is
  /// at most this far. Default 0.05 m, about one grid step of a 0.5 deg scan at 5 m.
  float sigma_p = 0.05f;
  /// Planes whose normals are closer than this angle (sine of it) have no usable intersection
  /// line. Default 0.17 (10 deg).
  float min_line_sine = 0.17f;
};

/// The refined vertex positions, 3 floats per scan vertex (the scan's xyz where a vertex is in
/// no segment or invalid). Smoothing (§4): p' = p - d_i n_k with d_i = n_k . p - d_k, the
/// signed distance of eq. (1), so p' lies on plane k. Edge improvement: a vertex of segment a
/// with a mesh neighbour in segment b != a moves to the closest point of the line where planes
/// a and b meet, when that is within sigma_p (with neighbours in two other segments b, c, to the
/// point where the three planes meet, when that is within sigma_p; else the closest line). The
/// moved vertex stays on plane a. Throws Error("refine", ...) when the sizes disagree.
std::vector<float> refine_segments(const Exec& exec, const Scan& scan, const Mesh& mesh,
                                   const Segmentation& seg, const RefineParams& params = {});

/// The same into `out` (3 floats per scan vertex), reusing its buffer from an earlier call (no
/// fresh pages for a caller that refines scan after scan); the result is the same as a fresh
/// call's. Throws as above, `out` unchanged then.
void refine_segments(const Exec& exec, const Scan& scan, const Mesh& mesh, const Segmentation& seg,
                     const RefineParams& params, std::vector<float>& out);

}  // namespace dualmap
