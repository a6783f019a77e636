// Exodus II (io_exodus.cpp): round trips of blocks, node sets, side sets and coordinates;
// the side numbering against the Exodus II manual's node lists, in files written here
// with the reference library itself; other element types; bad files.
#include <exodusII.h>

#include <algorithm>
#include <cstring>
#include <set>

#include "hexdual/core/budget.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/hex_tables.hpp"
#include "test_io_util.hpp"

using namespace iotest;

namespace {

struct ExoBlock {
  std::int64_t id;
  const char* topology;
  int nodes_per;
  std::vector<std::int64_t> conn;  // 1-based
  const char* name = nullptr;
};
struct ExoSideSet {
  std::int64_t id;
  std::vector<std::int64_t> elems, sides;
  const char* name = nullptr;
};

// A file written by the Exodus library directly (not by hexdual's writer).
void write_exo(const std::string& path, int dim, const std::vector<double>& x, const std::vector<double>& y,
               const std::vector<double>& z, const std::vector<ExoBlock>& blocks, const std::vector<ExoSideSet>& sides = {}) {
  int cpu = 8, io = 8;
  const int id = ex_create(path.c_str(), EX_CLOBBER | EX_ALL_INT64_API, &cpu, &io);
  REQUIRE(id >= 0);
  std::int64_t n_elem = 0;
  for (const ExoBlock& b : blocks) n_elem += static_cast<std::int64_t>(b.conn.size()) / b.nodes_per;
  REQUIRE(ex_put_init(id, "test", dim, static_cast<std::int64_t>(x.size()), n_elem, static_cast<std::int64_t>(blocks.size()), 0,
                      static_cast<std::int64_t>(sides.size())) >= 0);
  REQUIRE(ex_put_coord(id, x.data(), y.data(), dim == 3 ? z.data() : nullptr) >= 0);
  for (const ExoBlock& b : blocks) {
    REQUIRE(ex_put_block(id, EX_ELEM_BLOCK, b.id, b.topology, static_cast<std::int64_t>(b.conn.size()) / b.nodes_per,
                         b.nodes_per, 0, 0, 0) >= 0);
    REQUIRE(ex_put_conn(id, EX_ELEM_BLOCK, b.id, b.conn.data(), nullptr, nullptr) >= 0);
    if (b.name) REQUIRE(ex_put_name(id, EX_ELEM_BLOCK, b.id, b.name) >= 0);
  }
  for (const ExoSideSet& s : sides) {
    REQUIRE(ex_put_set_param(id, EX_SIDE_SET, s.id, static_cast<std::int64_t>(s.elems.size()), 0) >= 0);
    REQUIRE(ex_put_set(id, EX_SIDE_SET, s.id, s.elems.data(), s.sides.data()) >= 0);
    if (s.name) REQUIRE(ex_put_name(id, EX_SIDE_SET, s.id, s.name) >= 0);
  }
  REQUIRE(ex_close(id) >= 0);
}

// The unit cube's 8 nodes in Exodus HEX8 (= VTK) order.
const std::vector<double> kCubeX{0, 1, 1, 0, 0, 1, 1, 0}, kCubeY{0, 0, 1, 1, 0, 0, 1, 1}, kCubeZ{0, 0, 0, 0, 1, 1, 1, 1};
std::vector<std::int64_t> cube_conn() { return {1, 2, 3, 4, 5, 6, 7, 8}; }

std::string read_error(const std::string& path) {
  try {
    (void)read_mesh(path);
  } catch (const ParseError& e) {
    return e.what();
  }
  FAIL("no ParseError for " << path);
  return {};
}

}  // namespace

TEST_CASE("Exodus: the extensions and names select the format", "[core][io][exodus]") {
  for (const char* p : {"a.exo", "a.e", "a.ex2", "a.g", "a.gen", "A.EXO"}) CHECK(format_from_path(p) == MeshFormat::Exodus);
  CHECK(format_from_name("exodus") == MeshFormat::Exodus);
  CHECK(format_from_name("exo") == MeshFormat::Exodus);
  CHECK(std::string(format_title(MeshFormat::Exodus)) == "Exodus II");
}

