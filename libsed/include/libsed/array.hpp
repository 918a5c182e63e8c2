#pragma once
// Storage for the hot arrays (grain state, pair lists). Large std::vector buffers come from mmap
// and all start at the same offset within a 4 KiB page, so a loop that streams a dozen of them
// maps every stream onto the same L1 cache sets and the same 4K-alias slots: it thrashes (we
// measured the velocity update 8x slower than with staggered arrays). StaggeredAllocator gives
// each new buffer a different cache-line offset within its page. It changes addresses only, never
// values: results stay bit-identical.
#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>

namespace sed {

namespace detail {
inline std::size_t next_stagger() {
  static std::atomic<std::size_t> counter{0};
  return counter.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace detail

template <class T>
struct StaggeredAllocator {
  using value_type = T;
  StaggeredAllocator() noexcept = default;
  template <class U>
  StaggeredAllocator(const StaggeredAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    constexpr std::size_t page = 4096, line = 64;
    // 63 distinct cache-line offsets in [64, 4032], visited in a scattered order.
    const std::size_t offset = line * (1 + (detail::next_stagger() * 17) % 63);
    const std::size_t bytes = ((n * sizeof(T) + offset + page - 1) / page) * page;
    void* raw = std::aligned_alloc(page, bytes);
    if (!raw) throw std::bad_alloc();
    char* p = static_cast<char*>(raw) + offset;
    reinterpret_cast<void**>(p)[-1] = raw;  // offset >= 64 leaves room for the base pointer
    return reinterpret_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t) noexcept {
    if (p) std::free(reinterpret_cast<void**>(p)[-1]);
  }
  template <class U>
  bool operator==(const StaggeredAllocator<U>&) const noexcept {
    return true;
  }
  template <class U>
  bool operator!=(const StaggeredAllocator<U>&) const noexcept {
    return false;
  }
};

/// A std::vector whose buffer is staggered within its page (see above).
template <class T>
using Array = std::vector<T, StaggeredAllocator<T>>;

}  // namespace sed
