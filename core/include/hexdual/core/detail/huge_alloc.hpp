// An allocator for the kernel's big flat arrays that asks for transparent huge pages.
//
// Building a 10^7-hex mesh touches ~1.5 GB of fresh memory; with 4 KiB pages the page
// faults alone cost more than the build itself on a virtual machine (measured: 440 k
// faults, ~50 % of a 200^3 build). Arrays of 2 MiB or more are mapped 2 MiB-aligned and
// advised MADV_HUGEPAGE, which cuts the faults ~500-fold where the kernel allows THP
// ("madvise" or "always"); elsewhere it is plain operator new.
#pragma once

#include <cstddef>
#include <new>
#include <utility>
#include <vector>

namespace hexdual::detail {

void* huge_allocate(std::size_t bytes);
void huge_deallocate(void* p, std::size_t bytes) noexcept;

template <class T>
struct HugeAllocator {
  using value_type = T;
  HugeAllocator() = default;
  template <class U>
  constexpr HugeAllocator(const HugeAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) { return static_cast<T*>(huge_allocate(n * sizeof(T))); }
  void deallocate(T* p, std::size_t n) noexcept { huge_deallocate(p, n * sizeof(T)); }
  template <class U>
  friend bool operator==(const HugeAllocator&, const HugeAllocator<U>&) {
    return true;
  }
};

/// A std::vector whose storage uses huge pages when large.
template <class T>
using BigVector = std::vector<T, HugeAllocator<T>>;

/// HugeAllocator whose value-less construct default-initialises: resize() of a
/// trivial element type leaves the new elements unwritten, for arrays that are
/// about to be overwritten completely (the kernel build fills them in one pass).
template <class T>
struct HugeAllocatorNoInit {
  using value_type = T;
  HugeAllocatorNoInit() = default;
  template <class U>
  constexpr HugeAllocatorNoInit(const HugeAllocatorNoInit<U>&) noexcept {}
  T* allocate(std::size_t n) { return static_cast<T*>(huge_allocate(n * sizeof(T))); }
  void deallocate(T* p, std::size_t n) noexcept { huge_deallocate(p, n * sizeof(T)); }
  template <class U>
  void construct(U* p) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
  template <class U>
  friend bool operator==(const HugeAllocatorNoInit&, const HugeAllocatorNoInit<U>&) {
    return true;
  }
};

/// A BigVector whose resize(n) does not initialise trivial elements.
template <class T>
using BigBuffer = std::vector<T, HugeAllocatorNoInit<T>>;

}  // namespace hexdual::detail
