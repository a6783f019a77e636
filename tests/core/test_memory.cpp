// The retention of released big arrays (core/memory.hpp): what is kept, what is reused,
// and that lowering the limit gives the blocks back.
#include <catch2/catch.hpp>

#include <cstdint>

#include "hexdual/core/detail/huge_alloc.hpp"
#include "hexdual/core/memory.hpp"

using namespace hexdual;

namespace {
constexpr std::size_t kMiB = std::size_t{1} << 20;

/// Restores the limit a test changed (each CTest entry is its own process, but a run of
/// the whole binary is not).
struct LimitGuard {
  std::size_t saved = memory_retention_limit();
  ~LimitGuard() { set_memory_retention_limit(saved); }
};
}  // namespace

TEST_CASE("memory: a released big array is kept up to the limit and reused by the next that fits", "[core][memory]") {
  LimitGuard guard;
  set_memory_retention_limit(0);  // start empty
  REQUIRE(retained_memory_bytes() == 0);
  set_memory_retention_limit(64 * kMiB);
  REQUIRE(memory_retention_limit() == 64 * kMiB);

  const void* first = nullptr;
  {
    detail::BigVector<std::uint64_t> a(kMiB);  // 8 MiB: four 2 MiB pages
    a[12345] = 7;
    first = a.data();
  }
  // Kept whole: 8 MiB is a multiple of the 2 MiB block size.
  CHECK(retained_memory_bytes() == 8 * kMiB);
  {
    detail::BigVector<std::uint64_t> b(kMiB);
    CHECK(static_cast<const void*>(b.data()) == first);  // the warm block, not a fresh mapping
    CHECK(retained_memory_bytes() == 0);
    CHECK(b[12345] == 0);  // value-initialised as any vector
  }
  CHECK(retained_memory_bytes() == 8 * kMiB);

  // Small arrays never enter the cache (operator new).
  { detail::BigVector<char> small(4096); }
  CHECK(retained_memory_bytes() == 8 * kMiB);
}

TEST_CASE("memory: lowering the limit returns the kept blocks, and nothing beyond it is kept", "[core][memory]") {
  LimitGuard guard;
  set_memory_retention_limit(64 * kMiB);
  { detail::BigVector<std::uint64_t> a(kMiB), b(kMiB), c(kMiB); }
  REQUIRE(retained_memory_bytes() >= 24 * kMiB);
  // Down to 10 MiB: the oldest blocks go first, until what is left fits.
  set_memory_retention_limit(10 * kMiB);
  CHECK(retained_memory_bytes() <= 10 * kMiB);
  CHECK(retained_memory_bytes() == 8 * kMiB);
  set_memory_retention_limit(0);
  CHECK(retained_memory_bytes() == 0);
  // With limit 0 a released block goes straight back to the system.
  { detail::BigVector<std::uint64_t> d(kMiB); }
  CHECK(retained_memory_bytes() == 0);
  // A block larger than the limit is not kept either, and does not push out the others.
  set_memory_retention_limit(16 * kMiB);
  { detail::BigVector<std::uint64_t> e(kMiB); }
  CHECK(retained_memory_bytes() == 8 * kMiB);
  { detail::BigVector<std::uint64_t> f(4 * kMiB); }  // 32 MiB > 16 MiB
  CHECK(retained_memory_bytes() == 8 * kMiB);
}
