// --cells ID,... | @FILE | field:NAME[=V] (cell_set_arg.hpp).
#include "cell_set_arg.hpp"

#include <cmath>

#include "hexdual/core/hex_ids.hpp"

#include "cli.hpp"

namespace hexdual::cli {

namespace {

/// The ids of a parsed list, range-checked against the mesh (hex_ids.hpp).
std::vector<HexId> checked(const HexIdList& list, const HexMesh& mesh, const std::string& option) {
  check_hex_ids(list, mesh.n_hexes(), option);
  std::vector<HexId> out;
  out.reserve(list.ids.size());
  for (const std::uint64_t v : list.ids) out.push_back(HexId(static_cast<std::uint32_t>(v)));
  return out;
}

std::vector<HexId> from_field(const std::string& spec, const HexMesh& mesh, const std::string& option) {
  std::string name = spec;
  bool has_value = false;
  long long value = 0;
  if (const auto eq = spec.rfind('='); eq != std::string::npos) {
    name = spec.substr(0, eq);
    std::uint64_t magnitude = 0;
    const bool negative = spec.size() > eq + 2 && spec[eq + 1] == '-';
    if (!parse_hex_id(std::string_view(spec).substr(eq + (negative ? 2 : 1)), magnitude) || magnitude > (1ull << 53))
      throw UsageError(option + " field:" + spec + ": the value after '=' must be an integer");
    value = negative ? -static_cast<long long>(magnitude) : static_cast<long long>(magnitude);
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
    return checked(read_hex_id_file(text.substr(1), option), mesh, option);
  }
  if (text.rfind("field:", 0) == 0) return from_field(text.substr(6), mesh, option);
  HexIdList list;
  try {
    list = parse_hex_id_list(text, option, "ID,ID,..., @FILE or field:NAME");
  } catch (const Error& e) {
    throw UsageError(e.what());  // a malformed list is a usage error (exit 2)
  }
  return checked(list, mesh, option);
}

}  // namespace hexdual::cli
