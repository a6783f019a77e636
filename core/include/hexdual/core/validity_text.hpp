// The one phrase for counts of invalid hexes, "4 degenerate and 1 inverted hexes": refine's
// refusals and the command line's validity rule (tools/cli/validity_cli.hpp) both say it,
// each followed by its own list of the first hexes.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace hexdual {

/// The non-zero counts in the order degenerate, inverted, undefined, joined by ", " and
/// " and ", then " hex" or " hexes" by their total. Precondition: the total is > 0.
[[nodiscard]] inline std::string invalid_counts_phrase(std::size_t inverted, std::size_t degenerate, std::size_t undefined) {
  std::vector<std::string> parts;
  if (degenerate) parts.push_back(std::to_string(degenerate) + " degenerate");
  if (inverted) parts.push_back(std::to_string(inverted) + " inverted");
  if (undefined) parts.push_back(std::to_string(undefined) + " undefined");
  std::string s;
  for (std::size_t i = 0; i < parts.size(); ++i) s += (i == 0 ? "" : i + 1 == parts.size() ? " and " : ", ") + parts[i];
  return s + (inverted + degenerate + undefined == 1 ? " hex" : " hexes");
}

}  // namespace hexdual
