// The retention of released big arrays (core/memory.hpp): what is kept, what is reused,
// that lowering the limit gives the blocks back, and the default rule: no more is kept
// than the peak of big arrays in use or a floor, and no more than a cap.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "hexdual/core/detail/huge_alloc.hpp"
#include "hexdual/core/memory.hpp"

using namespace hexdual;

namespace {
constexpr std::size_t kMiB = std::size_t{1} << 20;

/// Restores the rule a test changed (each CTest entry is its own process, but a run of
/// the whole binary is not).
struct LimitGuard {
  bool follows = memory_retention_follows_peak();
  std::size_t saved = memory_retention_limit();
  std::size_t floor = big_array_memory().floor;
  ~LimitGuard() {
    if (follows)
      retain_memory_up_to_peak(floor);
    else
      set_memory_retention_limit(saved);
  }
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

TEST_CASE("memory: release_retained_memory returns every kept block and keeps the rule", "[core][memory]") {
  LimitGuard guard;
  for (const bool fixed : {true, false}) {
    set_memory_retention_limit(0);  // start empty
    if (fixed) {
      set_memory_retention_limit(64 * kMiB);
    } else {
      retain_memory_up_to_peak(64 * kMiB);
    }
    { detail::BigVector<std::uint64_t> a(kMiB), b(2 * kMiB); }  // 8 + 16 MiB released
    REQUIRE(retained_memory_bytes() == 24 * kMiB);
    const std::size_t limit = memory_retention_limit();
    release_retained_memory();
    CHECK(retained_memory_bytes() == 0);
    CHECK(big_array_memory().retained == 0);
    // The rule is unchanged: the same limit, and the next release is kept again.
    CHECK(memory_retention_follows_peak() == !fixed);
    CHECK(memory_retention_limit() == limit);
    { detail::BigVector<std::uint64_t> c(kMiB); }
    CHECK(retained_memory_bytes() == 8 * kMiB);
    release_retained_memory();
    release_retained_memory();  // nothing kept: nothing to do
    CHECK(retained_memory_bytes() == 0);
  }
}

TEST_CASE("memory: by default no more is kept than the peak in use, or the floor if that is more", "[core][memory]") {
  LimitGuard guard;
  set_memory_retention_limit(0);  // start empty
  retain_memory_up_to_peak(0);    // the default rule without a floor: the peak alone bounds it
  REQUIRE(memory_retention_follows_peak());
  const BigArrayMemory start = big_array_memory();
  REQUIRE(start.in_use == 0);  // no big array outlives a test case of test_core
  REQUIRE(start.retained == 0);
  REQUIRE(start.peak == 0);
  CHECK(start.cap >= (std::size_t{2} << 30));  // max(2 GiB, a quarter of physical memory)
  CHECK(memory_retention_limit() == 0);        // nothing was in use since the restart

  // Three 8 MiB arrays at once: the peak is 24 MiB, and all three are kept.
  { detail::BigVector<std::uint64_t> a(kMiB), b(kMiB), c(kMiB); }
  CHECK(big_array_memory().peak == 24 * kMiB);
  CHECK(big_array_memory().in_use == 0);
  CHECK(retained_memory_bytes() == 24 * kMiB);
  CHECK(memory_retention_limit() == 24 * kMiB);

  {
    // 16 MiB fits in no kept block (8 MiB each): it is fresh, and the kept blocks stay
    // (the bound is on what is kept; a program's next phase may want them again).
    detail::BigVector<std::uint64_t> e(2 * kMiB);
    CHECK(retained_memory_bytes() == 24 * kMiB);
    CHECK(big_array_memory().peak == 24 * kMiB);  // 16 in use: below the peak
  }
  // Released: 24 + 16 > 24, so the two oldest 8 MiB blocks go back; c and e are kept.
  CHECK(retained_memory_bytes() == 24 * kMiB);
  {
    detail::BigVector<std::uint64_t> c2(kMiB), e2(2 * kMiB);  // both warm
    CHECK(retained_memory_bytes() == 0);
    detail::BigVector<std::uint64_t> f(2 * kMiB);  // fresh: in use 40 MiB, the new peak
    CHECK(big_array_memory().peak == 40 * kMiB);
  }
  CHECK(retained_memory_bytes() == 40 * kMiB);

  // Restarting the peak at what is in use (nothing) returns what is beyond the floor.
  retain_memory_up_to_peak(16 * kMiB);
  CHECK(big_array_memory().peak == 0);
  CHECK(memory_retention_limit() == 16 * kMiB);
  // Released last was c2's block (8 MiB): it stays, the two older 16 MiB blocks go first.
  CHECK(retained_memory_bytes() == 8 * kMiB);
  // Up to the floor what is released is kept, whatever the peak: a 16 MiB array (fresh,
  // no kept block holds it) released makes 8 + 16 > 16, and the older block goes back.
  { detail::BigVector<std::uint64_t> g(2 * kMiB); }
  CHECK(big_array_memory().peak == 16 * kMiB);
  CHECK(retained_memory_bytes() == 16 * kMiB);

  // A fixed limit replaces the rule.
  set_memory_retention_limit(8 * kMiB);
  CHECK_FALSE(memory_retention_follows_peak());
  CHECK(retained_memory_bytes() == 0);  // the 16 MiB block is larger than 8 MiB
  { detail::BigVector<std::uint64_t> h(kMiB); }
  CHECK(retained_memory_bytes() == 8 * kMiB);
}

TEST_CASE("memory: HEXDUAL_RETAIN_MIB fixes the limit, unset or malformed it leaves the default rule", "[core][memory][retain_env]") {
  // The variable is read once per process. CTest runs this case as it is and twice more
  // with HEXDUAL_RETAIN_MIB=24 and =12x (tests/CMakeLists.txt). Every case that changes
  // the rule restores it (LimitGuard), so a run of the whole binary checks it too.
  const char* env = std::getenv("HEXDUAL_RETAIN_MIB");
  if (env && std::strcmp(env, "24") == 0) {
    CHECK_FALSE(memory_retention_follows_peak());
    CHECK(memory_retention_limit() == 24 * kMiB);
  } else {
    CHECK(memory_retention_follows_peak());  // unset, or not a whole number of MiB
    CHECK(memory_retention_limit() <= big_array_memory().cap);
  }
}
