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

/// A flag one thread at a time holds (acquire / release: what the holder wrote is seen by the
/// next holder).
struct SpinLock {
  std::atomic<bool> held{false};
  bool try_lock() {
    return !held.load(std::memory_order_relaxed) && !held.exchange(true, std::memory_order_acquire);
  }
  void unlock() { held.store(false, std::memory_order_release); }
};

/// The segments grown so far, in segment order, and the progress of both sides. Storage is
/// kept per calling thread from call to call (uninitialised: no page is touched that a call
/// does not write). Records [0, ready) are complete and never change again.
struct GrowLog {
  std::unique_ptr<Record[]> records;
  size_t record_capacity = 0;
  RawList members, frontier;  // every vertex is a member of at most one segment: n entries
  // Growing side, guarded by grow_lock (whoever holds it grows the next segment). Each side's
  // fields have cache lines of their own: the other side polls its flags, and a write to a
  // line another core reads costs a transfer.
  alignas(64) SpinLock grow_lock;
  size_t cursor = 0;  // next position in s.order to try as a seed (line 5)
  size_t members_used = 0, frontier_used = 0;
  double grow_ms = 0;  // block 1's growth time
  alignas(64) std::atomic<size_t> ready{0};  // records complete (release: contents visible)
  std::atomic<bool> done{false};  // no seed left in A: `ready` is final
  std::atomic<bool> growing{false};  // block 1 has started: it grows every segment from now on
  // Publishing side (block 0), guarded by publish_lock.
  alignas(64) SpinLock publish_lock;
  double expand_ms = 0;
  alignas(64) std::atomic<size_t> published{0};
  char pad[64 - sizeof(std::atomic<size_t>)];

  void reset(size_t n, size_t seeds) {
    if (record_capacity < seeds) {
      records.reset(new Record[seeds]);
      record_capacity = seeds;
    }
    members.reserve(n);
    frontier.reserve(n);
    cursor = members_used = frontier_used = 0;
    ready.store(0);
    done.store(false);
    growing.store(false);
    published.store(0);
    expand_ms = grow_ms = 0;
  }
  /// Every record published: the loop of lines 4-12 is over.
  bool finished() const {
    return done.load(std::memory_order_acquire) &&
           published.load(std::memory_order_acquire) == ready.load(std::memory_order_acquire);
  }
};

/// Scans below this many grid points run the plain loop. Growth on the second core runs ~1.5x
/// slower than on the calling one, whose caches hold the points, normals and adjacency from the
/// setup (docs/cupec.md, session 9): that pays only where ExpandSegment's first pass is long
/// enough to hide it, as on the 480 x 640 table_scene_mug (307 k points), not on the 181 x 361
/// office scan (65 k), where the growth is the longer of the two.
constexpr size_t kPipelineMinPoints = 150000;

/// Block 1 grows nothing when it starts this late (milliseconds after the loop began).
constexpr double kLateStartMs = 0.2;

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