TEST_CASE("Exodus: hex sides 1-6 are the manual's node lists", "[core][io][exodus]") {
  // One cube, six side sets: set s holds side s of element 1. The Exodus II manual's table
  // (side 1 = nodes 1,2,6,5; ...; 6 = 5,6,7,8) is typed here, not taken from the reader.
  const std::vector<std::vector<int>> manual{{1, 2, 6, 5}, {2, 3, 7, 6}, {3, 4, 8, 7}, {1, 5, 8, 4}, {1, 4, 3, 2}, {5, 6, 7, 8}};
  std::vector<ExoSideSet> sets;
  for (std::int64_t s = 1; s <= 6; ++s) sets.push_back({10 + s, {1}, {s}});
  const std::string path = tmp("sides.exo");
  write_exo(path, 3, kCubeX, kCubeY, kCubeZ, {{1, "HEX8", 8, cube_conn()}}, sets);
  const HexMesh m = read_mesh(path);
  REQUIRE(m.side_sets().size() == 6);
  for (std::size_t s = 0; s < 6; ++s) {
    const SideSet& set = m.side_sets()[s];
    CHECK(set.id == static_cast<std::int32_t>(11 + s));
    REQUIRE(set.faces.size() == 1);
    const int f = local_face_of(set.faces[0]);
    std::set<std::uint32_t> corners, expected;
    for (int k = 0; k < 4; ++k) corners.insert(m.cell(HexId(0))[static_cast<std::size_t>(hex::kFaceCorners[f][k])]);
    for (int node : manual[s]) expected.insert(static_cast<std::uint32_t>(node - 1));
    CHECK(corners == expected);
  }
  // Written back, each set names the same side: read by the library itself.
  const std::string out = tmp("sides_out.exo");
  write_mesh(m, out);
  int cpu = 8, io = 0;
  float version = 0;
  const int id = ex_open(out.c_str(), EX_READ | EX_ALL_INT64_API, &cpu, &io, &version);
  REQUIRE(id >= 0);
  for (std::int64_t s = 1; s <= 6; ++s) {
    std::int64_t elem = 0, side = 0;
    REQUIRE(ex_get_set(id, EX_SIDE_SET, 10 + s, &elem, &side) >= 0);
    CHECK(elem == 1);
    CHECK(side == s);
  }
  ex_close(id);
}

