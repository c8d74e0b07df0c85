#pragma once
// Przybylski & Putz, "Dual representation of 3D map for mobile robots", §3: plane extraction
// from one organized scan by normal-based region growing on the scan's triangle mesh.
//   1 primary segmentation   region growing over mesh neighbours, the four §3 conditions
//   2 plane fit              least squares, drop points far from the plane, fit again
//   3 acceptance             size and eq. (1): D = sum|d_i - mean d| / n < D_max
//   4 secondary segmentation growth of accepted segments by point-plane distance (a point may
//                            be claimed by several segments), then resegmentation by index
//   5 merging                adjacency list; similar neighbours merged, cross test decides
// Stages 6-7 (refinement, mesh simplification) live in host/simplify/ and run on any
// Segmentation.
//
// Every default below was chosen by measurement on the simulator's office / polyhedra / random
// scenes (SICK LMS 200 pattern, range noise sigma = 5 mm); see docs/przybylski.md.
#include "host/core/scan.hpp"
#include "host/seg/segmentation.hpp"
#include "kernels/backend.hpp"
#include "kernels/mesh.hpp"
#include "kernels/normals.hpp"

namespace dualmap {

struct PrzybylskiParams {
  // --- stage 1: primary segmentation (§3, the four conditions) ---
  /// Condition 2: Cartesian distance between the current and the neighbouring point must be
  /// below max_step + max_step_rel * range(current). Metres, fraction of range. Default 0.10 m
  /// + 0.05 * range (a 1 deg tilt step at 5 m is 0.087 m).
  float max_step = 0.10f;
  float max_step_rel = 0.05f;
  /// Condition 3: |n_cur . n_nb| must exceed this (cosine). Default cos 12 deg = 0.978.
  float min_normal_dot = 0.978f;
  /// Condition 4: |n_cur . unit(p_nb - p_cur)| must stay below this (cosine of the angle
  /// between the normal and the step; 0 = the step lies in the tangent plane). Default 0.35
  /// (the step may leave the tangent plane by up to ~20 deg, which 5 mm noise on a 2.6 cm grid
  /// step already reaches).
  float max_step_normal_dot = 0.35f;
  /// Added to §3: |n_seed . n_nb| must exceed this too, so that normals blurred across a crease
  /// cannot lead the growth round a corner in small steps (with the four conditions alone a
  /// wall and the floor grew into one segment, which eq. (1) then rejected: both were lost).
  /// Default cos 30 deg = 0.866; 0 turns the check off (the paper's growth).
  float min_seed_normal_dot = 0.866f;

  // --- stage 2: plane fit ---
  /// Points with |d_i| > max(outlier_min, outlier_factor * mean |d_i|) are removed before the
  /// second fit. Factor (unitless) and metres. Default 2.5 and 0.01 m.
  float outlier_factor = 2.5f;
  float outlier_min = 0.01f;

  // --- stage 3: acceptance ---
  /// A segment is a plane when it has more than min_points points (after stage 2) ...
  int min_points = 30;
  /// ... and D of eq. (1) is below d_max. Metres. Default 0.008 m (5 mm Gaussian noise gives
  /// D ~ 4 mm; a 0.5 m-radius cylinder patch of 30 deg gives D ~ 5 mm... see docs).
  float d_max = 0.008f;
  /// ... and (an addition to §3) its points spread at least min_width along the second
  /// principal axis (standard deviation, metres): a run of points along one scan line lies in
  /// the scanner's sweep plane with D ~ 0 and would pass eq. (1). Default 0.02 m.
  float min_width = 0.02f;

  // --- stage 4: secondary segmentation ---
  /// A neighbour joins an accepted segment when |n . p - d| < grow_distance. Metres.
  /// Default 0.015 m (3 sigma of the simulated range noise).
  float grow_distance = 0.015f;

  // --- stage 5: merging ---
  /// Neighbouring segments merge when n_a . n_b exceeds this. Default cos 8 deg = 0.990
  /// (two walls at 20 deg, dot 0.940, stay apart).
  float merge_normal_dot = 0.990f;
  /// ... and the smaller of the two cross-test average distances is below this (an addition to
  /// §3: without it, parallel neighbours offset by a step, e.g. a door in its frame, would
  /// merge). Metres. Default 0.02 m.
  float merge_max_distance = 0.02f;
};

/// Segments `scan` into planar segments by Przybylski & Putz's stages 1-5. `mesh` and
/// `normals` must have been computed from this scan (same rows x cols, else Error("przybylski",
/// ...)); vertices with a NaN normal never seed or join primary segments but may join in the
/// secondary growth. Returns dense labels (0 = not planar) and the plane of each segment (the
/// plane of the absorbing segment where segments merged, as §3 says), and the time of each
/// stage in stage_ms. Runs its loops on exec's CPU back-end; the result does not depend on it.
Segmentation segment_przybylski(const Exec& exec, const Scan& scan, const Mesh& mesh,
                                const Normals& normals, const PrzybylskiParams& params = {});

/// The same into `out`, reusing the buffers `out` holds from an earlier call (any scan size):
/// a caller that segments scan after scan with one Segmentation gets no fresh pages for the
/// labels (with glibc's default allocator settings a fresh page costs tens of microseconds on
/// this project's machines). The result is the same as a fresh call's.
void segment_przybylski(const Exec& exec, const Scan& scan, const Mesh& mesh,
                        const Normals& normals, const PrzybylskiParams& params, Segmentation& out);

struct SegmentOptions;

/// The parameters `dualmap segment` options stand for: sigma_p -> grow_distance (metres),
/// sigma_n -> min_normal_dot = 1 - sigma_n^2 / 2 (|n_i - n| < sigma_n), min_size -> segments
/// of at least min_size points. Throws Error("--sigma-p" / "--sigma-n" / "--min-size", ...)
/// for values out of range.
PrzybylskiParams przybylski_params(const SegmentOptions& options);

/// segment_przybylski with przybylski_params(options): the `--method przybylski` entry.
Segmentation segment_przybylski_options(const Exec& exec, const Scan& scan, const Mesh& mesh,
                                        const Normals& normals, const SegmentOptions& options);

}  // namespace dualmap
