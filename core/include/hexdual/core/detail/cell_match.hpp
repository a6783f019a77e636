// Small searches inside one hex's 8 vertex ids, for the kernel build's hot loops.
//
// `corner_mask` finds where an id sits in a cell (an 8-bit corner mask);
// `cell_ids_valid` checks that a cell's 8 ids are below n and pairwise distinct;
// `equal_mask6` tells which of a hex's 6 half-face slots hold a value. On
// x86-64 they use SSE2 (part of the x86-64 baseline): 2 compares and 2 packs give the
// corner mask, 8 compares after 5 shuffles cover the 28 pairs of a cell.
// Elsewhere the portable versions below are used; they are always compiled, and the
// tests check that both agree.
#pragma once

#include <array>
#include <cstdint>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace hexdual::detail {

/// Bit i set iff cell[i] == x.
[[nodiscard]] inline std::uint32_t corner_mask_portable(const std::array<std::uint32_t, 8>& cell, std::uint32_t x) {
  std::uint32_t r = 0;
  for (unsigned i = 0; i < 8; ++i) r |= static_cast<std::uint32_t>(cell[i] == x) << i;
  return r;
}

/// Bit i set iff p[i] == value, for i < 6 (a hex's 6 half-face slots).
[[nodiscard]] inline unsigned equal_mask6_portable(const std::uint32_t* p, std::uint32_t value) {
  unsigned m = 0;
  for (unsigned i = 0; i < 6; ++i) m |= static_cast<unsigned>(p[i] == value) << i;
  return m;
}

/// True iff every id is < n and the 8 ids are pairwise distinct.
[[nodiscard]] inline bool cell_ids_valid_portable(const std::array<std::uint32_t, 8>& cell, std::uint32_t n) {
  bool bad = false;
  for (int i = 0; i < 8; ++i) {
    bad |= cell[i] >= n;
    for (int j = 0; j < i; ++j) bad |= cell[i] == cell[j];
  }
  return !bad;
}

#if defined(__SSE2__)

/// One id broadcast to the 4 lanes once, for corner_mask in a loop.
struct Id1 {
  __m128i x;
  explicit Id1(std::uint32_t v) : x(_mm_set1_epi32(static_cast<int>(v))) {}
};

[[nodiscard]] inline std::uint32_t corner_mask(const std::array<std::uint32_t, 8>& cell, const Id1& x) {
  const __m128i lo = _mm_loadu_si128(reinterpret_cast<const __m128i*>(cell.data()));
  const __m128i hi = _mm_loadu_si128(reinterpret_cast<const __m128i*>(cell.data() + 4));
  const __m128i p = _mm_packs_epi32(_mm_cmpeq_epi32(lo, x.x), _mm_cmpeq_epi32(hi, x.x));
  return static_cast<std::uint32_t>(_mm_movemask_epi8(_mm_packs_epi16(p, _mm_setzero_si128())));
}

[[nodiscard]] inline unsigned equal_mask6(const std::uint32_t* p, std::uint32_t value) {
  const __m128i v = _mm_set1_epi32(static_cast<int>(value));
  const __m128i lo = _mm_cmpeq_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)), v);
  const __m128i hi = _mm_cmpeq_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p + 4)), v);
  // 16-bit lanes 0..5 are the slots (6, 7 come from the zero upper half of hi).
  return static_cast<unsigned>(_mm_movemask_epi8(_mm_packs_epi16(_mm_packs_epi32(lo, hi), _mm_setzero_si128()))) & 0x3fu;
}

[[nodiscard]] inline bool cell_ids_valid(const std::array<std::uint32_t, 8>& cell, std::uint32_t n) {
  if (n == 0) return false;
  const __m128i lo = _mm_loadu_si128(reinterpret_cast<const __m128i*>(cell.data()));
  const __m128i hi = _mm_loadu_si128(reinterpret_cast<const __m128i*>(cell.data() + 4));
  // Unsigned id >= n as a signed compare of both sides shifted by 2^31.
  const __m128i bias = _mm_set1_epi32(static_cast<int>(0x80000000u));
  const __m128i limit = _mm_set1_epi32(static_cast<int>((n - 1u) ^ 0x80000000u));
  __m128i bad = _mm_or_si128(_mm_cmpgt_epi32(_mm_xor_si128(lo, bias), limit),
                             _mm_cmpgt_epi32(_mm_xor_si128(hi, bias), limit));
  // Pairs (i, i+4), (i, i+4+r) for r = 1..3, then within each half (i, i+1) and (i, i+2).
  bad = _mm_or_si128(bad, _mm_cmpeq_epi32(lo, hi));
  bad = _mm_or_si128(bad, _mm_cmpeq_epi32(lo, _mm_shuffle_epi32(hi, 0x39)));
  bad = _mm_or_si128(bad, _mm_cmpeq_epi32(lo, _mm_shuffle_epi32(hi, 0x4e)));
  bad = _mm_or_si128(bad, _mm_cmpeq_epi32(lo, _mm_shuffle_epi32(hi, 0x93)));
  bad = _mm_or_si128(bad, _mm_cmpeq_epi32(lo, _mm_shuffle_epi32(lo, 0x39)));
  bad = _mm_or_si128(bad, _mm_cmpeq_epi32(lo, _mm_shuffle_epi32(lo, 0x4e)));
  bad = _mm_or_si128(bad, _mm_cmpeq_epi32(hi, _mm_shuffle_epi32(hi, 0x39)));
  bad = _mm_or_si128(bad, _mm_cmpeq_epi32(hi, _mm_shuffle_epi32(hi, 0x4e)));
  return _mm_movemask_epi8(bad) == 0;
}

#else

struct Id1 {
  std::uint32_t x;
  explicit Id1(std::uint32_t v) : x(v) {}
};

[[nodiscard]] inline std::uint32_t corner_mask(const std::array<std::uint32_t, 8>& cell, const Id1& x) {
  return corner_mask_portable(cell, x.x);
}

[[nodiscard]] inline unsigned equal_mask6(const std::uint32_t* p, std::uint32_t value) {
  return equal_mask6_portable(p, value);
}

[[nodiscard]] inline bool cell_ids_valid(const std::array<std::uint32_t, 8>& cell, std::uint32_t n) {
  return cell_ids_valid_portable(cell, n);
}

#endif

}  // namespace hexdual::detail
