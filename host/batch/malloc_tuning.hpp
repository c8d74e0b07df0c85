#pragma once
// Process-wide glibc malloc settings for high-rate batch processing (docs/batch.md).

namespace dualmap::batch {

/// Makes glibc's malloc keep freed blocks of up to `keep_bytes` in its heaps for reuse instead
/// of mmap-ing every big buffer afresh and unmapping it on free (M_MMAP_THRESHOLD) and giving
/// the top of a heap back to the kernel early (M_TRIM_THRESHOLD = 2 x keep_bytes). Without
/// this every scan's multi-MB buffers (mesh, normals, output encodings) arrive as fresh pages,
/// one page fault each, and the faults and unmaps of concurrent scans contend for the kernel's
/// per-process memory-map lock (docs/batch.md has the measurement). Memory stays bounded: what
/// is kept is what the scans in flight allocate, independent of the number of scans.
/// keep_bytes must lie in (0, 32 MiB] (glibc's ceiling for M_MMAP_THRESHOLD on 64-bit).
/// Returns false when it does not, or when malloc refused a setting (another C library, a
/// sanitizer's allocator: no effect); true otherwise.
bool keep_freed_memory_for_reuse(long keep_bytes = 32L << 20);

}  // namespace dualmap::batch
