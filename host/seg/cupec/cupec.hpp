#pragma once
// Cupec's planar segmentation (ARP3D.TR3 v2.1): region growing into planar segments
// (Alg. 1, criteria (2) and (3)), ExpandSegment (Alg. 2) which moves the boundary between two
// adjacent segments onto their separation plane (eqs. (4)-(5)) by an optimal cut, and Connect
// (Alg. 3, minimum spanning tree of the components of F''). The stages live beside this file:
// region_growing.*, expand_segment.*, wave_cut.*, connect.*; their shared state in state.hpp.
#include <cstdint>

#include "host/core/scan.hpp"
#include "host/seg/segmentation.hpp"
#include "kernels/backend.hpp"
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"

namespace dualmap {

/// Parameters of segment_cupec. The defaults were chosen by measurement on the simulator's
/// laser scenes (office, polyhedra, random at range noise 5 mm) and on SynPEB; docs/cupec.md
/// lists the sweep. Distances are absolute (metres): the method has no camera model, its
/// neighbours are the scan mesh's edges, so it needs no scaling with the angular step; range
/// noise of a laser scanner does not grow with range, so sigma_p is constant by default, and
/// sigma_p_per_m adds a term proportional to the range for depth cameras (noise ~ range^2).
struct CupecParams {
  /// Criterion (2): max |n^T p - d|, metres. 0 (default) = measured from the scan: noise_factor
  /// times the scan's range noise as measured by estimate_noise (clamped to sigma_p_min ..
  /// sigma_p_max), so one
  /// default serves a 1 mm and a 5 mm scanner alike. > 0: this value.
  double sigma_p = 0.0;
  double noise_factor = 4.5;   ///< sigma_p = noise_factor * measured noise when sigma_p == 0
  double sigma_p_min = 0.005;  ///< metres, floor of the measured sigma_p
  double sigma_p_max = 0.05;   ///< metres, ceiling of the measured sigma_p
  double sigma_p_per_m = 0.0;  ///< added to sigma_p per metre of the point's range (>= 0)
  double sigma_n = 0.20;       ///< criterion (3): max ||n_i - n||, unit-vector distance (> 0)
  int min_size = 30;           ///< segments with fewer points end with label 0 (>= 1)
  uint64_t seed = 1;           ///< seed of the generator that picks Alg. 1's random seeds
  bool expand = true;          ///< run ExpandSegment (Alg. 2); false = plain region growing
  /// ExpandSegment passes: 1 = the report's (Alg. 1 line 8, each segment right after it is
  /// grown); 2 (default) = and once more for every segment after Alg. 1 has assigned all
  /// points (beyond the report, measured: expand_again in expand_segment.cpp). 1 or 2.
  int expand_passes = 2;
  int refits = 2;              ///< least-squares refit + regrow rounds in Alg. 1 line 7 (>= 0)
  bool regrow_normal_test = false;  ///< keep criterion (3) when regrowing after a refit
                                    ///< (region_growing.cpp says why it is off by default)
  int expand_min_size = 10;    ///< segments smaller than this (their plane is the seed plane of
                               ///< a few noisy points) do not run ExpandSegment into others
  /// A least-squares refit + regrow round (Alg. 1 line 7) is kept only while the mean of the
  /// grown points' normals lies within regrow_normal_agreement * sigma_n of the refitted plane's
  /// normal (criterion (3) applied to the segment as a whole); 0 = no such check.
  /// region_growing.cpp says why.
  double regrow_normal_agreement = 1.0;
  double parallel_tol = 0.05;  ///< ||n - n'|| below this: planes parallel, eq. (4) undefined
  /// Alg. 2 line 5, beyond the report: G keeps only the vertices within expand_depth mesh
  /// steps (BFS layers) of F when the part beyond reaches F'' (the band where F's plane runs on
  /// across F', far from their boundary); expand_segment.cpp says why. 0 = unbounded (the
  /// report's G). >= 0. 5 (was 8): on the simulator's scenes the labels are still those of the
  /// unbounded G (test CupecSim.BoundedG...; 4 changes polyhedra's), and table_scene_mug's
  /// Alg. 2-3 takes 21 % fewer instructions (docs/cupec.md, fifth round).
  int expand_depth = 5;
};

/// Range noise of a scan along the surface normal, metres: the median over vertices of the
/// median |n_v . (p_u - p_v)| over mesh neighbours u, divided by 0.954 (the median of |X - Y|
/// for X, Y ~ N(0, s^2) is 0.954 s). Robust to edges and curvature as long as most vertices lie
/// on smooth surfaces. 0 when fewer than 10 vertices have a normal and 3 neighbours.
double estimate_noise(const Exec& exec, const Scan& scan, const Mesh& mesh, const Normals& normals);

/// Segments `scan` into planar segments with Cupec's method. `mesh` and `normals` are the
/// scan's mesh and normals (build_mesh, estimate_normals; normals oriented toward the sensor).
/// Vertices without a valid normal are never in a segment. The result's planes are least-squares
/// fits of the final point sets, oriented toward sensor_origin(scan). Same inputs and seed give the
/// same labels whatever `exec` says: the segmentation itself is the serial host stage, `exec`
/// only runs the per-vertex precomputation. Throws dualmap::Error when the mesh or normals do
/// not match the scan's grid or a parameter is out of range.
Segmentation segment_cupec(const Exec& exec, const Scan& scan, const Mesh& mesh,
                           const Normals& normals, const CupecParams& params = {});

struct SegmentOptions;
/// segment_cupec with `dualmap segment`'s options mapped onto CupecParams (unset options keep
/// CupecParams' defaults); the entry of host/seg/methods.cpp.
Segmentation segment_cupec_options(const Exec& exec, const Scan& scan, const Mesh& mesh,
                                   const Normals& normals, const SegmentOptions& options);

}  // namespace dualmap
