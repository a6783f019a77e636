// Memory kept for reuse. hexdual's big flat arrays (2 MiB and more: the kernel's, the
// refinement's, the readers') live on 2 MiB pages, and when one is released its block is
// kept for the next array that fits in it (core/src/huge_alloc.cpp). Fresh memory costs
// the kernel a fault and a zeroing per page, on a virtual machine as much as the work
// that fills it (measured: 1.2 of 2.4 CPU seconds of a 200^3 refinement to welded cells);
// a warm block costs nothing. A program that refines or builds large meshes one after
// the other (a benchmark, an adaptive loop) then runs at the speed of its own code.
//
// How much is kept. By default the kept blocks follow the program's own peak: no more is
// kept than the most big arrays it had in use at once, or 2 GiB if that is more, and
// never more than max(2 GiB, a quarter of physical memory). So a loop that refines
// 200^3 grids (3-4 GB of arrays per run) runs warm, and a small program keeps no more
// than before. A fixed limit replaces that rule: set_memory_retention_limit(bytes), or
// the environment variable HEXDUAL_RETAIN_MIB (a whole number of MiB) when it is set at
// the first big allocation. A program done with hexdual gives every kept block back with
// set_memory_retention_limit(0); release_retained_memory() gives them back and keeps the rule.
#pragma once

#include <cstddef>

namespace hexdual {

/// The most bytes of released big arrays that can be kept now: the fixed limit, or under
/// the default rule min(cap, max(floor, peak)) (see BigArrayMemory).
[[nodiscard]] std::size_t memory_retention_limit();

/// Fixes that limit, in place of the default rule. Lowering it returns the excess to the
/// system at once (the oldest blocks first); 0 returns every kept block. Thread-safe.
void set_memory_retention_limit(std::size_t bytes);

inline constexpr std::size_t kDefaultRetentionFloor = std::size_t{2} << 30;  ///< 2 GiB

/// Back to the default rule (kept blocks follow the peak), with the peak restarted at
/// what is in use now: a program that starts a smaller phase of work lets the kept
/// memory follow that phase (kept blocks beyond the new bound go back at once).
/// `floor_bytes`: what may be kept whatever the peak. Thread-safe.
void retain_memory_up_to_peak(std::size_t floor_bytes = kDefaultRetentionFloor);

/// Returns every kept block to the system now, the rule left as it is (blocks released
/// afterwards are kept as before). For a program about to build arrays that the kept
/// blocks do not fit (reuse takes a block at most twice the size): a phase that frees a
/// large structure and then builds one of other sizes would otherwise hold both. Thread-safe.
void release_retained_memory();

/// True under the default rule, false under a fixed limit.
[[nodiscard]] bool memory_retention_follows_peak();

/// Bytes of released big arrays held for reuse now (<= memory_retention_limit()).
[[nodiscard]] std::size_t retained_memory_bytes();

/// hexdual's big arrays (2 MiB and more), in bytes rounded up to whole 2 MiB blocks.
struct BigArrayMemory {
  std::size_t in_use = 0;    ///< held by live arrays now
  std::size_t peak = 0;      ///< the most in use at once since the rule was last set
  std::size_t retained = 0;  ///< released blocks kept for reuse
  std::size_t cap = 0;       ///< the default rule's ceiling on what is kept
  std::size_t floor = 0;     ///< the default rule's floor: kept whatever the peak
};
[[nodiscard]] BigArrayMemory big_array_memory();

}  // namespace hexdual
