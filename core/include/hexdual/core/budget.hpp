// The memory budget: how much one request (a file read, a grid, a refinement, a template
// check) may need before hexdual allocates it. Every reader and generator estimates what
// the request needs from what it declares (counts, levels, components: the result's arrays
// and the kernel built on them) and refuses past the limit with that figure, before the
// first big allocation:
//   "FILE:LINE: the file declares 5000000000 points and 0 cells, which need about 112 GiB;
//    the limit is 18.0 GiB (--max-memory / HEXDUAL_MAX_MEMORY)"
// so a hostile 63-byte header or a mistyped --levels is an error message, not a
// std::bad_alloc at 15 GB or the OOM killer. The estimates are of the result and its
// largest transient (within a factor of about 2, never below it), not a bound on the
// process: they decide whether to start, they do not meter allocations.
//
// The limit: set_memory_limit(bytes), else the environment variable HEXDUAL_MAX_MEMORY
// (read once, at the first call: a size such as 6G, 500M, 1.5G or bytes; K, M, G, T are
// powers of 1024), else 3/4 of physical memory. The CLI's global --max-memory SIZE sets it,
// Python's hexdual.set_memory_limit too. A stream with no size (a pipe, /dev/zero) is read
// up to the limit and refused past it.
//
// Thread-safe: the limit is one atomic value.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "hexdual/core/error.hpp"

namespace hexdual {

/// A request refused by the memory budget. what() is the complete message (with the file
/// and line when a reader refused it; ParseError is then thrown instead, with the same text).
class MemoryLimitError : public Error {
 public:
  MemoryLimitError(const std::string& message, std::uint64_t needed, std::uint64_t limit)
      : Error(message), needed_(needed), limit_(limit) {}
  [[nodiscard]] std::uint64_t needed() const { return needed_; }
  [[nodiscard]] std::uint64_t limit() const { return limit_; }

 private:
  std::uint64_t needed_, limit_;
};

/// The limit in force, in bytes (> 0).
[[nodiscard]] std::uint64_t memory_limit();
/// Sets the limit; 0 returns to the default (HEXDUAL_MAX_MEMORY, else 3/4 of physical memory).
void set_memory_limit(std::uint64_t bytes);
/// 3/4 of physical memory (at least 1 GiB when the system does not say).
[[nodiscard]] std::uint64_t default_memory_limit();

/// Parses a size: digits with an optional fraction and an optional suffix K, M, G or T
/// (powers of 1024; a trailing B or iB is allowed: 6G, 6GB, 6GiB, 1.5G, 512M, 1048576).
/// nullopt for anything else, 0, or a size beyond 2^63.
[[nodiscard]] std::optional<std::uint64_t> parse_memory_size(std::string_view text);
/// "12.3 GiB", "512 MiB", "900 KiB", "17 bytes".
[[nodiscard]] std::string format_bytes(std::uint64_t bytes);

/// "<what>, which need about X; the limit is Y (--max-memory / HEXDUAL_MAX_MEMORY)".
[[nodiscard]] std::string memory_limit_message(std::string_view what, std::uint64_t bytes);
/// Throws MemoryLimitError with memory_limit_message(what, bytes) when bytes > memory_limit().
void check_memory(std::uint64_t bytes, std::string_view what);
/// True when bytes <= memory_limit().
[[nodiscard]] bool fits_memory_limit(std::uint64_t bytes);

/// a * b and a + b saturating at UINT64_MAX: estimates of absurd requests must stay
/// absurd, not wrap to small numbers.
[[nodiscard]] constexpr std::uint64_t sat_mul(std::uint64_t a, std::uint64_t b) {
  return b != 0 && a > UINT64_MAX / b ? UINT64_MAX : a * b;
}
[[nodiscard]] constexpr std::uint64_t sat_add(std::uint64_t a, std::uint64_t b) { return a > UINT64_MAX - b ? UINT64_MAX : a + b; }

/// Bytes per element of what the kernel (HexMesh) holds, for the estimates: its measured
/// 169 B per hex with points (README, Performance) rounded up, and the transient of its
/// build (the face matching's keys, freed before it returns) on top.
inline constexpr std::uint64_t kKernelBytesPerHex = 320;
inline constexpr std::uint64_t kBytesPerPoint = 24;
inline constexpr std::uint64_t kBytesPerCell = 32;
/// A hex mesh of `points` points and `hexes` hexes built into the kernel, with its
/// attributes' `attribute_values` doubles.
[[nodiscard]] constexpr std::uint64_t mesh_bytes(std::uint64_t points, std::uint64_t hexes, std::uint64_t attribute_values = 0) {
  return sat_add(sat_add(sat_mul(points, kBytesPerPoint), sat_mul(hexes, kKernelBytesPerHex)), sat_mul(attribute_values, 8));
}

}  // namespace hexdual
