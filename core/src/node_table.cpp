// Reader for the thesis's node/hex tables, with consistent hex orientation (see
// node_table.hpp for the format and what the tables' node order turned out to be).
#include "hexdual/core/node_table.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <unordered_map>

#include "hexdual/core/budget.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/hex_tables.hpp"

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

struct FaceKeyHash {
  std::size_t operator()(const std::array<std::uint32_t, 4>& k) const noexcept {
    std::size_t h = 1469598103934665603ull;
    for (std::uint32_t v : k) h = (h ^ v) * 1099511628211ull;
    return h;
  }
};

// The face's vertex cycle, rotated to start at its smallest vertex.
std::array<std::uint32_t, 4> cycle(const HexCell& c, int f) {
  std::array<std::uint32_t, 4> q{};
  for (int i = 0; i < 4; ++i) q[i] = c[hex::kFaceCorners[f][i]];
  std::rotate(q.begin(), std::min_element(q.begin(), q.end()), q.end());
  return q;
}

void mirror(HexCell& c) {
  const HexCell old = c;
  for (int i = 0; i < 8; ++i) c[i] = old[hex::kMirrorX[i]];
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
  // The face map of orient_by_neighbours takes about 6 x 100 bytes a hex besides the kernel.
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

/// Orientation: hexes sharing a face must see its vertex cycle in opposite directions. A
/// breadth-first pass over face neighbours gives each hex a sign relative to the first
/// hex of its component; the hexes with sign -1 are mirrored (returned: how many).
/// component: each hex's component, numbered from 0. ParseError at a hex's line when its
/// neighbours disagree (a non-orientable arrangement).
std::size_t orient_by_neighbours(std::vector<HexCell>& cells, std::vector<int>& component,
                                 const std::vector<std::size_t>& line_of, const std::string& path) {
  const std::size_t nh = cells.size();
  struct Side {
    std::uint32_t hex;
    std::array<std::uint32_t, 4> cyc;
  };
  std::unordered_map<std::array<std::uint32_t, 4>, std::vector<Side>, FaceKeyHash> faces;
  faces.reserve(6 * nh);
  for (std::size_t h = 0; h < nh; ++h)
    for (int f = 0; f < 6; ++f) {
      auto cyc = cycle(cells[h], f);
      auto key = cyc;
      std::sort(key.begin(), key.end());
      faces[key].push_back({static_cast<std::uint32_t>(h), cyc});
    }
  std::vector<std::vector<std::pair<std::uint32_t, bool>>> adj(nh);  // (neighbour, same direction)
  for (const auto& [key, sides] : faces) {
    if (sides.size() != 2 || sides[0].hex == sides[1].hex) continue;  // the kernel reports these
    const bool same = sides[0].cyc == sides[1].cyc;
    adj[sides[0].hex].push_back({sides[1].hex, same});
    adj[sides[1].hex].push_back({sides[0].hex, same});
  }
  std::vector<int> sign(nh, 0);
  component.assign(nh, -1);
  int ncomp = 0;
  for (std::size_t s = 0; s < nh; ++s) {
    if (sign[s]) continue;
    sign[s] = 1;
    component[s] = ncomp;
    std::vector<std::uint32_t> stack{static_cast<std::uint32_t>(s)};
    while (!stack.empty()) {
      const std::uint32_t a = stack.back();
      stack.pop_back();
      for (const auto& [b, same] : adj[a]) {
        const int want = same ? -sign[a] : sign[a];
        if (!sign[b]) {
          sign[b] = want;
          component[b] = ncomp;
          stack.push_back(b);
        } else if (sign[b] != want) {
          throw ParseError(path, line_of[b],
                           "hex " + std::to_string(b + 1) + " cannot be oriented consistently with its neighbours");
        }
      }
    }
    ++ncomp;
  }
  std::size_t flipped = 0;
  for (std::size_t h = 0; h < nh; ++h)
    if (sign[h] < 0) {
      mirror(cells[h]);
      ++flipped;
    }
  return flipped;
}

/// Global orientation per component: every hex of a component whose hexes with
/// coordinates have mostly negative volume is mirrored (returned: whether any was).
/// complete: per hex, whether its 8 nodes have coordinates.
bool orient_by_volume(std::vector<HexCell>& cells, const std::vector<int>& component, const std::vector<Vec3>& pts,
                      std::vector<std::uint8_t>& complete) {
  const std::size_t nh = cells.size();
  const int ncomp = nh == 0 ? 0 : *std::max_element(component.begin(), component.end()) + 1;
  std::vector<long> vote(static_cast<std::size_t>(ncomp), 0);
  complete.assign(nh, 0);
  for (std::size_t h = 0; h < nh; ++h) {
    HexPoints p{};
    bool ok = true;
    for (int c = 0; c < 8; ++c) {
      p[c] = pts[cells[h][c]];
      ok = ok && has_coords(p[c]);
    }
    if (!ok) continue;
    complete[h] = 1;
    const double v = hex_volume(p);
    vote[static_cast<std::size_t>(component[h])] += v > 0 ? 1 : (v < 0 ? -1 : 0);
  }
  bool flipped = false;
  for (std::size_t h = 0; h < nh; ++h)
    if (vote[static_cast<std::size_t>(component[h])] < 0) {
      mirror(cells[h]);
      flipped = true;
    }
  return flipped;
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
  std::vector<int> component;
  out.flipped_hexes = orient_by_neighbours(cells, component, line_of, path);
  std::vector<std::uint8_t> complete;
  out.flipped_globally = orient_by_volume(cells, component, pts, complete);
  for (std::size_t h = 0; h < nh; ++h)
    if (complete[h]) out.complete.push_back(HexId(static_cast<std::uint32_t>(h)));
  for (const Vec3& p : pts) out.nodes_without_coordinates += has_coords(p) ? 0 : 1;
  try {
    out.mesh = HexMesh(std::move(pts), std::move(cells));
  } catch (const TopologyError& e) {
    throw ParseError(path, e.hex() < nh ? line_of[e.hex()] : 0, e.what());
  }
  return out;
}
}  // namespace hexdual
