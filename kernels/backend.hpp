#pragma once
// Back-end choice for the data-parallel kernels, and the one parallel_for every CPU back-end
// goes through. Rules (DESIGN.md): a work item writes only its own outputs, compaction by
// prefix sum, reductions over fixed chunks combined in order -> identical results everywhere.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <cstddef>
#include <string>

namespace dualmap {

enum class Backend { Serial, Tbb, OpenMP, Vulkan };

/// How to run a kernel: which back-end and how many CPU threads (0 = all cores).
struct Exec {
  Backend backend = Backend::Tbb;
  int threads = 0;
};

/// "serial" | "tbb" | "openmp" | "vulkan" -> Backend; throws dualmap::Error("--backend", ...)
/// for anything else.
Backend parse_backend(const std::string& name);
const char* backend_name(Backend b);

/// Number of threads `exec` runs on (resolves 0 to the core count; Serial is 1).
int thread_count(const Exec& exec);

namespace detail {
void openmp_for(size_t n, int threads, void (*body)(void*, size_t, size_t), void* ctx);
/// The TBB arena of `threads` (>= 1) threads that parallel_for uses on the calling thread:
/// created on this thread's first call with that count and kept until the thread ends (an
/// arena made per call cost more than a short loop: its worker had often not joined before the
/// loop was over). Threads that call parallel_for concurrently keep arenas of their own, as
/// they had with an arena per call.
tbb::task_arena& tbb_arena(int threads);
}  // namespace detail

/// Runs f(begin, end) over [0, n) split into chunks, on exec's CPU back-end.
/// The split never changes what is computed: f must write only the outputs of its own indices.
/// Vulkan is not a CPU back-end: kernels dispatch it themselves before reaching here; called with
/// Vulkan this runs on TBB (used by host code that is CPU-only).
template <class F>
void parallel_for_chunks(const Exec& exec, size_t n, F&& f) {
  if (n == 0) return;
  const int threads = thread_count(exec);
  if (exec.backend == Backend::Serial || threads == 1) {
    f(size_t{0}, n);
  } else if (exec.backend == Backend::OpenMP) {
    auto trampoline = [](void* ctx, size_t b, size_t e) { (*static_cast<F*>(ctx))(b, e); };
    detail::openmp_for(n, threads, trampoline, &f);
  } else {
    detail::tbb_arena(threads).execute([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1024),
                        [&](const tbb::blocked_range<size_t>& r) { f(r.begin(), r.end()); });
    });
  }
}

/// Runs f(i) for every i in [0, n) on exec's CPU back-end.
template <class F>
void parallel_for(const Exec& exec, size_t n, F&& f) {
  parallel_for_chunks(exec, n, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) f(i);
  });
}

}  // namespace dualmap
