// Hex ids given as text, parsed one way for every caller (the CLI's --cells ID,...|@FILE
// and refine's region cells:ID,...|cells:@FILE):
//   ID,ID,...   0-based hex ids separated by ',' (blanks around an id allowed)
//   FILE        one id per line; blank lines and '#' comments (to the line's end) allowed
// Ids are checked against a mesh's hex count separately (check_hex_ids), so that a list
// read before the mesh is known still names the line of an id out of range.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace hexdual {

/// Ids as given (order and duplicates kept) and, for ids read from a file, the line of
/// each (1-based; empty for an inline list).
struct HexIdList {
  std::vector<std::uint64_t> ids;
  std::vector<std::uint32_t> lines;
  std::string file;  ///< the file read, empty for an inline list
};

/// A whole token (blanks and a trailing '\r' trimmed) as a non-negative integer, or false.
[[nodiscard]] bool parse_hex_id(std::string_view token, std::uint64_t& id);

/// "ID,ID,...": Error("WHAT: 'TOKEN' is not a hex id (HINT)") for an empty or
/// non-numeric item (`hint` lists the accepted forms).
[[nodiscard]] HexIdList parse_hex_id_list(std::string_view text, const std::string& what, const std::string& hint);

/// One id per line of `path`: Error("WHAT @PATH: cannot open 'PATH'") when unreadable,
/// Error("PATH:LINE: 'TOKEN' is not a hex id (one per line)") for a bad line.
[[nodiscard]] HexIdList read_hex_id_file(const std::string& path, const std::string& what);

/// Error for the first id >= n_hexes: "PATH:LINE: hex N is out of range (the mesh has H
/// hexes, ids 0 to H-1)" for a file's id, "WHAT: hex N ..." for an inline one.
void check_hex_ids(const HexIdList& list, std::uint64_t n_hexes, const std::string& what);

}  // namespace hexdual
