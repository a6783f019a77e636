// --cells ID,... | @FILE | field:NAME[=V] (cell_set_arg.hpp).
#include "cell_set_arg.hpp"

#include <charconv>
#include <cmath>
#include <fstream>

#include "cli.hpp"

namespace hexdual::cli {

namespace {

/// A whole token as a non-negative id, or false.
bool parse_id(std::string_view s, long long& v) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && v >= 0;
}

void check_range(std::vector<HexId>& out, long long v, const HexMesh& mesh, const std::string& where) {
  if (v >= static_cast<long long>(mesh.n_hexes()))
    throw Error(where + ": hex " + std::to_string(v) + " is out of range (the mesh has " + std::to_string(mesh.n_hexes()) +
                " hexes, ids 0 to " + std::to_string(static_cast<long long>(mesh.n_hexes()) - 1) + ")");
  out.push_back(HexId(static_cast<std::uint32_t>(v)));
}

std::vector<HexId> from_file(const std::string& path, const HexMesh& mesh, const std::string& option) {
  std::ifstream in(path);
  if (!in) throw Error(option + " @" + path + ": cannot open " + quote(path));
  std::vector<HexId> out;
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    const auto hash = line.find('#');
    std::string_view s(line);
    if (hash != std::string::npos) s = s.substr(0, hash);
    if (s.find_first_not_of(" \t\r") == std::string_view::npos) continue;
    long long v;
    const std::string where = path + ":" + std::to_string(n);
    if (!parse_id(s, v)) throw Error(where + ": " + quote(std::string(s.substr(0, 40))) + " is not a hex id (one per line)");
    check_range(out, v, mesh, where);
  }
  if (in.bad()) throw Error(option + " @" + path + ": read error");
  return out;
}

std::vector<HexId> from_field(const std::string& spec, const HexMesh& mesh, const std::string& option) {
  std::string name = spec;
  bool has_value = false;
  long long value = 0;
  if (const auto eq = spec.rfind('='); eq != std::string::npos) {
    name = spec.substr(0, eq);
    if (!parse_id(std::string_view(spec).substr(eq + 1), value) &&
        !(spec.size() > eq + 2 && spec[eq + 1] == '-' && parse_id(std::string_view(spec).substr(eq + 2), value) &&
          (value = -value, true)))
      throw UsageError(option + " field:" + spec + ": the value after '=' must be an integer");
    has_value = true;
  }
  if (name.empty()) throw UsageError(option + " field:NAME needs an attribute name");
  const std::string what = option + " field:" + spec;
  const Attribute* a = mesh.hex_attributes().find(name);
  if (!a) {
    std::string names;
    for (const Attribute& x : mesh.hex_attributes().all()) names += (names.empty() ? "" : ", ") + x.name;
    throw Error(what + ": the mesh has no hex attribute " + quote(name) +
                (names.empty() ? std::string(" (it has none)") : " (it has: " + names + ")"));
  }
  if (a->components != 1)
    throw Error(what + ": the attribute " + quote(name) + " has " + std::to_string(a->components) +
                " components; a cell set needs a 1-component attribute");
  std::vector<HexId> out;
  for (std::size_t h = 0; h < mesh.n_hexes(); ++h) {
    double v;
    if (a->is_int()) {
      v = std::get<AttributeValues<std::int32_t>>(a->values)[h];
    } else {
      v = std::get<AttributeValues<double>>(a->values)[h];
      if (v != std::floor(v))
        throw Error(what + ": hex " + std::to_string(h) + " has the non-integral value " + short_number(v) + " in " + quote(name));
    }
    if (has_value ? v == static_cast<double>(value) : v != 0.0) out.push_back(HexId(static_cast<std::uint32_t>(h)));
  }
  return out;
}

}  // namespace

std::vector<HexId> parse_cell_set(const std::string& text, const HexMesh& mesh, const std::string& option) {
  if (text.rfind('@', 0) == 0) {
    if (text.size() == 1) throw UsageError(option + " @FILE needs a file name");
    return from_file(text.substr(1), mesh, option);
  }
  if (text.rfind("field:", 0) == 0) return from_field(text.substr(6), mesh, option);
  std::vector<HexId> out;
  std::size_t start = 0;
  while (true) {
    const auto comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    long long v;
    if (!parse_id(item, v) || v >= static_cast<long long>(kInvalidIndex))
      throw UsageError(option + ": " + quote(item) + " is not a hex id (ID,ID,..., @FILE or field:NAME)");
    check_range(out, v, mesh, option);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

}  // namespace hexdual::cli
