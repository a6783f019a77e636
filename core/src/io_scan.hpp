// Integer scanning for the text readers (io_common.hpp's Reader): std::from_chars with a
// fast path for the integers mesh files are made of (vertex ids, counts, tags).
//
// Contract: scan_int64(b, e, v) returns exactly what std::from_chars(b, e, v) returns for
// a base-10 std::int64_t (the same ptr, the same ec, the same value; v untouched on an
// error), for every input. It is faster where the result is plainly the same: an optional
// '-' and 1 to 18 digits (which cannot overflow) not followed by another digit are summed
// eight bytes at a time (digit_run8: which of 8 bytes are digits, by bit arithmetic;
// digits_value8: their value in three multiplications), the rest byte by byte; anything
// else (no digit, 19 digits and more) is std::from_chars's own.
//
// Doubles need no such path: GCC 12's std::from_chars for double is Eisel-Lemire
// (fast_float), correctly rounded; a Clinger fast path in front of it (exact for at most
// 15-16 digits) was measured 13% faster on %.15g text and slower on the 17-digit
// shortest round-trip text hexdual and most tools write, so it is not here.
// tests/core/test_io_scan.cpp checks scan_int64 against std::from_chars on random and
// adversarial tokens.
#pragma once

#include <bit>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <limits>
#include <system_error>

namespace hexdual::io {

namespace scan_detail {
inline bool is_digit(char c) { return static_cast<unsigned char>(c - '0') < 10; }
inline bool is_space(char c) { return c == ' ' || c == '\n' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }
inline constexpr std::uint64_t kPow10Int[20] = {1ULL,
                                                10ULL,
                                                100ULL,
                                                1000ULL,
                                                10000ULL,
                                                100000ULL,
                                                1000000ULL,
                                                10000000ULL,
                                                100000000ULL,
                                                1000000000ULL,
                                                10000000000ULL,
                                                100000000000ULL,
                                                1000000000000ULL,
                                                10000000000000ULL,
                                                100000000000000ULL,
                                                1000000000000000ULL,
                                                10000000000000000ULL,
                                                100000000000000000ULL,
                                                1000000000000000000ULL,
                                                10000000000000000000ULL};
}  // namespace scan_detail

/// The number of leading digit bytes of the 8 bytes at p (little-endian byte order: the
/// first byte is the lowest), and in `digits` those bytes minus '0' (the rest zero).
inline int digit_run8(const char* p, std::uint64_t& digits) {
  std::uint64_t w;
  std::memcpy(&w, p, 8);
  if constexpr (std::endian::native == std::endian::big) w = __builtin_bswap64(w);
  // A byte is a digit iff its high nibble is 3 and adding 6 does not carry out of the
  // low nibble; a byte that is not has a bit set in `bad` (bytes above it may too).
  const std::uint64_t bad = ((w & 0xF0F0F0F0F0F0F0F0ULL) ^ 0x3030303030303030ULL) |
                            (((w + 0x0606060606060606ULL) & 0xF0F0F0F0F0F0F0F0ULL) ^ 0x3030303030303030ULL);
  const int n = bad == 0 ? 8 : std::countr_zero(bad) / 8;
  digits = n == 0 ? 0 : (w - 0x3030303030303030ULL) & (~std::uint64_t{0} >> (64 - 8 * n));
  return n;
}

/// The value of n (1..8) digits as digit_run8 gives them: shifted so that they end at
/// the top byte (the missing leading digits are zeros), then combined pairwise.
inline std::uint64_t digits_value8(std::uint64_t d, int n) {
  d <<= 8 * (8 - n);
  d = d * 10 + (d >> 8);
  d = (((d & 0x000000FF000000FFULL) * (100 + (1000000ULL << 32))) +
       (((d >> 16) & 0x000000FF000000FFULL) * (1 + (10000ULL << 32)))) >> 32;
  return d;
}

/// Consumes the digits at p into m (m = 10 m + digit each), eight at a time where eight
/// bytes are left, and counts them in `count`; stops after the digit that makes count
/// exceed `max` (m then holds no meaning: the caller gives up).
inline const char* digit_run(const char* p, const char* e, std::uint64_t& m, int& count, int max) {
  while (e - p >= 8) {
    std::uint64_t w;
    const int n = digit_run8(p, w);
    if (n == 0) return p;
    count += n;
    if (count > max) return p + n;
    m = m * scan_detail::kPow10Int[n] + digits_value8(w, n);
    p += n;
    if (n < 8) return p;
  }
  for (; p < e && scan_detail::is_digit(*p); ++p) {
    if (++count > max) return p + 1;
    m = 10 * m + static_cast<unsigned char>(*p - '0');
  }
  return p;
}

/// std::from_chars(b, e, v) for std::int64_t, base 10 (see the header comment).
inline std::from_chars_result scan_int64(const char* b, const char* e, std::int64_t& v) {
  const char* p = b;
  const bool neg = p < e && *p == '-';
  p += neg;
  std::uint64_t x = 0;
  int count = 0;
  p = digit_run(p, e, x, count, 18);  // 18 digits cannot overflow
  if (count == 0 || count > 18 || (p < e && scan_detail::is_digit(*p))) return std::from_chars(b, e, v);
  v = neg ? -static_cast<std::int64_t>(x) : static_cast<std::int64_t>(x);
  return {p, std::errc()};
}

}  // namespace hexdual::io
