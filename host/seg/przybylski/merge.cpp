// Stage 5 of Przybylski & Putz §3: merging of similar neighbouring segments.
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "host/seg/przybylski/neighbours.hpp"
#include "host/seg/przybylski/stages.hpp"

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

double mean_abs_distance(const Scan& scan, const std::vector<uint32_t>& points,
                         const Plane& plane, CrossSum& c) {
  if (points.empty()) return 0.0;
  for (; c.done < points.size(); ++c.done)
    c.sum += std::fabs(plane.signed_distance(scan.point(points[c.done]).cast<double>()));
  return c.sum / static_cast<double>(points.size());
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
  std::vector<std::vector<int>> adj(count + 1);
  for (size_t i = 0; i < label.size(); ++i) {
    const int a = label[i];
    if (a <= 0 || a > count) continue;
    for_each_neighbour(mesh, i, [&](size_t j) {
      const int b = label[j];
      // Most boundary vertices repeat the last pair: skip it before the sort.
      if (b > 0 && b <= count && b != a && (adj[a].empty() || adj[a].back() != b))
        adj[a].push_back(b);
    });
  }
  for (auto& list : adj) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  return adj;
}

void merge_segments(const Scan& scan, const Mesh& mesh, std::vector<int32_t>& label,
                    std::vector<Plane>& planes, const PrzybylskiParams& params) {
  const int count = static_cast<int>(planes.size());
  if (count < 2) return;
  std::vector<std::vector<int>> adj = segment_adjacency(mesh, label, count);
  std::vector<std::vector<uint32_t>> points(count + 1);
  {
    std::vector<uint32_t> size(count + 1, 0);
    for (int32_t l : label)
      if (l > 0 && l <= count) ++size[l];
    for (int k = 1; k <= count; ++k) points[k].reserve(size[k]);
  }
  for (size_t i = 0; i < label.size(); ++i)
    if (label[i] > 0 && label[i] <= count) points[label[i]].push_back(static_cast<uint32_t>(i));
  // cross[{s, t}]: points of s against the plane of t.
  std::unordered_map<uint64_t, CrossSum> cross;
  auto cross_mean = [&](int s, int t) {
    const uint64_t key = (static_cast<uint64_t>(s) << 32) | static_cast<uint32_t>(t);
    return mean_abs_distance(scan, points[s], planes[t - 1], cross[key]);
  };
  std::vector<int> into(count + 1);  // segment each one was merged into (itself while alive)
  for (int k = 0; k <= count; ++k) into[k] = k;
  auto absorb = [&](int absorber, int absorbed) {
    // The absorbed segment's points and adjacency list join the absorber; its plane stays (§3).
    points[absorber].insert(points[absorber].end(), points[absorbed].begin(),
                            points[absorbed].end());
    std::vector<uint32_t>().swap(points[absorbed]);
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
        const double s_to_t = cross_mean(s, t);
        const double t_to_s = cross_mean(t, s);
        if (std::min(s_to_t, t_to_s) > params.merge_max_distance) continue;
        if (s_to_t > t_to_s) {
          absorb(t, s);
        } else {
          absorb(s, t);
          j = static_cast<size_t>(-1);  // s's list changed: start it again
        }
        changed = true;
      }
    }
  }
  for (auto& l : label) {
    if (l <= 0 || l > count) continue;
    while (into[l] != l) l = into[l];
  }
  compact_labels(label, planes);
}

}  // namespace dualmap::przybylski
