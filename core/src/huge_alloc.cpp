#include "hexdual/core/detail/huge_alloc.hpp"

#include <sys/mman.h>

#include <cstdint>

namespace hexdual::detail {

namespace {
constexpr std::size_t kHuge = std::size_t{2} << 20;
std::size_t round_up(std::size_t n) { return (n + kHuge - 1) / kHuge * kHuge; }
}  // namespace

void* huge_allocate(std::size_t bytes) {
  if (bytes < kHuge) return ::operator new(bytes);
  // Map one extra huge page so that the block can start on a 2 MiB boundary.
  const std::size_t len = round_up(bytes) + kHuge;
  void* raw = mmap(nullptr, len, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) throw std::bad_alloc();
  const auto base = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t aligned = (base + kHuge - 1) / kHuge * kHuge;
  if (aligned > base) munmap(raw, aligned - base);
  const std::uintptr_t end = base + len, used_end = aligned + round_up(bytes);
  if (end > used_end) munmap(reinterpret_cast<void*>(used_end), end - used_end);
  void* p = reinterpret_cast<void*>(aligned);
  madvise(p, round_up(bytes), MADV_HUGEPAGE);
  return p;
}

void huge_deallocate(void* p, std::size_t bytes) noexcept {
  if (!p) return;
  if (bytes < kHuge) {
    ::operator delete(p);
    return;
  }
  munmap(p, round_up(bytes));
}

}  // namespace hexdual::detail