/// Lines 5-7 once, with log.grow_lock held: the next seed still in A (s.order from
/// log.cursor) grows a segment, appended to the log. Sets log.done instead when A holds no seed.
void grow_next(State& s, GrowLog& log) {
  const uint8_t* status = s.grow_status.data();
  const int32_t* order = s.order.data();
  const size_t seeds = s.order.size();
  size_t cursor = log.cursor;
  while (cursor < seeds && status[order[cursor]] != State::kGrowFree) ++cursor;
  if (cursor == seeds) {
    log.cursor = cursor;
    log.done.store(true, std::memory_order_release);
    return;
  }
  log.cursor = cursor + 1;
  const GrownSegment g = grow_members(s, order[cursor]);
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

/// Record k = log.published, with log.publish_lock held and k < log.ready: labels segment k's
/// points in s.seg (line 10), appends its plane and size (line 11's id) and runs its
/// ExpandSegment (line 8), as the serial loop does right after growing it.
void publish_next(State& s, GrowLog& log) {
  const size_t k = log.published.load(std::memory_order_relaxed);
  const Record& r = log.records[k];
  const int32_t id = static_cast<int32_t>(s.planes.size());  // line 11: j <- j + 1
  Plane plane;
  plane.n = Eigen::Vector3d(r.plane[0], r.plane[1], r.plane[2]);
  plane.d = r.plane[3];
  s.planes.push_back(plane);
  s.size.push_back(static_cast<int32_t>(r.count));
  int32_t* seg = s.seg.data();
  const int32_t* members = log.members.data() + r.members_at;
  for (uint32_t i = 0; i < r.count; ++i) seg[members[i]] = id;
  if (s.params.expand && static_cast<int32_t>(r.count) >= s.params.expand_min_size) {
    const int32_t* f = log.frontier.data() + r.frontier_at;
    s.list_f.assign(f, f + r.frontier_count);
    const auto t0 = clock_type::now();
    expand_segment(s, id, s.list_f);  // line 8
    log.expand_ms += ms(clock_type::now() - t0).count();
  }
  log.published.store(k + 1, std::memory_order_release);
}

/// Publishes one record when one is waiting and the lock is free; true when it did.
bool try_publish(State& s, GrowLog& log) {
  if (log.published.load(std::memory_order_acquire) >= log.ready.load(std::memory_order_acquire) ||
      !log.publish_lock.try_lock())
    return false;
  const bool any = log.published.load(std::memory_order_relaxed) < log.ready.load(std::memory_order_acquire);
  if (any) publish_next(s, log);
  log.publish_lock.unlock();
  return any;
}

/// Block 1: grows segment after segment until A has no seed left (from the segment the
/// publishing side has not grown itself meanwhile).
void grow_all(State& s, GrowLog& log) {
  log.growing.store(true, std::memory_order_relaxed);
  const auto t0 = clock_type::now();
  unsigned spins = 0;
  while (!log.done.load(std::memory_order_acquire)) {
    if (!log.grow_lock.try_lock()) {  // block 0 grows the segment it waits for
      relax(spins);
      continue;
    }
    if (!log.done.load(std::memory_order_relaxed)) grow_next(s, log);
    log.grow_lock.unlock();
  }
  log.grow_ms = ms(clock_type::now() - t0).count();
}

/// Block 0: publishes records as they come. When none is waiting and block 1 has not started
/// (it may never run alongside, or run after this block), it grows the next segment itself,
/// so it never waits for a block that is not running.
void publish_as_grown(State& s, GrowLog& log) {
  unsigned spins = 0;
  while (!log.finished()) {
    if (try_publish(s, log)) continue;
    if (!log.growing.load(std::memory_order_relaxed) && !log.done.load(std::memory_order_acquire) &&
        log.grow_lock.try_lock()) {
      if (!log.done.load(std::memory_order_relaxed)) grow_next(s, log);
      log.grow_lock.unlock();
    } else {
      relax(spins);
    }
  }
}

}  // namespace

GrowExpandTimes grow_and_expand(State& s, const Exec& exec, void (*finish)(void*), void* finish_ctx,
                                GrowSchedule schedule) {
  const bool only_publisher = schedule == GrowSchedule::kPublisherOnly;
  GrowExpandTimes t;
  const auto t0 = clock_type::now();
  const bool small = schedule == GrowSchedule::kAuto && s.n < kPipelineMinPoints;
  if (!only_publisher && (exec.backend == Backend::Serial || thread_count(exec) < 2 || small)) {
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
    if (finish) finish(finish_ctx);
    return t;
  }
  static thread_local GrowLog log;
  log.reset(s.n, s.order.size());
  struct Ctx {
    State* s;
    GrowLog* log;
    bool late_start_rule;  // kAuto: block 1 stays out when it starts late
    clock_type::time_point t0, finish_start;
    void (*finish)(void*);
    void* finish_ctx;
  } ctx{&s, &log, schedule == GrowSchedule::kAuto, t0, t0, finish, finish_ctx};
  // Block 0 (the calling thread, under TBB) publishes and expands, then runs `finish`: the
  // labels and ExpandSegment's state stay in its caches, as in the plain loop. Block 1 grows
  // on the second thread from when that is free; until then block 0 grows what it needs.
  detail::run_blocks(exec, only_publisher ? 1 : 2, [](void* p, int block) {
    Ctx& c = *static_cast<Ctx*>(p);
    GrowLog& log = *c.log;
    if (block == 1) {
      // A second thread that starts late had no free core: it would likely lose it again in
      // the middle of a segment, which block 0 then waits for. It leaves the growth to block 0.
      // (kTwoThreads, for tests: it joins whenever it starts.)
      if (!c.late_start_rule || ms(clock_type::now() - c.t0).count() <= kLateStartMs)
        grow_all(*c.s, log);
      return;
    }
    publish_as_grown(*c.s, log);
    c.finish_start = clock_type::now();
    if (c.finish) c.finish(c.finish_ctx);
  }, &ctx);
  t.expand_ms = log.expand_ms;
  t.grow_ms = ms(ctx.finish_start - t0).count() - log.expand_ms;
  t.grow_work_ms = log.grow_ms;
  return t;
}

}  // namespace dualmap::cupec
