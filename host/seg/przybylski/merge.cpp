// Stage 5 of Przybylski & Putz §3: merging of similar neighbouring segments.
#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <unordered_map>

#include "host/seg/przybylski/cross_bounds.hpp"
#include "host/seg/przybylski/neighbours.hpp"
#include "host/seg/przybylski/segment_points.hpp"
#include "host/seg/przybylski/stages.hpp"
#include "host/seg/przybylski/tasks.hpp"

namespace dualmap::przybylski {
namespace {

/// Running sum of |distance| of a segment's points (in their list order) to another segment's
/// plane, over the first `done` points. Point lists only grow at their end (absorb) and planes
/// never change while merging, so a sum is extended, never recomputed: the same additions in
/// the same order as a fresh sum, hence the same value.
struct CrossSum {
  double sum = 0.0;
  size_t done = 0;
};

/// The mean |distance| so far (sum over the points done, divided by all the points; 0 for
/// none). The terms are >= 0, so it never exceeds the full mean.
double mean_so_far(const CrossSum& c, size_t points) {
  return points == 0 ? 0.0 : c.sum / static_cast<double>(points);
}

/// Extends c over `points` until all are done or the mean so far exceeds `cap`; returns whether
/// it does (then the full mean does too, whatever the points not yet added).
bool extend_past(const Scan& scan, const std::vector<uint32_t>& points, const Plane& plane,
                 CrossSum& c, double cap) {
  constexpr size_t kChunk = 64;  // the cap is checked between chunks of additions
  while (c.done < points.size() && !(mean_so_far(c, points.size()) > cap)) {
    const size_t end = std::min(points.size(), c.done + kChunk);
    for (; c.done < end; ++c.done)
      c.sum += std::fabs(plane.signed_distance(scan.point(points[c.done]).cast<double>()));
  }
  return mean_so_far(c, points.size()) > cap;
}

void sorted_insert(std::vector<int>& list, int v) {
  auto it = std::lower_bound(list.begin(), list.end(), v);
  if (it == list.end() || *it != v) list.insert(it, v);
}

void sorted_erase(std::vector<int>& list, int v) {
  auto it = std::lower_bound(list.begin(), list.end(), v);
  if (it != list.end() && *it == v) list.erase(it);
}

}  // namespace

std::vector<std::vector<int>> segment_adjacency(const Mesh& mesh,
                                                const std::vector<int32_t>& label, int count) {
  return segment_adjacency(Exec{Backend::Serial, 1}, mesh, label, count);
}

std::vector<std::vector<int>> segment_adjacency(const Exec& exec, const Mesh& mesh,
                                                const std::vector<int32_t>& label, int count) {
  // Rows in parallel: each chunk collects its pairs as keys a << 32 | b with a < b, then all
  // keys are sorted and made unique, so the lists do not depend on the split. A mesh edge is a
  // neighbour bit at both ends (it belongs to the same triangles seen from either, Mesh::nbr),
  // so each is looked at once, from the end it leaves in a forward direction (k = 0, 1, 2).
  std::vector<uint64_t> keys;
  std::mutex keys_mutex;
  const long cols = mesh.cols;
  // Blocks of 16 rows, one task each (parallel_for_chunks would make all 181 rows of a scan
  // one chunk).
  constexpr size_t kRowsPerTask = 16;
  const size_t row_count = mesh.cols > 0 ? static_cast<size_t>(std::max(mesh.rows, 0)) : 0;
  parallel_for_tasks(exec, (row_count + kRowsPerTask - 1) / kRowsPerTask, [&](size_t block) {
    const size_t r0 = block * kRowsPerTask, r1 = std::min(row_count, r0 + kRowsPerTask);
    std::vector<uint64_t> local;
    const uint32_t segments = static_cast<uint32_t>(std::max(count, 0));
    for (size_t r = r0; r < r1; ++r)
      for (int k = 0; k < 3; ++k) {  // one straight loop per forward direction
        if (k >= 1 && r + 1 >= row_count) continue;
        const size_t step =
            static_cast<size_t>(kNeighbourOffsets[k][0] * cols + kNeighbourOffsets[k][1]);
        const size_t begin = r * static_cast<size_t>(cols);
        const size_t end = begin + static_cast<size_t>(k == 2 ? cols : cols - 1);
        for (size_t i = begin; i < end; ++i) {
          const int32_t a = label[i], b = label[i + step];
          if (a == b || !((mesh.nbr[i] >> k) & 1u)) continue;  // most edges: inside a segment
          // l - 1 < count as unsigned: 1 <= l <= count in one test.
          if (static_cast<uint32_t>(a) - 1u >= segments ||
              static_cast<uint32_t>(b) - 1u >= segments)
            continue;
          const uint64_t key = a < b ? (static_cast<uint64_t>(a) << 32) | static_cast<uint32_t>(b)
                                     : (static_cast<uint64_t>(b) << 32) | static_cast<uint32_t>(a);
          // Most boundary vertices repeat the last pair: skip it before the sort.
          if (local.empty() || local.back() != key) local.push_back(key);
        }
      }
    const std::lock_guard<std::mutex> lock(keys_mutex);
    keys.insert(keys.end(), local.begin(), local.end());
  });
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  // Keys in ascending (a, b): b's list gains the smaller a's in ascending order before its own
  // pairs (b, c > b) add the larger ones, so every list comes out sorted.
  std::vector<std::vector<int>> adj(count + 1);
  for (uint64_t key : keys) {
    const int a = static_cast<int>(key >> 32), b = static_cast<int>(key & 0xffffffffu);
    adj[a].push_back(b);
    adj[b].push_back(a);
  }
  return adj;
}

void merge_segments(const Scan& scan, const Mesh& mesh, std::vector<int32_t>& label,
                    std::vector<Plane>& planes, const PrzybylskiParams& params) {
  merge_segments(Exec{Backend::Serial, 1}, scan, mesh, label, planes, params);
}

void merge_segments(const Exec& exec, const Scan& scan, const Mesh& mesh,
                    std::vector<int32_t>& label, std::vector<Plane>& planes,
                    const PrzybylskiParams& params) {
  const int count = static_cast<int>(planes.size());
  if (count < 2) return;
  std::vector<std::vector<int>> adj = segment_adjacency(exec, mesh, label, count);
  // Each segment's points in ascending index order, and their moments (the least-squares fit
  // of a union is their sum), one task per segment: the same additions in the same order as
  // one pass over the scan.
  static thread_local SegmentPoints members_buffer;
  SegmentPoints& members = members_buffer;  // the tasks read this thread's buffer
  group_by_label(exec, label.data(), label.size(), count, members);
  std::vector<std::vector<uint32_t>> points(count + 1);
  std::vector<PlaneMoments> moments(count + 1);
  std::vector<double> extent(count + 1, 0.0);  // largest |coordinate| of each list, metres
  parallel_for_tasks(exec, static_cast<size_t>(count), [&](size_t t) {
    const int k = static_cast<int>(t) + 1;
    const uint32_t* first = members.index.data() + members.offset[k - 1];
    points[k].assign(first, first + members.size(k));
    PlaneMoments m;
    double e = 0.0;
    for (uint32_t i : points[k]) {
      const Eigen::Vector3d p = scan.point(i).cast<double>();
      m.add(p);
      e = std::max(e, p.cwiseAbs().maxCoeff());
    }
    moments[k] = m;
    extent[k] = e;
  });
  // cross[{s, t}]: points of s against the plane of t.
  std::unordered_map<uint64_t, CrossSum> cross;
  auto cross_key = [](int s, int t) {
    return (static_cast<uint64_t>(s) << 32) | static_cast<uint32_t>(t);
  };
  auto cross_sum = [&](int s, int t) -> CrossSum& { return cross[cross_key(s, t)]; };
  const double cap = params.merge_max_distance;
  // On more than one thread: the sums of the pairs the loop below tests first (neighbours with
  // similar normals, both ways) whose cap test the moments' bounds leave open, one task per
  // pair before it starts (some are never needed: the loop would not test a pair whose segment
  // was absorbed first, so one thread sums lazily). A sum is a prefix of one sequential sum
  // over the segment's list, extended later where the list grew; whether it ends past the cap
  // only depends on the full sum (the terms are >= 0, so a partial mean past the cap stays past
  // it), so the loop decides exactly as if it had summed from scratch.
  if (thread_count(exec) > 1) {
    std::vector<std::pair<int, int>> pairs;
    for (int s = 1; s <= count; ++s)
      for (int t : adj[s])
        if (planes[s - 1].n.dot(planes[t - 1].n) > params.merge_normal_dot) {
          // Only the sums the moments' bounds may leave open at the cap (the others would
          // mostly not be needed).
          const MeanBounds m = mean_bounds(moments[s], planes[t - 1], extent[s]);
          if (!(m.lo > cap) && !(m.hi <= cap)) pairs.push_back({s, t});
        }
    std::vector<CrossSum> sums(pairs.size());
    parallel_for_tasks(exec, pairs.size(), [&](size_t p) {
      const auto [s, t] = pairs[p];
      extend_past(scan, points[s], planes[t - 1], sums[p], cap);
    });
    cross.reserve(2 * pairs.size());
    for (size_t p = 0; p < pairs.size(); ++p) cross[cross_key(pairs[p].first, pairs[p].second)] = sums[p];
  }
  std::vector<int> into(count + 1);  // segment each one was merged into (itself while alive)
  for (int k = 0; k <= count; ++k) into[k] = k;
  auto absorb = [&](int absorber, int absorbed) {
    // The absorbed segment's points and adjacency list join the absorber; its plane stays (§3).
    points[absorber].insert(points[absorber].end(), points[absorbed].begin(),
                            points[absorbed].end());
    std::vector<uint32_t>().swap(points[absorbed]);
    moments[absorber].merge(moments[absorbed]);
    moments[absorbed] = PlaneMoments{};
    extent[absorber] = std::max(extent[absorber], extent[absorbed]);
    for (int x : adj[absorbed]) {
      if (x == absorber) continue;
      sorted_insert(adj[absorber], x);
      sorted_erase(adj[x], absorbed);
      sorted_insert(adj[x], absorber);
    }
    sorted_erase(adj[absorber], absorbed);
    adj[absorbed].clear();
    into[absorbed] = absorber;
  };
  bool changed = true;
  while (changed) {
    changed = false;
    for (int s = 1; s <= count; ++s) {
      for (size_t j = 0; into[s] == s && j < adj[s].size(); ++j) {
        const int t = adj[s][j];
        if (planes[s - 1].n.dot(planes[t - 1].n) <= params.merge_normal_dot) continue;
        // Cross test (§3): the mean distance of s's points to t's plane and of t's points to s's
        // plane. The segment whose points lie farther (on average) from the other's plane is
        // merged into the other: the noisier or smaller part joins the cleaner one.
        // Pairs whose smaller mean exceeds merge_max_distance stay apart. A mean is only
        // summed until it exceeds that cap: a mean past the cap is greater than any mean
        // within it, which is all the comparisons below need to know.
        // Each mean is settled from the moments where their bounds (mean_bounds) decide, else
        // summed only as far as the decision needs (the sums are prefixes of one sequential
        // sum per list, and a partial mean never exceeds the full one).
        CrossSum& ts = cross_sum(t, s);
        CrossSum& st = cross_sum(s, t);
        // Bounds on the mean of a's points to b's plane: the mean itself once its sum is done.
        auto bounds = [&](int a, int b, const CrossSum& c) -> MeanBounds {
          if (c.done == points[a].size()) {
            const double mean = mean_so_far(c, points[a].size());
            return {mean, mean};
          }
          return mean_bounds(moments[a], planes[b - 1], extent[a]);
        };
        // Whether the mean of a's points to b's plane exceeds `limit`.
        auto exceeds = [&](int a, int b, CrossSum& c, double limit) {
          const MeanBounds m = bounds(a, b, c);
          if (m.lo > limit) return true;
          if (m.hi <= limit) return false;
          return extend_past(scan, points[a], planes[b - 1], c, limit);
        };
        const bool ts_over = exceeds(t, s, ts, cap);
        if (ts_over && exceeds(s, t, st, cap)) continue;
        // Beyond §3: a merge whose union would fit its least-squares plane with an RMS above
        // sigma_p (grow_distance, the secondary growth's distance bound) is not made, so every
        // segment keeps RMS <= sigma_p. The cross test alone allows mean distances up to
        // merge_max_distance (20 mm) > sigma_p (15 mm), so without this check a merge could
        // break the bound that stage 2's capped outlier limit (fit.cpp) establishes.
        PlaneMoments both = moments[s];
        both.merge(moments[t]);
        if (const PlaneFit f = fit_plane(both); f.ok && f.rms > params.grow_distance) continue;
        // s is the farther one when its mean is past the cap or, neither being past it, above
        // t's. With t's past the cap, s's is not (else the pair was skipped above). With t's
        // within the cap, a mean of s past the cap is above it too, so both cases are "s's
        // mean above t's": settled by the bounds when they do not overlap, else with t's mean
        // complete and s's sum extended only until its partial mean passes it (then the full
        // one does as well) or it is complete.
        bool s_farther = false;
        if (!ts_over) {
          const MeanBounds m_st = bounds(s, t, st), m_ts = bounds(t, s, ts);
          if (m_st.lo > m_ts.hi) {
            s_farther = true;
          } else if (!(m_st.hi <= m_ts.lo)) {
            const double all = std::numeric_limits<double>::infinity();  // the whole sum
            extend_past(scan, points[t], planes[s - 1], ts, all);
            s_farther = extend_past(scan, points[s], planes[t - 1], st,
                                    mean_so_far(ts, points[t].size()));
          }
        }
        if (s_farther) {
          absorb(t, s);
        } else {
          absorb(s, t);
          j = static_cast<size_t>(-1);  // s's list changed: start it again
        }
        changed = true;
      }
    }
  }
  // The final labels in one pass: each old id goes to the segment that absorbed it (the end of
  // its chain in `into`), and the segments left are numbered densely in ascending id, as
  // compact_labels() would number them (every one holds points: each old id with points
  // passes them on).
  std::vector<int32_t> final_id(count + 1, 0);
  std::vector<Plane> kept;
  for (int k = 1; k <= count; ++k)
    if (into[k] == k && !points[k].empty()) {
      kept.push_back(planes[k - 1]);
      final_id[k] = static_cast<int32_t>(kept.size());
    }
  for (int k = 1; k <= count; ++k) {
    int r = k;
    while (into[r] != r) r = into[r];
    final_id[k] = final_id[r];
  }
  for (auto& l : label) l = (l > 0 && l <= count) ? final_id[l] : 0;
  planes = std::move(kept);
}

}  // namespace dualmap::przybylski
