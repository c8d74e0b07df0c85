// 2D polygon helpers: Douglas-Peucker, crossing test, hole bridging, ear clipping.
#include "host/simplify/polygon2d.hpp"

#include "host/simplify/grid2d.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace dualmap::simplify_detail {
namespace {

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

/// Proper crossing or collinear overlap of segments ab and cd.
bool segments_cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                    const Eigen::Vector2d& d) {
  const double d1 = cross(a, b, c), d2 = cross(a, b, d), d3 = cross(c, d, a), d4 = cross(c, d, b);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return true;
  auto on = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r) {
    return std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) &&
           std::min(p.y(), q.y()) <= r.y() && r.y() <= std::max(p.y(), q.y());
  };
  return (d1 == 0 && on(a, b, c)) || (d2 == 0 && on(a, b, d)) || (d3 == 0 && on(c, d, a)) ||
         (d4 == 0 && on(c, d, b));
}

/// DP on loop[first..last] (indices modulo n), marking kept vertices.
void dp_chain(const Loop& loop, size_t first, size_t last, double tol, std::vector<char>& keep) {
  const size_t n = loop.size();
  std::vector<std::pair<size_t, size_t>> stack{{first, last}};
  while (!stack.empty()) {
    auto [a, b] = stack.back();
    stack.pop_back();
    const size_t span = (b + n - a) % n;
    if (span < 2) continue;
    double worst = -1;
    size_t at = a;
    for (size_t k = 1; k < span; ++k) {
      const size_t i = (a + k) % n;
      const double dist = segment_distance(loop[i].p, loop[a].p, loop[b].p);
      if (dist > worst) {
        worst = dist;
        at = i;
      }
    }
    if (worst > tol) {
      keep[at] = 1;
      stack.push_back({a, at});
      stack.push_back({at, b});
    }
  }
}

/// The interior wedge of a counter-clockwise ring at vertex p (from prev a, to next b) contains
/// direction d.
bool in_wedge(const Eigen::Vector2d& a, const Eigen::Vector2d& p, const Eigen::Vector2d& b,
              const Eigen::Vector2d& d) {
  auto ang = [](const Eigen::Vector2d& v) { return std::atan2(v.y(), v.x()); };
  auto ccw = [](double from, double to) {
    double x = to - from;
    while (x < 0) x += 2 * M_PI;
    while (x >= 2 * M_PI) x -= 2 * M_PI;
    return x;
  };
  const double start = ang(b - p);
  return ccw(start, ang(d)) <= ccw(start, ang(a - p)) + 1e-12;
}

/// Ear clipping of a counter-clockwise ring (holes already bridged in): an ear is a convex
/// vertex whose triangle holds no other remaining ring vertex (copies of its own corners, from
/// the bridges, excepted). The vertices sit in a grid, so an ear test looks only at the
/// vertices near its triangle.
void ear_clip(const Loop& ring, std::vector<size_t>& tris) {
  const size_t n = ring.size();
  if (n < 3) return;
  std::vector<Box2> points(n);
  for (size_t i = 0; i < n; ++i) points[i] = {ring[i].p.x(), ring[i].p.y(), ring[i].p.x(), ring[i].p.y()};
  Box2 bounds{INFINITY, INFINITY, -INFINITY, -INFINITY};
  for (const Box2& b : points) {
    bounds.x0 = std::min(bounds.x0, b.x0);
    bounds.y0 = std::min(bounds.y0, b.y0);
    bounds.x1 = std::max(bounds.x1, b.x1);
    bounds.y1 = std::max(bounds.y1, b.y1);
  }
  const BoxGrid grid(bounds, points);
  std::vector<char> removed(n, 0);
  std::vector<size_t> prev(n), next(n);
  for (size_t i = 0; i < n; ++i) {
    prev[i] = (i + n - 1) % n;
    next[i] = (i + 1) % n;
  }
  auto emit = [&](size_t a, size_t b, size_t c) {  // bridge copies can make a triangle flat
    if (ring[a].id != ring[b].id && ring[b].id != ring[c].id && ring[a].id != ring[c].id)
      tris.insert(tris.end(), {ring[a].id, ring[b].id, ring[c].id});
  };
  auto is_ear = [&](size_t i) {
    const size_t a = prev[i], c = next[i];
    const Eigen::Vector2d &pa = ring[a].p, &pb = ring[i].p, &pc = ring[c].p;
    if (!(cross(pa, pb, pc) > 0)) return false;
    const Box2 box{std::min({pa.x(), pb.x(), pc.x()}), std::min({pa.y(), pb.y(), pc.y()}),
                   std::max({pa.x(), pb.x(), pc.x()}), std::max({pa.y(), pb.y(), pc.y()})};
    bool ear = true;
    grid.query(box, [&](uint32_t j) {
      if (!ear || removed[j] || j == a || j == i || j == c) return;
      const size_t id = ring[j].id;
      if (id == ring[a].id || id == ring[i].id || id == ring[c].id) return;
      const Eigen::Vector2d& p = ring[j].p;
      if (cross(pa, pb, p) >= 0 && cross(pb, pc, p) >= 0 && cross(pc, pa, p) >= 0) ear = false;
    });
    return ear;
  };
  size_t remaining = n, i = 0, misses = 0;
  while (remaining > 3) {
    if (is_ear(i) || misses > remaining) {
      // misses > remaining: no ear left (a folded or crossing input); clip anyway so that the
      // loop ends, at the most convex vertex.
      if (misses > remaining) {
        size_t best = i;
        double bc = -INFINITY;
        size_t j = i;
        do {
          const double c = cross(ring[prev[j]].p, ring[j].p, ring[next[j]].p);
          if (c > bc) {
            bc = c;
            best = j;
          }
          j = next[j];
        } while (j != i);
        i = best;
      }
      emit(prev[i], i, next[i]);
      next[prev[i]] = next[i];
      prev[next[i]] = prev[i];
      removed[i] = 1;
      --remaining;
      i = prev[i];
      misses = 0;
    } else {
      i = next[i];
      ++misses;
    }
  }
  emit(prev[i], i, next[i]);
}

}  // namespace

