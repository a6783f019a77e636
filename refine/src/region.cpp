// Region specs: parsing and marking on the finest lattice.
#include "hexdual/refine/region.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "hexdual/core/attribute_keys.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/grid.hpp"

namespace hexdual::refine {

namespace {

[[noreturn]] void bad(std::string_view spec, const std::string& why) {
  throw Error("region " + quote(spec) + ": " + why);
}

long parse_int(std::string_view spec, std::string_view s, const char* what) {
  long v = 0;
  const auto* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, v);
  if (s.empty() || r.ec != std::errc() || r.ptr != end)
    bad(spec, std::string(what) + " " + quote(s) + " is not an integer");
  return v;
}

/// Exactly `count` finite numbers separated by ',' (`form` names them in messages).
std::vector<double> parse_numbers(std::string_view spec, std::string_view s, std::size_t count, const char* form) {
  std::vector<double> v;
  std::size_t start = 0;
  while (true) {
    const auto comma = s.find(',', start);
    std::string_view item = s.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    double x = 0;
    const auto* end = item.data() + item.size();
    const auto r = std::from_chars(item.data(), end, x);
    if (item.empty() || r.ec != std::errc() || r.ptr != end) bad(spec, quote(item) + " is not a number (" + form + ")");
    if (!std::isfinite(x)) bad(spec, quote(item) + " is not finite");
    v.push_back(x);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (v.size() != count) bad(spec, std::string("expected ") + form + ", " + std::to_string(count) + " numbers, not " + std::to_string(v.size()));
  return v;
}

Vec3 centroid(const HexMesh& m, std::size_t h) {
  Vec3 c{0, 0, 0};
  for (const std::uint32_t v : m.cell(HexId(static_cast<std::uint32_t>(h)))) c = c + m.points()[v];
  return (1.0 / 8.0) * c;
}

/// Marks the hexes h of `m` with eligible(h) that spec `s` (ball, aabb, cells or field)
/// selects; input_id(h): the input hex h lies in (for cells:), of `n_input` input hexes.
/// (The hexes: `nh` of them, centroid(h) each, `attributes` theirs or nullptr for hexes
/// that have none, whose field: specs are refused.)
template <class Eligible, class InputId, class Centroid>
void mark_direct(std::size_t nh, Centroid centroid, const AttributeSet* attributes, const RegionSpec& s,
                 std::vector<char>& marked, Eligible eligible, InputId input_id, std::uint64_t n_input) {
  switch (s.kind) {
    case RegionSpec::Kind::Ball: {
      const double r2 = s.radius * s.radius;
      for (std::size_t h = 0; h < nh; ++h) {
        if (!eligible(h)) continue;
        const Vec3 d = centroid(h) - s.centre;
        if (dot(d, d) <= r2) marked[h] = 1;
      }
      break;
    }
    case RegionSpec::Kind::Aabb: {
      for (std::size_t h = 0; h < nh; ++h) {
        if (!eligible(h)) continue;
        const Vec3 c = centroid(h);
        bool in = true;
        for (int a = 0; a < 3 && in; ++a) in = c[a] >= s.min[a] && c[a] <= s.max[a];
        if (in) marked[h] = 1;
      }
      break;
    }
    case RegionSpec::Kind::Cells: {
      check_hex_ids(s.cells, n_input, "region " + quote(s.text));
      std::vector<char> named(static_cast<std::size_t>(n_input), 0);
      for (const std::uint64_t id : s.cells.ids) named[static_cast<std::size_t>(id)] = 1;
      for (std::size_t h = 0; h < nh; ++h)
        if (eligible(h) && named[input_id(h)]) marked[h] = 1;
      break;
    }
    case RegionSpec::Kind::Field: {
      if (!attributes)
        throw Error("region " + quote(s.text) + ": field: needs the grid's hex attributes, which this grid given by its "
                    "points alone does not have");
      const Attribute* a = attributes->find(s.field);
      if (!a) {
        std::string names;
        for (const Attribute& x : attributes->all()) names += (names.empty() ? "" : ", ") + x.name;
        throw Error("region " + quote(s.text) + ": the mesh has no hex attribute " + quote(s.field) +
                    (names.empty() ? std::string(" (it has none)") : " (it has: " + names + ")"));
      }
      const std::size_t w = static_cast<std::size_t>(a->components);
      // Never a silent first component: a multi-component attribute needs field:NAME[C].
      if (w > 1 && s.component < 0)
        throw Error("region " + quote(s.text) + ": the attribute " + quote(s.field) + " has " + std::to_string(w) +
                    " components: name one, field:" + escape_text(s.field) + "[0] to field:" + escape_text(s.field) + "[" +
                    std::to_string(w - 1) + "]");
      if (s.component >= 0 && static_cast<std::size_t>(s.component) >= w)
        throw Error("region " + quote(s.text) + ": the attribute " + quote(s.field) + " has " + std::to_string(w) +
                    " component" + (w == 1 ? "" : "s") + ", no component " + std::to_string(s.component));
      const std::size_t c = s.component < 0 ? 0 : static_cast<std::size_t>(s.component);
      for (std::size_t h = 0; h < nh; ++h) {
        if (!eligible(h)) continue;
        const bool nonzero = a->is_int() ? std::get<0>(a->values)[h * w + c] != 0 : std::get<1>(a->values)[h * w + c] != 0.0;
        if (nonzero) marked[h] = 1;
      }
      break;
    }
    case RegionSpec::Kind::Box:
    case RegionSpec::Kind::Top: break;  // the grid's own (mark_region)
  }
}

[[noreturn]] void selects_nothing(std::span<const RegionSpec> specs, const std::string& where) {
  std::string all;
  for (const RegionSpec& s : specs) all += (all.empty() ? "" : " ") + s.text;
  throw Error("region " + quote(all, 400) + " selects no cell" + where);
}

}  // namespace

RegionSpec parse_region(std::string_view spec) {
  RegionSpec r;
  r.text = std::string(spec);
  const auto colon = spec.find(':');
  if (colon == std::string_view::npos)
    bad(spec, "expected box:I0-I1,J0-J1,K0-K1, top:N, field:NAME, ball:X,Y,Z,R, aabb:X0,Y0,Z0,X1,Y1,Z1 or cells:ID,...|@FILE");
  const std::string_view kind = spec.substr(0, colon);
  std::string_view rest = spec.substr(colon + 1);
  if (kind == "box") {
    r.kind = RegionSpec::Kind::Box;
    std::size_t start = 0;
    for (int a = 0; a < 3; ++a) {
      const auto comma = rest.find(',', start);
      if ((a < 2) != (comma != std::string_view::npos))
        bad(spec, "a box needs exactly three ranges I0-I1,J0-J1,K0-K1");
      const std::string_view range = rest.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
      const auto dash = range.find('-');
      static constexpr const char* kAxis[3] = {"I", "J", "K"};
      if (dash == std::string_view::npos) {
        // A single index "I" is the range I-I.
        const long v = parse_int(spec, range, kAxis[a]);
        r.lo[a] = r.hi[a] = static_cast<std::int32_t>(v);
        if (v < 0 || v > (1L << 30)) bad(spec, std::string(kAxis[a]) + " index " + std::to_string(v) + " out of range");
      } else {
        const long lo = parse_int(spec, range.substr(0, dash), kAxis[a]);
        const long hi = parse_int(spec, range.substr(dash + 1), kAxis[a]);
        if (lo < 0 || hi < 0 || lo > (1L << 30) || hi > (1L << 30))
          bad(spec, std::string(kAxis[a]) + " range " + std::string(range) + " out of range");
        if (hi < lo) bad(spec, std::string(kAxis[a]) + " range " + std::string(range) + " ends before it starts");
        r.lo[a] = static_cast<std::int32_t>(lo);
        r.hi[a] = static_cast<std::int32_t>(hi);
      }
      start = comma == std::string_view::npos ? rest.size() : comma + 1;
    }
  } else if (kind == "top") {
    r.kind = RegionSpec::Kind::Top;
    const long n = parse_int(spec, rest, "the layer count");
    if (n < 1 || n > (1L << 30)) bad(spec, "the layer count must be >= 1");
    r.layers = static_cast<int>(n);
  } else if (kind == "field") {
    r.kind = RegionSpec::Kind::Field;
    if (rest.empty()) bad(spec, "field: needs an attribute name");
    // field:NAME[C]: component C of a multi-component attribute (field:ijk[2]: k).
    if (rest.back() == ']') {
      const auto open = rest.rfind('[');
      if (open == std::string_view::npos || open == 0) bad(spec, "field:NAME[C] needs a name before '['");
      const long c = parse_int(spec, rest.substr(open + 1, rest.size() - open - 2), "the component");
      if (c < 0 || c > 1'000'000) bad(spec, "the component must be >= 0");
      r.component = static_cast<int>(c);
      rest = rest.substr(0, open);
    }
    r.field = std::string(rest);
  } else if (kind == "ball") {
    r.kind = RegionSpec::Kind::Ball;
    const auto v = parse_numbers(spec, rest, 4, "ball:X,Y,Z,R");
    r.centre = {v[0], v[1], v[2]};
    r.radius = v[3];
    if (r.radius < 0) bad(spec, "the radius must be >= 0");
  } else if (kind == "aabb") {
    r.kind = RegionSpec::Kind::Aabb;
    const auto v = parse_numbers(spec, rest, 6, "aabb:X0,Y0,Z0,X1,Y1,Z1");
    r.min = {v[0], v[1], v[2]};
    r.max = {v[3], v[4], v[5]};
    for (int a = 0; a < 3; ++a)
      if (r.max[a] < r.min[a])
        bad(spec, std::string("the box's ") + "xyz"[a] + " range " + short_number(r.min[a]) + " to " + short_number(r.max[a]) +
                      " ends before it starts");
  } else if (kind == "cells") {
    r.kind = RegionSpec::Kind::Cells;
    const std::string what = "region " + quote(spec);
    if (!rest.empty() && rest.front() == '@') {
      if (rest.size() == 1) bad(spec, "cells:@FILE needs a file name");
      r.cells = read_hex_id_file(std::string(rest.substr(1)), what);
    } else {
      r.cells = parse_hex_id_list(rest, what, "cells:ID,ID,... or cells:@FILE");
    }
  } else {
    bad(spec, "unknown kind " + quote(kind) + " (box, top, field, ball, aabb or cells)");
  }
  return r;
}

namespace {

/// mark_region over `nh` hexes of lm (its mesh's, or its cells' when it holds none), their
/// centroids, attributes (nullptr: none) and input hexes from the callables.
template <class Centroid, class InputId>
std::vector<char> mark_lattice(const LatticeMesh& lm, std::size_t nh, std::span<const RegionSpec> specs, Centroid centroid,
                               const AttributeSet* attributes, InputId input_id) {
  std::vector<char> marked(nh, 0);
  const int r = lm.resolution;
  const GridDims dims = lm.dims();
  for (const RegionSpec& s : specs) {
    std::size_t hits = 0;
    switch (s.kind) {
      case RegionSpec::Kind::Box: {
        for (int a = 0; a < 3; ++a)
          if (s.hi[a] >= lm.base_dims[a])
            throw Error("region " + quote(s.text) + ": " + "IJK"[a] + " range " + std::to_string(s.lo[a]) + "-" +
                        std::to_string(s.hi[a]) + " is outside the grid's cells 0-" + std::to_string(lm.base_dims[a] - 1));
        for (std::size_t h = 0; h < nh; ++h) {
          const Cell& c = lm.cell[h];
          if (c[0] == kNoCell) continue;
          bool in = true;
          for (int a = 0; a < 3 && in; ++a) in = (c[a] >> r) >= s.lo[a] && (c[a] >> r) <= s.hi[a];
          if (in) {
            hits += !marked[h];
            marked[h] = 1;
          }
        }
        break;
      }
      case RegionSpec::Kind::Top: {
        if (s.layers > dims[2])
          throw Error("region " + quote(s.text) + ": the grid has only " + std::to_string(dims[2]) + " cell layers" +
                      (r ? " at this level" : ""));
        const int k0 = dims[2] - s.layers;
        for (std::size_t h = 0; h < nh; ++h) {
          const Cell& c = lm.cell[h];
          if (c[0] != kNoCell && c[2] >= k0) {
            hits += !marked[h];
            marked[h] = 1;
          }
        }
        break;
      }
      case RegionSpec::Kind::Field:
      case RegionSpec::Kind::Ball:
      case RegionSpec::Kind::Aabb:
      case RegionSpec::Kind::Cells: {
        // Evaluated on the finest cells; cells: names input hexes, reached by input_id.
        const std::uint64_t n_input =
            std::uint64_t(lm.base_dims[0]) * std::uint64_t(lm.base_dims[1]) * std::uint64_t(lm.base_dims[2]);
        mark_direct(
            nh, centroid, attributes, s, marked, [&](std::size_t h) { return lm.cell[h][0] != kNoCell; },
            [&](std::size_t h) { return input_id(s, h); }, n_input);
        break;
      }
    }
    (void)hits;
  }
  std::size_t total = 0;
  for (char m : marked) total += m != 0;
  if (total == 0) selects_nothing(specs, r ? " of the finest lattice (level " + std::to_string(r + 1) + ")" : "");
  return marked;
}

}  // namespace

std::vector<char> mark_region(const LatticeMesh& lm, std::span<const RegionSpec> specs) {
  const HexMesh& m = lm.mesh;
  // cells: names input hexes, reached by source_cell (start_refinement writes it).
  const Attribute* src = m.hex_attributes().find(keys::source_cell.name);
  auto input_id = [&](const RegionSpec& s, std::size_t h) {
    if (!src || !src->is_int() || src->components != 1)
      throw Error("region " + quote(s.text) + ": the mesh has no source_cell attribute (start_refinement writes it)");
    return static_cast<std::size_t>(std::get<0>(src->values)[h]);
  };
  return mark_lattice(
      lm, m.n_hexes(), specs, [&](std::size_t h) { return centroid(m, h); }, &m.hex_attributes(), input_id);
}

std::vector<char> mark_region(const LatticeMesh& cells, std::span<const RegionSpec> specs, const CellCorners& corners) {
  if (cells.resolution != 0 || cells.mesh.n_hexes() != 0)
    throw Error("mark_region: the corners form is for a lattice of an input grid's cells with no hexes");
  auto centroid_of = [&](std::size_t h) {
    const HexPoints hp = corners(cells.cell[h]);
    Vec3 c{0, 0, 0};
    for (const Vec3& p : hp) c = c + p;  // (centroid's sum, in corner order)
    return (1.0 / 8.0) * c;
  };
  return mark_lattice(cells, cells.cell.size(), specs, centroid_of, nullptr, [&](const RegionSpec&, std::size_t h) {
    const Cell& c = cells.cell[h];
    return static_cast<std::size_t>(grid_hex(cells.base_dims, c[0], c[1], c[2]));
  });
}

std::vector<char> mark_cells(const HexMesh& mesh, std::span<const RegionSpec> specs) {
  std::vector<char> marked(mesh.n_hexes(), 0);
  for (const RegionSpec& s : specs) {
    if (s.kind == RegionSpec::Kind::Box || s.kind == RegionSpec::Kind::Top)
      throw Error("region " + quote(s.text) + ": box: and top: need a structured grid; on this mesh use ball:, aabb:, cells: or field:");
    mark_direct(
        mesh.n_hexes(), [&](std::size_t h) { return centroid(mesh, h); }, &mesh.hex_attributes(), s, marked,
        [](std::size_t) { return true; }, [](std::size_t h) { return h; }, mesh.n_hexes());
  }
  if (std::find(marked.begin(), marked.end(), 1) == marked.end()) selects_nothing(specs, "");
  return marked;
}

}  // namespace hexdual::refine
