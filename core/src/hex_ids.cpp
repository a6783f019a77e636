// Hex ids as text (hex_ids.hpp).
#include "hexdual/core/hex_ids.hpp"

#include <charconv>
#include <fstream>

#include "hexdual/core/error.hpp"

namespace hexdual {

bool parse_hex_id(std::string_view s, std::uint64_t& v) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

HexIdList parse_hex_id_list(std::string_view text, const std::string& what, const std::string& hint) {
  HexIdList out;
  std::size_t start = 0;
  while (true) {
    const auto comma = text.find(',', start);
    const std::string_view item = text.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    std::uint64_t v = 0;
    if (!parse_hex_id(item, v)) throw Error(what + ": " + quote(item) + " is not a hex id (" + hint + ")");
    out.ids.push_back(v);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

HexIdList read_hex_id_file(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw Error(what + " @" + escape_text(path, 200) + ": cannot open " + quote(path, 200));
  HexIdList out;
  out.file = path;
  std::string line;
  for (std::uint32_t n = 1; std::getline(in, line); ++n) {
    std::string_view s(line);
    if (const auto hash = s.find('#'); hash != std::string_view::npos) s = s.substr(0, hash);
    if (s.find_first_not_of(" \t\r") == std::string_view::npos) continue;
    std::uint64_t v = 0;
    if (!parse_hex_id(s, v))
      throw ParseError(path, n, quote(s.substr(0, 40)) + " is not a hex id (one per line)");
    out.ids.push_back(v);
    out.lines.push_back(n);
  }
  if (in.bad()) throw Error(what + " @" + escape_text(path, 200) + ": read error");
  return out;
}

void check_hex_ids(const HexIdList& list, std::uint64_t n_hexes, const std::string& what) {
  for (std::size_t i = 0; i < list.ids.size(); ++i) {
    if (list.ids[i] < n_hexes) continue;
    const std::string where = list.lines.empty() ? what : list.file + ":" + std::to_string(list.lines[i]);
    throw Error(where + ": hex " + std::to_string(list.ids[i]) + " is out of range (the mesh has " + std::to_string(n_hexes) +
                " hexes" + (n_hexes ? ", ids 0 to " + std::to_string(n_hexes - 1) : std::string()) + ")");
  }
}

}  // namespace hexdual
