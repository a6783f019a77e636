// Pieces shared by the sheet-operation commands (pillow, dice, extract-sheet, collapse-chord).
#pragma once

#include <cstdint>
#include <cstdlib>
#include <string>

#include "cli.hpp"
#include "hexdual/core/handles.hpp"
#include "hexdual/dual/sheet_ops.hpp"

namespace hexdual::cli {

/// Runs a sheet operation. A refusal becomes an Error without the library's "op: "
/// prefix, since main() already names the command.
template <class F>
SheetOpResult run_sheet_op(F&& op) {
  try {
    return op();
  } catch (const SheetOpError& e) {
    const std::string m = e.what();
    const auto colon = m.find(": ");
    throw Error(colon == std::string::npos ? m : m.substr(colon + 2));
  }
}

/// Parses a non-negative id given as --`option` (`what` names it in the error).
inline std::uint32_t parse_id(const std::string& text, const std::string& option, const std::string& what) {
  char* end = nullptr;
  const long long n = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || n < 0 || n >= static_cast<long long>(kInvalidIndex))
    throw UsageError("--" + option + ": '" + text + "' is not a " + what + " id");
  return static_cast<std::uint32_t>(n);
}

/// Parses the value of --sheet.
inline SheetId parse_sheet_id(const std::string& text) { return SheetId(parse_id(text, "sheet", "sheet")); }

/// Parses the value of --chord.
inline ChordId parse_chord_id(const std::string& text) { return ChordId(parse_id(text, "chord", "chord")); }

}  // namespace hexdual::cli
