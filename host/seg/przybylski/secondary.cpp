// Stage 4 of Przybylski & Putz §3: secondary segmentation (growth of the accepted segments by
// the point-plane distance) and resegmentation by segment index.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>

#include "host/seg/przybylski/edges.hpp"
#include "host/seg/przybylski/segment_points.hpp"
#include "host/seg/przybylski/stages.hpp"
#include "host/seg/przybylski/tasks.hpp"

namespace dualmap::przybylski {
namespace {

/// |n . p_i - d| for plane (nx, ny, nz, d), floats.
inline float plane_distance(const float* xyz, size_t i, const float* pl) {
  return std::fabs(pl[0] * xyz[3 * i] + pl[1] * xyz[3 * i + 1] + pl[2] * xyz[3 * i + 2] - pl[3]);
}

/// Packs a claim so that the smaller key is the better one: the distance's bit pattern (a
/// non-negative finite float orders like its bits) above the segment index (lower wins a tie).
inline uint64_t claim_key(float dist, uint32_t k) {
  uint32_t bits;
  std::memcpy(&bits, &dist, sizeof bits);
  return (static_cast<uint64_t>(bits) << 32) | k;
}

/// Keeps the smaller of best and key; order-independent, so the result does not depend on the
/// back-end or on which task claims first.
inline void claim(uint64_t& best, uint64_t key) {
  std::atomic_ref<uint64_t> ref(best);
  uint64_t cur = ref.load(std::memory_order_relaxed);
  while (key < cur && !ref.compare_exchange_weak(cur, key, std::memory_order_relaxed)) {
  }
}

/// Per-thread scratch of the growth, kept across calls (no fresh pages per call): the stamp of
/// the last growth that reached each point (a new stamp per segment, so nothing is cleared).
struct GrowScratch {
  std::vector<uint32_t> visited;
  std::vector<uint32_t> queue;
  uint32_t stamp = 0;

