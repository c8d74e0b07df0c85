#pragma once
// Internal to host/seg/cupec: the state the stages of Cupec's method share — the sanitised
// mesh adjacency, the per-vertex segment label, the segment planes — and reusable scratch
// buffers, so that no stage allocates per vertex. Serial code (design card: the cut search
// and the MST merging are the host's serial stage).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "host/core/plane.hpp"
#include "host/seg/cupec/cupec.hpp"
#include "host/seg/cupec/local_index.hpp"

namespace dualmap::cupec {

/// A set of indices in [0, n) that clears in O(1): an index is in the set when its stamp equals
/// the current epoch.
class StampSet {
 public:
  /// Makes the set hold indices [0, n), empty. Keeps the memory when n is unchanged (the
  /// segmentation reuses its State from call to call: fresh pages cost more than the work).
  void resize(size_t n) {
    if (stamp_.size() == n) return clear();
    stamp_.assign(n, 0);
    epoch_ = 1;
  }
  void clear() {
    if (++epoch_ == 0) {  // wrapped: really clear once every 2^32 uses
      std::fill(stamp_.begin(), stamp_.end(), 0u);
      epoch_ = 1;
    }
  }
  bool contains(size_t i) const { return stamp_[i] == epoch_; }
  void insert(size_t i) { stamp_[i] = epoch_; }
  void erase(size_t i) { stamp_[i] = 0; }
  /// Inserts i; returns false when it was already there.
  bool add(size_t i) {
    if (stamp_[i] == epoch_) return false;
    stamp_[i] = epoch_;
    return true;
  }

 private:
  std::vector<uint32_t> stamp_;
  uint32_t epoch_ = 1;
};

/// A set of indices in [0, n) as one byte each (a quarter of StampSet's memory, for sets that
/// are probed often at random); the owner clears it by erasing what it inserted.
class FlagSet {
 public:
  /// Makes the set hold indices [0, n), empty.
  void reset(size_t n) { flag_.assign(n, 0); }
  size_t size() const { return flag_.size(); }
  bool contains(size_t i) const { return flag_[i] != 0; }
  void insert(size_t i) { flag_[i] = 1; }
  void erase(size_t i) { flag_[i] = 0; }

 private:
  std::vector<uint8_t> flag_;
};

/// A map index -> T over [0, n) that clears in O(1) (unset entries read as `fallback`). Each
/// entry keeps its stamp next to its value, so a lookup reads one cache line.
template <class T>
class StampMap {
 public:
  /// Makes the map hold indices [0, n), empty; keeps the memory when n is unchanged.
  void resize(size_t n) {
    if (entry_.size() == n) return clear();
    entry_.assign(n, Entry{0u, T{}});
    epoch_ = 1;
  }
  void clear() {
    if (++epoch_ == 0) {  // wrapped: really clear once every 2^32 uses
      for (Entry& e : entry_) e.stamp = 0;
      epoch_ = 1;
    }
  }
  bool has(size_t i) const { return entry_[i].stamp == epoch_; }
  T get(size_t i, T fallback) const {
    const Entry& e = entry_[i];
    return e.stamp == epoch_ ? e.value : fallback;
  }
  void set(size_t i, T v) { entry_[i] = Entry{epoch_, v}; }

 private:
  struct Entry {
    uint32_t stamp;
    T value;
  };
  std::vector<Entry> entry_;
  uint32_t epoch_ = 1;
};

/// The nine sums State::fit accumulates, in its order: x, y, z, xx, xy, xz, yy, yz, zz of the
/// points relative to the first one (metres, metres^2).
struct MomentSums {
  double s[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  /// Adds a point (x, y, z) relative to the origin: its coordinates, then the six distinct
  /// products of p p^T in PlaneMoments::add's order (the other three are the same products),
  /// so a fit from these sums is PlaneMoments' to the last bit. The one place the sums are
  /// accumulated (State::fit, the growth passes, the final fit).
  void add(double x, double y, double z) {
    s[0] += x;
    s[1] += y;
    s[2] += z;
    s[3] += x * x;
    s[4] += x * y;
    s[5] += x * z;
    s[6] += y * y;
    s[7] += y * z;
    s[8] += z * z;
  }
};

/// MomentSums::add in vector lanes, for loops the compiler vectorises per CPU clone: the sums
/// kept as first = (x, y, z, xx), second = (xy, xz, yy, yz) and zz, each lane the same IEEE
/// operations in the same order as MomentSums::add (x * 1 is x exactly; no FMA under
/// -ffp-contract=off), so the same bits whatever the clone. The one lane form of the sums
/// (region_growing.cpp's member sums, segment_cupec's final-fit pass); the caller keeps the
/// three sums in its own registers.
struct MomentLanes {
  typedef double D4 __attribute__((vector_size(32)));
  typedef int64_t I4 __attribute__((vector_size(32)));
  /// Adds the point whose lanes d are (x, y, z, x) relative to the origin.
  [[gnu::always_inline]] static void add(D4 d, D4& first, D4& second, double& zz) {
    first += d * D4{1.0, 1.0, 1.0, d[0]};
#if defined(__clang__)  // the same lanes (clang builds the TSan tests: tests/tsan)
    second += __builtin_shufflevector(d, d, 0, 0, 1, 1) * __builtin_shufflevector(d, d, 1, 2, 1, 2);
#else
    second += __builtin_shuffle(d, I4{0, 0, 1, 1}) * __builtin_shuffle(d, I4{1, 2, 1, 2});
#endif
    zz += d[2] * d[2];
  }
  /// The three sums as MomentSums' s[0..8].
  static void store(D4 first, D4 second, double zz, double* out9) {
    for (int j = 0; j < 4; ++j) out9[j] = first[j], out9[4 + j] = second[j];
    out9[8] = zz;
  }
};

/// A list of int32 entries whose memory is not filled when it grows (its owner writes every
/// entry before reading it): no first-touch cost for pages a call never uses.
class RawList {
 public:
  /// Makes room for n entries (their values are unspecified); keeps the memory when it has it.
  void reserve(size_t n) {
    if (capacity_ >= n) return;
    data_.reset(new int32_t[n]);
    capacity_ = n;
  }
  int32_t* data() { return data_.get(); }

