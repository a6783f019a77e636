// Progress of a long operation on stderr, for the command line.
//
//   Progress p("reading g.vtu", total);   // total units of work (bytes, hexes, ...)
//   for (...) p.advance(n);               // cheap: a counter, a clock read now and then
//   // the line is cleared when p goes out of scope (or at p.done())
//
// It reports only when stderr is a terminal and quiet mode is off (set_quiet, which
// the CLI's global --quiet sets), and only once the operation has run for half a
// second, so short operations print nothing. It then redraws one line,
// "reading g.vtu: 42%", at most four times a second. With total == 0 the length is
// unknown: the label alone is shown ("computing the dual of g.vtu ..."), and "done in
// 1.2 s" when it ends. Not thread-safe: one Progress per thread; nested ones are fine
// (the inner one draws, the outer resumes).
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace hexdual {

class Progress {
 public:
  Progress(std::string label, std::uint64_t total);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// n more units done.
  void advance(std::uint64_t n) {
    done_ += n;
    if (done_ >= next_check_) check();
  }
  /// Finished: clears the line (or, for an unknown total, prints the time taken).
  void done();

  /// Quiet mode: nothing is ever drawn (the CLI's --quiet).
  static void set_quiet(bool quiet);
  [[nodiscard]] static bool quiet();
  /// Whether progress would be drawn at all (stderr is a terminal, not quiet).
  [[nodiscard]] static bool enabled();

 private:
  void check();
  void draw();

  std::string label_;
  std::uint64_t total_, done_ = 0, next_check_ = 0, step_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  bool active_, drawn_ = false, finished_ = false;
};

}  // namespace hexdual
