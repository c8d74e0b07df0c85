#pragma once
// The stages of Przybylski & Putz's plane extraction (§3), one function each, so that each can
// be tested on hand-made inputs. segment_przybylski() composes them. Labels: one int32 per
// scan vertex, 0 = in no segment, k >= 1 = segment k (planes[k - 1]).
#include <cstdint>
#include <vector>

#include "host/core/plane.hpp"
#include "host/seg/przybylski/przybylski.hpp"

namespace dualmap::przybylski {

/// Stage 1 (§3 primary segmentation): region growing over mesh neighbours with an explicit
/// stack (the paper's recursion without its depth limit). A neighbour joins when it is
/// unassigned, closer than max_step + max_step_rel * range, |n_cur . n_nb| > min_normal_dot and
/// |n_cur . unit(p_nb - p_cur)| < max_step_normal_dot, and (an addition) |n_seed . n_nb| >
/// min_seed_normal_dot. Seeds are taken in order of increasing
/// planarity score (most planar first; ties by index). Returns labels 0..count.
std::vector<int32_t> primary_segmentation(const Scan& scan, const Mesh& mesh,
                                          const Normals& normals, const PrzybylskiParams& params,
                                          int& count);

struct EdgeMasks;
/// The same with the per-edge conditions already evaluated (edge_masks(), host/seg/przybylski/
/// edges.hpp, with the same params): the region growing then only reads bits.
std::vector<int32_t> primary_segmentation(const Scan& scan, const Mesh& mesh,
                                          const Normals& normals, const EdgeMasks& masks,
                                          const PrzybylskiParams& params, int& count);
/// The same, the seed order's per-vertex work on exec's back-end (the growth itself is
/// serial: it depends on the order); the result does not depend on the back-end.
std::vector<int32_t> primary_segmentation(const Exec& exec, const Scan& scan, const Mesh& mesh,
                                          const Normals& normals, const EdgeMasks& masks,
                                          const PrzybylskiParams& params, int& count);
/// The same into `label` (resized to the scan, its buffer reused).
void primary_segmentation(const Exec& exec, const Scan& scan, const Mesh& mesh,
                          const Normals& normals, const EdgeMasks& masks,
                          const PrzybylskiParams& params, std::vector<int32_t>& label, int& count);

/// Stage 2 + 3 result for one segment.
struct SegmentFit {
  Plane plane;
  int size = 0;                ///< points kept after the outlier removal
  double mean_distance = 0.0;  ///< mean |d_i| of the first fit, metres
  double deviation = 0.0;      ///< D of eq. (1) over the kept points, metres
  double rms = 0.0;            ///< RMS distance of the kept points to the plane, metres
  double width = 0.0;          ///< std dev along the second principal axis, metres
  bool ok = false;             ///< false when the fit is degenerate (too few / collinear points)
};

/// Stage 2 (§3): least-squares plane of each segment 1..count, mean point-plane distance, then
/// points with |d_i| > max(outlier_min, outlier_factor * mean) leave the segment (label 0) and
/// the plane is fitted again. Normals face the scanner. Also computes D of eq. (1).
std::vector<SegmentFit> fit_segments(const Scan& scan, std::vector<int32_t>& label, int count,
                                     const PrzybylskiParams& params);

/// The same with one task per segment on exec's back-end; the result does not depend on the
/// back-end or thread count.
std::vector<SegmentFit> fit_segments(const Exec& exec, const Scan& scan,
                                     std::vector<int32_t>& label, int count,
                                     const PrzybylskiParams& params);
/// The same into `fits` (its buffer reused).
void fit_segments(const Exec& exec, const Scan& scan, std::vector<int32_t>& label, int count,
                  const PrzybylskiParams& params, std::vector<SegmentFit>& fits);

/// Eq. (1): D = sum |d_i - mean(d)| / n over the points of `label == k`, d_i signed.
double mean_absolute_deviation(const Scan& scan, const std::vector<int32_t>& label, int k,
                               const Plane& plane);

/// Stage 3 (§3 acceptance): keeps segments with size > min_points, D < d_max and width >=
/// min_width (an addition against one-scan-line segments), relabels the
/// kept ones densely 1..K (order kept) and clears the others. Returns their planes.
std::vector<Plane> accept_segments(std::vector<int32_t>& label,
                                   const std::vector<SegmentFit>& fits,
                                   const PrzybylskiParams& params);

/// Stage 4 (§3 secondary segmentation + resegmentation). Each segment, in index order, grows
/// from all its points over mesh neighbours (step below the stage-1 distance limit) to every
/// point with |n . p - d| < grow_distance, whether or not another segment holds it already, so a
/// point may be claimed by several segments. Each point then belongs to the claiming segment
/// whose plane is closest (smaller |d|; an exact tie goes to the lower index). Resegmentation
/// then grows over mesh neighbours with equal owner index only: each connected piece becomes a
/// segment of its own with its parent's plane; the points of pieces of at most min_points
/// points join an adjacent kept segment when within grow_distance of its plane (else label 0).
/// Rewrites label and planes.
void secondary_segmentation(const Scan& scan, const Mesh& mesh, std::vector<int32_t>& label,
                            std::vector<Plane>& planes, const PrzybylskiParams& params);

/// The same with the edge masks precomputed (edge_masks() with the same params) and the
/// point-plane distance tests of the growth run on exec's back-end; the result does not depend
/// on the back-end or thread count.
void secondary_segmentation(const Exec& exec, const Scan& scan, const Mesh& mesh,
                            const EdgeMasks& masks, std::vector<int32_t>& label,
                            std::vector<Plane>& planes, const PrzybylskiParams& params);

/// Segment adjacency: sorted, unique neighbour lists (1-based ids) of segments 1..count, two
/// segments being neighbours when a mesh edge joins their points.
std::vector<std::vector<int>> segment_adjacency(const Mesh& mesh,
                                                const std::vector<int32_t>& label, int count);
/// The same, the rows scanned in parallel on exec's back-end (the same lists on every one).
std::vector<std::vector<int>> segment_adjacency(const Exec& exec, const Mesh& mesh,
                                                const std::vector<int32_t>& label, int count);

/// Stage 5 (§3 merging). For each segment and each neighbour on its adjacency list: when
/// n_a . n_b > merge_normal_dot, the cross test computes the mean |distance| of a's points to
/// b's plane and of b's points to a's plane; the segment whose points have the greater mean
/// distance to the other's plane is absorbed by the other, whose plane stays unchanged and
/// whose adjacency list gains the absorbed one's.
/// Pairs whose smaller mean exceeds merge_max_distance are not merged. Repeats until nothing
/// merges; then relabels densely. Rewrites label and planes.
void merge_segments(const Scan& scan, const Mesh& mesh, std::vector<int32_t>& label,
                    std::vector<Plane>& planes, const PrzybylskiParams& params);
/// The same, the adjacency built on exec's back-end; the result does not depend on it.
void merge_segments(const Exec& exec, const Scan& scan, const Mesh& mesh,
                    std::vector<int32_t>& label, std::vector<Plane>& planes,
                    const PrzybylskiParams& params);

/// Relabels segments densely 1..K in order of first appearance of their old id (ascending old
/// id), dropping ids with no point; planes follow. Returns K.
int compact_labels(std::vector<int32_t>& label, std::vector<Plane>& planes);

}  // namespace dualmap::przybylski
