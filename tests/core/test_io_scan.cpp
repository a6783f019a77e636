// io_scan.hpp's integer scanner against its definition: std::from_chars for a base-10
// std::int64_t must give the same pointer, the same error and the same value on every
// input, whichever of the scanner's paths (eight bytes at a time, byte by byte, the
// from_chars fallback) a token takes.
#include <catch2/catch.hpp>

#include <charconv>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "../../core/src/io_scan.hpp"

using hexdual::io::scan_int64;

namespace {

/// The number of mismatches between scan_int64 and std::from_chars on [b, e); the first
/// few are described in `why`.
struct Compare {
  std::size_t checked = 0, mismatches = 0;
  std::string why;
  void operator()(const std::string& s) {
    const char* b = s.data();
    const char* e = b + s.size();
    std::int64_t a = 0x5a5a5a5a, r = 0x5a5a5a5a;  // untouched on an error, by both
    const auto x = scan_int64(b, e, a);
    const auto y = std::from_chars(b, e, r);
    ++checked;
    if (x.ptr != y.ptr || x.ec != y.ec || a != r) {
      if (++mismatches <= 5)
        why += "'" + s + "': scan " + std::to_string(a) + " at " + std::to_string(x.ptr - b) + ", from_chars " +
               std::to_string(r) + " at " + std::to_string(y.ptr - b) + "\n";
    }
  }
};

}  // namespace

TEST_CASE("scan_int64 is std::from_chars on random integers of every length and terminator", "[core][io][scan]") {
  Compare cmp;
  std::mt19937_64 rng(2323);
  const std::string terminators[] = {"", " ", "\n", "\r\n", "\t7", "x", ".5", "e3", "-", ":", "/", "0", "123456789"};
  for (int digits = 1; digits <= 21; ++digits) {
    for (int trial = 0; trial < 400; ++trial) {
      std::string num;
      if (trial % 3 == 0) num += '-';
      // Leading zeros in some, so that a long token can still be a small value.
      for (int k = 0; k < digits; ++k)
        num += static_cast<char>('0' + (k == 0 && trial % 5 != 0 ? 1 + rng() % 9 : rng() % 10));
      for (const std::string& t : terminators) cmp(num + t);
    }
  }
  // The extremes of int64 and one past them.
  for (const char* s : {"9223372036854775807", "9223372036854775808", "-9223372036854775808", "-9223372036854775809",
                        "999999999999999999", "1000000000000000000", "-999999999999999999", "99999999999999999999999",
                        "0000000000000000000000000000042", "-0", "0", "00000000"})
    for (const std::string& t : terminators) cmp(std::string(s) + t);
  INFO(cmp.why);
  CHECK(cmp.mismatches == 0);
  CHECK(cmp.checked > 100000);
}

TEST_CASE("scan_int64 is std::from_chars on every 8-byte string of digits and their neighbours", "[core][io][scan]") {
  // Every string of 8 bytes over the digits' edges ('0', '9'), the bytes on either side
  // of them in ASCII ('/', ':'), a minus, a space and a byte whose +6 carries into the
  // next byte (0xfa): all the cases of digit_run8's bit arithmetic, alone (the 8-byte path
  // then the end) and followed by more digits (the 8-byte path twice).
  const char alphabet[] = {'0', '9', '/', ':', '-', ' ', '\xfa'};
  constexpr int kSymbols = sizeof alphabet;
  Compare cmp;
  std::string s(8, '0');
  std::uint64_t code = 0, total = 1;
  for (int k = 0; k < 8; ++k) total *= kSymbols;
  for (code = 0; code < total; ++code) {
    std::uint64_t c = code;
    for (int k = 0; k < 8; ++k, c /= kSymbols) s[static_cast<std::size_t>(k)] = alphabet[c % kSymbols];
    cmp(s);
    if (code % 7 == 0) cmp(s + "12345678 ");
  }
  // The fallback's own cases: nothing to scan.
  for (const char* t : {"", "-", "--1", "+1", " 1", "-x", "x1"}) cmp(t);
  INFO(cmp.why);
  CHECK(cmp.mismatches == 0);
  CHECK(cmp.checked == total + (total + 6) / 7 + 7);
}
