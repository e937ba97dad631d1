#pragma once
// Allocation on transparent huge pages for the fusion hot paths. On the machines measured
// here a first touch of a 4 KB page costs ~50 us (virtualised page faults): 32 MB took
// 420 ms in 4 KB pages and 46 ms in 2 MB pages. Buffers of >= 512 KB are therefore
// rounded up to whole 2 MB pages, 2 MB aligned and advised MADV_HUGEPAGE (a hint; where
// THP is off this is an ordinary aligned allocation). Smaller ones use malloc.
#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>

#include <sys/mman.h>

namespace probgrasp::fusion::detail {

inline constexpr size_t kHugePageBytes = size_t(2) << 20;

/// Returns memory for `bytes` (nullptr on failure); release with std::free. `*reserved`
/// receives the bytes actually reserved.
inline void* allocateHugeAware(size_t bytes, size_t* reserved = nullptr) {
  if (bytes >= (kHugePageBytes >> 2)) {
    const size_t rounded = (bytes + kHugePageBytes - 1) / kHugePageBytes * kHugePageBytes;
    void* p = std::aligned_alloc(kHugePageBytes, rounded);
#ifdef MADV_HUGEPAGE
    if (p) madvise(p, rounded, MADV_HUGEPAGE);
#endif
    if (reserved) *reserved = rounded;
    return p;
  }
  if (reserved) *reserved = bytes;
  return std::malloc(bytes == 0 ? 1 : bytes);
}

/// std::vector allocator on top of allocateHugeAware.
template <typename T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <typename U>
  HugePageAllocator(const HugePageAllocator<U>&) {}
  T* allocate(size_t n) {
    void* p = allocateHugeAware(n * sizeof(T));
    if (!p) throw std::bad_alloc();
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t) { std::free(p); }
  template <typename U>
  bool operator==(const HugePageAllocator<U>&) const {
    return true;
  }
  template <typename U>
  bool operator!=(const HugePageAllocator<U>&) const {
    return false;
  }
};

template <typename T>
using HugeVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace probgrasp::fusion::detail
