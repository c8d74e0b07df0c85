// Stage 4 of Przybylski & Putz §3: secondary segmentation (growth of the accepted segments by
// the point-plane distance) and resegmentation by segment index.
#include <tbb/enumerable_thread_specific.h>

#include <cmath>
#include <limits>

#include "host/seg/przybylski/edges.hpp"
#include "host/seg/przybylski/stages.hpp"
#include "host/seg/przybylski/tasks.hpp"

namespace dualmap::przybylski {
namespace {

/// Points of each segment 1..count, as one array sorted by label (CSR: offset[k-1]..offset[k]).
struct SegmentPoints {
  std::vector<uint32_t> offset, index;
};

SegmentPoints group_by_label(const std::vector<int32_t>& label, int count) {
  SegmentPoints g;
  g.offset.assign(count + 1, 0);
  for (int32_t l : label)
    if (l > 0 && l <= count) ++g.offset[l];
  for (int k = 0; k < count; ++k) g.offset[k + 1] += g.offset[k];
  g.index.resize(g.offset[count]);
  std::vector<uint32_t> fill(g.offset.begin(), g.offset.end() - 1);
  for (size_t i = 0; i < label.size(); ++i)
    if (label[i] > 0 && label[i] <= count) g.index[fill[label[i] - 1]++] = static_cast<uint32_t>(i);
  return g;
}

/// |n . p_i - d| for plane (nx, ny, nz, d), floats.
inline float plane_distance(const float* xyz, size_t i, const float* pl) {
  return std::fabs(pl[0] * xyz[3 * i] + pl[1] * xyz[3 * i + 1] + pl[2] * xyz[3 * i + 2] - pl[3]);
}

struct Claim {
  uint32_t point;
  float dist;
};

/// Per-thread scratch of the growth: the id of the last segment that reached each point.
struct GrowScratch {
  std::vector<int32_t> visited;
  std::vector<uint32_t> queue;
};

}  // namespace

void secondary_segmentation(const Scan& scan, const Mesh& mesh, std::vector<int32_t>& label,
                            std::vector<Plane>& planes, const PrzybylskiParams& params) {
  const Exec serial{Backend::Serial, 1};
  Normals none;
  none.n.assign(3 * scan.size(), std::numeric_limits<float>::quiet_NaN());
  const EdgeMasks masks = edge_masks(serial, scan, mesh, none, params);
  secondary_segmentation(serial, scan, mesh, masks, label, planes, params);
}

void secondary_segmentation(const Exec& exec, const Scan& scan, const Mesh& mesh,
                            const EdgeMasks& masks, std::vector<int32_t>& label,
                            std::vector<Plane>& planes, const PrzybylskiParams& params) {
  const int count = static_cast<int>(planes.size());
  const size_t n = label.size();
  const float* xyz = scan.xyz.data();
  const SegmentPoints members = group_by_label(label, count);
  std::vector<float> pl(4 * static_cast<size_t>(count));
  for (int k = 0; k < count; ++k) {
    for (int j = 0; j < 3; ++j) pl[4 * k + j] = static_cast<float>(planes[k].n[j]);
    pl[4 * k + 3] = static_cast<float>(planes[k].d);
  }
  // Growth of each segment, one task per segment: breadth-first from all its points over mesh
  // edges within the distance limit, to any point near its plane, owned or not (§3). Each task
  // lists the points it claims with their distance.
  std::vector<std::vector<Claim>> claims(count);
  tbb::enumerable_thread_specific<GrowScratch> scratch([n] {
    GrowScratch s;
    s.visited.assign(n, 0);
    return s;
  });
  parallel_for_tasks(exec, static_cast<size_t>(count), [&](size_t k) {
    GrowScratch& s = scratch.local();
    const int32_t id = static_cast<int32_t>(k) + 1;
    const float* plane = &pl[4 * k];
    std::vector<Claim>& out = claims[k];
    s.queue.clear();
    out.reserve(2 * static_cast<size_t>(members.offset[k + 1] - members.offset[k]));
    for (uint32_t m = members.offset[k]; m < members.offset[k + 1]; ++m) {
      const uint32_t i = members.index[m];
      s.visited[i] = id;
      out.push_back({i, plane_distance(xyz, i, plane)});
      s.queue.push_back(i);
    }
    for (size_t head = 0; head < s.queue.size(); ++head) {
      const size_t cur = s.queue[head];
      for_each_masked(mesh, cur, masks.near[cur], [&](size_t nb) {
        if (s.visited[nb] == id) return;
        const float dist = plane_distance(xyz, nb, plane);
        if (!(dist < params.grow_distance)) return;
        s.visited[nb] = id;
        out.push_back({static_cast<uint32_t>(nb), dist});
        s.queue.push_back(static_cast<uint32_t>(nb));
      });
    }
  });
  // Owner of each point: the claiming segment with the closest plane (strictly closer replaces
  // and segments are taken in index order, so on an exact tie the lower index keeps it).
  std::vector<int32_t> owner(n, 0);
  std::vector<float> owner_dist(n, std::numeric_limits<float>::infinity());
  for (int k = 0; k < count; ++k)
    for (const Claim& c : claims[k])
      if (c.dist < owner_dist[c.point]) {
        owner_dist[c.point] = c.dist;
        owner[c.point] = k + 1;
      }
  claims = {};
  // Resegmentation: growth over neighbours with the same owner index, so that every segment is
  // one connected set. Each piece keeps its parent's plane; pieces too small to have been
  // accepted in stage 3 are dropped.
  std::vector<int32_t> out(n, 0);
  std::vector<Plane> out_planes;
  std::vector<uint32_t> out_parent;
  std::vector<char> done(n, 0);
  std::vector<uint32_t> queue;
  queue.reserve(n);
  for (size_t seed = 0; seed < n; ++seed) {
    if (owner[seed] == 0 || done[seed]) continue;
    const int32_t parent = owner[seed];
    queue.clear();
    queue.push_back(static_cast<uint32_t>(seed));
    done[seed] = 1;
    for (size_t head = 0; head < queue.size(); ++head) {
      const size_t cur = queue[head];
      for_each_masked(mesh, cur, masks.near[cur], [&](size_t nb) {
        if (done[nb] || owner[nb] != parent) return;
        done[nb] = 1;
        queue.push_back(static_cast<uint32_t>(nb));
      });
    }
    if (static_cast<int>(queue.size()) <= params.min_points) continue;
    out_planes.push_back(planes[parent - 1]);
    out_parent.push_back(static_cast<uint32_t>(parent - 1));
    const int32_t id = static_cast<int32_t>(out_planes.size());
    for (uint32_t i : queue) out[i] = id;
  }
  // Pieces too small to keep are often speckle where two nearly coplanar planes of one surface
  // both grew (the closer one wins point by point): their points join an adjacent kept segment
  // instead, by one more distance-limited growth from all kept segments (breadth-first, seeds
  // in index order), so no hole is left and every segment stays connected.
  queue.clear();
  for (size_t i = 0; i < n; ++i)
    if (out[i] > 0) queue.push_back(static_cast<uint32_t>(i));
  for (size_t head = 0; head < queue.size(); ++head) {
    const size_t cur = queue[head];
    const int32_t id = out[cur];
    const float* plane = &pl[4 * out_parent[id - 1]];
    for_each_masked(mesh, cur, masks.near[cur], [&](size_t nb) {
      if (out[nb] != 0 || owner[nb] == 0) return;
      if (!(plane_distance(xyz, nb, plane) < params.grow_distance)) return;
      out[nb] = id;
      queue.push_back(static_cast<uint32_t>(nb));
    });
  }
  label = std::move(out);
  planes = std::move(out_planes);
}

}  // namespace dualmap::przybylski
