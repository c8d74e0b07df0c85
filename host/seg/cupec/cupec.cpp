#include "host/seg/cupec/cupec.hpp"

#include <algorithm>
#include <chrono>

#include "host/seg/cupec/expand_segment.hpp"
#include "host/seg/cupec/grow_pipeline.hpp"
#include "host/seg/cupec/seed_order.hpp"
#include "host/seg/cupec/state.hpp"
#include "kernels/cpu_clones.hpp"

namespace dualmap {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

typedef cupec::MomentLanes::D4 D4;

/// The final fit's pass: cnt[id] += the points of segment id (cnt[0]: of none) and sums[id]
/// (origin = its first, lowest vertex) += MomentSums::add of each, in ascending vertex order:
/// the sums State::fit forms from the segment's ascending vertex list. The current run's sums
/// stay in registers, as MomentLanes' lanes (the same bits whatever the clone).
DUALMAP_CPU_CLONES
void count_and_sum(const int32_t* __restrict seg, const float* __restrict xyz, size_t n,
                   int32_t* __restrict cnt, cupec::SegmentSums* __restrict sums) {
  int32_t cur = 0, c = 0;  // the segment of the current run and its count so far (0: A)
  D4 origin = {0, 0, 0, 0}, first = {0, 0, 0, 0}, second = {0, 0, 0, 0};
  double zz = 0;
  auto put_back = [&] {
    cnt[cur] = c;
    if (cur <= 0) return;
    cupec::SegmentSums& t = sums[cur];
    for (int j = 0; j < 3; ++j) t.origin[j] = origin[j];
    cupec::MomentLanes::store(first, second, zz, t.m.s);
  };
  for (size_t v = 0; v < n; ++v) {
    const int32_t id = seg[v];
    const float* q = xyz + 3 * v;
    if (id != cur) {  // a new run: put the last one's count and sums back, take this one's
      put_back();
      cur = id;
      c = cnt[id];
      if (id > 0) {  // the segment's first vertex gives its origin, else its sums so far
        const cupec::SegmentSums& t = sums[id];
        if (c == 0) {
          origin = D4{q[0], q[1], q[2], q[0]};
          first = second = D4{0, 0, 0, 0};
          zz = 0;
        } else {
          origin = D4{t.origin[0], t.origin[1], t.origin[2], t.origin[0]};
          first = D4{t.m.s[0], t.m.s[1], t.m.s[2], t.m.s[3]};
          second = D4{t.m.s[4], t.m.s[5], t.m.s[6], t.m.s[7]};
          zz = t.m.s[8];
        }
      }
    }
    ++c;
    if (cur <= 0) continue;
    cupec::MomentLanes::add(D4{q[0], q[1], q[2], q[0]} - origin, first, second, zz);
  }
  put_back();
}

/// Line 9/13 (the segments, labels made dense, planes refitted), into `out`.
void final_segments(cupec::State& s, const CupecParams& params, Segmentation& out) {
  // Line 9/13: the segments, with labels made dense over those of at least min_size points and
  // planes refitted by least squares to their final point sets (ExpandSegment moved points
  // between segments after their planes were fitted).
  const size_t ids = s.planes.size();
  std::vector<int32_t>& count = s.count;
  std::vector<int32_t>& dense = s.dense;
  count.assign(ids + 1, 0);
  dense.assign(ids, 0);
  // One pass over the vertices counts each segment's points and sums State::fit's moments of
  // them in ascending vertex order, relative to its first (lowest) vertex: the sums State::fit
  // forms from the segment's vertex list in ascending order, so the same fit, to the last bit.
  // The sums of the segment the current run of vertices belongs to stay in registers.
  std::vector<cupec::SegmentSums>& sums = s.final_sums;
  if (sums.size() < ids) sums.resize(ids);
  count_and_sum(s.seg.data(), s.xyz, s.n, count.data(), sums.data());
  int32_t k = 0;
  for (size_t id = 1; id < ids; ++id)
    if (count[id] >= params.min_size) dense[id] = ++k;
  out.label.resize(s.n);
  for (size_t v = 0; v < s.n; ++v) {
    const int32_t id = s.seg[v];
    out.label[v] = id > 0 ? dense[id] : 0;
  }
  out.planes.resize(static_cast<size_t>(k));
  const bool have_last_fit = s.last_fit.size() == ids;  // expand_again ran (expand_segment.cpp)
  for (size_t id = 1; id < ids; ++id) {
    if (dense[id] == 0) continue;
    // A segment untouched since expand_again fitted it has the same points in the same
    // (ascending) order: the same fit, already computed.
    const cupec::SegmentSums& t = sums[id];
    const PlaneFit f = have_last_fit && s.last_fit[id].ok
                           ? s.last_fit[id]
                           : s.fit_sums(Eigen::Vector3d(t.origin[0], t.origin[1], t.origin[2]),
                                        static_cast<size_t>(count[id]), t.m);
    out.planes[dense[id] - 1] = f.ok ? f.plane : s.planes[id];
  }
}

/// What runs after Alg. 1's loop (grow_and_expand's `finish`): the second ExpandSegment pass
/// and the final segments, with their times.
struct Finish {
  cupec::State* s;
  const CupecParams* params;
  Segmentation* out;
  double expand_again_ms = 0, fit_ms = 0;
  static void run(void* p) {
    Finish& f = *static_cast<Finish*>(p);
    auto t0 = std::chrono::steady_clock::now();
    if (f.params->expand && f.params->expand_passes > 1) {
      cupec::expand_again(*f.s);  // beyond the report: expand_segment.cpp says why
      f.expand_again_ms = ms_since(t0);
      t0 = std::chrono::steady_clock::now();
    }
    final_segments(*f.s, *f.params, *f.out);
    f.fit_ms = ms_since(t0);
  }
};

}  // namespace