double signed_area2(const Loop& loop) {
  double a = 0;
  for (size_t i = 0, n = loop.size(); i < n; ++i) {
    const Eigen::Vector2d& p = loop[i].p;
    const Eigen::Vector2d& q = loop[(i + 1) % n].p;
    a += p.x() * q.y() - q.x() * p.y();
  }
  return a;
}

Loop simplify_loop(const Loop& loop, double tol) {
  const size_t n = loop.size();
  if (n <= 3 || tol <= 0) return loop;
  size_t far = 0;
  double best = -1;
  for (size_t i = 1; i < n; ++i) {
    const double d = (loop[i].p - loop[0].p).squaredNorm();
    if (d > best) {
      best = d;
      far = i;
    }
  }
  std::vector<char> keep(n, 0);
  keep[0] = keep[far] = 1;
  size_t anchors = 0;
  for (size_t i = 0; i < n; ++i) {
    keep[i] |= loop[i].pinned;
    anchors += keep[i];
  }
  if (anchors == 2) {
    dp_chain(loop, 0, far, tol, keep);
    dp_chain(loop, far, 0, tol, keep);
  } else {  // pinned vertices split the loop into chains, each simplified between its ends
    std::vector<size_t> kept;
    for (size_t i = 0; i < n; ++i)
      if (keep[i]) kept.push_back(i);
    for (size_t j = 0; j < kept.size(); ++j)
      dp_chain(loop, kept[j], kept[(j + 1) % kept.size()], tol, keep);
  }
  Loop out;
  for (size_t i = 0; i < n; ++i)
    if (keep[i]) out.push_back(loop[i]);
  return out;
}

namespace {

Box2 edge_box(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return {std::min(a.x(), b.x()), std::min(a.y(), b.y()), std::max(a.x(), b.x()),
          std::max(a.y(), b.y())};
}

Box2 bounds_of(const std::vector<Box2>& boxes) {
  Box2 b{INFINITY, INFINITY, -INFINITY, -INFINITY};
  for (const Box2& x : boxes) {
    b.x0 = std::min(b.x0, x.x0);
    b.y0 = std::min(b.y0, x.y0);
    b.x1 = std::max(b.x1, x.x1);
    b.y1 = std::max(b.y1, x.y1);
  }
  if (boxes.empty()) b = {0, 0, 1, 1};
  return b;
}

/// The edges of a set of loops, for crossing queries through a BoxGrid.
struct EdgeSet {
  struct Edge {
    Eigen::Vector2d a, b;
    size_t ia, ib;
  };
  std::vector<Edge> edges;
  std::vector<Box2> boxes;
  void add(const LoopVertex& u, const LoopVertex& v) {
    edges.push_back({u.p, v.p, u.id, v.id});
    boxes.push_back(edge_box(u.p, v.p));
  }
  void add_loop(const Loop& l) {
    for (size_t i = 0, n = l.size(); i < n; ++i) add(l[i], l[(i + 1) % n]);
  }
};

}  // namespace

bool loops_cross(const std::vector<const Loop*>& loops) {
  EdgeSet set;
  for (const Loop* l : loops) set.add_loop(*l);
  const BoxGrid grid(bounds_of(set.boxes), set.boxes);
  std::vector<uint32_t> seen(set.edges.size(), 0xffffffffu);
  for (size_t i = 0; i < set.edges.size(); ++i) {
    const EdgeSet::Edge& e = set.edges[i];
    bool hit = false;
    grid.query(set.boxes[i], [&](uint32_t j) {
      if (hit || j <= i || seen[j] == i) return;
      seen[j] = static_cast<uint32_t>(i);
      const EdgeSet::Edge& f = set.edges[j];
      if (e.ia == f.ia || e.ia == f.ib || e.ib == f.ia || e.ib == f.ib) return;
      hit = segments_cross(e.a, e.b, f.a, f.b);
    });
    if (hit) return true;
  }
  return false;
}

