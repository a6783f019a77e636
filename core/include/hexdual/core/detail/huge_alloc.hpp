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
#include <type_traits>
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

/// The huge-page allocator whose value-initialising construct() (resize(n), vector(n))
/// does nothing, for arrays that are fully overwritten before they are read (the kernel
/// build, the dual's arrays, the union-find's parents). Only for implicit-lifetime element
/// types (trivially copyable and destructible), whose objects the allocation itself
/// creates; constructions with arguments forward as usual. The one such allocator of the
/// tree: every layer's "no fill" arrays are BigBuffer.
template <class T>
struct NoInitAllocator : HugeAllocator<T> {
  using value_type = T;
  template <class U>
  struct rebind {
    using other = NoInitAllocator<U>;
  };
  NoInitAllocator() = default;
  template <class U>
  constexpr NoInitAllocator(const NoInitAllocator<U>&) noexcept {}
  template <class U>
  void construct(U* p) noexcept {
    static_assert(std::is_trivially_copyable_v<U> && std::is_trivially_destructible_v<U>);
    (void)p;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
  template <class U>
  friend bool operator==(const NoInitAllocator&, const NoInitAllocator<U>&) {
    return true;
  }
};

/// A BigVector whose resize(n) does not initialise trivial elements.
template <class T>
using BigBuffer = std::vector<T, NoInitAllocator<T>>;

}  // namespace hexdual::detail
