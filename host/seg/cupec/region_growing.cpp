#include "host/seg/cupec/region_growing.hpp"

#include <cstddef>
#include <utility>

namespace dualmap::cupec {
namespace {

/// One growth pass's result, in grow_segment's scratch (State::grow_*, n entries each).
struct Pass {
  int32_t* members = nullptr;   ///< the vertices taken, in breadth-first order (seed first)
  int32_t* frontier = nullptr;  ///< those with a mesh neighbour in an earlier segment, same order
  size_t count = 0, frontier_count = 0;
  MomentSums sums;        ///< State::fit's sums of `members` (same order, same bits)
  double normal_sum[3] = {0, 0, 0};  ///< sum of the members' normals in order (kNormalSum)
};

/// One breadth-first pass: from `seed`, add adjacent unassigned vertices satisfying criteria
/// (2) and, when kNormalTest, (3) for `plane`. The seed itself is always in (Alg. 1 line 6:
/// F_j <- P_i). out.members doubles as the BFS queue.
/// The vertices taken are marked kGrowing in s.seg while the pass runs, those that failed the
/// criteria kRejected (one load tells "assigned, taken or failed"), all reset to 0 (still in
/// A) before it returns. out.frontier gets those of out.members (in their order) with a mesh
/// neighbour in an earlier segment: read from the same loads, and the only members
/// ExpandSegment's queue Q starts from.
/// Beside the lists the pass sums what grow_segment needs of them, in the members' order, with
/// the operations of the separate loops they replace (so the same bits): State::fit's moment
/// sums and, when kNormalSum, the sum of the members' normals.
/// Each vertex's six neighbour labels are read before any of them is marked: marking one
/// neighbour changes no other neighbour's label (they are distinct vertices), so the snapshot
/// gives the sequential loop's decisions, in the same (ascending k) order, without a branch per
/// neighbour. An absent neighbour reads v itself (kGrowing: neither free nor assigned).
template <bool kNormalTest, bool kUniformTol, bool kNormalSum>
void grow_pass(State& s, int seed, const Plane& plane, Pass& out) {
  int32_t* __restrict seg = s.seg.data();
  const uint8_t* __restrict nbr = s.nbr.data();
  const float* __restrict xyz = s.xyz;
  const float* __restrict nrm = s.nrm;
  const float* __restrict tol = s.tol.data();
  int32_t* __restrict members = out.members;
  int32_t* __restrict frontier = out.frontier;
  int32_t* __restrict rejected = s.grow_rejected.data();
  const ptrdiff_t delta[6] = {s.delta[0], s.delta[1], s.delta[2], s.delta[3], s.delta[4], s.delta[5]};
  const float t_uniform = s.tol_uniform;
  // Criterion (2) exactly as State::criterion2 computes it (same operations, same order; for
  // t >= 0, as every tolerance is, |e| <= t is e <= t && e >= -t), (3) as State::criterion3.
  const double nx = plane.n.x(), ny = plane.n.y(), nz = plane.n.z(), d = plane.d;
  const double sigma_n2 = s.params.sigma_n * s.params.sigma_n;
  // State::fit's sums, relative to the first member (the seed).
  const double ox = xyz[3 * static_cast<size_t>(seed)], oy = xyz[3 * static_cast<size_t>(seed) + 1],
               oz = xyz[3 * static_cast<size_t>(seed) + 2];
  MomentSums sums;
  double snx = 0, sny = 0, snz = 0;
  auto take = [&](size_t u, const float* p) {
    sums.add(static_cast<double>(p[0]) - ox, static_cast<double>(p[1]) - oy,
             static_cast<double>(p[2]) - oz);
    if constexpr (kNormalSum) {
      snx += static_cast<double>(nrm[3 * u]);
      sny += static_cast<double>(nrm[3 * u + 1]);
      snz += static_cast<double>(nrm[3 * u + 2]);
    }
  };
  size_t count = 0, fcount = 0, rcount = 0;
  seg[seed] = State::kGrowing;
  members[count++] = seed;
  take(static_cast<size_t>(seed), xyz + 3 * static_cast<size_t>(seed));
  for (size_t head = 0; head < count; ++head) {
    const ptrdiff_t v = members[head];
    bool touches_other = false;  // a neighbour in an earlier segment (s.seg > 0)
    for (unsigned m = nbr[v]; m != 0; m &= m - 1) {  // lowest k first
      const size_t u = static_cast<size_t>(v + delta[__builtin_ctz(m)]);
      const int32_t su = seg[u];
      if (su != 0) {  // in an earlier segment, or taken by this pass
        touches_other |= su > 0;
        continue;
      }
      const float* p = xyz + 3 * u;
      const double e = nx * p[0] + ny * p[1] + nz * p[2] - d;
      const float t = kUniformTol ? t_uniform : tol[u];
      bool ok = e <= t && e >= -t;
      if constexpr (kNormalTest) {
        const double dx = nrm[3 * u] - nx, dy = nrm[3 * u + 1] - ny, dz = nrm[3 * u + 2] - nz;
        ok = ok && dx * dx + dy * dy + dz * dz <= sigma_n2;
      }
      if (!ok) {
        seg[u] = State::kRejected;  // the test is the same from any neighbour: not again
        rejected[rcount++] = static_cast<int32_t>(u);
        continue;
      }
      seg[u] = State::kGrowing;
      members[count++] = static_cast<int32_t>(u);
      take(u, p);
    }
    if (touches_other) frontier[fcount++] = static_cast<int32_t>(v);
  }
  for (size_t i = 0; i < count; ++i) seg[members[i]] = 0;
  for (size_t i = 0; i < rcount; ++i) seg[rejected[i]] = 0;
  out.count = count;
  out.frontier_count = fcount;
  out.sums = sums;
  out.normal_sum[0] = snx;
  out.normal_sum[1] = sny;
  out.normal_sum[2] = snz;
}

/// grow_pass with its flags chosen at run time.
void run_pass(State& s, int seed, const Plane& plane, bool normal_test, bool normal_sum,
              Pass& out) {
  const bool uniform = s.tol_uniform == s.tol_uniform;
  const int which = (normal_test ? 4 : 0) | (uniform ? 2 : 0) | (normal_sum ? 1 : 0);
  switch (which) {
    case 0: return grow_pass<false, false, false>(s, seed, plane, out);
    case 1: return grow_pass<false, false, true>(s, seed, plane, out);
    case 2: return grow_pass<false, true, false>(s, seed, plane, out);
    case 3: return grow_pass<false, true, true>(s, seed, plane, out);
    case 4: return grow_pass<true, false, false>(s, seed, plane, out);
    case 5: return grow_pass<true, false, true>(s, seed, plane, out);
    case 6: return grow_pass<true, true, false>(s, seed, plane, out);
    default: return grow_pass<true, true, true>(s, seed, plane, out);
  }
}

}  // namespace

void grow_segment(State& s, int seed, int32_t id, std::vector<int32_t>& frontier) {
  // Alg. 1 lines 5-7: the plane through the seed point with the seed normal.
  Plane plane;
  plane.n = s.normal(seed).normalized();
  plane.d = plane.n.dot(s.point(seed));
  Pass pass_a, pass_b;
  pass_a.members = s.grow_members[0].data();
  pass_a.frontier = s.grow_frontier[0].data();
  pass_b.members = s.grow_members[1].data();
  pass_b.frontier = s.grow_frontier[1].data();
  Pass* members = &pass_a;  // the segment so far
  Pass* trial = &pass_b;    // a regrowth, kept or not
  run_pass(s, seed, plane, true, false, *members);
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
  // The fits are of the passes' own moment sums (grow_pass): State::fit of the members, the
  // same bits, without reading the points again.
  const Eigen::Vector3d origin = s.point(seed);  // members[0], State::fit's origin
  const bool agreement = s.params.regrow_normal_agreement > 0;
  // members_fit = the fit of *members when `fitted` (a round that keeps its members reuses it).
  PlaneFit members_fit;
  bool fitted = false;
  for (int round = 0; round < s.params.refits && members->count >= 3; ++round) {
    const PlaneFit f = s.fit_sums(origin, members->count, members->sums);
    members_fit = f;
    fitted = true;
    if (!f.ok) break;
    run_pass(s, seed, f.plane, s.params.regrow_normal_test, agreement, *trial);
    if (trial->count < members->count) break;  // the refitted plane grows less: keep the last
    if (agreement) {
      Eigen::Vector3d mean(trial->normal_sum[0], trial->normal_sum[1], trial->normal_sum[2]);
      if (mean.norm() > 0) mean.normalize();
      if ((mean - f.plane.n).norm() > s.params.regrow_normal_agreement * s.params.sigma_n) break;
    }
    const bool grew = trial->count > members->count;
    std::swap(members, trial);
    fitted = false;
    plane = f.plane;
    if (!grew) break;
  }
  // The segment's plane, used by ExpandSegment's criterion (2) and eqs. (4)-(5): the
  // least-squares plane of its points once grown (the seed plane while under 3 points).
  if (members->count >= 3) {
    const PlaneFit f = fitted ? members_fit : s.fit_sums(origin, members->count, members->sums);
    if (f.ok) plane = f.plane;
  }
  int32_t* seg = s.seg.data();
  for (size_t i = 0; i < members->count; ++i) seg[members->members[i]] = id;
  s.planes[id] = plane;
  s.size[id] = static_cast<int32_t>(members->count);
  frontier.assign(members->frontier, members->frontier + members->frontier_count);
}

}  // namespace dualmap::cupec
