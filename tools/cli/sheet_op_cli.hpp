// Pieces shared by the sheet-operation commands (pillow, dice, extract-sheet).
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

/// Parses the value of --sheet.
inline SheetId parse_sheet_id(const std::string& text) {
  char* end = nullptr;
  const long long n = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || n < 0 || n >= static_cast<long long>(kInvalidIndex))
    throw UsageError("--sheet: '" + text + "' is not a sheet id");
  return SheetId(static_cast<std::uint32_t>(n));
}

}  // namespace hexdual::cli