 private:
  std::unique_ptr<int32_t[]> data_;
  size_t capacity_ = 0;
};

/// A point set's MomentSums with the origin they are relative to (its first point, metres).
struct SegmentSums {
  double origin[3] = {0, 0, 0};
  MomentSums m;
};

/// Everything the stages share. Vertex v is grid point v = r * cols + c.
struct State {
  int rows = 0, cols = 0;
  size_t n = 0;
  CupecParams params;
  const float* xyz = nullptr;  ///< 3 per vertex
  const float* nrm = nullptr;  ///< 3 per vertex, unit or NaN
  const uint8_t* tri = nullptr;///< mesh triangle flags per cell (kTriUpper | kTriLower)
  std::vector<uint8_t> nbr;    ///< adjacency bits: symmetric, in bounds, usable vertices only
  std::vector<uint8_t> usable; ///< 1 when the vertex has a point and a unit normal
  std::vector<float> tol;      ///< criterion (2) threshold of each vertex, metres
  /// tol[v] of every usable vertex when they are all equal (sigma_p_per_m = 0), else NaN.
  float tol_uniform = NAN;
  /// tol[v] for a usable vertex v, read from tol_uniform when that is set.
  float tolerance(int v) const { return tol_uniform == tol_uniform ? tol_uniform : tol[v]; }
  int delta[6] = {};           ///< index offset of neighbour direction k (kNeighbourOffsets)
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();  ///< sensor_origin(scan)

  std::vector<int32_t> seg;    ///< 0 = unassigned (still in A), else segment id 1..
  /// s.seg of a vertex taken by a growth pass while it runs, in the reference growth of
  /// tests/cupec_grow_test.cpp (region_growing.cpp marks s.grow_status instead; never seen
  /// outside a pass).
  static constexpr int32_t kGrowing = -1;
  static constexpr int32_t kRejected = -2;  ///< failed the growth pass's criteria (same scope)
  std::vector<Plane> planes;   ///< planes[id]; index 0 unused
  std::vector<int32_t> size;   ///< points per segment id
  /// expand_again's least-squares fit of segment id's points (ascending vertex order), while
  /// no point has entered or left it since (ok = false otherwise): the final fit reuses it.
  std::vector<PlaneFit> last_fit;

