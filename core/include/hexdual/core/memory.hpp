// Memory kept for reuse. hexdual's big flat arrays (2 MiB and more: the kernel's, the
// refinement's, the readers') live on 2 MiB pages, and when one is released its block is
// kept, up to a limit, for the next array that fits in it (core/src/huge_alloc.cpp).
// Fresh memory costs the kernel a fault and a zeroing per page, on a virtual machine as
// much as the work that fills it (measured: 1.5 of 4.4 CPU seconds of a 200^3 refinement
// to welded cells); a warm block costs nothing. A program that refines or builds large
// meshes one after the other (a benchmark, an adaptive loop) runs at the speed of its
// own code when the limit holds its working set; a program done with hexdual gives the
// blocks back by lowering the limit to 0.
//
// The limit starts at 2 GiB (it holds the working set of a 128^3 refinement, a 4 M-hex
// result: at 1.5 GiB that ran 15-25% slower), or at the environment variable
// HEXDUAL_RETAIN_MIB (a whole number of MiB) when that is set at the first big allocation.
#pragma once

#include <cstddef>

namespace hexdual {

/// The most bytes of released big arrays kept for reuse.
[[nodiscard]] std::size_t memory_retention_limit();

/// Sets that limit. Lowering it returns the excess to the system at once (the oldest
/// blocks first); 0 returns every kept block. Thread-safe.
void set_memory_retention_limit(std::size_t bytes);

/// Bytes of released big arrays held for reuse now (<= memory_retention_limit()).
[[nodiscard]] std::size_t retained_memory_bytes();

}  // namespace hexdual