void triangulate(const Loop& outer, const std::vector<Loop>& holes, std::vector<size_t>& tris) {
  Loop ring = outer;
  // Bridge each hole to a visible ring vertex, the hole with the rightmost vertex first.
  // Visibility is tested against every loop edge (through a grid: the ring's edges are the
  // outer loop's, the bridged holes' and the bridges so far) and the bridges (a short list).
  EdgeSet all;
  all.add_loop(outer);
  for (const Loop& h : holes) all.add_loop(h);
  const BoxGrid edge_grid(bounds_of(all.boxes), all.boxes);
  std::vector<EdgeSet::Edge> bridges;
  std::vector<uint32_t> seen(all.edges.size(), 0xffffffffu);
  uint32_t query_id = 0;
  std::vector<size_t> order(holes.size());
  std::iota(order.begin(), order.end(), size_t{0});
  auto max_x = [&](const Loop& h) {
    double m = -INFINITY;
    for (const LoopVertex& v : h) m = std::max(m, v.p.x());
    return m;
  };
  std::vector<double> hole_x(holes.size());
  for (size_t h = 0; h < holes.size(); ++h) hole_x[h] = max_x(holes[h]);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return hole_x[a] > hole_x[b]; });
  std::vector<double> dist2;
  std::vector<size_t> cand;
  for (size_t h : order) {
    const Loop& hole = holes[h];
    if (hole.size() < 3) continue;
    size_t m = 0;
    for (size_t i = 1; i < hole.size(); ++i)
      if (hole[i].p.x() > hole[m].p.x()) m = i;
    const Eigen::Vector2d pm = hole[m].p;
    const size_t hole_id = hole[m].id;
    auto crosses = [&](const EdgeSet::Edge& e, const LoopVertex& pv) {
      if (e.ia == pv.id || e.ib == pv.id || e.ia == hole_id || e.ib == hole_id) return false;
      return segments_cross(e.a, e.b, pv.p, pm);
    };
    auto blocked = [&](size_t j) {
      const LoopVertex& pv = ring[j];
      const size_t n = ring.size();
      if (!in_wedge(ring[(j + n - 1) % n].p, pv.p, ring[(j + 1) % n].p, pm - pv.p)) return true;
      for (const EdgeSet::Edge& e : bridges)
        if (crosses(e, pv)) return true;
      bool hit = false;
      ++query_id;
      edge_grid.query(edge_box(pv.p, pm), [&](uint32_t k) {
        if (hit || seen[k] == query_id) return;
        seen[k] = query_id;
        hit = crosses(all.edges[k], pv);
      });
      return hit;
    };
    // Candidates nearest first: the few nearest by partial sort, the rest only if all of
    // those are blocked (rare), so a hole costs O(ring) rather than O(ring log ring).
    const size_t n = ring.size();
    dist2.resize(n);
    cand.resize(n);
    for (size_t j = 0; j < n; ++j) {
      dist2[j] = (ring[j].p - pm).squaredNorm();
      cand[j] = j;
    }
    auto nearer = [&](size_t a, size_t b) {
      return dist2[a] < dist2[b] || (dist2[a] == dist2[b] && a < b);
    };
    const size_t first = std::min<size_t>(n, 16);
    std::partial_sort(cand.begin(), cand.begin() + static_cast<long>(first), cand.end(), nearer);
    size_t at = n == 0 ? 0 : cand[0];
    bool found = false;
    for (size_t t = 0; t < first && !found; ++t)
      if (!blocked(cand[t])) {
        at = cand[t];
        found = true;
      }
    if (!found && n > first) {
      std::sort(cand.begin() + static_cast<long>(first), cand.end(), nearer);
      for (size_t t = first; t < n && !found; ++t)
        if (!blocked(cand[t])) {
          at = cand[t];
          found = true;
        }
    }
    bridges.push_back({ring[at].p, pm, ring[at].id, hole_id});
    Loop spliced;
    spliced.reserve(ring.size() + hole.size() + 2);
    spliced.insert(spliced.end(), ring.begin(), ring.begin() + static_cast<long>(at) + 1);
    for (size_t k = 0; k <= hole.size(); ++k) spliced.push_back(hole[(m + k) % hole.size()]);
    spliced.push_back(ring[at]);
    spliced.insert(spliced.end(), ring.begin() + static_cast<long>(at) + 1, ring.end());
    ring = std::move(spliced);
  }
  ear_clip(ring, tris);
}

}  // namespace dualmap::simplify_detail
