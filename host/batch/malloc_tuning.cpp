#include "host/batch/malloc_tuning.hpp"

#include <cstdlib>  // defines __GLIBC__ with glibc
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace dualmap::batch {

bool keep_freed_memory_for_reuse(long keep_bytes) {
  if (keep_bytes <= 0 || keep_bytes > (32L << 20)) return false;
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
  // Fixing M_MMAP_THRESHOLD also turns off glibc's dynamic threshold, which otherwise only
  // rises after a first mmap-ed block is freed and still trims heap tops eagerly.
  const bool mmap_ok = mallopt(M_MMAP_THRESHOLD, static_cast<int>(keep_bytes)) == 1;
  const bool trim_ok = mallopt(M_TRIM_THRESHOLD, static_cast<int>(2 * keep_bytes)) == 1;
  return mmap_ok && trim_ok;
#else
  return false;  // not glibc's malloc (or ASan's allocator, which ignores mallopt)
#endif
}

}  // namespace dualmap::batch
