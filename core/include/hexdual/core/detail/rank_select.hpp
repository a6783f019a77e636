// A bit vector with constant-time rank and near-constant-time select.
//
// The kernel numbers faces and edges by their "primary" slot (a half-face, or a
// hex-local edge) in increasing slot order. The id of the entity at a primary slot is
// then rank(slot), and the slot of an entity id is select(id): about 1.3 bits of
// directory per slot instead of a 32-bit map in each direction.
#pragma once

#include <bit>
#include <cstdint>
#include <vector>

#include "hexdual/core/detail/huge_alloc.hpp"

namespace hexdual::detail {

/// The number of set bits of x. std::popcount is one instruction where the target has
/// POPCNT, but Debian builds for baseline x86-64, where it is a call into libgcc: the
/// branch-free SWAR count inline is cheaper than the call on the kernel's hot lookups.
[[nodiscard]] inline std::uint32_t popcount64(std::uint64_t x) {
#if defined(__POPCNT__) || !(defined(__x86_64__) || defined(__i386__))
  return static_cast<std::uint32_t>(std::popcount(x));
#else
  x = x - ((x >> 1) & 0x5555555555555555ull);
  x = (x & 0x3333333333333333ull) + ((x >> 2) & 0x3333333333333333ull);
  x = (x + (x >> 4)) & 0x0f0f0f0f0f0f0f0full;
  return static_cast<std::uint32_t>((x * 0x0101010101010101ull) >> 56);
#endif
}

class RankSelectBits {
 public:
  void assign(std::size_t n_bits) {
    bits_.assign((n_bits + 63) / 64, 0);
    n_bits_ = n_bits;
    rank_.clear();
    samples_.clear();
  }
  void set(std::size_t i) { bits_[i >> 6] |= std::uint64_t{1} << (i & 63); }
  /// Sets the bits of v (below 2^32) at positions i, i+1, ...: bit k of v to bit i+k.
  void set_bits(std::size_t i, std::uint32_t v) {
    const unsigned s = i & 63;
    bits_[i >> 6] |= std::uint64_t{v} << s;
    // The part of v beyond this word (zero unless s > 32), kept off the last word's end.
    if (s > 32) {
      const std::uint64_t high = std::uint64_t{v} >> (64 - s);
      if (high != 0) bits_[(i >> 6) + 1] |= high;
    }
  }
  [[nodiscard]] bool test(std::size_t i) const { return (bits_[i >> 6] >> (i & 63)) & 1u; }
  [[nodiscard]] std::size_t size() const { return n_bits_; }

  /// Builds the directories; call after the last set().
  void finish() {
    rank_.resize(bits_.size() + 1);
    samples_.clear();
    std::uint32_t count = 0;
    for (std::size_t w = 0; w < bits_.size(); ++w) {
      rank_[w] = count;
      const auto pc = static_cast<std::uint32_t>(std::popcount(bits_[w]));
      // Record the word holding every 64th set bit.
      while (samples_.size() * kSample < count + pc) samples_.push_back(static_cast<std::uint32_t>(w));
      count += pc;
    }
    rank_[bits_.size()] = count;
  }
  /// Number of set bits before position i.
  [[nodiscard]] std::uint32_t rank(std::size_t i) const {
    const std::uint64_t mask = (std::uint64_t{1} << (i & 63)) - 1;
    return rank_[i >> 6] + popcount64(bits_[i >> 6] & mask);
  }
  [[nodiscard]] std::uint32_t count() const { return rank_.empty() ? 0 : rank_.back(); }
  /// Position of the k-th set bit (k from 0).
  [[nodiscard]] std::size_t select(std::uint32_t k) const {
    std::size_t w = samples_[k / kSample];
    while (rank_[w + 1] <= k) ++w;
    std::uint64_t word = bits_[w];
    for (std::uint32_t r = k - rank_[w]; r > 0; --r) word &= word - 1;  // drop the lower set bits
    return w * 64 + static_cast<std::size_t>(std::countr_zero(word));
  }
  [[nodiscard]] std::size_t bytes() const {
    return bits_.capacity() * 8 + rank_.capacity() * 4 + samples_.capacity() * 4;
  }

 private:
  static constexpr std::uint32_t kSample = 64;
  BigVector<std::uint64_t> bits_;
  BigVector<std::uint32_t> rank_;
  std::vector<std::uint32_t> samples_;
  std::size_t n_bits_ = 0;
};

}  // namespace hexdual::detail