TEST_CASE("Exodus: a 2x2x2 grid with two blocks, a side set and a node set round-trips", "[core][io][exodus]") {
  HexMesh m = box_grid({2, 2, 2}, {2, 2, 2});
  // Blocks interleaved in the mesh's order: x < 1 is block 20, x > 1 block 10.
  auto block = m.hex_attributes().add(keys::exodus_block);
  std::vector<std::uint32_t> file_order_10, file_order_20;
  for (std::uint32_t h = 0; h < m.n_hexes(); ++h) {
    const bool low = m.point(VertexId(m.cell(HexId(h))[0])).x < 0.5;
    block[h] = low ? 20 : 10;
    (low ? file_order_20 : file_order_10).push_back(h);
  }
  // The bottom (z = 0): 4 faces, 9 nodes, found from the coordinates.
  SideSet bottom{7, "bottom", {}};
  for (std::uint32_t h = 0; h < m.n_hexes(); ++h)
    if (m.point(VertexId(m.cell(HexId(h))[0])).z < 0.5) bottom.faces.push_back(half_face(HexId(h), 4));
  NodeSet bottom_nodes{3, "bottom_nodes", {}};
  for (std::uint32_t v = 0; v < m.n_vertices(); ++v)
    if (m.point(VertexId(v)).z == 0) bottom_nodes.vertices.push_back(VertexId(v));
  REQUIRE(bottom.faces.size() == 4);
  REQUIRE(bottom_nodes.vertices.size() == 9);
  m.side_sets().push_back(bottom);
  m.node_sets().push_back(bottom_nodes);
  m.node_sets().push_back({4, "", {}});  // an empty set keeps its id

  const std::string path = tmp("grid.exo");
  write_mesh(m, path);
  const HexMesh r = read_mesh(path);
  // The file holds block 10 then block 20 (ascending ids), each in the mesh's order.
  std::vector<std::uint32_t> order = file_order_10;
  order.insert(order.end(), file_order_20.begin(), file_order_20.end());
  REQUIRE(r.n_hexes() == 8);
  REQUIRE(r.n_vertices() == 27);
  for (std::uint32_t v = 0; v < 27; ++v) CHECK(r.point(VertexId(v)) == m.point(VertexId(v)));  // exactly
  const auto rb = r.hex_attributes().get(keys::exodus_block);
  for (std::uint32_t i = 0; i < 8; ++i) {
    CHECK(r.cell(HexId(i)) == m.cell(HexId(order[i])));
    CHECK(rb[i] == (i < 4 ? 10 : 20));
  }
  REQUIRE(r.side_sets().size() == 1);
  CHECK(r.side_sets()[0].id == 7);
  CHECK(r.side_sets()[0].name == "bottom");
  REQUIRE(r.side_sets()[0].faces.size() == 4);
  for (const HalfFaceId hf : r.side_sets()[0].faces)
    for (int k = 0; k < 4; ++k)
      CHECK(r.point(VertexId(r.cell(hex_of(hf))[static_cast<std::size_t>(hex::kFaceCorners[local_face_of(hf)][k])])).z == 0);
  REQUIRE(r.node_sets().size() == 2);
  CHECK(r.node_sets()[0] == bottom_nodes);
  CHECK(r.node_sets()[1].id == 4);
  CHECK(r.node_sets()[1].vertices.empty());
  // Only exodus_block is carried: the grid's ijk is a listed loss.
  const auto losses = attribute_losses(m, MeshFormat::Exodus);
  REQUIRE(losses.size() == 1);
  CHECK(losses[0].find("'ijk'") != std::string::npos);
  CHECK(attribute_losses(r, MeshFormat::Exodus).empty());
}

TEST_CASE("Exodus: a mesh without exodus_block is one block of id 1, an empty mesh is written", "[core][io][exodus]") {
  const HexMesh m = box_grid({3, 1, 1});
  const std::string path = tmp("one_block.exo");
  write_mesh(m, path);
  const HexMesh r = read_mesh(path);
  REQUIRE(r.n_hexes() == 3);
  for (const std::int32_t b : r.hex_attributes().get(keys::exodus_block)) CHECK(b == 1);
  const std::string empty = tmp("empty.exo");
  write_mesh(HexMesh(), empty);
  CHECK(read_mesh(empty).n_hexes() == 0);
}

namespace {
// The 1-based nodes of a half-face of `m`.
std::set<std::uint32_t> face_nodes_1(const HexMesh& m, HalfFaceId hf) {
  std::set<std::uint32_t> out;
  for (int k = 0; k < 4; ++k)
    out.insert(m.cell(hex_of(hf))[static_cast<std::size_t>(hex::kFaceCorners[local_face_of(hf)][k])] + 1);
  return out;
}
}  // namespace

