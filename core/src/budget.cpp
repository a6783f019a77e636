// The memory budget (budget.hpp).
#include "hexdual/core/budget.hpp"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace hexdual {

namespace {

std::atomic<std::uint64_t> g_limit{0};  // 0: not yet decided

std::uint64_t physical_memory() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0 ? static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page) : 0;
}

std::uint64_t limit_from_environment() {
  if (const char* env = std::getenv("HEXDUAL_MAX_MEMORY"); env && *env)
    if (const auto v = parse_memory_size(env)) return *v;
  return default_memory_limit();
}

}  // namespace

std::uint64_t default_memory_limit() {
  const std::uint64_t phys = physical_memory();
  return phys >= (std::uint64_t{4} << 30) / 3 ? phys / 4 * 3 : std::uint64_t{1} << 30;
}

std::uint64_t memory_limit() {
  std::uint64_t v = g_limit.load(std::memory_order_relaxed);
  if (v == 0) {
    const std::uint64_t d = limit_from_environment();
    std::uint64_t expected = 0;
    v = g_limit.compare_exchange_strong(expected, d) ? d : expected;
  }
  return v;
}

void set_memory_limit(std::uint64_t bytes) { g_limit.store(bytes ? bytes : limit_from_environment()); }

std::optional<std::uint64_t> parse_memory_size(std::string_view t) {
  std::size_t i = 0;
  double whole = 0;
  bool digits = false;
  while (i < t.size() && t[i] >= '0' && t[i] <= '9') {
    whole = whole * 10 + (t[i++] - '0');
    digits = true;
  }
  if (i < t.size() && t[i] == '.') {
    double scale = 0.1;
    for (++i; i < t.size() && t[i] >= '0' && t[i] <= '9'; ++i, scale /= 10) {
      whole += (t[i] - '0') * scale;
      digits = true;
    }
  }
  if (!digits) return std::nullopt;
  double mult = 1;
  if (i < t.size()) {
    switch (t[i] | 0x20) {
      case 'k': mult = 1024.0; break;
      case 'm': mult = 1024.0 * 1024; break;
      case 'g': mult = 1024.0 * 1024 * 1024; break;
      case 't': mult = 1024.0 * 1024 * 1024 * 1024; break;
      case 'b': mult = 1; break;
      default: return std::nullopt;
    }
    const bool unit_b = (t[i] | 0x20) == 'b';
    ++i;
    if (!unit_b) {
      if (i < t.size() && t[i] == 'i') ++i;
      if (i < t.size() && (t[i] | 0x20) == 'b') ++i;
    }
  }
  if (i != t.size()) return std::nullopt;
  const double bytes = std::floor(whole * mult);
  if (!(bytes >= 1) || bytes > 9.2e18) return std::nullopt;
  return static_cast<std::uint64_t>(bytes);
}

std::string format_bytes(std::uint64_t bytes) {
  static const char* const units[] = {"KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  if (bytes < 1024) return std::to_string(bytes) + (bytes == 1 ? " byte" : " bytes");
  double v = static_cast<double>(bytes) / 1024;
  int u = 0;
  while (v >= 1024 && u < 5) {
    v /= 1024;
    ++u;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, v < 100 ? "%.1f %s" : "%.0f %s", v, units[u]);
  return buf;
}

std::string memory_limit_message(std::string_view what, std::uint64_t bytes) {
  std::string s(what);
  s.append(", which need about ")
      .append(bytes == UINT64_MAX ? std::string("more than 16 EiB") : format_bytes(bytes))
      .append("; the limit is ")
      .append(format_bytes(memory_limit()))
      .append(" (--max-memory / HEXDUAL_MAX_MEMORY)");
  return s;
}

bool fits_memory_limit(std::uint64_t bytes) { return bytes <= memory_limit(); }

void check_memory(std::uint64_t bytes, std::string_view what) {
  if (!fits_memory_limit(bytes)) throw MemoryLimitError(memory_limit_message(what, bytes), bytes, memory_limit());
}

}  // namespace hexdual
