#pragma once
// Alg. 1 of ARP3D.TR3 (lines 4-12: grow a segment from a random seed, ExpandSegment it, until A
// is empty) with the growth of later segments overlapping the expansion of earlier ones.
//
// Why that is the serial loop's result: the growth of line 7 considers only the points still
// in A, and ExpandSegment (line 8) moves points between segments already made and never
// returns one to A (Alg. 2 grows F into its neighbours F' only). So which points are in A
// after segment j is grown, and hence the next seed (line 5) and the next segment's points,
// plane and frontier, depend on the growths alone, not on the expansions between them
// (grow_members reads s.grow_status, never s.seg). One thread can therefore grow segment after
// segment while another publishes each into s.seg, s.planes and s.size and runs its
// ExpandSegment, in segment order: each expansion sees the state of the serial loop.
#include "host/seg/cupec/state.hpp"
#include "kernels/backend.hpp"

namespace dualmap::cupec {

/// Wall and work milliseconds of grow_and_expand.
struct GrowExpandTimes {
  double grow_ms = 0;    ///< wall time of the loop not spent in ExpandSegment
  double expand_ms = 0;  ///< time spent in ExpandSegment (the publishing thread)
  double grow_work_ms = 0;  ///< the second thread's growth time (0 when it did not grow)
};

/// How grow_and_expand runs on an exec with 2 or more CPU threads. kAuto: as grow_and_expand
/// says; for tests, kTwoThreads: the two blocks whatever the scan's size, the second one
/// growing from whenever it starts (kAuto leaves it out when it starts over 0.2 ms late);
/// kPublisherOnly: no growing thread, the calling one grows each segment when it needs it (its
/// path while block 1 has not started).
enum class GrowSchedule { kAuto, kTwoThreads, kPublisherOnly };

/// Alg. 1 lines 4-12 over the seeds s.order (segment_cupec's seed order): every free seed
/// grows a segment (grow_members), which gets the next id and, when params.expand and it has
/// at least params.expand_min_size points, ExpandSegment. On exec with 2 or more CPU threads,
/// for scans of at least 150 000 grid points (grow_pipeline.cpp says why), the growth runs
/// ahead on a second thread (detail::run_blocks with two blocks) while the calling one labels
/// and expands; serially it is the plain loop. The result is the same bits either way (the
/// comment at the top says why). Then `finish(finish_ctx)` (when not null) runs once, after
/// the loop, on the thread that ran the ExpandSegments (the stages after Alg. 1 find their
/// data in that core's caches); its time is not in the returned times.
GrowExpandTimes grow_and_expand(State& s, const Exec& exec, void (*finish)(void*) = nullptr,
                                void* finish_ctx = nullptr, GrowSchedule schedule = GrowSchedule::kAuto);

}  // namespace dualmap::cupec
