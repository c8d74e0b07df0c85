#include "host/seg/cupec/grow_pipeline.hpp"

#include <atomic>
#include <chrono>
#include <cstring>
#include <memory>
#include <thread>
#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include "host/seg/cupec/expand_segment.hpp"
#include "host/seg/cupec/region_growing.hpp"
#include "kernels/grid_loop.hpp"

namespace dualmap::cupec {
namespace {

using clock_type = std::chrono::steady_clock;
using ms = std::chrono::duration<double, std::milli>;

/// One grown segment as the growing thread hands it over: its plane (n, d), its point count and
/// where its members and frontier lie in the log.
struct Record {
  double plane[4];
  uint32_t count, members_at, frontier_at, frontier_count;
};

/// The segments grown so far, in segment order, and what the growing side needs to go on.
/// Storage is kept per calling thread from call to call (uninitialised: no page is touched
/// that a call does not write). Entries [0, ready) are complete and never change again.
struct GrowLog {
  std::unique_ptr<Record[]> records;
  size_t record_capacity = 0;
  RawList members, frontier;  // every vertex is a member of at most one segment: n entries
  // Growing side, guarded by `busy` (whoever holds it grows the next segment).
  size_t cursor = 0;  // next position in s.order to try as a seed (line 5)
  size_t members_used = 0, frontier_used = 0;
  std::atomic<bool> busy{false};
  std::atomic<size_t> ready{0};  // records complete (release: their contents are visible)
  std::atomic<bool> done{false};  // no seed left in A: `ready` is final
  std::atomic<bool> growing{false};  // the growing thread runs: the publishing one only waits