TEST_CASE("Exodus: quad and shell blocks become side sets, other 2-D/1-D blocks are skipped with a count",
          "[core][io][exodus][mixed]") {
  // Element 1: a QUAD4 block 5 "floor" on the cube's bottom (nodes 1,4,3,2); element 2
  // the cube (block 9 "solid"); element 3 a SHELL4 block 2 on its x+ side (nodes
  // 2,3,7,6); elements 4-5 a TRI3 block, element 6 a BAR2 block. Side set 2 "top" holds
  // side 6 of element 2 (nodes 5,6,7,8) and side 1 of element 1, a quad (dropped).
  const std::string path = tmp("mixed.exo");
  write_exo(path, 3, kCubeX, kCubeY, kCubeZ,
            {{5, "QUAD4", 4, {1, 4, 3, 2}, "floor"},
             {9, "HEX8", 8, cube_conn(), "solid"},
             {2, "SHELL4", 4, {2, 3, 7, 6}, "wall"},
             {7, "TRI3", 3, {1, 2, 3, 1, 3, 4}},
             {8, "BAR2", 2, {1, 2}}},
            {{2, {2, 1}, {6, 1}, "top"}});
  const RawMesh raw = read_raw_mesh(path);
  REQUIRE(raw.cells.size() == 1);
  REQUIRE(raw.notes.size() == 2);
  CHECK(raw.notes[0] == "skipped 1 line and 2 triangles (not hexahedra or boundary quads)");
  CHECK(raw.notes[1] == "2 quads became faces of 2 side sets");
  const HexMesh m = read_mesh(path);
  REQUIRE(m.n_hexes() == 1);
  CHECK(m.hex_attributes().get(keys::exodus_block)[0] == 9);
  REQUIRE(m.block_names() == std::vector<BlockName>{{9, "solid"}});
  // Set 2: the file's side set ("top", its own name) and the shell block 2's face merged.
  REQUIRE(m.side_sets().size() == 2);
  const SideSet& wall_top = m.side_sets()[0].id == 2 ? m.side_sets()[0] : m.side_sets()[1];
  const SideSet& floor = m.side_sets()[0].id == 5 ? m.side_sets()[0] : m.side_sets()[1];
  CHECK(wall_top.id == 2);
  CHECK(wall_top.name == "top");
  REQUIRE(wall_top.faces.size() == 2);
  std::set<std::set<std::uint32_t>> faces{face_nodes_1(m, wall_top.faces[0]), face_nodes_1(m, wall_top.faces[1])};
  CHECK(faces == std::set<std::set<std::uint32_t>>{{5, 6, 7, 8}, {2, 3, 7, 6}});
  CHECK(floor.id == 5);
  CHECK(floor.name == "floor");
  REQUIRE(floor.faces.size() == 1);
  CHECK(face_nodes_1(m, floor.faces[0]) == std::set<std::uint32_t>{1, 2, 3, 4});

  // Written and read back: the quads are now Exodus side sets (side 5 = nodes 1,4,3,2), the
  // hex block keeps its name, read by the library itself.
  const std::string out = tmp("mixed_out.exo");
  write_mesh(m, out);
  CHECK(read_mesh(out).side_sets() == m.side_sets());
  int cpu = 8, io = 0;
  float version = 0;
  const int id = ex_open(out.c_str(), EX_READ | EX_ALL_INT64_API, &cpu, &io, &version);
  REQUIRE(id >= 0);
  char name[64] = {};
  REQUIRE(ex_get_name(id, EX_ELEM_BLOCK, 9, name) >= 0);
  CHECK(std::string(name) == "solid");
  REQUIRE(ex_get_name(id, EX_SIDE_SET, 5, name) >= 0);
  CHECK(std::string(name) == "floor");
  std::int64_t elem = 0, side = 0;
  REQUIRE(ex_get_set(id, EX_SIDE_SET, 5, &elem, &side) >= 0);
  CHECK(elem == 1);
  CHECK(side == 5);
  ex_close(id);
  // Other formats cannot name blocks: said, not silent.
  const auto losses = attribute_losses(m, MeshFormat::Vtu);
  CHECK(std::count(losses.begin(), losses.end(),
                   "element block 9 'solid': only Exodus II keeps element block names: name dropped") == 1);
  CHECK(attribute_losses(m, MeshFormat::Exodus).empty());

  // A quad on no face of the hexes is refused naming its element, unless --hexes-only.
  const std::string loose = tmp("loose_quad.exo");
  write_exo(loose, 3, kCubeX, kCubeY, kCubeZ, {{9, "HEX8", 8, cube_conn()}, {4, "QUAD4", 4, {1, 2, 7, 8}}});
  CHECK(read_error(loose) == loose + ": element 2, a quad on points 0 1 6 7 (0-based), matches no face of the hexahedra");
  ReadOptions hexes_only;
  hexes_only.hexes_only = true;
  const RawMesh kept = read_raw_mesh(loose, hexes_only);
  CHECK(kept.cells.size() == 1);
  CHECK(std::find(kept.notes.begin(), kept.notes.end(),
                  "dropped 1 quads that match no face of the hexahedra kept (--hexes-only)") != kept.notes.end());
}

