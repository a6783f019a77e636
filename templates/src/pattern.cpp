// Text form of split patterns.
#include "hexdual/templates/pattern.hpp"

#include "hexdual/core/error.hpp"

namespace hexdual::templates {

std::string to_bits(SplitPattern p) {
  std::string s(hex::kEdges, '0');
  for (int e = 0; e < hex::kEdges; ++e)
    if (p.split(e)) s[static_cast<std::size_t>(e)] = '1';
  return s;
}

SplitPattern pattern_from_bits(std::string_view bits) {
  if (bits.size() != static_cast<std::size_t>(hex::kEdges))
    throw Error("pattern '" + std::string(bits) + "' must have 12 characters (one per edge), not " +
                std::to_string(bits.size()));
  EdgeMask m = 0;
  for (int e = 0; e < hex::kEdges; ++e) {
    const char c = bits[static_cast<std::size_t>(e)];
    if (c != '0' && c != '1') throw Error("pattern '" + std::string(bits) + "': character " + std::to_string(e) + " is not 0 or 1");
    if (c == '1') m = static_cast<EdgeMask>(m | (1u << e));
  }
  return SplitPattern(m);
}

}  // namespace hexdual::templates
