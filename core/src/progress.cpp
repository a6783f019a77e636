// Progress lines on stderr (see progress.hpp).
#include "hexdual/core/progress.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdio>

namespace hexdual {

namespace {
std::atomic<bool> g_quiet{false};
using Clock = std::chrono::steady_clock;
constexpr auto kDelay = std::chrono::milliseconds(500);
constexpr auto kRedraw = std::chrono::milliseconds(250);
}  // namespace

void Progress::set_quiet(bool quiet) { g_quiet = quiet; }
bool Progress::quiet() { return g_quiet; }
bool Progress::enabled() { return !g_quiet && ::isatty(STDERR_FILENO) == 1; }

Progress::Progress(std::string label, std::uint64_t total)
    : label_(std::move(label)), total_(total), step_(total / 512 + 1), start_(Clock::now()), last_draw_(start_),
      active_(enabled()) {
  next_check_ = active_ ? step_ : UINT64_MAX;
  // An unknown length cannot be checked from advance(): show the label now.
  if (active_ && total_ == 0) draw();
}

Progress::~Progress() { done(); }

void Progress::check() {
  next_check_ = done_ + step_;
  const auto now = Clock::now();
  if (now - start_ < kDelay || now - last_draw_ < kRedraw) return;
  last_draw_ = now;
  draw();
}

void Progress::draw() {
  drawn_ = true;
  if (total_ == 0) {
    std::fprintf(stderr, "%s ...", label_.c_str());
  } else {
    const double pct = 100.0 * static_cast<double>(done_ < total_ ? done_ : total_) / static_cast<double>(total_);
    std::fprintf(stderr, "\r%s: %3.0f%%\x1b[K", label_.c_str(), pct);
  }
  std::fflush(stderr);
}

void Progress::done() {
  if (finished_) return;
  finished_ = true;
  if (!drawn_) return;
  if (total_ == 0) {
    const double s = std::chrono::duration<double>(Clock::now() - start_).count();
    std::fprintf(stderr, " done in %.1f s\n", s);
  } else {
    std::fprintf(stderr, "\r\x1b[K");
  }
  std::fflush(stderr);
}

}  // namespace hexdual
