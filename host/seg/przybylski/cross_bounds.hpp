#pragma once
// Bounds on a segment's mean |point-plane distance| from its moments, for stage 5's cross test
// (Przybylski & Putz §3: the mean distance of one segment's points to the other's plane): most
// decisions of the merge loop follow from these in O(1), without a pass over the points.
#include <algorithm>
#include <cmath>
#include <limits>

#include "host/core/plane.hpp"

namespace dualmap::przybylski {

/// Bounds [lo, hi] on the mean |distance| of N = m.count points to `plane` (unit normal) as a
/// sum computed in doubles gives it: the terms |plane.signed_distance(p_i)| added one by one in
/// any order, divided by N, the p_i being the doubles whose moments m holds (summed in any
/// order). From the moments alone, O(1): lo from |sum d_i| <= sum |d_i| (the mean signed
/// distance), hi from sum |d_i| <= sqrt(N sum d_i^2) (Cauchy-Schwarz; sum d_i^2 from the second
/// moments). `extent` (metres) bounds every coordinate's magnitude. Both are widened by a bound
/// on every rounding involved (the sum's, the terms', the moments' and these formulas', each
/// below (N + 8) 4 u times the magnitudes, u = 2^-53), so lo <= the computed mean <= hi: a
/// decision these settle is the one the full sum would make. N = 0 or non-finite input gives
/// NaN or infinite bounds, which settle nothing.
struct MeanBounds {
  double lo, hi;
};
inline MeanBounds mean_bounds(const PlaneMoments& m, const Plane& plane, double extent) {
  const double count = static_cast<double>(m.count);
  constexpr double u = 0.5 * std::numeric_limits<double>::epsilon();
  const double scale = 3.0 * extent + std::fabs(plane.d) + 1.0;
  const double slack = 4.0 * (count + 8.0) * u * scale;             // metres
  const double slack_sq = 4.0 * (count + 8.0) * u * scale * scale;  // square metres
  const double widen = 2.0 * (count + 2.0) * u;                     // relative
  const double signed_mean = (plane.n.dot(m.sum) - count * plane.d) / count;
  const double mean_sq = (plane.n.dot(m.outer * plane.n) - 2.0 * plane.d * plane.n.dot(m.sum)) /
                             count + plane.d * plane.d;
  return {(std::fabs(signed_mean) - slack) * (1.0 - widen),
          (std::sqrt(std::max(mean_sq + slack_sq, 0.0)) + slack) * (1.0 + widen)};
}

}  // namespace dualmap::przybylski
