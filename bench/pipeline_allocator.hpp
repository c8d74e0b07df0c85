#pragma once
// The allocator setting of the pipeline benchmarks (bench_cupec, bench_przybylski): the one
// `dualmap batch` runs with (host/batch/malloc_tuning.hpp, docs/batch.md), because a benchmark
// loop is the same high-rate use, scan after scan. glibc's defaults give every call's fresh
// result buffers (labels, planes, meshes) fresh pages, and a page fault costs tens of
// microseconds on this project's VM: measured ~300 faults and 5-7 ms per Przybylski call on
// office 181 x 361 (docs/przybylski.md). DUALMAP_BENCH_GLIBC_MALLOC=1 keeps glibc's defaults,
// for the figure without the setting. The choice is printed in the benchmark's context.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <cstring>

#include "host/batch/malloc_tuning.hpp"

namespace dualmap {

inline void use_batch_allocator_setting() {
  const char* env = std::getenv("DUALMAP_BENCH_GLIBC_MALLOC");
  const bool defaults = env != nullptr && *env != '\0' && std::strcmp(env, "0") != 0;
  const bool kept = !defaults && batch::keep_freed_memory_for_reuse();
  benchmark::AddCustomContext(
      "malloc", kept ? "freed blocks up to 32 MiB kept for reuse (dualmap batch's setting)"
                     : "glibc defaults");
}

}  // namespace dualmap

/// BENCHMARK_MAIN with the batch allocator setting applied first.
#define DUALMAP_PIPELINE_BENCHMARK_MAIN()                                   \
  int main(int argc, char** argv) {                                        \
    dualmap::use_batch_allocator_setting();                                \
    benchmark::Initialize(&argc, argv);                                    \
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;      \
    benchmark::RunSpecifiedBenchmarks();                                   \
    benchmark::Shutdown();                                                 \
    return 0;                                                              \
  }
