#include "host/seg/cupec/region_growing.hpp"

#include <utility>

namespace dualmap::cupec {
namespace {

/// One breadth-first pass: from `seed`, add adjacent unassigned vertices satisfying criteria
/// (2) and, when normal_test, (3) for `plane`. `out` doubles as the BFS queue. The seed itself is always in
/// (Alg. 1 line 6: F_j <- P_i).
/// The vertices taken are marked kGrowing in s.seg while the pass runs, those that failed the
/// criteria kRejected (one load tells "assigned, taken or failed"), all reset to 0 (still in
/// A) before it returns. `frontier`
/// gets those of `out` (in out's order) with a mesh neighbour in an earlier segment: read from
/// the same loads, and the only members ExpandSegment's queue Q starts from.
void grow_pass(State& s, int seed, const Plane& plane, bool normal_test,
               std::vector<int32_t>& out, std::vector<int32_t>& frontier) {
  out.clear();
  frontier.clear();
  int32_t* seg = s.seg.data();
  const uint8_t* nbr = s.nbr.data();
  const float* xyz = s.xyz;
  std::vector<int32_t>& rejected = s.list_h;
  rejected.clear();
  seg[seed] = State::kGrowing;
  out.push_back(seed);
  // Criterion (2) exactly as State::criterion2 computes it (same operations, same order).
  const double nx = plane.n.x(), ny = plane.n.y(), nz = plane.n.z(), d = plane.d;
  for (size_t head = 0; head < out.size(); ++head) {
    const int v = out[head];
    bool touches_other = false;  // a neighbour in an earlier segment (s.seg > 0)
    for (unsigned m = nbr[v]; m != 0; m &= m - 1) {
      const int u = v + s.delta[__builtin_ctz(m)];
      const int32_t su = seg[u];
      if (su != 0) {  // in an earlier segment, or taken by this pass
        touches_other |= su > 0;
        continue;
      }
      const float* p = xyz + 3 * static_cast<size_t>(u);
      const double e = nx * p[0] + ny * p[1] + nz * p[2] - d;
      const float t = s.tolerance(u);
      if (!(e <= t && e >= -t) || (normal_test && !s.criterion3(plane, u))) {
        seg[u] = State::kRejected;  // the test is the same from any neighbour: not again
        rejected.push_back(u);
        continue;
      }
      seg[u] = State::kGrowing;
      out.push_back(u);
    }
    if (touches_other) frontier.push_back(v);
  }
  for (int32_t v : out) seg[v] = 0;
  for (int32_t v : rejected) seg[v] = 0;
}

}  // namespace

void grow_segment(State& s, int seed, int32_t id, std::vector<int32_t>& members,
                  std::vector<int32_t>& frontier) {
  // Alg. 1 lines 5-7: the plane through the seed point with the seed normal.
  Plane plane;
  plane.n = s.normal(seed).normalized();
  plane.d = plane.n.dot(s.point(seed));
  std::vector<int32_t>& trial_frontier = s.list_g;
  grow_pass(s, seed, plane, true, members, frontier);
  // Least-squares refit, here and why: the seed normal is one noisy local estimate, and a plane
  // tilted by an angle t against the true surface leaves the sigma_p band after sigma_p / tan t
  // metres, so growth from the seed plane stops early on large surfaces. The plane fitted to the
  // hundreds of points grown so far is far more accurate; growing again from the same seed with
  // it recovers the whole surface. Repeated while the segment keeps growing (at most
  // params.refits times). Cupec's RVL regrows after a refit in the same way, and without the
  // normal test (REFERENCE-NOTES); we do the same by default (params.regrow_normal_test): near a
  // crease the normals blend the two surfaces and fail criterion (3) for both, so with it the
  // two segments never touch, a strip of small segments fills the gap and ExpandSegment has no
  // boundary to fit. Without it the first segment grows past the crease by the sigma_p band,
  // exactly the overlap G that Alg. 2 then cuts along the separation plane. Criterion (2) alone
  // still keeps every point within sigma_p of the plane.
  // One guard (params.regrow_normal_agreement): the regrown segment as a whole must satisfy
  // criterion (3), i.e. the mean of its points' normals must lie within sigma_n of the
  // refitted plane. A seed with a corrupt normal (near a nodding scanner's tilt axis the rows
  // crowd together and 5 x 5 PCA normals err by tens of degrees) grows a few points whose
  // refitted plane cuts a real surface at a steep angle; regrown without (3), that plane
  // takes a long band of the surface (within sigma_p of the line where the two meet), which
  // splits the true segment in two and which no cut returns. Measured on the simulator's
  // polyhedra (seed 1): 23 of 28 correct, 2 over without the guard, 26 of 28, 0 over with it.
  std::vector<int32_t>& trial = s.list_c;
  // members_fit = s.fit(members) when `fitted` (a round that keeps its members reuses it below).
  PlaneFit members_fit;
  bool fitted = false;
  for (int round = 0; round < s.params.refits && members.size() >= 3; ++round) {
    const PlaneFit f = s.fit(members);
    members_fit = f;
    fitted = true;
    if (!f.ok) break;
    grow_pass(s, seed, f.plane, s.params.regrow_normal_test, trial, trial_frontier);
    if (trial.size() < members.size()) break;  // the refitted plane grows less: keep the last
    if (s.params.regrow_normal_agreement > 0) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (int32_t v : trial) mean += s.normal(v);
      if (mean.norm() > 0) mean.normalize();
      if ((mean - f.plane.n).norm() > s.params.regrow_normal_agreement * s.params.sigma_n) break;
    }
    const bool grew = trial.size() > members.size();
    std::swap(members, trial);
    std::swap(frontier, trial_frontier);
    fitted = false;
    plane = f.plane;
    if (!grew) break;
  }
  // The segment's plane, used by ExpandSegment's criterion (2) and eqs. (4)-(5): the
  // least-squares plane of its points once grown (the seed plane while under 3 points).
  if (members.size() >= 3) {
    const PlaneFit f = fitted ? members_fit : s.fit(members);
    if (f.ok) plane = f.plane;
  }
  for (int32_t v : members) s.seg[v] = id;
  s.planes[id] = plane;
  s.size[id] = static_cast<int32_t>(members.size());
}

}  // namespace dualmap::cupec