  // Scratch, reused by every call of every stage.
  std::vector<int32_t> queue, list_a, list_b, list_c, list_d, list_e, list_f;
  std::vector<int32_t> order, count, dense, sorted;  ///< segment_cupec's seed order and labels
  std::vector<uint32_t> draws;  ///< seed_order's generator draws (scratch)
  std::vector<SegmentSums> final_sums;  ///< segment_cupec's final fits: per segment id
  std::vector<int32_t> uf, uf_count;              ///< union-find scratch (Connect)
  /// grow_segment's lists (region_growing.cpp), room for n entries each:
  /// the members and the frontier of two passes (the segment so far and a regrowth), and the
  /// vertices a pass rejected.
  RawList grow_members[2], grow_frontier[2], grow_rejected;
  /// grow_segment's second rejected list (the pass kept beside the one running) and, per
  /// queue position of the pass running, the neighbour directions known not to be free.
  RawList grow_rejected_other, grow_known;
  /// grow_segment's view of s.seg, a byte per vertex (region_growing.cpp): kGrowFree while
  /// s.seg is 0, kGrowAssigned once it is > 0; the other values only while a pass runs.
  std::vector<uint8_t> grow_status;
  static constexpr uint8_t kGrowFree = 1, kGrowAssigned = 2;
  /// What grow_segment did (counters over the State's current segmentation).
  struct GrowCounters {
    uint64_t passes = 0;          ///< breadth-first passes run
    uint64_t pops = 0;            ///< vertices taken by them
    uint64_t proven_smaller = 0;  ///< regrowths skipped: proven to grow fewer points
  } grow_counters;
  struct Link { int32_t length, a, b; };           ///< a candidate MST edge (Connect)
  std::vector<Link> links;
  struct Reach { int32_t comp, dist, parent; };    ///< Connect's BFS through G, per vertex
  StampMap<Reach> reach;
  /// The same labels packed in 32 bits (connect.cpp's PackedReach), used when they fit.
  StampMap<uint32_t> reach_packed;
  std::vector<int32_t> seg_queue, comp_start, cycle, runs, moved, bucket_now, bucket_next,
      comp_one;
  std::vector<uint8_t> comp_next_to;  ///< ExpandSegment: per G_i, bit 0 next to F, bit 1 next to F''
  StampSet visited, queued_seg;
  /// G of the ExpandSegment step running (Alg. 2 line 5); empty between steps (at rest).
  FlagSet in_g;
  /// ExpandSegment's growth of G: the vertices of F' found to fail criterion (2) (at rest: empty).
  FlagSet failed2;
  StampMap<int32_t> comp;
  std::vector<int32_t> wave_exits;  ///< cut_component: exit triangles of the wave, t * 2 + cost
  /// Per vertex v = (r, c): bit k (k < 6) = wedge k of v (the triangle between neighbour
  /// directions k and k+1, kNeighbourOffsets order) is a triangle of the mesh (its cell inside
  /// the grid and its flag set in tri); bit 6 = c is 0, bit 7 = c >= cols - 2. Fixed per scan.
  std::vector<uint8_t> wedges;
  static constexpr uint8_t kFirstColumn = 1u << 6, kLastCellColumn = 1u << 7;
  StampMap<int32_t> link_head, link_tail;  ///< ExpandSegment: per segment id, its F-vertex list
  std::vector<int32_t> link_v, link_next;  ///< the lists' entries: vertex, next entry (-1 ends)
  /// expand_again: per vertex, 1 while all its mesh neighbours may be in its own segment
  /// (cleared when a neighbour or the vertex itself changes segment).
  std::vector<uint8_t> interior;
  /// True when in_g and failed2 are known to be at rest (a segmentation
  /// with this State finished): init_state then skips refilling them.
  bool scratch_at_rest = false;
  /// cut_component's local index of the component being cut (local_index.hpp).
  CutIndex cut_local;

  Eigen::Vector3d point(int v) const {
    return {xyz[3 * v], xyz[3 * v + 1], xyz[3 * v + 2]};
  }
  Eigen::Vector3d normal(int v) const {
    return {nrm[3 * v], nrm[3 * v + 1], nrm[3 * v + 2]};
  }
  /// Signed distance of vertex v to plane pl, metres (criterion (2) is |.| <= tol[v]).
  double distance(const Plane& pl, int v) const {
    return pl.n.x() * xyz[3 * v] + pl.n.y() * xyz[3 * v + 1] + pl.n.z() * xyz[3 * v + 2] - pl.d;
  }
  bool criterion2(const Plane& pl, int v) const {
    const double e = distance(pl, v);
    const float t = tolerance(v);
    return e <= t && e >= -t;
  }
  /// Criterion (3): ||n_v - n|| <= sigma_n.
  bool criterion3(const Plane& pl, int v) const {
    const double dx = nrm[3 * v] - pl.n.x(), dy = nrm[3 * v + 1] - pl.n.y(),
                 dz = nrm[3 * v + 2] - pl.n.z();
    return dx * dx + dy * dy + dz * dz <= params.sigma_n * params.sigma_n;
  }
  /// Calls f(u, k) for each mesh neighbour u of v (k: direction, kNeighbourOffsets order).
  template <class F>
  void for_each_neighbour(int v, F&& f) const {
    for (unsigned m = nbr[v]; m != 0; m &= m - 1) {  // set bits, lowest k first
      const int k = __builtin_ctz(m);
      f(v + delta[k], k);
    }
  }
  /// Least-squares plane of the given vertices, oriented toward the sensor.
  PlaneFit fit(const int32_t* vertices, size_t count) const;
  /// fit() from its sums: `count` points whose first one is `origin` (a fit of the same points
  /// in the same order gives the same bits).
  PlaneFit fit_sums(const Eigen::Vector3d& origin, size_t count, const MomentSums& sums) const;
  PlaneFit fit(const std::vector<int32_t>& vertices) const { return fit(vertices.data(), vertices.size()); }
};

/// Sets up `s` for a scan (sanitised adjacency, thresholds) on exec's back-end.
void init_state(State& s, const Exec& exec, const Scan& scan, const Mesh& mesh,
                const Normals& normals, const CupecParams& params);

}  // namespace dualmap::cupec
