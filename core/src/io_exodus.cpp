// Exodus II (the format of Cubit, Sculpt and Sandia's automesh) through the reference
// library (SEACAS exodus, Debian's libexodusii-dev), which reads and writes the NetCDF
// (classic or HDF5-based netCDF-4) files by path.
//
// Reading (read_exodus):
//  * 3-D coordinates only: a 2-D (or 1-D) file is refused. Coordinates must be finite.
//  * Element blocks, in the file's order (which numbers the elements 1.. for the sets):
//    HEX / HEX8 / HEXAHEDRON blocks of 8 nodes become the cells, in the same corner order
//    (Exodus's HEX8 numbering is VTK's, 1-based), and each hex's block id the int32 hex
//    attribute "exodus_block" (keys::exodus_block). Quadratic hexes (HEX20, HEX27) are
//    refused: their corners alone would straighten curved edges and leave the mid-side
//    nodes as loose vertices. The names of the HEX8 blocks become RawMesh::block_names
//    (what the "exodus_block" ids are called). Other blocks are mixed cells (io_mixed.hpp),
//    as in the other readers: a block of 4-node QUAD / QUAD4 / SHELL / SHELL4 elements
//    (meshio and exporters write boundary quads so) becomes side-set faces, the side
//    set's id the block id and its name the block name, each quad matched by its nodes
//    to a face of the hexes (one that matches none is a ParseError, or dropped with
//    --hexes-only); blocks of other 0-2-D elements (TRI, BEAM, BAR, TRUSS, SPHERE,
//    QUAD8, ...) are skipped with a count in RawMesh::notes; TETRA, WEDGE / PENTA,
//    PYRAMID, NFACED blocks refuse the file with their counts by type, or are dropped
//    with ReadOptions::hexes_only (a note says what); unknown types refuse the file,
//    naming the element counts by type.
//  * Node sets become RawMesh::node_sets, side sets (element, side) RawMesh::side_sets,
//    with the file's ids and names; a side on an element that is not a hex (a quad or
//    a dropped volume) is dropped. A quad block with the id of a side set adds its faces
//    to that set (which keeps its name, else takes the block's).
//    Exodus numbers a hex's sides 1..6 (the Exodus II manual: side 1 = nodes 1,2,6,5;
//    2 = 2,3,7,6; 3 = 3,4,8,7; 4 = 1,5,8,4; 5 = 1,4,3,2; 6 = 5,6,7,8); kExodusSideFace
//    maps them to hexdual's local faces, derived below from the two corner tables.
//  * Variables (results), attributes, id maps, QA and info records are not read; a file
//    with nodal, element or global variables says so in a note (RawMesh::notes: "not
//    read: 2 nodal variables and 1 element variable over 3 time steps (hexdual reads the
//    mesh)"), so that `info` does not pass over them in silence.
//  * Counts are checked against the memory budget (budget.hpp) before anything is sized.
//  * Every failure is a ParseError naming the file: a file that is not NetCDF or HDF5 is
//    recognised by its first bytes before the library sees it, an HDF5 file shorter than
//    its superblock declares is refused as truncated, and the library's own errors come
//    with its message.
// Writing (write_exodus): one HEX8 element block per distinct value of "exodus_block"
// (ascending ids; hexes of a block in the mesh's order; named by HexMesh::block_names
// where it has the id), else one block of id 1; the node
// sets and side sets with their ids and names. No other attribute is written
// (attribute_losses lists them). The file goes to a temporary beside the target, renamed
// when complete (output.hpp); a pipe or device is refused (NetCDF seeks).
//
// The library keeps global state (its error text, its options) and is not thread-safe:
// every call holds one mutex.
#include <exodusII.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>

#include "hexdual/core/hex_tables.hpp"
#include "hexdual/core/output.hpp"
#include "io_common.hpp"
#include "io_mixed.hpp"

