// keep_freed_memory_for_reuse (host/batch/malloc_tuning.hpp): after it, a big buffer freed and
// allocated again is served from malloc's heap (no fresh pages), measured by the process's
// minor page faults (getrusage). Before it, glibc maps each such buffer afresh.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cstring>
#include <memory>

#include "host/batch/malloc_tuning.hpp"

namespace dualmap {
namespace {

long minor_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

// Minor faults of `rounds` rounds of: allocate first_bytes + r x 64 KiB, touch every byte,
// free. Each buffer is a little bigger than the one freed before it, as the buffers of
// successive scans of varying size are: glibc's default maps each afresh (its dynamic mmap
// threshold only rises to the size last freed), a heap that keeps freed memory only grows.
long faults_of_growing_buffers(size_t first_bytes, int rounds) {
  const long before = minor_faults();
  for (int r = 0; r < rounds; ++r) {
    const size_t bytes = first_bytes + static_cast<size_t>(r) * (64u << 10);
    std::unique_ptr<char[]> p(new char[bytes]);
    std::memset(p.get(), r, bytes);
    volatile char sink = p[bytes / 2];
    (void)sink;
  }
  return minor_faults() - before;
}

TEST(BatchMalloc, RejectsSizesGlibcCannotHonour) {
  EXPECT_FALSE(batch::keep_freed_memory_for_reuse(0));
  EXPECT_FALSE(batch::keep_freed_memory_for_reuse(-1));
  EXPECT_FALSE(batch::keep_freed_memory_for_reuse((32L << 20) + 1));
}

TEST(BatchMalloc, FreedBigBuffersAreReusedWithoutFreshPages) {
  constexpr int kRounds = 20;
  constexpr long kPage = 4096;
  const long default_faults = faults_of_growing_buffers(1u << 20, kRounds);
  if (!batch::keep_freed_memory_for_reuse())
    GTEST_SKIP() << "not glibc's malloc (or a sanitizer's allocator): nothing to tune";
  // Bigger than anything before, so the default would map every one of them afresh.
  const long tuned_faults = faults_of_growing_buffers(2u << 20, kRounds);
  EXPECT_GT(default_faults, kRounds * (1L << 20) / kPage / 2) << "glibc's default changed?";
  // One heap growth to 2 MiB, then 64 KiB per round: ~830 pages of the ~11,000 touched.
  EXPECT_LT(tuned_faults, kRounds * (2L << 20) / kPage / 4) << "default " << default_faults;
}

}  // namespace
}  // namespace dualmap