TEST_CASE("Exodus: tetra, wedge and pyramid blocks are refused by type, or dropped with --hexes-only",
          "[core][io][exodus][mixed]") {
  // Elements: 1 the cube, 2-3 tets, 4 a wedge; side set 1 names side 1 of the cube and
  // side 1 of a tet.
  const std::string tets = tmp("tets.exo");
  write_exo(tets, 3, kCubeX, kCubeY, kCubeZ,
            {{1, "HEX8", 8, cube_conn()}, {2, "TETRA", 4, {1, 2, 3, 5, 1, 3, 4, 5}}, {3, "WEDGE", 6, {1, 2, 3, 5, 6, 7}}},
            {{1, {1, 2}, {1, 1}}});
  CHECK(read_error(tets) ==
        tets + ": 2 tetrahedra and 1 prism beside 1 hexahedron: hexdual reads all-hex meshes (--hexes-only keeps the hexes)");
  ReadOptions hexes_only;
  hexes_only.hexes_only = true;
  const RawMesh raw = read_raw_mesh(tets, hexes_only);
  REQUIRE(raw.cells.size() == 1);
  CHECK(raw.points.size() == 8);
  CHECK(raw.notes == std::vector<std::string>{"dropped 2 tetrahedra and 1 prism (--hexes-only)"});
  REQUIRE(raw.side_sets.size() == 1);
  REQUIRE(raw.side_sets[0].faces.size() == 1);  // the tet's side is dropped with it
  CHECK(hex_of(raw.side_sets[0].faces[0]).idx() == 0);
  // PYRAMID and the PENTA spelling of a wedge count by their kinds too.
  const std::string pyr = tmp("pyramid.exo");
  write_exo(pyr, 3, kCubeX, kCubeY, kCubeZ,
            {{1, "HEX8", 8, cube_conn()}, {2, "PYRAMID5", 5, {1, 2, 3, 4, 5}}, {3, "PENTA6", 6, {1, 2, 3, 5, 6, 7}}});
  CHECK(read_error(pyr).find(": 1 prism and 1 pyramid beside 1 hexahedron") != std::string::npos);
  // An unknown type still refuses the file by its name.
  const std::string odd = tmp("odd.exo");
  write_exo(odd, 3, kCubeX, kCubeY, kCubeZ, {{1, "HEX8", 8, cube_conn()}, {2, "BLOB", 4, {1, 2, 3, 4}}});
  CHECK(read_error(odd) == odd + ": elements of unknown type: 1 BLOB (4 nodes) (hexdual reads all-hex meshes)");
  std::vector<double> x(20, 0.0), y(20, 0.0), z(20, 0.0);
  for (int i = 0; i < 8; ++i) {
    x[static_cast<std::size_t>(i)] = kCubeX[static_cast<std::size_t>(i)];
    y[static_cast<std::size_t>(i)] = kCubeY[static_cast<std::size_t>(i)];
    z[static_cast<std::size_t>(i)] = kCubeZ[static_cast<std::size_t>(i)];
  }
  std::vector<std::int64_t> conn20(20);
  for (int i = 0; i < 20; ++i) conn20[static_cast<std::size_t>(i)] = i + 1;
  const std::string hex20 = tmp("hex20.exo");
  write_exo(hex20, 3, x, y, z, {{1, "HEX20", 20, conn20}});
  CHECK(read_error(hex20).find("quadratic hexahedra: 1 HEX20 (20 nodes)") != std::string::npos);
}