namespace hexdual::io {

namespace {

/// The Exodus II manual's hex sides (1-based corners, side 1 first).
constexpr std::array<std::array<int, 4>, 6> kExodusSideNodes{{
    {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 4, 8, 7}, {1, 5, 8, 4}, {1, 4, 3, 2}, {5, 6, 7, 8}}};

// The local face (hex_tables.hpp) with the same corners as Exodus side s+1, or -1.
constexpr int face_of_exodus_side(int s) {
  for (int f = 0; f < hex::kFaces; ++f) {
    int hits = 0;
    for (int k = 0; k < 4; ++k)
      for (int j = 0; j < 4; ++j) hits += hex::kFaceCorners[static_cast<std::size_t>(f)][static_cast<std::size_t>(j)] ==
                                          kExodusSideNodes[static_cast<std::size_t>(s)][static_cast<std::size_t>(k)] - 1;
    if (hits == 4) return f;
  }
  return -1;
}
constexpr std::array<int, 6> make_side_faces() {
  std::array<int, 6> t{};
  for (int s = 0; s < 6; ++s) t[static_cast<std::size_t>(s)] = face_of_exodus_side(s);
  return t;
}
}  // namespace

/// kExodusSideFace[s - 1]: hexdual's local face for Exodus hex side s.
inline constexpr std::array<int, 6> kExodusSideFace = make_side_faces();
static_assert(kExodusSideFace[0] >= 0 && kExodusSideFace[1] >= 0 && kExodusSideFace[2] >= 0 && kExodusSideFace[3] >= 0 &&
              kExodusSideFace[4] >= 0 && kExodusSideFace[5] >= 0);

namespace {

std::mutex& library_mutex() {
  static std::mutex m;
  return m;
}

// The library's last error, as one line.
std::string library_error() {
  const char* msg = nullptr;
  const char* func = nullptr;
  int code = 0;
  ex_get_err(&msg, &func, &code);
  std::string s = msg && *msg ? msg : "failed";
  if (s.rfind("Error: ", 0) == 0) s.erase(0, 7);
  for (char& c : s)
    if (c == '\n' || c == '\t') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  if (code > 0) s += std::string(" (") + std::strerror(code) + ")";
  else if (code < 0) s += " (NetCDF error " + std::to_string(code) + ")";
  return escape_text(s, 200);
}

// The Exodus library with its messages off (errors are read back with ex_get_err).
void quiet_library() {
  static std::once_flag once;
  std::call_once(once, [] { ex_opts(EX_DEFAULT); });
}

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

/// What an element block's topology is, for reading: hexes, quads (side-set faces), or
/// other cells of `cell` kind that MixedCells counts (skipped, or refused when 3-D).
enum class BlockKind { Hex, QuadraticHex, Quad, Other, Unknown };
struct BlockClass {
  BlockKind kind;
  CellKind cell = CellKind::kCount;
};

BlockClass classify(const std::string& topology, std::int64_t nodes) {
  const std::string t = upper(topology);
  auto starts = [&](const char* p) { return t.rfind(p, 0) == 0; };
  if (starts("HEX")) return {nodes == 8 ? BlockKind::Hex : BlockKind::QuadraticHex};
  if (starts("TET")) return {BlockKind::Other, CellKind::Tetrahedron};
  if (starts("WEDGE") || starts("PENTA")) return {BlockKind::Other, CellKind::Prism};
  if (starts("PYRAMID")) return {BlockKind::Other, CellKind::Pyramid};
  if (starts("NFACED")) return {BlockKind::Other, CellKind::Other3D};
  if (starts("QUAD") || starts("SHELL"))  // SHELL3 is a triangle, QUAD8/9 and SHELL8/9 quadratic
    return nodes == 4 ? BlockClass{BlockKind::Quad} : BlockClass{BlockKind::Other, nodes == 3 ? CellKind::Triangle : CellKind::Other2D};
  if (starts("TRI")) return {BlockKind::Other, CellKind::Triangle};
  if (starts("NSIDED")) return {BlockKind::Other, CellKind::Other2D};
  if (starts("BEAM") || starts("BAR") || starts("TRUSS") || starts("EDGE") || starts("SPRING"))
    return {BlockKind::Other, CellKind::Line};
  if (starts("SPHERE") || starts("CIRCLE") || starts("POINT")) return {BlockKind::Other, CellKind::Point};
  return {BlockKind::Unknown};
}

std::uint64_t read_le(const unsigned char* p, int n) {
  std::uint64_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

// Refuses, before the library sees it, a file that is not NetCDF (classic "CDF\1",
// 64-bit offset "CDF\2", CDF-5 "CDF\5") or HDF5 (netCDF-4: its signature at 0 or at a
// power of two from 512), and an HDF5 file shorter than its superblock's end-of-file
// address (a truncated download; the library would print its own misleading message).
void check_signature(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ParseError(path, 0, "read error (is a directory)");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw ParseError(path, 0, std::string("cannot open: ") + std::strerror(errno));
  std::fseek(f, 0, SEEK_END);
  const long size = std::ftell(f);
  unsigned char head[64] = {};
  auto read_at = [&](long at) {
    std::memset(head, 0, sizeof head);
    if (std::fseek(f, at, SEEK_SET) != 0) return std::size_t{0};
    return std::fread(head, 1, sizeof head, f);
  };
  std::size_t n = read_at(0);
  if (n >= 4 && head[0] == 'C' && head[1] == 'D' && head[2] == 'F' && (head[3] == 1 || head[3] == 2 || head[3] == 5)) {
    std::fclose(f);
    return;
  }
  static constexpr unsigned char kHdf5[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  // (size is -1 when ftell fails; the offsets stop well before they could overflow.)
  for (long at = 0; at < size && at <= (long{1} << 40); at = at == 0 ? 512 : 2 * at) {
    n = at == 0 ? n : read_at(at);
    if (n < 8 || std::memcmp(head, kHdf5, 8) != 0) continue;
    std::fclose(f);
    // The end-of-file address: superblock version 0/1 after 24 (v1: 28) bytes and two
    // addresses, version 2/3 after 12 bytes and two addresses; offsets of head[13] bytes
    // (v0/1) or head[9] (v2/3).
    const int version = head[8];
    const int osize = version <= 1 ? head[13] : head[9];
    const std::size_t at_eof = (version == 0 ? 24 : version == 1 ? 28 : 12) + 2 * static_cast<std::size_t>(osize);
    if ((osize == 4 || osize == 8) && version <= 3 && at_eof + static_cast<std::size_t>(osize) <= n) {
      const std::uint64_t eof = read_le(head + at_eof, osize) + static_cast<std::uint64_t>(at);
      if (eof != ~std::uint64_t{0} && eof > static_cast<std::uint64_t>(size))
        throw ParseError(path, 0, "truncated: its HDF5 superblock (netCDF-4) declares " + std::to_string(eof) +
                                      " bytes, the file has " + std::to_string(size));
    }
    return;
  }
  std::fclose(f);
  throw ParseError(path, 0, "not an Exodus II file: it is neither NetCDF nor HDF5 (netCDF-4) by its first bytes");
}

/// An open Exodus file, closed on every path out. Errors name the file: ParseError when
/// reading, Error when writing.
class ExodusFile {
 public:
  ExodusFile(std::string file, int id, bool writing = false) : file_(std::move(file)), id_(id), writing_(writing) {}
  ExodusFile(const ExodusFile&) = delete;
  ExodusFile& operator=(const ExodusFile&) = delete;
  ~ExodusFile() {
    if (id_ >= 0) ex_close(id_);
  }
  [[nodiscard]] int id() const { return id_; }
  /// Throws naming the file and `what` when rc < 0 (rc > 0: the library's warnings).
  void check(int rc, const std::string& what) const {
    if (rc < 0) fail(what + ": " + library_error());
  }
  [[noreturn]] void fail(const std::string& message) const {
    if (writing_) throw Error(escape_text(file_, 200) + ": " + message);
    throw ParseError(file_, 0, message);
  }
  /// Closes the file (the written data reaches it), throwing on failure.
  void close() {
    const int rc = ex_close(id_);
    id_ = -1;
    check(rc, "closing");
  }

 private:
  std::string file_;
  int id_;
  bool writing_;
};

std::vector<std::int64_t> entity_ids(const ExodusFile& ex, ex_entity_type type, std::int64_t n, const char* what) {
  std::vector<std::int64_t> ids(static_cast<std::size_t>(n));
  if (n > 0) ex.check(ex_get_ids(ex.id(), type, ids.data()), std::string("reading the ") + what + " ids");
  return ids;
}

std::vector<std::string> entity_names(const ExodusFile& ex, ex_entity_type type, std::size_t n, int name_length) {
  std::vector<std::string> out(n);
  if (n == 0) return out;
  std::vector<std::vector<char>> bufs(n, std::vector<char>(static_cast<std::size_t>(name_length) + 1, '\0'));
  std::vector<char*> ptrs(n);
  for (std::size_t i = 0; i < n; ++i) ptrs[i] = bufs[i].data();
  if (ex_get_names(ex.id(), type, ptrs.data()) < 0) return out;  // names are optional
  for (std::size_t i = 0; i < n; ++i) {
    bufs[i].back() = '\0';
    out[i] = bufs[i].data();
    while (!out[i].empty() && out[i].back() == ' ') out[i].pop_back();  // Fortran-style padding
  }
  return out;
}

std::int32_t id32(const ExodusFile& ex, std::int64_t id, const std::string& what) {
  if (id < std::numeric_limits<std::int32_t>::min() || id > std::numeric_limits<std::int32_t>::max())
    ex.fail(what + " id " + std::to_string(id) + " does not fit hexdual's 32-bit ids");
  return static_cast<std::int32_t>(id);
}

// Counts by topology, for refusals: "12 TETRA4, 3 WEDGE6".
std::string counts_text(const std::map<std::string, std::int64_t>& counts) {
  std::string s;
  for (const auto& [type, n] : counts) s += (s.empty() ? "" : ", ") + std::to_string(n) + " " + escape_text(type, 32);
  return s;
}

/// An id that two of the sets share, if any.
template <class Set>
std::optional<std::int32_t> repeated_id(const std::vector<Set>& sets) {
  std::vector<std::int32_t> ids;
  for (const Set& s : sets) ids.push_back(s.id);
  std::sort(ids.begin(), ids.end());
  const auto d = std::adjacent_find(ids.begin(), ids.end());
  return d == ids.end() ? std::nullopt : std::optional(*d);
}

// "not read: ..." for the file's variables, or "" when it has none.
std::string unread_variables(const ExodusFile& ex) {
  std::vector<std::string> parts;
  for (const auto& [type, what] : {std::pair{EX_NODAL, "nodal"}, std::pair{EX_ELEM_BLOCK, "element"}, std::pair{EX_GLOBAL, "global"},
                                   std::pair{EX_NODE_SET, "node-set"}, std::pair{EX_SIDE_SET, "side-set"}}) {
    int n = 0;
    if (ex_get_variable_param(ex.id(), type, &n) < 0 || n <= 0) continue;
    parts.push_back(std::to_string(n) + " " + what + (n == 1 ? " variable" : " variables"));
  }
  if (parts.empty()) return {};
  std::string s = "not read: ";
  for (std::size_t i = 0; i < parts.size(); ++i) s += (i == 0 ? "" : i + 1 == parts.size() ? " and " : ", ") + parts[i];
  const auto steps = ex_inquire_int(ex.id(), EX_INQ_TIME);
  if (steps > 0) s += " over " + std::to_string(steps) + (steps == 1 ? " time step" : " time steps");
  return s + " (hexdual reads the mesh, not results)";
}

}  // namespace

RawMesh read_exodus(const std::string& path) {
  check_signature(path);
  const std::lock_guard lock(library_mutex());
  quiet_library();
  int cpu_word = 8, io_word = 0;
  float version = 0;
  const int id = ex_open(path.c_str(), EX_READ | EX_ALL_INT64_API, &cpu_word, &io_word, &version);
  if (id < 0) throw ParseError(path, 0, "cannot open as Exodus II: " + library_error());
  ExodusFile ex(path, id);

  ex_init_params init{};
  ex.check(ex_get_init_ext(id, &init), "reading the header");
  if (init.num_dim != 3)
    ex.fail("a " + std::to_string(init.num_dim) + "-D Exodus file: hexdual reads 3-D hex meshes");
  if (init.num_nodes < 0 || init.num_elem < 0 || init.num_elem_blk < 0 || init.num_node_sets < 0 || init.num_side_sets < 0)
    ex.fail("negative counts in the header");
  const auto n_nodes = static_cast<std::uint64_t>(init.num_nodes);
  if (n_nodes > kMaxPoints)
    ex.fail(std::to_string(n_nodes) + " nodes: more than hexdual's 32-bit vertex ids can number");

  // Names: as long as the longest the file holds.
  const auto used = ex_inquire_int(id, EX_INQ_DB_MAX_USED_NAME_LENGTH);
  const int name_length = static_cast<int>(std::clamp<std::int64_t>(used, 32, 256));
  ex_set_max_name_length(id, name_length);

  // The blocks: which are hexes, how many elements each.
  const std::vector<std::int64_t> block_ids = entity_ids(ex, EX_ELEM_BLOCK, init.num_elem_blk, "element block");
  struct Block {
    std::int64_t id, count, nodes;
    std::string topology;
    BlockClass what;
  };
  std::vector<Block> blocks;
  std::uint64_t n_hexes = 0, n_elements = 0, n_quads = 0;
  std::map<std::string, std::int64_t> refused, quadratic;
  for (const std::int64_t b : block_ids) {
    ex_block blk{};
    blk.id = b;
    blk.type = EX_ELEM_BLOCK;
    ex.check(ex_get_block_param(id, &blk), "reading element block " + std::to_string(b));
    blk.topology[MAX_STR_LENGTH] = '\0';
    Block k{b, blk.num_entry, blk.num_nodes_per_entry, blk.topology, classify(blk.topology, blk.num_nodes_per_entry)};
    if (k.count < 0 || k.nodes < 0) ex.fail("element block " + std::to_string(b) + " has negative counts");
    if (k.count == 0) k.what = {BlockKind::Other, CellKind::kCount};  // nothing to read (NULL blocks, empty ones)
    const std::string label = upper(k.topology) + " (" + std::to_string(k.nodes) + " nodes)";
    if (k.what.kind == BlockKind::Unknown) refused[label] += k.count;
    if (k.what.kind == BlockKind::QuadraticHex) quadratic[label] += k.count;
    if (k.what.kind == BlockKind::Hex) n_hexes += static_cast<std::uint64_t>(k.count);
    if (k.what.kind == BlockKind::Quad) n_quads += static_cast<std::uint64_t>(k.count);
    n_elements += static_cast<std::uint64_t>(k.count);
    blocks.push_back(std::move(k));
  }
  if (!refused.empty())
    ex.fail("elements of unknown type: " + counts_text(refused) + " (hexdual reads all-hex meshes)");
  if (!quadratic.empty())
    ex.fail("quadratic hexahedra: " + counts_text(quadratic) + " (hexdual reads linear 8-node hexes)");
  if (n_hexes > kMaxHexes)
    ex.fail(std::to_string(n_hexes) + " hexes: more than hexdual's 32-bit ids can number");

  // The sets' sizes, for the budget.
  const std::vector<std::int64_t> node_set_ids = entity_ids(ex, EX_NODE_SET, init.num_node_sets, "node set");
  const std::vector<std::int64_t> side_set_ids = entity_ids(ex, EX_SIDE_SET, init.num_side_sets, "side set");
  std::vector<std::int64_t> node_set_sizes, side_set_sizes;
  std::uint64_t set_entries = 0;
  for (const auto& [ids, sizes, type, what] :
       {std::tuple{&node_set_ids, &node_set_sizes, EX_NODE_SET, "node set "},
        std::tuple{&side_set_ids, &side_set_sizes, EX_SIDE_SET, "side set "}}) {
    for (const std::int64_t s : *ids) {
      std::int64_t n = 0, n_df = 0;
      ex.check(ex_get_set_param(id, type, s, &n, &n_df), std::string("reading ") + what + std::to_string(s));
      if (n < 0) ex.fail(std::string(what) + std::to_string(s) + " has a negative size");
      sizes->push_back(n);
      set_entries = sat_add(set_entries, sat_mul(static_cast<std::uint64_t>(n), 2));
    }
  }
  {
    // The coordinates come in three arrays before they are interleaved, the connectivity
    // of the largest block as int64 before it is narrowed: both counted as values.
    ReadBudget own;
    ReadBudget& budget = own.previous ? *own.previous : own;
    const std::string msg =
        budget.add(n_nodes, n_hexes, sat_add(sat_mul(n_nodes, 3), sat_add(sat_mul(sat_add(n_hexes, n_quads), 8), set_entries)));
    if (!msg.empty()) ex.fail(msg);
  }

  RawMesh raw;
  {
    std::vector<double> x(n_nodes), y(n_nodes), z(n_nodes);
    if (n_nodes > 0) ex.check(ex_get_coord(id, x.data(), y.data(), z.data()), "reading the coordinates");
    raw.points.resize(n_nodes);
    for (std::size_t i = 0; i < n_nodes; ++i) {
      if (!std::isfinite(x[i]) || !std::isfinite(y[i]) || !std::isfinite(z[i]))
        ex.fail("node " + std::to_string(i + 1) + " has a non-finite coordinate (" + short_number(x[i]) + ", " +
                short_number(y[i]) + ", " + short_number(z[i]) + ")");
      raw.points[i] = Vec3{x[i], y[i], z[i]};
    }
  }

  // The hexes, and the cell of every element (the sets name elements 1..num_elem).
  constexpr std::uint32_t kNoCell = 0xFFFFFFFF;
  std::vector<std::uint32_t> cell_of_element(static_cast<std::size_t>(n_elements), kNoCell);
  raw.cells.reserve(static_cast<std::size_t>(n_hexes));
  Attribute block_attr;
  block_attr.name = keys::exodus_block.name;
  AttributeValues<std::int32_t> block_of_hex;
  block_of_hex.reserve(static_cast<std::size_t>(n_hexes));
  const std::vector<std::string> block_names = entity_names(ex, EX_ELEM_BLOCK, blocks.size(), name_length);
  MixedCells mixed("element");  // the quads by their file element number (1-based)
  std::uint64_t element = 0;
  for (std::size_t bi = 0; bi < blocks.size(); ++bi) {
    const Block& b = blocks[bi];
    if (b.what.kind == BlockKind::Other) {
      if (b.what.cell != CellKind::kCount) mixed.count(b.what.cell, static_cast<std::uint64_t>(b.count));
      element += static_cast<std::uint64_t>(b.count);
      continue;
    }
    const bool quads = b.what.kind == BlockKind::Quad;
    const std::int32_t block32 = id32(ex, b.id, "element block");
    if (!block_names[bi].empty()) {
      if (quads) mixed.name(block32, block_names[bi]);
      else raw.block_names.push_back({block32, block_names[bi]});
    }
    const std::size_t per = quads ? 4 : 8;
    std::vector<std::int64_t> conn(static_cast<std::size_t>(b.count) * per);
    ex.check(ex_get_conn(id, EX_ELEM_BLOCK, b.id, conn.data(), nullptr, nullptr),
             "reading the connectivity of element block " + std::to_string(b.id));
    for (std::int64_t e = 0; e < b.count; ++e, ++element) {
      HexCell c;
      for (std::size_t k = 0; k < per; ++k) {
        const std::int64_t v = conn[static_cast<std::size_t>(e) * per + k];
        if (v < 1 || static_cast<std::uint64_t>(v) > n_nodes)
          ex.fail("element " + std::to_string(e + 1) + " of block " + std::to_string(b.id) + " refers to node " +
                  std::to_string(v) + ", out of range [1, " + std::to_string(n_nodes) + "]");
        c[k] = static_cast<std::uint32_t>(v - 1);
      }
      if (quads) {
        mixed.add_quad({c[0], c[1], c[2], c[3]}, block32, element + 1);
        continue;
      }
      cell_of_element[element] = static_cast<std::uint32_t>(raw.cells.size());
      raw.cells.push_back(c);
      block_of_hex.push_back(block32);
    }
  }
  block_attr.values = std::move(block_of_hex);
  raw.cell_data.push_back(std::move(block_attr));
  mixed.finish(path, raw);  // refuses or drops 3-D cells, quads to side sets, the notes
  raw.notes.push_back(unread_variables(ex));
  if (raw.notes.back().empty()) raw.notes.pop_back();
  const std::size_t n_quad_sets = raw.side_sets.size();

  const std::vector<std::string> node_set_names = entity_names(ex, EX_NODE_SET, node_set_ids.size(), name_length);
  for (std::size_t i = 0; i < node_set_ids.size(); ++i) {
    const std::int64_t s = node_set_ids[i];
    std::vector<std::int64_t> nodes(static_cast<std::size_t>(node_set_sizes[i]));
    if (!nodes.empty()) ex.check(ex_get_set(id, EX_NODE_SET, s, nodes.data(), nullptr), "reading node set " + std::to_string(s));
    NodeSet set{id32(ex, s, "node set"), node_set_names[i], {}};
    set.vertices.reserve(nodes.size());
    for (const std::int64_t v : nodes) {
      if (v < 1 || static_cast<std::uint64_t>(v) > n_nodes)
        ex.fail("node set " + std::to_string(s) + " names node " + std::to_string(v) + ", out of range [1, " +
                std::to_string(n_nodes) + "]");
      set.vertices.push_back(VertexId(static_cast<std::uint32_t>(v - 1)));
    }
    raw.node_sets.push_back(std::move(set));
  }

  const std::vector<std::string> side_set_names = entity_names(ex, EX_SIDE_SET, side_set_ids.size(), name_length);
  for (std::size_t i = 0; i < side_set_ids.size(); ++i) {
    const std::int64_t s = side_set_ids[i];
    const auto n = static_cast<std::size_t>(side_set_sizes[i]);
    std::vector<std::int64_t> elems(n), sides(n);
    if (n > 0) ex.check(ex_get_set(id, EX_SIDE_SET, s, elems.data(), sides.data()), "reading side set " + std::to_string(s));
    SideSet set{id32(ex, s, "side set"), side_set_names[i], {}};
    set.faces.reserve(n);
    for (std::size_t j = 0; j < n; ++j) {
      if (elems[j] < 1 || static_cast<std::uint64_t>(elems[j]) > n_elements)
        ex.fail("side set " + std::to_string(s) + " names element " + std::to_string(elems[j]) + ", out of range [1, " +
                std::to_string(n_elements) + "]");
      const std::uint32_t cell = cell_of_element[static_cast<std::size_t>(elems[j] - 1)];
      if (cell == kNoCell) continue;  // a side of a skipped (0-2-D) element
      if (sides[j] < 1 || sides[j] > 6)
        ex.fail("side set " + std::to_string(s) + " names side " + std::to_string(sides[j]) + " of element " +
                std::to_string(elems[j]) + ": a hex has sides 1 to 6");
      set.faces.push_back(half_face(HexId(cell), kExodusSideFace[static_cast<std::size_t>(sides[j] - 1)]));
    }
    // A quad block of the same id: one set, the file's side-set name first.
    const auto same = std::find_if(raw.side_sets.begin(), raw.side_sets.begin() + static_cast<std::ptrdiff_t>(n_quad_sets),
                                   [&](const SideSet& q) { return q.id == set.id; });
    if (same == raw.side_sets.begin() + static_cast<std::ptrdiff_t>(n_quad_sets)) {
      raw.side_sets.push_back(std::move(set));
      continue;
    }
    same->faces.insert(same->faces.end(), set.faces.begin(), set.faces.end());
    if (!set.name.empty()) same->name = std::move(set.name);
  }
  normalise(raw.side_sets);
  return raw;
}

void write_exodus(const HexMesh& mesh, const std::string& path) {
  OutputFile file(path);
  if (file.direct())
    throw Error(escape_text(path, 200) + ": Exodus II is written to files only (the NetCDF library seeks): not to a pipe, "
                                         "a device or standard output");
  const std::size_t nv = mesh.n_vertices(), nh = mesh.n_hexes();
  // The blocks: by "exodus_block" when the mesh has it (int32, 1 component), else one.
  std::vector<std::int32_t> block_of(nh, 1);
  if (const Attribute* a = mesh.hex_attributes().find(keys::exodus_block); a && a->is_int() && a->components == 1) {
    const auto& v = std::get<AttributeValues<std::int32_t>>(a->values);
    std::copy(v.begin(), v.end(), block_of.begin());
  }
  std::vector<std::int32_t> ids(block_of.begin(), block_of.end());
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  // File element (0-based) of each hex: block by block, each in the mesh's order.
  std::vector<std::int64_t> element_of(nh);
  std::vector<std::vector<std::int64_t>> conn(ids.size());
  {
    std::vector<std::size_t> count(ids.size(), 0);
    std::vector<std::size_t> block_index(nh);
    for (std::size_t h = 0; h < nh; ++h) {
      block_index[h] = static_cast<std::size_t>(std::lower_bound(ids.begin(), ids.end(), block_of[h]) - ids.begin());
      ++count[block_index[h]];
    }
    std::vector<std::int64_t> first(ids.size(), 0);
    for (std::size_t b = 1; b < ids.size(); ++b) first[b] = first[b - 1] + static_cast<std::int64_t>(count[b - 1]);
    for (std::size_t b = 0; b < ids.size(); ++b) conn[b].reserve(8 * count[b]);
    for (std::size_t h = 0; h < nh; ++h) {
      const std::size_t b = block_index[h];
      element_of[h] = first[b] + static_cast<std::int64_t>(conn[b].size() / 8);
      for (const std::uint32_t v : mesh.cell(HexId(static_cast<std::uint32_t>(h)))) conn[b].push_back(std::int64_t{v} + 1);
    }
  }
  std::size_t longest = 32;
  for (const SideSet& s : mesh.side_sets()) longest = std::max(longest, s.name.size());
  for (const NodeSet& s : mesh.node_sets()) longest = std::max(longest, s.name.size());
  for (const BlockName& b : mesh.block_names()) longest = std::max(longest, b.name.size());

  {
    const std::lock_guard lock(library_mutex());
    quiet_library();
    int cpu_word = 8, io_word = 8;
    // 64-bit integers on disk only when 32 bits cannot number the nodes (they need netCDF-4).
    const bool big = nv > 0x7FFFFFFF || 8 * nh > 0x7FFFFFFF;
    const int mode = EX_CLOBBER | EX_ALL_INT64_API | (big ? EX_ALL_INT64_DB | EX_NETCDF4 : 0);
    const int id = ex_create(file.written_path().c_str(), mode, &cpu_word, &io_word);
    if (id < 0) throw Error(escape_text(path, 200) + ": cannot create an Exodus II file: " + library_error());
    ExodusFile ex(path, id, true);
    ex_set_max_name_length(id, static_cast<int>(std::min<std::size_t>(longest, 256)));
    ex_init_params init{};
    std::strncpy(init.title, "hexdual", MAX_LINE_LENGTH);
    init.num_dim = 3;
    init.num_nodes = static_cast<std::int64_t>(nv);
    init.num_elem = static_cast<std::int64_t>(nh);
    init.num_elem_blk = nh ? static_cast<std::int64_t>(ids.size()) : 0;
    init.num_node_sets = static_cast<std::int64_t>(mesh.node_sets().size());
    init.num_side_sets = static_cast<std::int64_t>(mesh.side_sets().size());
    ex.check(ex_put_init_ext(id, &init), "writing the header");
    // The library takes a repeated id and writes two sets that readers cannot tell apart.
    if (const auto d = repeated_id(mesh.side_sets()))
      ex.fail("two side sets have the id " + std::to_string(*d) + ": Exodus II set ids are unique");
    if (const auto d = repeated_id(mesh.node_sets()))
      ex.fail("two node sets have the id " + std::to_string(*d) + ": Exodus II set ids are unique");
    {
      std::vector<std::int32_t> set_ids;
      for (const NodeSet& s : mesh.node_sets()) set_ids.push_back(s.id);
      std::sort(set_ids.begin(), set_ids.end());
      if (const auto d = std::adjacent_find(set_ids.begin(), set_ids.end()); d != set_ids.end())
        ex.fail("two node sets have the id " + std::to_string(*d) + ": Exodus II set ids are unique");
    }
    {
      std::vector<double> x(nv), y(nv), z(nv);
      const auto pts = mesh.points();
      for (std::size_t i = 0; i < nv; ++i) {
        x[i] = pts[i].x;
        y[i] = pts[i].y;
        z[i] = pts[i].z;
      }
      if (nv) ex.check(ex_put_coord(id, x.data(), y.data(), z.data()), "writing the coordinates");
      char cx[] = "x", cy[] = "y", cz[] = "z";
      char* names[] = {cx, cy, cz};
      ex.check(ex_put_coord_names(id, names), "writing the coordinate names");
    }
    if (nh)
      for (std::size_t b = 0; b < ids.size(); ++b) {
        ex.check(ex_put_block(id, EX_ELEM_BLOCK, ids[b], "HEX8", static_cast<std::int64_t>(conn[b].size() / 8), 8, 0, 0, 0),
                 "writing element block " + std::to_string(ids[b]));
        ex.check(ex_put_conn(id, EX_ELEM_BLOCK, ids[b], conn[b].data(), nullptr, nullptr),
                 "writing the connectivity of element block " + std::to_string(ids[b]));
        const auto named = std::find_if(mesh.block_names().begin(), mesh.block_names().end(),
                                        [&](const BlockName& n) { return n.id == ids[b]; });
        if (named != mesh.block_names().end() && !named->name.empty())
          ex.check(ex_put_name(id, EX_ELEM_BLOCK, ids[b], named->name.c_str()), "naming element block " + std::to_string(ids[b]));
      }
    for (const NodeSet& s : mesh.node_sets()) {
      ex.check(ex_put_set_param(id, EX_NODE_SET, s.id, static_cast<std::int64_t>(s.vertices.size()), 0),
               "writing node set " + std::to_string(s.id));
      std::vector<std::int64_t> nodes;
      nodes.reserve(s.vertices.size());
      for (const VertexId v : s.vertices) nodes.push_back(std::int64_t{v.value} + 1);
      if (!nodes.empty())
        ex.check(ex_put_set(id, EX_NODE_SET, s.id, nodes.data(), nullptr), "writing node set " + std::to_string(s.id));
      if (!s.name.empty()) ex.check(ex_put_name(id, EX_NODE_SET, s.id, s.name.c_str()), "naming node set " + std::to_string(s.id));
    }
    // The inverse of kExodusSideFace.
    std::array<std::int64_t, 6> side_of_face{};
    for (std::size_t s = 0; s < 6; ++s) side_of_face[static_cast<std::size_t>(kExodusSideFace[s])] = static_cast<std::int64_t>(s + 1);
    for (const SideSet& s : mesh.side_sets()) {
      ex.check(ex_put_set_param(id, EX_SIDE_SET, s.id, static_cast<std::int64_t>(s.faces.size()), 0),
               "writing side set " + std::to_string(s.id));
      std::vector<std::int64_t> elems, sides;
      elems.reserve(s.faces.size());
      sides.reserve(s.faces.size());
      for (const HalfFaceId hf : s.faces) {
        elems.push_back(element_of[hex_of(hf).idx()] + 1);
        sides.push_back(side_of_face[static_cast<std::size_t>(local_face_of(hf))]);
      }
      if (!elems.empty())
        ex.check(ex_put_set(id, EX_SIDE_SET, s.id, elems.data(), sides.data()), "writing side set " + std::to_string(s.id));
      if (!s.name.empty()) ex.check(ex_put_name(id, EX_SIDE_SET, s.id, s.name.c_str()), "naming side set " + std::to_string(s.id));
    }
    ex.close();
  }
  file.commit();
}

}  // namespace hexdual::io
