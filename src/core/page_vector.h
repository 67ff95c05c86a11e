// PageVector<T>: a std::vector whose block never shares a memory page with another block (when
// it is at least a page long; shorter ones get cache lines of their own).
//
// Why: a core's hardware prefetchers stream a few lines past the rows it reads, but never across
// a 4 KiB page. With the per-tablet arrays packed end to end on the heap, the DEM thread that
// sweeps the last rows of one array pulled the first rows of the next array, which another thread
// had just written, into its own cache every step, and that thread then missed on its own rows
// (measured 2026-12-16 with per-block timers: the first 16 rows of thread 0 took 2.1x as long at
// 2 threads as at 1 with the arrays packed, 1.04x with each on pages of its own; padding every
// block by a cache line changed nothing). See docs/dem.md, "What crosses cores every step".
#pragma once
#include <cstddef>
#include <new>
#include <vector>

namespace drumsim {

// A memory page, and a cache line with its buddy (the adjacent-line prefetcher fetches lines in
// aligned pairs): data one thread writes and another must not pull over is aligned to these.
inline constexpr std::size_t kPageBytes = 4096, kLinePairBytes = 128;

template <class T>
struct PageAllocator {
  using value_type = T;
  static constexpr std::size_t kPage = kPageBytes, kLine = kLinePairBytes;

  PageAllocator() = default;
  template <class U>
  PageAllocator(const PageAllocator<U>&) noexcept {}

  // Blocks of a page or more: page-aligned, rounded up to whole pages. Smaller: line-aligned,
  // rounded up to whole (128-byte) lines.
  static std::size_t alignment(std::size_t bytes) { return bytes >= kPage ? kPage : kLine; }
  static std::size_t rounded(std::size_t bytes) {
    const std::size_t a = alignment(bytes);
    return (bytes + a - 1) / a * a;
  }

  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / 2 / sizeof(T)) throw std::bad_array_new_length();
    const std::size_t bytes = n * sizeof(T);
    return static_cast<T*>(::operator new(rounded(bytes), std::align_val_t{alignment(bytes)}));
  }
  void deallocate(T* p, std::size_t n) noexcept {
    const std::size_t bytes = n * sizeof(T);
    ::operator delete(p, rounded(bytes), std::align_val_t{alignment(bytes)});
  }

  template <class U>
  bool operator==(const PageAllocator<U>&) const noexcept {
    return true;
  }
  template <class U>
  bool operator!=(const PageAllocator<U>&) const noexcept {
    return false;
  }
};

template <class T>
using PageVector = std::vector<T, PageAllocator<T>>;

}  // namespace drumsim