  /// A stamp no point of an n-point scan carries yet.
  uint32_t next(size_t n) {
    if (visited.size() != n || stamp == std::numeric_limits<uint32_t>::max()) {
      visited.assign(n, 0);
      stamp = 0;
    }
    return ++stamp;
  }
};

/// Buffers of one call on the calling thread, kept across calls.
struct Workspace {
  std::vector<uint64_t> best;
  std::vector<int32_t> owner, out, left;
  std::vector<uint8_t> inner;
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
  static thread_local SegmentPoints members_buffer, by_owner_buffer;
  SegmentPoints& members = members_buffer;  // the tasks read this thread's buffers
  group_by_label(exec, label.data(), n, count, members);
  std::vector<float> pl(4 * static_cast<size_t>(count));
  for (int k = 0; k < count; ++k) {
    for (int j = 0; j < 3; ++j) pl[4 * k + j] = static_cast<float>(planes[k].n[j]);
    pl[4 * k + 3] = static_cast<float>(planes[k].d);
  }
  // Growth of each segment, one task per segment: breadth-first from all its points over mesh
  // edges within the distance limit, to any point near its plane, owned or not (§3). Each
  // claim goes straight into the point's best (distance, segment) key.
  static thread_local Workspace ws;
  ws.best.resize(n);
  ws.inner.resize(n);
  uint64_t* const best = ws.best.data();
  uint8_t* const inner = ws.inner.data();
  const uint8_t* const near = masks.near.data();
  const int32_t* const lab = label.data();
  const NeighbourSteps steps(mesh);
  const float grow = params.grow_distance;
  const float inf = std::numeric_limits<float>::infinity();
  // Each segment's own points first, one work item per point (no atomics): the point's claim
  // by its segment, and whether every near neighbour is in that segment too (then the growth
  // need not look around it: all it would find is already its own).
  parallel_for(exec, n, [&](size_t i) {
    const int32_t l = lab[i];
    uint64_t key = std::numeric_limits<uint64_t>::max();
    bool interior = false;
    if (l > 0 && l <= count) {
      const float dist = plane_distance(xyz, i, &pl[4 * static_cast<size_t>(l - 1)]);
      if (dist < inf) key = claim_key(dist, static_cast<uint32_t>(l - 1));
      interior = true;
      for_each_masked(steps, i, near[i], [&](size_t nb) { interior &= lab[nb] == l; });
    }
    best[i] = key;
    inner[i] = interior;
  });
  parallel_for_tasks(exec, static_cast<size_t>(count), [&](size_t k) {
    static thread_local GrowScratch s;
    const uint32_t stamp = s.next(n);
    if (s.queue.size() != n) s.queue.resize(n);
    uint32_t* const visited = s.visited.data();
    uint32_t* const queue = s.queue.data();  // each point enters at most once: n is enough
    const uint32_t k32 = static_cast<uint32_t>(k);
    const float* plane = &pl[4 * k];
    size_t tail = 0;
    for (uint32_t m = members.offset[k]; m < members.offset[k + 1]; ++m) {
      const uint32_t i = members.index[m];  // claimed above
      visited[i] = stamp;
      if (!inner[i]) queue[tail++] = i;
    }
    for (size_t head = 0; head < tail; ++head) {
      const size_t cur = queue[head];
      for_each_masked(steps, cur, near[cur], [&](size_t nb) {
        if (visited[nb] == stamp) return;
        // Seen now, joined or not: a point too far from plane k is too far whichever
        // neighbour reaches it, so the test runs once per point and segment.
        visited[nb] = stamp;
        const float dist = plane_distance(xyz, nb, plane);
        if (!(dist < grow)) return;
        claim(best[nb], claim_key(dist, k32));
        queue[tail++] = static_cast<uint32_t>(nb);
      });
    }
  });
  // Owner of each point: the claiming segment with the closest plane (on an exact tie the lower
  // index keeps it). One work item per point also sets up the resegmentation's buffers:
  // left[i], the owner of point i while it is in no piece yet, then 0 (one load per test), and
  // out[i], the piece it ends in (none yet).
  ws.owner.resize(n);
  ws.left.resize(n);
  ws.out.resize(n);
  int32_t* const owner = ws.owner.data();
  int32_t* const left = ws.left.data();
  int32_t* const out = ws.out.data();
  parallel_for(exec, n, [&](size_t i) {
    const int32_t o = best[i] == std::numeric_limits<uint64_t>::max()
                          ? 0
                          : static_cast<int32_t>(best[i] & 0xffffffffu) + 1;
    owner[i] = o;
    left[i] = o;
    out[i] = 0;
  });
  // Resegmentation: growth over neighbours with the same owner index, so that every segment is
  // one connected set. Each piece keeps its parent's plane; pieces too small to have been
  // accepted in stage 3 are dropped.
  // A growth only walks points of one owner and only takes points no earlier growth of that
  // owner took, so the pieces of each owner are found on their own, one task per owner, from
  // its points in index order; the pieces of all owners, in the order of their seeds, are then
  // the pieces of one scan-wide pass over the seeds in index order.
  SegmentPoints& by_owner = by_owner_buffer;
  group_by_label(exec, owner, n, count, by_owner);
  struct Piece {
    uint32_t seed, begin, end;  ///< first point; its points are piece_points[begin, end)
    int32_t parent;
  };
  std::vector<std::vector<Piece>> owner_pieces(static_cast<size_t>(count)),
      owner_dropped(static_cast<size_t>(count));
  if (ws.queue.size() != n) ws.queue.resize(n);
  uint32_t* const queue = ws.queue.data();
  uint32_t* const piece_points = queue;  // each owner's points fill its range of by_owner
  parallel_for_tasks(exec, static_cast<size_t>(count), [&](size_t k) {
    const int32_t parent = static_cast<int32_t>(k) + 1;
    const uint32_t base = by_owner.offset[k];
    uint32_t* const q = piece_points + base;
    size_t tail = 0;
    for (uint32_t m = by_owner.offset[k]; m < by_owner.offset[k + 1]; ++m) {
      const uint32_t seed = by_owner.index[m];
      if (left[seed] == 0) continue;
      const size_t first = tail;
      q[tail++] = seed;
      left[seed] = 0;
      for (size_t head = first; head < tail; ++head) {
        const size_t cur = q[head];
        for_each_masked(steps, cur, near[cur], [&](size_t nb) {
          // left[nb] is owner[nb] until a piece takes nb, then 0 (never `parent`): one test
          // for "nb is parent's and in no piece yet".
          if (left[nb] != parent) return;
          left[nb] = 0;
          q[tail++] = static_cast<uint32_t>(nb);
        });
      }
      // Pieces too small to have been accepted in stage 3 are dropped (most are a few points).
      (static_cast<int>(tail - first) > params.min_points ? owner_pieces : owner_dropped)[k]
          .push_back({seed, static_cast<uint32_t>(base + first),
                      static_cast<uint32_t>(base + tail), parent});
    }
  });
  std::vector<Piece> pieces;
  for (const std::vector<Piece>& list : owner_pieces)
    pieces.insert(pieces.end(), list.begin(), list.end());
  std::sort(pieces.begin(), pieces.end(),
            [](const Piece& a, const Piece& b) { return a.seed < b.seed; });
  std::vector<Plane> out_planes;
  std::vector<uint32_t> out_parent;
  for (const Piece& piece : pieces) {
    out_planes.push_back(planes[piece.parent - 1]);
    out_parent.push_back(static_cast<uint32_t>(piece.parent - 1));
  }
  parallel_for_tasks(exec, pieces.size(), [&](size_t j) {
    for (uint32_t q = pieces[j].begin; q < pieces[j].end; ++q)
      out[piece_points[q]] = static_cast<int32_t>(j) + 1;
  });
  // Pieces too small to keep are often speckle where two nearly coplanar planes of one surface
  // both grew (the closer one wins point by point): their points join an adjacent kept segment
  // instead, by one more distance-limited growth from all kept segments (breadth-first, seeds
  // in index order), so no hole is left and every segment stays connected.
  // Only kept points beside such a point can take any (out[] only fills, so a kept point with
  // none beside it now never gets one): the growth from them alone is the same growth.
  // A kept point feeds it when a dropped point (owned, in no kept piece) is among its near
  // neighbours: found from the dropped points (a few thousand on office, where a pass over
  // every kept point's neighbours looked at all of them), each marking the kept points whose
  // near mask holds the edge back to it (direction k from the dropped point is k + 3 mod 6
  // from the kept one); inner[] (free again) holds the marks, then the feeding points are
  // taken in index order.
  std::fill(inner, inner + n, uint8_t{0});
  const int rows = mesh.rows, cols = mesh.cols;
  for (const std::vector<Piece>& list : owner_dropped)
    for (const Piece& piece : list)
      for (uint32_t q = piece.begin; q < piece.end; ++q) {
        const uint32_t d = piece_points[q];
        const int r = static_cast<int>(d / static_cast<uint32_t>(cols));
        const int c = static_cast<int>(d % static_cast<uint32_t>(cols));
        for (int k = 0; k < 6; ++k) {
          const int rr = r + kNeighbourOffsets[k][0], cc = c + kNeighbourOffsets[k][1];
          if (rr < 0 || cc < 0 || rr >= rows || cc >= cols) continue;
          const size_t i = static_cast<size_t>(rr) * static_cast<size_t>(cols) + cc;
          if (out[i] > 0 && ((near[i] >> ((k + 3) % 6)) & 1u)) inner[i] = 1;
        }
      }
  size_t tail = 0;
  for (size_t i = 0; i < n; ++i) {
    queue[tail] = static_cast<uint32_t>(i);
    tail += inner[i];
  }
  for (size_t head = 0; head < tail; ++head) {
    const size_t cur = queue[head];
    const int32_t id = out[cur];
    const float* plane = &pl[4 * out_parent[id - 1]];
    for_each_masked(steps, cur, near[cur], [&](size_t nb) {
      if (out[nb] != 0 || owner[nb] == 0) return;
      if (!(plane_distance(xyz, nb, plane) < grow)) return;
      out[nb] = id;
      queue[tail++] = static_cast<uint32_t>(nb);
    });
  }
  label.swap(ws.out);  // ws.out keeps the old labels' buffer for the next call
  planes = std::move(out_planes);
}

}  // namespace dualmap::przybylski