TEST_CASE("Exodus: bad files are one-line errors naming the file", "[core][io][exodus][errors]") {
  // A text file with an Exodus extension.
  const std::string text = tmp("text.exo");
  write_text(text, "this is not a mesh\n");
  CHECK(read_error(text) == text + ": not an Exodus II file: it is neither NetCDF nor HDF5 (netCDF-4) by its first bytes");
  // A directory, a missing file.
  fs::create_directories(tmp("dir.exo"));
  CHECK(read_error(tmp("dir.exo")) == tmp("dir.exo") + ": read error (is a directory)");
  CHECK(read_error(tmp("missing.exo")).rfind(tmp("missing.exo") + ": cannot open", 0) == 0);
  // A 2-D file.
  const std::string flat = tmp("flat.exo");
  write_exo(flat, 2, {0, 1, 1, 0}, {0, 0, 1, 1}, {}, {{1, "QUAD4", 4, {1, 2, 3, 4}}});
  CHECK(read_error(flat) == flat + ": a 2-D Exodus file: hexdual reads 3-D hex meshes");
  // A side that a hex does not have, a node out of range.
  const std::string side7 = tmp("side7.exo");
  write_exo(side7, 3, kCubeX, kCubeY, kCubeZ, {{1, "HEX8", 8, cube_conn()}}, {{1, {1}, {7}}});
  CHECK(read_error(side7).find("side set 1 names side 7 of element 1: a hex has sides 1 to 6") != std::string::npos);
  // Truncated at several lengths (a classic NetCDF file as hexdual writes it): an error, never a crash.
  const std::string good = tmp("good.exo");
  write_mesh(box_grid({2, 2, 2}), good);
  const std::string bytes = read_text(good);
  for (const std::size_t cut : {std::size_t{0}, std::size_t{3}, std::size_t{100}, bytes.size() / 2, bytes.size() - 1}) {
    const std::string t = tmp("cut.exo");
    write_text(t, bytes.substr(0, cut));
    bool threw = false;
    try {
      (void)read_mesh(t);
    } catch (const Error& e) {
      threw = true;
      CHECK(std::string(e.what()).rfind(t + ": ", 0) == 0);
      CHECK(std::string(e.what()).find('\n') == std::string::npos);
    }
    CHECK(threw);
  }
  // From memory: refused (the library reads by path).
  CHECK_THROWS_AS(read_mesh_buffer(bytes, MeshFormat::Auto, "mem.exo"), ParseError);
}

TEST_CASE("Exodus: a failed write leaves no file, a pipe is refused", "[core][io][exodus][errors]") {
  HexMesh m = box_grid({1, 1, 1});
  m.side_sets().push_back({1, "a", {half_face(HexId(0), 0)}});
  m.side_sets().push_back({1, "b", {half_face(HexId(0), 1)}});  // the same id twice: the library refuses
  const std::string path = tmp("dup.exo");
  CHECK_THROWS_AS(write_mesh(m, path), Error);
  CHECK(!fs::exists(path));
  for (const auto& entry : fs::directory_iterator(scratch())) CHECK(entry.path().string().find("dup.exo.tmp") == std::string::npos);
  WriteOptions o;
  o.format = MeshFormat::Exodus;
  try {
    write_mesh(box_grid({1, 1, 1}), "-", o);
    FAIL("written to stdout");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("files only") != std::string::npos);
  }
}

