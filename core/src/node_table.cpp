// Reader for the thesis's node/hex tables, with consistent hex orientation (orient.hpp; see
// node_table.hpp for the format and what the tables' node order turned out to be).
#include "hexdual/core/node_table.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "hexdual/core/budget.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/hex_tables.hpp"
#include "hexdual/core/orient.hpp"

namespace hexdual {

namespace {

struct Lines {
  std::ifstream in;
  std::string path, text;
  std::size_t no = 0;
  // The next line that is neither blank nor a comment, split into tokens.
  bool next(std::vector<std::string>& tok) {
    while (std::getline(in, text)) {
      ++no;
      tok.clear();
      std::size_t i = 0;
      while (i < text.size()) {
        while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
        const std::size_t s = i;
        while (i < text.size() && !std::isspace(static_cast<unsigned char>(text[i]))) ++i;
        if (i > s) tok.push_back(text.substr(s, i - s));
      }
      if (tok.empty() || tok[0][0] == '#') continue;
      return true;
    }
    return false;
  }
  [[noreturn]] void fail(const std::string& msg) const { throw ParseError(path, no, msg); }
};

long parse_int(const Lines& l, const std::string& t, const char* what) {
  long v = 0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || end != t.data() + t.size()) l.fail(std::string(what) + ": '" + t + "' is not an integer");
  return v;
}

double parse_coord(const Lines& l, const std::string& t) {
  std::string low = t;
  for (char& c : low) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (low == "nan") return std::nan("");
  double v = 0;
  const char* b = t.data() + (t.size() > 1 && t[0] == '+' ? 1 : 0);
  const auto [end, ec] = std::from_chars(b, t.data() + t.size(), v);
  if (ec != std::errc() || end != t.data() + t.size() || !std::isfinite(v))
    l.fail("'" + t + "' is not a coordinate (a number or nan)");
  return v;
}

std::size_t header(Lines& l, std::vector<std::string>& tok, const char* name) {
  if (!l.next(tok)) l.fail(std::string("missing '") + name + " COUNT' line");
  if (tok.size() != 2 || tok[0] != name) l.fail(std::string("expected '") + name + " COUNT', found '" + l.text + "'");
  const long n = parse_int(l, tok[1], name);
  if (n < 1 || n > 100'000'000) l.fail(std::string(name) + " count must be in 1..100000000, not " + std::to_string(n));
  return static_cast<std::size_t>(n);
}


bool has_coords(const Vec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

}  // namespace

bool is_node_table_path(const std::string& path) {
  return path.size() > 4 && path.compare(path.size() - 4, 4, ".txt") == 0;
}

AnyMesh read_any_mesh(const std::string& path, MeshFormat format) {
  AnyMesh out;
  if (format == MeshFormat::Auto && is_node_table_path(path)) {
    out.table = read_node_table(path);
    out.mesh = std::move(out.table->mesh);
    out.table->mesh = HexMesh();
    return out;
  }
  out.mesh = read_mesh(path, format);
  return out;
}

namespace {

/// The size of `path` in bytes (UINTMAX_MAX when it is not a regular file: a pipe), or
/// nullopt when the file system cannot say (then no count is checked against it).
std::optional<std::uintmax_t> file_bytes_of(const std::string& path) {
  std::error_code ec;
  const auto bytes = std::filesystem::is_regular_file(path, ec) ? std::filesystem::file_size(path, ec) : UINTMAX_MAX;
  if (ec) return std::nullopt;
  return bytes;
}

/// The "nodes N" section: N positions by node id (NaN where the table gives "nan").
/// Refused (ParseError at the line): a count the file cannot hold or the memory budget
/// refuses, a missing, malformed, repeated or out-of-range node line.
std::vector<Vec3> read_nodes(Lines& l, std::vector<std::string>& tok, std::optional<std::uintmax_t> file_bytes) {
  const std::size_t nn = header(l, tok, "nodes");
  // What the counts declare, before it is allocated: each node line takes at least 8
  // bytes ("1 0 0 0\n") of the file, and the budget (budget.hpp) counts the kernel too.
  if (file_bytes && nn > *file_bytes / 8)
    l.fail("nodes " + std::to_string(nn) + " cannot fit in the " + std::to_string(*file_bytes) +
           " bytes of the file (truncated or corrupt count)");
  if (!fits_memory_limit(mesh_bytes(nn, 0)))
    l.fail(memory_limit_message("the table declares " + std::to_string(nn) + " nodes", mesh_bytes(nn, 0)));
  std::vector<Vec3> pts(nn);
  std::vector<std::uint8_t> seen(nn, 0);
  for (std::size_t i = 0; i < nn; ++i) {
    if (!l.next(tok)) l.fail("only " + std::to_string(i) + " of " + std::to_string(nn) + " node lines");
    if (tok.size() != 4) l.fail("a node line is 'id x y z', found " + std::to_string(tok.size()) + " fields");
    const long id = parse_int(l, tok[0], "node id");
    if (id < 1 || static_cast<std::size_t>(id) > nn) l.fail("node id " + tok[0] + " out of range 1.." + std::to_string(nn));
    if (seen[id - 1]) l.fail("node id " + tok[0] + " given twice");
    seen[id - 1] = 1;
    pts[id - 1] = {parse_coord(l, tok[1]), parse_coord(l, tok[2]), parse_coord(l, tok[3])};
  }
  return pts;
}

/// The "hexes M" section: the cells by hex id (0-based node ids) and each hex's line
/// (line_of). Refused as read_nodes, and for anything after the last hex line.
std::vector<HexCell> read_hexes(Lines& l, std::vector<std::string>& tok, std::size_t nn,
                                std::optional<std::uintmax_t> file_bytes,
                                std::vector<std::size_t>& line_of) {
  const std::size_t nh = header(l, tok, "hexes");
  if (file_bytes && nh > *file_bytes / 18)  // "1 1 2 3 4 5 6 7 8\n"
    l.fail("hexes " + std::to_string(nh) + " cannot fit in the " + std::to_string(*file_bytes) +
           " bytes of the file (truncated or corrupt count)");
  // Orienting (orient_cells) takes about 80 bytes a hex besides the kernel: 600 leaves room.
  if (!fits_memory_limit(sat_add(mesh_bytes(nn, nh), sat_mul(nh, 600))))
    l.fail(memory_limit_message("the table declares " + std::to_string(nn) + " nodes and " + std::to_string(nh) + " hexes",
                                sat_add(mesh_bytes(nn, nh), sat_mul(nh, 600))));
  std::vector<HexCell> cells(nh);
  line_of.assign(nh, 0);
  for (std::size_t i = 0; i < nh; ++i) {
    if (!l.next(tok)) l.fail("only " + std::to_string(i) + " of " + std::to_string(nh) + " hex lines");
    if (tok.size() != 9) l.fail("a hex line is 'id n1 ... n8', found " + std::to_string(tok.size()) + " fields");
    const long id = parse_int(l, tok[0], "hex id");
    if (id < 1 || static_cast<std::size_t>(id) > nh) l.fail("hex id " + tok[0] + " out of range 1.." + std::to_string(nh));
    if (line_of[id - 1]) l.fail("hex id " + tok[0] + " given twice");
    line_of[id - 1] = l.no;
    for (int c = 0; c < 8; ++c) {
      const long v = parse_int(l, tok[1 + c], "node id");
      if (v < 1 || static_cast<std::size_t>(v) > nn) l.fail("node id " + tok[1 + c] + " out of range 1.." + std::to_string(nn));
      cells[id - 1][c] = static_cast<std::uint32_t>(v - 1);
    }
  }
  if (l.next(tok)) l.fail("unexpected line after the " + std::to_string(nh) + " hexes");
  return cells;
}

}  // namespace

NodeTable read_node_table(const std::string& path) {
  Lines l;
  l.path = path;
  l.in.open(path);
  if (!l.in) throw ParseError(path, 0, "cannot open file");
  std::vector<std::string> tok;
  const std::optional<std::uintmax_t> file_bytes = file_bytes_of(path);
  std::vector<Vec3> pts = read_nodes(l, tok, file_bytes);
  std::vector<std::size_t> line_of;
  std::vector<HexCell> cells = read_hexes(l, tok, pts.size(), file_bytes, line_of);
  const std::size_t nh = cells.size();

  NodeTable out;
  // Orientation (orient.hpp): consistent across shared faces, each component outward by
  // the volume of its hexes with coordinates.
  try {
    const OrientResult r = orient_cells(pts, cells);
    for (const OrientedComponent& c : r.components) {
      // Mirrored to agree with the component's first hex, before any turn as a whole.
      out.flipped_hexes += c.turned ? c.cells - c.flipped : c.flipped;
      out.flipped_globally = out.flipped_globally || c.turned;
    }
  } catch (const TopologyError& e) {
    const std::size_t line = e.hex() < nh ? line_of[e.hex()] : 0;
    if (e.kind() == TopologyError::Kind::InconsistentOrientation)
      throw ParseError(path, line, "hex " + std::to_string(e.hex() + 1) + " cannot be oriented consistently with its neighbours");
    throw ParseError(path, line, e.what());
  }
  for (std::size_t h = 0; h < nh; ++h) {
    bool all = true;
    for (std::uint32_t v : cells[h]) all = all && has_coords(pts[v]);
    if (all) out.complete.push_back(HexId(static_cast<std::uint32_t>(h)));
  }
  for (const Vec3& p : pts) out.nodes_without_coordinates += has_coords(p) ? 0 : 1;
  try {
    out.mesh = HexMesh(std::move(pts), std::move(cells));
  } catch (const TopologyError& e) {
    throw ParseError(path, e.hex() < nh ? line_of[e.hex()] : 0, e.what());
  }
  return out;
}
}  // namespace hexdual
