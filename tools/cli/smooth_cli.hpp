// Pieces shared by the commands that smooth (smooth, pillow --smooth, collapse-chord
// --smooth and refine --smooth): the --iterations and --threads values, the progress line, the before/after quality
// table and its JSON object.
#pragma once

#include <cstdint>
#include <cstdlib>
#include <string>

#include "cli.hpp"
#include "hexdual/core/progress.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/core/smooth.hpp"

namespace hexdual::cli {

/// Parses the integer value of option `name` in [lo, hi]; a UsageError naming the option
/// and the value otherwise.
inline int parse_int_option(const std::string& text, const char* name, long lo, long hi) {
  char* end = nullptr;
  const long n = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || n < lo || n > hi)
    throw UsageError(std::string("--") + name + ": '" + text + "' is not an integer in [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "]");
  return static_cast<int>(n);
}

/// Parses --iterations: an integer in [0, 100000].
inline int parse_iterations(const std::string& text) { return parse_int_option(text, "iterations", 0, 100000); }

/// Parses --threads: an integer in [1, 256] (SmoothOptions::threads; the result is the same
/// for any value).
inline int parse_threads(const std::string& text) { return parse_int_option(text, "threads", 1, 256); }

/// The smoothing options of a sheet operation's --smooth (pillow, collapse-chord): the
/// defaults, with --iterations N and --threads N, each a UsageError "--NAME needs
/// --smooth" when given without --smooth.
inline SmoothOptions parse_smooth_after_op(const Args& args) {
  SmoothOptions so;
  if (auto n = args.get("iterations")) {
    if (!args.has("smooth")) throw UsageError("--iterations needs --smooth");
    so.iterations = parse_iterations(*n);
  }
  if (auto t = args.get("threads")) {
    if (!args.has("smooth")) throw UsageError("--threads needs --smooth");
    so.threads = parse_threads(*t);
  }
  return so;
}

/// smooth() with a progress line on stderr ("smoothing LABEL: 42%": a terminal only, after
/// half a second, not with hexdual --quiet; core/progress.hpp).
inline SmoothReport smooth_with_progress(HexMesh& mesh, SmoothOptions options, const std::string& label) {
  Progress progress("smoothing " + label, 1000);
  std::uint64_t shown = 0;
  options.progress = [&](double f) {
    const auto at = static_cast<std::uint64_t>(f * 1000);
    if (at > shown) progress.advance(at - shown), shown = at;
  };
  return smooth(mesh, options);
}

/// The before/after table in the thesis's columns (format_quality_table's), one labelled
/// row each, and the inverted counts:
///           # Elements  Ave       Std Dev    Min       Max
///   before  13,624      0.9905    3.10E-02   0.0502    1.0000
///   after   13,624      ...
///   inverted: 0 -> 0
inline std::string format_before_after(const SmoothReport& r) {
  const std::string b = format_quality_table(r.before), a = format_quality_table(r.after);
  const auto nl = b.find('\n');
  std::string out = "        " + b.substr(0, nl + 1);
  out += "before  " + b.substr(nl + 1);
  out += "after   " + a.substr(a.find('\n') + 1);
  out += "inverted: " + std::to_string(r.before.inverted) + " -> " + std::to_string(r.after.inverted);
  if (r.before.degenerate || r.after.degenerate)
    out += ", degenerate: " + std::to_string(r.before.degenerate) + " -> " + std::to_string(r.after.degenerate);
  out += '\n';
  return out;
}

/// {"elements","ave","std","min","max","inverted","degenerate"}
inline void json_quality(RecordWriter& j, const QualityTable& t) {
  j.begin_object().key("elements").value(t.elements).key("ave").value(t.ave).key("std").value(t.std);
  j.key("min").value(t.min).key("max").value(t.max).key("inverted").value(t.inverted);
  j.key("degenerate").value(t.degenerate).end_object();
}

/// The members "before", "after", "iterations", "moved", "frozen", "boundary" of a smoothing
/// report, into the object being written.
inline void json_smooth_members(RecordWriter& j, const SmoothReport& r) {
  j.key("before");
  json_quality(j, r.before);
  j.key("after");
  json_quality(j, r.after);
  j.key("iterations").value(r.iterations).key("moved").value(r.moved).key("frozen").value(r.frozen);
  j.key("boundary").begin_object().key("plane").value(r.boundary.plane).key("line").value(r.boundary.line);
  j.key("surface").value(r.boundary.surface).key("fixed").value(r.boundary.fixed).end_object();
}

}  // namespace hexdual::cli
