// cache_line.h: memory that no other object shares a cache line with.
//
// Two threads that write to different variables in one cache line take the line from each
// other at every write (false sharing): on this project's machines the two halves of a split
// pass (simplify/pass.cpp) ran each at about half speed while their counters and the grid's
// pools sat next to each other. Objects written by different threads side by side are aligned
// to kCacheLine (alignas), and small vectors of them use CacheLineAllocator, which gives each
// vector whole lines of its own.
#pragma once

#include <cstddef>
#include <new>

namespace feaprep {

// Two lines: recent Intel cores fetch lines in pairs (the adjacent-line prefetcher), so a
// neighbour one line away can still steal.
constexpr std::size_t kCacheLine = 128;

template <class T>
struct CacheLineAllocator {
  using value_type = T;
  CacheLineAllocator() = default;
  template <class U>
  CacheLineAllocator(const CacheLineAllocator<U>&) {}
  T* allocate(std::size_t n) {
    const std::size_t bytes = (n * sizeof(T) + kCacheLine - 1) / kCacheLine * kCacheLine;
    return static_cast<T*>(::operator new(bytes, std::align_val_t(kCacheLine)));
  }
  void deallocate(T* p, std::size_t) { ::operator delete(p, std::align_val_t(kCacheLine)); }
  template <class U>
  bool operator==(const CacheLineAllocator<U>&) const { return true; }
};

}  // namespace feaprep
