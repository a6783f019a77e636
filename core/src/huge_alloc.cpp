// Huge-page backed storage for the kernel's big arrays, with a small cache of
// released blocks.
//
// Fresh memory costs a page fault and a kernel-side zeroing per page; on the virtual
// machines hexdual is measured on, that is ~1 GB/s, as slow as the whole build. Two
// things keep it off the hot path: blocks of >= 2 MiB are 2 MiB-aligned and advised
// MADV_HUGEPAGE (1 fault per 2 MiB instead of 512), and released blocks are kept for the
// next allocations that fit in them, as jemalloc retains extents. A refinement loop that
// builds mesh after mesh, or a benchmark, then reuses warm pages.
//
// How much is kept (core/memory.hpp): by default no more than the most the program has
// had in use at once (its peak), or a floor of 2 GiB if that is more, and never more than
// a cap. The peak sizes the cache by the program's own working set: a 200^3 refinement
// loop cycles through 3-4 GB of arrays (the kernel build's temporaries, the plan's, the
// result's) and would otherwise fault ~2 GB of fresh pages per run; a small program
// keeps what the floor allows, as before. The bound is on what is kept, not on in use +
// kept: a program whose phases use arrays of different sizes (a build's temporaries,
// then the arrays of the next step) needs the blocks of both phases kept to run warm, and
// a bound on the sum thrashed there (measured: a 200^3 kernel build 1.6x slower). When a
// release would exceed the bound, the oldest kept blocks are returned first: blocks of
// sizes a program no longer asks for (an earlier, other-sized mesh) would otherwise fill
// the cache for good, and every block of the sizes now in use would then be fresh.
#include "hexdual/core/detail/huge_alloc.hpp"

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <optional>
#include <vector>

#include "hexdual/core/memory.hpp"

namespace hexdual::detail {

namespace {
constexpr std::size_t kHuge = std::size_t{2} << 20;
constexpr std::size_t kMinCapBytes = std::size_t{2} << 30;        // the cap is at least 2 GiB
std::size_t round_up(std::size_t n) { return (n + kHuge - 1) / kHuge * kHuge; }

/// HEXDUAL_RETAIN_MIB in bytes if it is a whole number of MiB; none (the default rule)
/// when unset or anything else (a typo in an environment variable must not stop a program).
std::optional<std::size_t> fixed_limit_from_env() {
  const char* env = std::getenv("HEXDUAL_RETAIN_MIB");
  if (!env || !*env) return std::nullopt;
  std::size_t mib = 0;
  const char* end = env + std::strlen(env);
  const auto [ptr, ec] = std::from_chars(env, end, mib);
  if (ec != std::errc() || ptr != end || mib > (std::size_t{1} << 30)) return std::nullopt;
  return mib << 20;
}

/// max(2 GiB, a quarter of physical memory): the most the default rule keeps.
std::size_t default_cap() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  const std::size_t phys = pages > 0 && page > 0 ? static_cast<std::size_t>(pages) * static_cast<std::size_t>(page) : 0;
  return std::max(kMinCapBytes, phys / 4);
}

struct Cache {
  std::mutex mutex;
  std::vector<std::pair<void*, std::size_t>> blocks;  // oldest first
  std::size_t bytes = 0;   // kept
  std::size_t in_use = 0;  // handed out, not yet released
  std::size_t peak = 0;    // the most in use since the rule was last set
  std::size_t floor = kDefaultRetentionFloor;  // kept whatever the peak
  std::size_t cap = default_cap();
  std::optional<std::size_t> fixed_limit = fixed_limit_from_env();  // none: the default rule

  /// The most bytes that may be kept now.
  std::size_t limit() const {
    if (fixed_limit) return *fixed_limit;
    return std::min(cap, std::max(floor, peak));
  }

  /// Returns the oldest blocks to the system until `incoming` more bytes fit within
  /// limit(). Called with the mutex held.
  void make_room(std::size_t incoming) {
    const std::size_t bound = limit();
    std::size_t drop = 0;
    std::size_t left = bytes;
    while (drop < blocks.size() && left + incoming > bound) left -= blocks[drop++].second;
    for (std::size_t i = 0; i < drop; ++i) munmap(blocks[i].first, blocks[i].second);
    blocks.erase(blocks.begin(), blocks.begin() + static_cast<std::ptrdiff_t>(drop));
    bytes = left;
  }

