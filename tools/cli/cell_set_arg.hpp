// The CLI's one parser of a set of hexes given on the command line (--cells), shared by
// every command that takes one:
//   ID,ID,...      0-based hex ids, separated by ','
//   @FILE          ids in FILE, one per line; blank lines and '#' comments (to the line's
//                  end) are allowed
//   field:NAME     the hexes whose hex attribute NAME (int32, or float64 with integral
//                  values) is not 0; field:NAME=V those where it equals the integer V
// Postcondition: the ids as given (file order, duplicates kept: callers ignore them), each
// below mesh.n_hexes(). Errors: UsageError (exit 2) for a malformed list; Error (exit 1)
// naming FILE:LINE for a bad line of FILE or an unreadable FILE, naming the attribute when
// it is missing, has more than one component or a non-integral value, and naming the id
// out of range.
#pragma once

#include <string>
#include <vector>

#include "hexdual/core/hex_mesh.hpp"

namespace hexdual::cli {

[[nodiscard]] std::vector<HexId> parse_cell_set(const std::string& text, const HexMesh& mesh,
                                                const std::string& option = "--cells");

}  // namespace hexdual::cli
