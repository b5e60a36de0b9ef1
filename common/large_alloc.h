// Large arrays on transparent huge pages.
//
// Why: a fresh array's first touch costs one page fault per 4 KiB page, and on virtual machines a
// fault is expensive — measured here, zero-filling a fresh 32 MB std::vector takes ~80 ms, the same
// array on huge pages ~5 ms. Arrays of LargeAllocationBytes or more are mapped directly and
// advised MADV_HUGEPAGE (honoured where the kernel's transparent huge pages are "madvise" or
// "always"; elsewhere they are ordinary pages, as fast as before). Smaller ones use operator new.
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <new>
#include <type_traits>
#include <vector>

namespace hogel {

inline constexpr size_t kLargeAllocationBytes = size_t(4) << 20;
inline constexpr size_t kHugePageBytes = size_t(2) << 20;

inline void* AllocateLarge(size_t bytes) {
  if (bytes < kLargeAllocationBytes) return ::operator new(bytes);
  const size_t mapped = (bytes + kHugePageBytes - 1) / kHugePageBytes * kHugePageBytes;
  void* p = ::mmap(nullptr, mapped, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) throw std::bad_alloc();
  ::madvise(p, mapped, MADV_HUGEPAGE);  // advice only: without it, ordinary pages
  return p;
}

inline void FreeLarge(void* p, size_t bytes) {
  if (!p) return;
  if (bytes < kLargeAllocationBytes) {
    ::operator delete(p);
    return;
  }
  ::munmap(p, (bytes + kHugePageBytes - 1) / kHugePageBytes * kHugePageBytes);
}

template <typename T>
struct LargeAllocator {
  using value_type = T;
  LargeAllocator() = default;
  template <typename U>
  LargeAllocator(const LargeAllocator<U>&) {}
  T* allocate(size_t n) { return static_cast<T*>(AllocateLarge(n * sizeof(T))); }
  void deallocate(T* p, size_t n) { FreeLarge(p, n * sizeof(T)); }
  template <typename U>
  bool operator==(const LargeAllocator<U>&) const {
    return true;
  }
};

template <typename T>
using LargeVector = std::vector<T, LargeAllocator<T>>;

// An array of `n` trivial values, not initialised (nothing is written before it is filled).
template <typename T>
class LargeArray {
  static_assert(std::is_trivially_default_constructible_v<T> &&
                std::is_trivially_destructible_v<T>);

 public:
  explicit LargeArray(size_t n) : n_(n), p_(static_cast<T*>(AllocateLarge(n * sizeof(T)))) {}
  ~LargeArray() { FreeLarge(p_, n_ * sizeof(T)); }
  LargeArray(const LargeArray&) = delete;
  LargeArray& operator=(const LargeArray&) = delete;
  T& operator[](size_t i) { return p_[i]; }
  const T& operator[](size_t i) const { return p_[i]; }
  T* data() { return p_; }
  size_t size() const { return n_; }

 private:
  size_t n_;
  T* p_;
};

}  // namespace hogel