TEST_CASE("Exodus: the counts a file declares are checked against the memory budget first", "[core][io][exodus][errors]") {
  // A header declaring 10 million nodes and hexes, with no data written (netCDF-4 leaves
  // unwritten variables out of the file, so it stays small; classic NetCDF fills them).
  const std::string path = tmp("huge.exo");
  int cpu = 8, io = 8;
  const int id = ex_create(path.c_str(), EX_CLOBBER | EX_ALL_INT64_API | EX_NETCDF4, &cpu, &io);
  REQUIRE(id >= 0);
  REQUIRE(ex_put_init(id, "huge", 3, 10'000'000, 10'000'000, 1, 0, 0) >= 0);
  REQUIRE(ex_put_block(id, EX_ELEM_BLOCK, 1, "HEX8", 10'000'000, 8, 0, 0, 0) >= 0);
  REQUIRE(ex_close(id) >= 0);
  REQUIRE(fs::file_size(path) < 100'000);
  struct LimitGuard {
    LimitGuard() { set_memory_limit(std::uint64_t{1} << 30); }
    ~LimitGuard() { set_memory_limit(0); }
  } guard;
  const std::string e = read_error(path);
  // mesh_bytes: 10^7 x (24 + 320) bytes, and 11 x 10^7 values (3 coordinates, 8 corners
  // per node and hex) x 8 bytes, = 4.3 GB, over the 1 GiB limit.
  CHECK(e.rfind(path + ": the file declares 10000000 points and 10000000 cells with 110000000 attribute values", 0) == 0);
  CHECK(e.find("--max-memory") != std::string::npos);
}

TEST_CASE("Exodus: a file with results says in a note that its variables are not read", "[core][io][exodus]") {
  // The cube written by the library with 2 nodal variables, 1 element variable and 3 time steps.
  const std::string path = tmp("results.exo");
  int cpu = 8, io = 8;
  const int id = ex_create(path.c_str(), EX_CLOBBER | EX_ALL_INT64_API, &cpu, &io);
  REQUIRE(id >= 0);
  REQUIRE(ex_put_init(id, "results", 3, 8, 1, 1, 0, 0) >= 0);
  REQUIRE(ex_put_coord(id, kCubeX.data(), kCubeY.data(), kCubeZ.data()) >= 0);
  REQUIRE(ex_put_block(id, EX_ELEM_BLOCK, 1, "HEX8", 1, 8, 0, 0, 0) >= 0);
  const std::vector<std::int64_t> conn = cube_conn();
  REQUIRE(ex_put_conn(id, EX_ELEM_BLOCK, 1, conn.data(), nullptr, nullptr) >= 0);
  REQUIRE(ex_put_variable_param(id, EX_NODAL, 2) >= 0);
  REQUIRE(ex_put_variable_param(id, EX_ELEM_BLOCK, 1) >= 0);
  const std::vector<double> nodal(8, 1.5), elem(1, 2.5);
  for (int step = 1; step <= 3; ++step) {
    const double t = step;
    REQUIRE(ex_put_time(id, step, &t) >= 0);
    for (int v = 1; v <= 2; ++v) REQUIRE(ex_put_var(id, step, EX_NODAL, v, 0, 8, nodal.data()) >= 0);
    REQUIRE(ex_put_var(id, step, EX_ELEM_BLOCK, 1, 1, 1, elem.data()) >= 0);
  }
  REQUIRE(ex_close(id) >= 0);
  const RawMesh raw = read_raw_mesh(path);
  CHECK(raw.cells.size() == 1);
  CHECK(raw.notes == std::vector<std::string>{
                         "not read: 2 nodal variables and 1 element variable over 3 time steps (hexdual reads the mesh, not results)"});
  // hexdual's own files have none.
  write_mesh(read_mesh(path), tmp("results_out.exo"));
  CHECK(read_raw_mesh(tmp("results_out.exo")).notes.empty());
}