  void reset(size_t n, size_t seeds) {
    if (record_capacity < seeds) {
      records.reset(new Record[seeds]);
      record_capacity = seeds;
    }
    members.reserve(n);
    frontier.reserve(n);
    cursor = members_used = frontier_used = 0;
    busy.store(false);
    ready.store(0);
    done.store(false);
    growing.store(false);
  }
  bool try_lock() { return !busy.load(std::memory_order_relaxed) && !busy.exchange(true, std::memory_order_acquire); }
  void unlock() { busy.store(false, std::memory_order_release); }
};

/// A short pause in a wait loop; after a while it lets another thread have the core.
inline void relax(unsigned& spins) {
  if (++spins < 256) {
#if defined(__SSE2__)
    _mm_pause();
#endif
  } else {
    std::this_thread::yield();
  }
}

/// Lines 5-7 once, with `log.busy` held: the next seed still in A (s.order from log.cursor)
/// grows a segment, appended to the log. Sets log.done instead when A holds no seed.
void grow_next(State& s, GrowLog& log) {
  const uint8_t* status = s.grow_status.data();
  const size_t seeds = s.order.size();
  while (log.cursor < seeds && status[s.order[log.cursor]] != State::kGrowFree) ++log.cursor;
  if (log.cursor == seeds) {
    log.done.store(true, std::memory_order_release);
    return;
  }
  const GrownSegment g = grow_members(s, s.order[log.cursor++]);
  const size_t k = log.ready.load(std::memory_order_relaxed);
  Record& r = log.records[k];
  for (int j = 0; j < 3; ++j) r.plane[j] = g.plane.n[j];
  r.plane[3] = g.plane.d;
  r.count = static_cast<uint32_t>(g.count);
  r.members_at = static_cast<uint32_t>(log.members_used);
  r.frontier_at = static_cast<uint32_t>(log.frontier_used);
  r.frontier_count = static_cast<uint32_t>(g.frontier_count);
  std::memcpy(log.members.data() + log.members_used, g.members, g.count * sizeof(int32_t));
  std::memcpy(log.frontier.data() + log.frontier_used, g.frontier, g.frontier_count * sizeof(int32_t));
  log.members_used += g.count;
  log.frontier_used += g.frontier_count;
  log.ready.store(k + 1, std::memory_order_release);
}

/// The growing thread: grows segment after segment until A has no seed left.
void grow_all(State& s, GrowLog& log) {
  log.growing.store(true, std::memory_order_relaxed);
  unsigned spins = 0;
  while (!log.done.load(std::memory_order_acquire)) {
    if (!log.try_lock()) {  // the publishing side is growing the segment it waits for
      relax(spins);
      continue;
    }
    if (!log.done.load(std::memory_order_relaxed)) grow_next(s, log);
    log.unlock();
  }
}

/// The publishing thread: segment after segment in order, labels them in s.seg, appends their
/// plane and size (line 11's id) and runs ExpandSegment (line 8) as the serial loop does. When
/// the next segment is not grown yet it grows it itself (so it never waits on a thread that
/// may not run: with one worker the blocks run one after the other, in either order).
double publish_all(State& s, GrowLog& log) {
  double expand_ms = 0;
  const CupecParams& p = s.params;
  int32_t* seg = s.seg.data();
  for (size_t k = 0;; ++k) {
    unsigned spins = 0;
    while (log.ready.load(std::memory_order_acquire) <= k) {
      if (log.done.load(std::memory_order_acquire)) break;
      if (!log.growing.load(std::memory_order_relaxed) && log.try_lock()) {
        if (!log.done.load(std::memory_order_relaxed) && log.ready.load(std::memory_order_relaxed) <= k)
          grow_next(s, log);
        log.unlock();
      } else {
        relax(spins);
      }
    }
    if (log.ready.load(std::memory_order_acquire) <= k) break;  // done: A is empty (line 4)
    const Record& r = log.records[k];
    const int32_t id = static_cast<int32_t>(s.planes.size());  // line 11: j <- j + 1
    Plane plane;
    plane.n = Eigen::Vector3d(r.plane[0], r.plane[1], r.plane[2]);
    plane.d = r.plane[3];
    s.planes.push_back(plane);
    s.size.push_back(static_cast<int32_t>(r.count));
    const int32_t* members = log.members.data() + r.members_at;
    for (uint32_t i = 0; i < r.count; ++i) seg[members[i]] = id;  // line 10: F_j leaves A
    if (p.expand && static_cast<int32_t>(r.count) >= p.expand_min_size) {
      const int32_t* f = log.frontier.data() + r.frontier_at;
      s.list_f.assign(f, f + r.frontier_count);
      const auto t0 = clock_type::now();
      expand_segment(s, id, s.list_f);  // line 8
      expand_ms += ms(clock_type::now() - t0).count();
    }
  }
  return expand_ms;
}

}  // namespace

GrowExpandTimes grow_and_expand(State& s, const Exec& exec, bool only_publisher) {
  GrowExpandTimes t;
  const auto t0 = clock_type::now();
  if (!only_publisher && (exec.backend == Backend::Serial || thread_count(exec) < 2)) {
    // The plain loop: one clock reading after each grow and each expand, the time between
    // readings to the stage that ends there (the loop's own work is in the grow time).
    const uint8_t* in_segment = s.grow_status.data();  // s.seg != 0 as a byte
    auto tick = t0;
    for (int32_t seed : s.order) {  // lines 4-12: until no points are left in A
      if (in_segment[seed] != State::kGrowFree) continue;
      const int32_t id = static_cast<int32_t>(s.planes.size());  // line 11
      s.planes.emplace_back();
      s.size.push_back(0);
      grow_segment(s, seed, id, s.list_f);  // lines 6-7; line 10
      if (s.params.expand && s.size[id] >= s.params.expand_min_size) {
        const auto tg = clock_type::now();
        t.grow_ms += ms(tg - tick).count();
        expand_segment(s, id, s.list_f);  // line 8
        tick = clock_type::now();
        t.expand_ms += ms(tick - tg).count();
      }
    }
    t.grow_ms += ms(clock_type::now() - tick).count();
    t.grow_work_ms = t.grow_ms;
    return t;
  }
  static thread_local GrowLog log;
  log.reset(s.n, s.order.size());
  struct Ctx {
    State* s;
    GrowLog* log;
    double expand_ms, grow_ms;
    bool only_publisher;
  } ctx{&s, &log, 0, 0, only_publisher};
  // Block 0 (the calling thread, under TBB) grows; block 1, the publishing side, runs on the
  // second thread from when it is free, or after block 0 when it never is.
  detail::run_blocks(exec, only_publisher ? 1 : 2, [](void* p, int block) {
    Ctx& c = *static_cast<Ctx*>(p);
    if (block == 0 && !c.only_publisher) {
      const auto g0 = clock_type::now();
      grow_all(*c.s, *c.log);
      c.grow_ms = ms(clock_type::now() - g0).count();
    } else {
      c.expand_ms = publish_all(*c.s, *c.log);
    }
  }, &ctx);
  const double wall = ms(clock_type::now() - t0).count();
  t.expand_ms = ctx.expand_ms;
  t.grow_ms = wall - ctx.expand_ms;
  t.grow_work_ms = ctx.grow_ms;
  return t;
}

}  // namespace dualmap::cupec