Segmentation segment_cupec(const Exec& exec, const Scan& scan, const Mesh& mesh,
                           const Normals& normals, const CupecParams& params) {
  using clock = std::chrono::steady_clock;
  Segmentation out;
  auto t0 = clock::now();
  CupecParams p = params;
  if (p.sigma_p == 0.0 && p.noise_factor > 0 && p.sigma_p_min > 0) {
    // The default: sigma_p from the scan's own noise (CupecParams::sigma_p).
    p.sigma_p = std::clamp(p.noise_factor * estimate_noise(exec, scan, mesh, normals),
                           p.sigma_p_min, std::max(p.sigma_p_min, p.sigma_p_max));
    out.stage_ms.emplace_back("cupec noise", ms_since(t0));
    t0 = clock::now();
  }
  // The State (~90 bytes per vertex of scratch) is kept per thread from call to call: on this
  // machine fresh pages cost ~25 ms for a 181 x 361 scan, more than Algorithms 1-3 take.
  static thread_local cupec::State cached;
  cupec::State& s = cached;
  cupec::init_state(s, exec, scan, mesh, normals, p);
  out.stage_ms.emplace_back("cupec setup", ms_since(t0));

  // Alg. 1 line 5, "randomly select a point": the seeds are taken in the order of a seeded
  // random permutation of the usable vertices, skipping those already assigned — each pick is
  // uniform among the points still in A.
  t0 = clock::now();
  std::vector<int32_t>& order = s.order;
  cupec::seed_order(s.usable.data(), s.n, params.seed, order, s.draws);
  out.stage_ms.emplace_back("cupec seed order", ms_since(t0));

  // Alg. 1 lines 4-12, the growth of later segments overlapping the expansion of earlier ones
  // on a second thread (grow_pipeline.hpp says why that is the serial loop's result).
  // Then the second ExpandSegment pass and the final segments (Finish), on the thread whose
  // caches hold what they read.
  Finish finish{&s, &params, &out};
  const cupec::GrowExpandTimes times = cupec::grow_and_expand(s, exec, &Finish::run, &finish);
  const double grow_ms = times.grow_ms, expand_ms = times.expand_ms + finish.expand_again_ms;
  out.stage_ms.emplace_back("cupec grow (Alg. 1)", grow_ms);
  out.stage_ms.emplace_back("cupec expand (Alg. 2-3)", expand_ms);
  // The growth's own time, on whichever thread grew (above, "grow" is only the part of it the
  // expansions did not hide); not a stage of its own: it overlaps the two above.
  out.stage_ms.emplace_back("cupec Alg. 1 growth, overlapped", times.grow_work_ms);

  out.stage_ms.emplace_back("cupec fit", finish.fit_ms);
  s.scratch_at_rest = true;  // every stage left its scratch at rest (state.hpp)
  return out;
}

}  // namespace dualmap
