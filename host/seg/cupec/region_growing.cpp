#include "host/seg/cupec/region_growing.hpp"

#include <cstddef>
#include <utility>

#include "kernels/cpu_clones.hpp"

namespace dualmap::cupec {
namespace {

// s.grow_status while a pass runs, beside State::kGrowFree (s.seg 0, the only odd value) and
// kGrowAssigned (s.seg > 0): one byte load tells "free, in an earlier segment, taken or
// failed" (s.seg is four bytes a vertex; the status array is a quarter of its footprint).
// kGrowFree is the only odd status and kGrowAssigned the only one with bit 1 set.
constexpr uint8_t kTaken = 4;      ///< taken by the pass
constexpr uint8_t kRejected = 8;   ///< failed the pass's criteria (the test is the same from any neighbour)
constexpr uint8_t kFlooded = 16;   ///< reached by provably_smaller's flood
static_assert(State::kGrowFree == 1 && State::kGrowAssigned == 2);

/// Bit j of the 6-bit mask m moved to bit (j + by) % 6 (0 < by < 6).
constexpr unsigned rotl6(unsigned m, unsigned by) { return ((m << by) | (m >> (6 - by))) & 63u; }

/// known[k][nb]: the directions of u = v + delta[k] decided once v (with mesh neighbours nb)
/// is done: k + 3 (v), k + 4 if nb has k - 1 and k + 2 if nb has k + 1 (grow_pass says why).
/// other[k][o]: which of those are in an earlier segment when o says which of v's are.
struct KnownTable {
  uint8_t known[6][64], other[6][64];
  constexpr KnownTable() : known{}, other{} {
    for (unsigned k = 0; k < 6; ++k)
      for (unsigned nb = 0; nb < 64; ++nb) {
        const unsigned bit = 1u << k;
        const unsigned shared = (rotl6(nb, 5) & rotl6(bit, 4)) | (rotl6(nb, 1) & rotl6(bit, 2));
        known[k][nb] = static_cast<uint8_t>(rotl6(bit, 3) | shared);
        other[k][nb] = static_cast<uint8_t>(shared);
      }
  }
};
constexpr KnownTable kKnown;

/// One growth pass's result, in grow_segment's scratch (n entries each).
struct Pass {
  int32_t* members = nullptr;   ///< the vertices taken, in breadth-first order (seed first)
  int32_t* frontier = nullptr;  ///< those with a mesh neighbour in an earlier segment, same order
  int32_t* rejected = nullptr;  ///< the free neighbours of members that failed the criteria
  size_t count = 0, frontier_count = 0, rejected_count = 0;
  bool marked = false;  ///< members and rejected still carry kTaken / kRejected in s.grow_status
  bool summed = false;  ///< sums holds State::fit's sums of members
  MomentSums sums;
};

/// Criterion (2) exactly as State::criterion2 computes it (same operations, same order; for
/// t >= 0, as every tolerance is, |e| <= t is e <= t && e >= -t) and, when kNormalTest, (3) as
/// State::criterion3, for one plane.
template <bool kNormalTest, bool kUniformTol>
struct Criteria {
  const float* xyz;
  const float* nrm;
  const float* tol;
  float t_uniform;
  double nx, ny, nz, d, sigma_n2;
  Criteria(const State& s, const Plane& plane)
      : xyz(s.xyz), nrm(s.nrm), tol(s.tol.data()), t_uniform(s.tol_uniform), nx(plane.n.x()),
        ny(plane.n.y()), nz(plane.n.z()), d(plane.d), sigma_n2(s.params.sigma_n * s.params.sigma_n) {}
  bool operator()(size_t u) const {
    const float* p = xyz + 3 * u;
    const double e = nx * p[0] + ny * p[1] + nz * p[2] - d;
    const float t = kUniformTol ? t_uniform : tol[u];
    bool ok = e <= t && e >= -t;
    if constexpr (kNormalTest) {
      const double dx = nrm[3 * u] - nx, dy = nrm[3 * u + 1] - ny, dz = nrm[3 * u + 2] - nz;
      ok = ok && dx * dx + dy * dy + dz * dz <= sigma_n2;
    }
    return ok;
  }
};

/// One breadth-first pass: from `seed`, add adjacent free vertices satisfying `ok` (Alg. 1
/// line 7's criteria for one plane). The seed itself is always in (Alg. 1 line 6: F_j <- P_i).
/// out.members doubles as the BFS queue. The vertices taken are marked kTaken in
/// s.grow_status, those that failed kRejected (out.rejected), left marked (out.marked) for
/// provably_smaller until release(). out.frontier gets those of out.members (in their order)
/// with a mesh neighbour in an earlier segment: the only members ExpandSegment's queue Q
/// starts from.
/// Known directions (same decisions as probing every neighbour): when v takes u in direction
/// k, u's neighbours in directions k+3 (v itself), k+4 and k+2 (v's neighbours in directions
/// k-1 and k+1, the two vertices the edge (v, u) shares: d_k + d_{k+2} = d_{k+1} for the
/// kNeighbourOffsets ring) are, once v's neighbours are all decided, taken, failed or in an
/// earlier segment, and stay so for the rest of the pass: u's probe of them would decide
/// nothing, so u skips them (s.grow_known bits 0-5, kKnown.known) and learns from v which of
/// them are in an earlier segment (bits 8-13, kKnown.other), for its frontier test. v's labels
/// are read before any is marked: marking one neighbour changes no other's label (distinct
/// vertices), so this gives the sequential loop's decisions, in the same (ascending k) order.
template <class Ok>
void grow_pass(State& s, int seed, const Ok& ok, Pass& out) {
  uint8_t* __restrict st = s.grow_status.data();
  const uint8_t* __restrict nbr = s.nbr.data();
  int32_t* __restrict members = out.members;
  int32_t* __restrict frontier = out.frontier;
  int32_t* __restrict rejected = out.rejected;
  int32_t* __restrict known = s.grow_known.data();
  const ptrdiff_t delta[6] = {s.delta[0], s.delta[1], s.delta[2], s.delta[3], s.delta[4], s.delta[5]};
  size_t count = 0, fcount = 0, rcount = 0;
  st[seed] = kTaken;
  known[0] = 0;
  members[count++] = seed;
  for (size_t head = 0; head < count; ++head) {
    const ptrdiff_t v = members[head];
    const unsigned nb = nbr[v];
    const unsigned kn = static_cast<unsigned>(known[head]);
    const unsigned probe = nb & ~kn & 63u;
    unsigned free = 0, any = 0;  // neighbours still in A; the OR of the probed statuses
    for (unsigned m = probe; m != 0; m &= m - 1) {
      const unsigned k = static_cast<unsigned>(__builtin_ctz(m));  // lowest k first
      const unsigned su = st[v + delta[k]];
      free |= (su & 1u) << k;
      any |= su;
    }
    unsigned other = nb & kn >> 8;  // neighbours in an earlier segment, known from v's parent
    if ((any & State::kGrowAssigned) | other) {  // v touches an earlier segment (few do)
      frontier[fcount++] = static_cast<int32_t>(v);
      for (unsigned m = probe; m != 0; m &= m - 1) {
        const unsigned k = static_cast<unsigned>(__builtin_ctz(m));
        other |= static_cast<unsigned>(st[v + delta[k]] == State::kGrowAssigned) << k;
      }
    }
    for (unsigned m = free; m != 0; m &= m - 1) {
      const unsigned k = static_cast<unsigned>(__builtin_ctz(m));
      const size_t u = static_cast<size_t>(v + delta[k]);
      if (!ok(u)) {
        st[u] = kRejected;
        rejected[rcount++] = static_cast<int32_t>(u);
        continue;
      }
      st[u] = kTaken;
      known[count] = kKnown.known[k][nb] | (other != 0 ? kKnown.other[k][other] << 8 : 0u);
      members[count++] = static_cast<int32_t>(u);
    }
  }
  out.count = count;
  out.frontier_count = fcount;
  out.rejected_count = rcount;
  out.marked = true;
  out.summed = false;
  ++s.grow_counters.passes;
  s.grow_counters.pops += count;
}

/// Puts the vertices a pass marked back in A (kGrowFree).
void release(State& s, Pass& p) {
  if (!p.marked) return;
  uint8_t* st = s.grow_status.data();
  for (size_t i = 0; i < p.count; ++i) st[p.members[i]] = State::kGrowFree;
  for (size_t i = 0; i < p.rejected_count; ++i) st[p.rejected[i]] = State::kGrowFree;
  p.marked = false;
}

/// State::fit's moment sums of `count` vertices (relative to vertices[0]), in their order
/// (MomentLanes: MomentSums::add's operations, the same bits whatever the clone).
DUALMAP_CPU_CLONES
void member_sums(const float* __restrict xyz, const int32_t* __restrict vertices, size_t count,
                 MomentSums& out) {
  const size_t o = 3 * static_cast<size_t>(vertices[0]);
  const double ox = xyz[o], oy = xyz[o + 1], oz = xyz[o + 2];
  MomentLanes::D4 first = {0, 0, 0, 0}, second = {0, 0, 0, 0};
  double zz = 0;
  for (size_t i = 0; i < count; ++i) {
    const float* q = xyz + 3 * static_cast<size_t>(vertices[i]);
    const double x = static_cast<double>(q[0]) - ox, y = static_cast<double>(q[1]) - oy,
                 z = static_cast<double>(q[2]) - oz;
    MomentLanes::add(MomentLanes::D4{x, y, z, x}, first, second, zz);
  }
  MomentLanes::store(first, second, zz, out.s);
}

/// State::fit's moment sums of p.members (relative to the seed, members[0]): the sums
/// State::fit forms from the list, so the same fit.
const MomentSums& sums_of(const State& s, Pass& p) {
  if (!p.summed) member_sums(s.xyz, p.members, p.count, p.sums);
  p.summed = true;
  return p.sums;
}

/// The mean of `count` vertices' normals, normalized: the sum in their order (lane j the
/// sum of component j, the same adds as a loop per component).
DUALMAP_CPU_CLONES
void normal_sum(const float* __restrict nrm, const int32_t* __restrict vertices, size_t count,
                double* __restrict out3) {
  typedef MomentLanes::D4 D4;
  D4 sum = {0, 0, 0, 0};
  for (size_t i = 0; i < count; ++i) {
    const float* q = nrm + 3 * static_cast<size_t>(vertices[i]);
    sum += D4{static_cast<double>(q[0]), static_cast<double>(q[1]), static_cast<double>(q[2]), 0.0};
  }
  for (int j = 0; j < 3; ++j) out3[j] = sum[j];
}

Eigen::Vector3d mean_normal(const State& s, const Pass& p) {
  double sum[3];
  normal_sum(s.nrm, p.members, p.count, sum);
  Eigen::Vector3d mean(sum[0], sum[1], sum[2]);
  if (mean.norm() > 0) mean.normalize();
  return mean;
}

/// True when a pass from p's seed (p.members[0]) with criteria `ok` provably takes fewer
/// vertices than p (which must still be marked): then grow_segment's regrowth would be
/// discarded (line "trial->count < members->count") and need not run. False says nothing.
/// Why it is exact: the regrowth S2 is the seed's component among the free vertices passing
/// `ok`. Its part inside p's set S1 lies in {seed} U {u in S1 : ok(u)}, i.e. misses the
/// `removed` members other than the seed that fail. Each piece of S2 outside S1 joins S1
/// through a free neighbour of S1, and every free neighbour of S1 is in p.rejected (the pass
/// tested each one), so S2 \ S1 lies in the flood A from the p.rejected vertices passing `ok`
/// over free vertices outside S1 passing `ok`. |S2| <= |S1| - removed + |A| < |S1| when
/// removed > |A|. The flood gives up past `budget` vertices (a regrowth that gains that
/// much is rarely smaller), which only makes the answer false.
template <class Ok>
bool provably_smaller(State& s, const Pass& p, const Ok& ok) {
  uint8_t* st = s.grow_status.data();
  const uint8_t* nbr = s.nbr.data();
  int32_t* flood = s.grow_known.data();  // free between passes
  const size_t budget = p.count / 16 + 16;
  size_t count = 0;
  bool gave_up = false;
  for (size_t i = 0; i < p.rejected_count && !gave_up; ++i) {
    const int32_t u = p.rejected[i];
    if (!ok(static_cast<size_t>(u))) continue;
    if (count == budget) gave_up = true;
    else st[u] = kFlooded, flood[count++] = u;
  }
  for (size_t head = 0; head < count && !gave_up; ++head) {
    const int v = flood[head];
    for (unsigned m = nbr[v]; m != 0; m &= m - 1) {
      const int w = v + s.delta[__builtin_ctz(m)];
      if (st[w] != State::kGrowFree || !ok(static_cast<size_t>(w))) continue;
      if (count == budget) {
        gave_up = true;
        break;
      }
      st[w] = kFlooded;
      flood[count++] = w;
    }
  }
  // The flooded p.rejected vertices lose their kRejected mark: release(p) sets them free
  // anyway, and nothing reads them before it.
  for (size_t i = 0; i < count; ++i) st[flood[i]] = State::kGrowFree;
  if (gave_up) return false;
  size_t removed = 0;
  for (size_t i = 1; i < p.count; ++i)  // members[0] is the seed, in S2 whatever ok says
    if (!ok(static_cast<size_t>(p.members[i])) && ++removed > count) return true;
  return false;
}

/// The pass, or with `proof` the provably_smaller test, for the criteria chosen at run time.
/// Returns provably_smaller's answer (false for a pass).
bool run(State& s, int seed, const Plane& plane, bool normal_test, Pass& out, bool proof) {
  auto go = [&](const auto& ok) {
    if (proof) return provably_smaller(s, out, ok);
    grow_pass(s, seed, ok, out);
    return false;
  };
  const bool uniform = s.tol_uniform == s.tol_uniform;
  if (normal_test)
    return uniform ? go(Criteria<true, true>(s, plane)) : go(Criteria<true, false>(s, plane));
  return uniform ? go(Criteria<false, true>(s, plane)) : go(Criteria<false, false>(s, plane));
}

}  // namespace

GrownSegment grow_members(State& s, int seed) {
  // Alg. 1 lines 5-7: the plane through the seed point with the seed normal.
  Plane plane;
  plane.n = s.normal(seed).normalized();
  plane.d = plane.n.dot(s.point(seed));
  Pass pass_a, pass_b;
  pass_a.members = s.grow_members[0].data();
  pass_a.frontier = s.grow_frontier[0].data();
  pass_a.rejected = s.grow_rejected.data();
  pass_b.members = s.grow_members[1].data();
  pass_b.frontier = s.grow_frontier[1].data();
  pass_b.rejected = s.grow_rejected_other.data();
  Pass* members = &pass_a;  // the segment so far
  Pass* trial = &pass_b;    // a regrowth, kept or not
  run(s, seed, plane, true, *members, false);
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
  // The sums a fit or the guard needs are formed only then (a discarded regrowth needs none).
  const Eigen::Vector3d origin = s.point(seed);  // members[0], State::fit's origin
  const bool agreement = s.params.regrow_normal_agreement > 0;
  // members_fit = the fit of *members when `fitted` (a round that keeps its members reuses it).
  PlaneFit members_fit;
  bool fitted = false;
  for (int round = 0; round < s.params.refits && members->count >= 3; ++round) {
    const PlaneFit f = s.fit_sums(origin, members->count, sums_of(s, *members));
    members_fit = f;
    fitted = true;
    if (!f.ok) break;
    // A regrowth proven smaller is discarded below without a look at it: skip it.
    if (run(s, seed, f.plane, s.params.regrow_normal_test, *members, true)) {
      ++s.grow_counters.proven_smaller;
      break;
    }
    release(s, *members);
    run(s, seed, f.plane, s.params.regrow_normal_test, *trial, false);
    if (trial->count < members->count) break;  // the refitted plane grows less: keep the last
    if (agreement && (mean_normal(s, *trial) - f.plane.n).norm() >
                         s.params.regrow_normal_agreement * s.params.sigma_n)
      break;
    const bool grew = trial->count > members->count;
    std::swap(members, trial);
    fitted = false;
    plane = f.plane;
    if (!grew) break;
  }
  // The segment's plane, used by ExpandSegment's criterion (2) and eqs. (4)-(5): the
  // least-squares plane of its points once grown (the seed plane while under 3 points).
  if (members->count >= 3) {
    const PlaneFit f = fitted ? members_fit : s.fit_sums(origin, members->count, sums_of(s, *members));
    if (f.ok) plane = f.plane;
  }
  release(s, pass_a);
  release(s, pass_b);
  uint8_t* st = s.grow_status.data();  // line 10: the members leave A
  for (size_t i = 0; i < members->count; ++i) st[members->members[i]] = State::kGrowAssigned;
  return {plane, members->members, members->count, members->frontier, members->frontier_count};
}

void grow_segment(State& s, int seed, int32_t id, std::vector<int32_t>& frontier) {
  const GrownSegment g = grow_members(s, seed);
  int32_t* seg = s.seg.data();
  for (size_t i = 0; i < g.count; ++i) seg[g.members[i]] = id;
  s.planes[id] = g.plane;
  s.size[id] = static_cast<int32_t>(g.count);
  frontier.assign(g.frontier, g.frontier + g.frontier_count);
}

}  // namespace dualmap::cupec
