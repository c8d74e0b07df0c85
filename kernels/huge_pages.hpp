#pragma once
// Large buffers backed by transparent huge pages. On this kind of (virtualized) machine a page
// fault costs microseconds, and a fresh 17 MB octree takes ~4000 of them with 4 KiB pages: more
// than building the tree. HugePageAllocator asks Linux for 2 MiB pages (madvise MADV_HUGEPAGE)
// on allocations of 1 MiB and more; elsewhere, or when the kernel declines, it is plain memory.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace dualmap {

inline constexpr size_t kHugePageBytes = size_t{2} << 20;

/// Advises huge pages for the 2 MiB-aligned part of [p, p + bytes); no effect when not Linux.
inline void advise_huge_pages(void* p, size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  const auto begin = (reinterpret_cast<uintptr_t>(p) + kHugePageBytes - 1) & ~(kHugePageBytes - 1);
  const auto end = (reinterpret_cast<uintptr_t>(p) + bytes) & ~(kHugePageBytes - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

/// std::allocator with 2 MiB alignment and huge-page advice for allocations >= 1 MiB.
template <class T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) {}

  T* allocate(size_t n) {
    const size_t bytes = n * sizeof(T);
    if (bytes < (size_t{1} << 20)) return static_cast<T*>(::operator new(bytes));
    const size_t rounded = (bytes + kHugePageBytes - 1) & ~(kHugePageBytes - 1);
    void* p = std::aligned_alloc(kHugePageBytes, rounded);
    if (!p) throw std::bad_alloc();
    advise_huge_pages(p, rounded);
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t n) {
    if (n * sizeof(T) < (size_t{1} << 20)) ::operator delete(p);
    else std::free(p);
  }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const { return true; }
};

template <class T>
using HugeVector = std::vector<T, HugePageAllocator<T>>;

/// Reserves capacity for n elements in a std::vector that is still empty and advises huge pages
/// for it (used for output vectors whose type is fixed by an API).
template <class T>
void reserve_huge(std::vector<T>& v, size_t n) {
  if (!v.empty() || n <= v.capacity()) return;
  v.reserve(n);
  advise_huge_pages(v.data(), n * sizeof(T));
}

}  // namespace dualmap