  void hand_out(std::size_t len) {
    in_use += len;
    peak = std::max(peak, in_use);
  }
};
// Never destroyed: a static object elsewhere (a mesh held in a function-local static)
// may release its arrays after this cache would have been destroyed at exit, and would
// then write into a dead vector (seen as a double free at exit). The process's exit
// returns the retained blocks to the system anyway.
Cache& cache() {
  static Cache* c = new Cache;
  return *c;
}

void* map_aligned(std::size_t len) {
  // Map one extra huge page so that the block can start on a 2 MiB boundary.
  const std::size_t total = len + kHuge;
  void* raw = mmap(nullptr, total, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) throw std::bad_alloc();
  const auto base = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t aligned = (base + kHuge - 1) / kHuge * kHuge;
  if (aligned > base) munmap(raw, aligned - base);
  const std::uintptr_t end = base + total, used_end = aligned + len;
  if (end > used_end) munmap(reinterpret_cast<void*>(used_end), end - used_end);
  void* p = reinterpret_cast<void*>(aligned);
  madvise(p, len, MADV_HUGEPAGE);
  return p;
}
}  // namespace

void* huge_allocate(std::size_t bytes) {
  if (bytes < kHuge) return ::operator new(bytes);
  const std::size_t len = round_up(bytes);
  {
    Cache& c = cache();
    std::lock_guard lock(c.mutex);
    // The smallest kept block that fits, the most recently released among equals (blocks
    // are kept oldest first); a larger one, up to twice the size, is cut to the size (its
    // tail, 2 MiB-aligned as both sizes are multiples of 2 MiB, goes back to the system).
    // So arrays of other sizes reuse warm pages too: the checker's tables those of the
    // mesh refined before. A block more than twice the size is left for a request of its
    // own size: cutting it would return more warm pages than it reuses.
    std::size_t best = c.blocks.size();
    for (std::size_t i = c.blocks.size(); i-- > 0;) {
      const std::size_t size = c.blocks[i].second;
      if (size >= len && size / 2 <= len && (best == c.blocks.size() || size < c.blocks[best].second)) best = i;
    }
    if (best != c.blocks.size()) {
      auto [p, size] = c.blocks[best];
      c.blocks.erase(c.blocks.begin() + static_cast<std::ptrdiff_t>(best));
      c.bytes -= size;
      if (size > len) munmap(static_cast<char*>(p) + len, size - len);
      c.hand_out(len);
      return p;
    }
  }
  void* p = map_aligned(len);  // a fresh block (counted once it exists: a failed map is no peak)
  Cache& c = cache();
  std::lock_guard lock(c.mutex);
  c.hand_out(len);
  return p;
}

void huge_deallocate(void* p, std::size_t bytes) noexcept {
  if (!p) return;
  if (bytes < kHuge) {
    ::operator delete(p);
    return;
  }
  const std::size_t len = round_up(bytes);
  Cache& c = cache();
  {
    std::lock_guard lock(c.mutex);
    c.in_use -= len;
    if (len <= c.limit()) {
      c.make_room(len);  // the oldest go back to the system
      try {
        c.blocks.emplace_back(p, len);
        c.bytes += len;
        return;
      } catch (...) {
        // no room to remember it: give it back below
      }
    }
  }
  munmap(p, len);
}

}  // namespace hexdual::detail

namespace hexdual {

std::size_t memory_retention_limit() {
  detail::Cache& c = detail::cache();
  std::lock_guard lock(c.mutex);
  return c.limit();
}

void set_memory_retention_limit(std::size_t bytes) {
  detail::Cache& c = detail::cache();
  std::lock_guard lock(c.mutex);
  c.fixed_limit = bytes;
  c.make_room(0);
}

void retain_memory_up_to_peak(std::size_t floor_bytes) {
  detail::Cache& c = detail::cache();
  std::lock_guard lock(c.mutex);
  c.fixed_limit.reset();
  c.floor = floor_bytes;
  c.peak = c.in_use;
  c.make_room(0);  // what is kept beyond the new bound goes back
}

void release_retained_memory() {
  detail::Cache& c = detail::cache();
  std::lock_guard lock(c.mutex);
  for (const auto& [p, len] : c.blocks) munmap(p, len);
  c.blocks.clear();
  c.bytes = 0;
}

bool memory_retention_follows_peak() {
  detail::Cache& c = detail::cache();
  std::lock_guard lock(c.mutex);
  return !c.fixed_limit;
}

std::size_t retained_memory_bytes() {
  detail::Cache& c = detail::cache();
  std::lock_guard lock(c.mutex);
  return c.bytes;
}

BigArrayMemory big_array_memory() {
  detail::Cache& c = detail::cache();
  std::lock_guard lock(c.mutex);
  return {c.in_use, c.peak, c.bytes, c.cap, c.floor};
}

}  // namespace hexdual
