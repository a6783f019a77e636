// The thesis's template tables: node order, orientation, Table D-1's quality shape,
// and the reader's errors.
#include <unistd.h>
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "hexdual/core/error.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/node_table.hpp"
#include "hexdual/core/quality.hpp"

using namespace hexdual;

namespace {

const std::string three = std::string(HEXDUAL_EXAMPLES) + "/thesis-three-concave-template.txt";
const std::string two = std::string(HEXDUAL_EXAMPLES) + "/thesis-two-concave-template.txt";

// The raw tables, read here with a few lines of independent parsing.
struct Raw {
  std::map<int, bool> has_coords;  // node id -> all three coordinates given
  std::map<int, std::array<double, 3>> coords;
  std::vector<std::array<int, 8>> hexes;
};
Raw raw(const std::string& path) {
  std::ifstream in(path);
  Raw r;
  std::string line, mode;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string first;
    ss >> first;
    if (first == "nodes" || first == "hexes") {
      mode = first;
      continue;
    }
    if (mode == "nodes") {
      std::string x, y, z;
      ss >> x >> y >> z;
      r.has_coords[std::stoi(first)] = x != "nan" && y != "nan" && z != "nan";
      if (r.has_coords[std::stoi(first)]) r.coords[std::stoi(first)] = {std::stod(x), std::stod(y), std::stod(z)};
    } else {
      std::array<int, 8> h{};
      for (int& v : h) ss >> v;
      r.hexes.push_back(h);
    }
  }
  return r;
}

// Whether a hex (node ids in VTK order, all with coordinates) has a flat corner or axis
// triple: three vectors whose determinant is 0 relative to their lengths (within 1e-9),
// or a vector of zero length. Written out here independently of core/quality.cpp: at
// corner c the edges to its three neighbours along the hex's edges, at the centre the
// three sums of parallel edges.
bool has_flat_triple(const Raw& r, const std::array<int, 8>& h) {
  using V = std::array<double, 3>;
  auto at = [&](int corner) { return r.coords.at(h[static_cast<std::size_t>(corner)]); };
  auto sub = [](V a, V b) { return V{a[0] - b[0], a[1] - b[1], a[2] - b[2]}; };
  auto add = [](V a, V b) { return V{a[0] + b[0], a[1] + b[1], a[2] + b[2]}; };
  auto len = [](V a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); };
  auto flat = [&](V a, V b, V c) {
    const double det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
    const double l = len(a) * len(b) * len(c);
    return l == 0 || std::abs(det) <= 1e-9 * l;
  };
  const int nb[8][3] = {{1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7}, {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}};
  for (int c = 0; c < 8; ++c)
    if (flat(sub(at(nb[c][0]), at(c)), sub(at(nb[c][1]), at(c)), sub(at(nb[c][2]), at(c)))) return true;
  const V x1 = add(add(sub(at(1), at(0)), sub(at(2), at(3))), add(sub(at(5), at(4)), sub(at(6), at(7))));
  const V x2 = add(add(sub(at(3), at(0)), sub(at(2), at(1))), add(sub(at(7), at(4)), sub(at(6), at(5))));
  const V x3 = add(add(sub(at(4), at(0)), sub(at(5), at(1))), add(sub(at(6), at(2)), sub(at(7), at(3))));
  return flat(x1, x2, x3);
}

// Number of faces shared by two hexes when node k+4 (k = 0..3) of each hex is taken to
// lie above node (k*dir + rot) mod 4 of the first face.
std::size_t shared_faces(const Raw& r, int rot, int dir) {
  std::map<std::set<int>, int> count;
  for (const auto& h : r.hexes) {
    int top[4];
    for (int k = 0; k < 4; ++k) top[(rot + dir * k + 8) % 4] = h[4 + k];
    ++count[{h[0], h[1], h[2], h[3]}];
    ++count[{h[4], h[5], h[6], h[7]}];
    for (int k = 0; k < 4; ++k) ++count[{h[k], h[(k + 1) % 4], top[(k + 1) % 4], top[k]}];
  }
  std::size_t shared = 0;
  for (const auto& [f, n] : count) shared += n == 2 ? 1 : 0;
  return shared;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("hexdual_test_" + name + "_" + std::to_string(::getpid()));
  std::ofstream(p) << text;
  return p.string();
}

}  // namespace

TEST_CASE("the thesis's node order is VTK order", "[core][node_table]") {
  // Of the 8 ways to put nodes 5-8 above a cyclic 1-2-3-4, only "5 above 1, 6 above 2"
  // makes the hexes fit together: 456 shared faces (+288 boundary = 6*200).
  const Raw r = raw(three);
  REQUIRE(r.hexes.size() == 200);
  // top[(rot + dir*k) % 4] = node 5+k, i.e. node 5+k above node 1+((rot + dir*k) % 4)
  CHECK(shared_faces(r, 0, 1) == 456);
  for (int rot = 0; rot < 4; ++rot)
    for (int dir : {1, -1})
      if (rot != 0 || dir != 1) CHECK(shared_faces(r, rot, dir) < 300);
  CHECK(shared_faces(raw(two), 0, 1) == 39);
}

TEST_CASE("three-concave table: mesh, orientation and Table D-1", "[core][node_table]") {
  const NodeTable t = read_node_table(three);
  CHECK(t.mesh.n_hexes() == 200);
  CHECK(t.mesh.n_vertices() == 369);
  CHECK(t.mesh.n_boundary_faces() == 288);
  CHECK(t.mesh.n_faces() == 456 + 288);
  // As printed, the hexes are already consistent and right-handed.
  CHECK(t.flipped_hexes == 0);
  CHECK_FALSE(t.flipped_globally);

  // Hexes with all 8 coordinates, counted independently in the file.
  const Raw r = raw(three);
  std::size_t complete = 0;
  for (const auto& h : r.hexes) {
    bool ok = true;
    for (int v : h) ok = ok && r.has_coords.at(v);
    complete += ok ? 1 : 0;
  }
  CHECK(complete == 177);
  REQUIRE(t.complete.size() == complete);
  CHECK(t.nodes_without_coordinates == 31);  // nodes 330-360 are missing from Table D-2

  // Table D-1 (200 elements): Ave 0.1708, Std Dev 2.92E-1, Min 0.0000, Max 0.9221.
  // Over the 177 hexes we can evaluate: Ave 0.1596, Std Dev 0.2799, Min 0, Max 0.9198.
  // The 23 hexes that use nodes 330-360 are missing, and the coordinates are printed
  // with two decimals, so the shape (low average, flat corners at 0, a best hex near
  // 0.92) is reproduced, not the digits.
  const QualityTable q = quality_table(t.mesh, t.complete);
  CHECK(q.elements == 177);
  CHECK(q.ave == Approx(0.1596).margin(5e-4));
  CHECK(q.ave == Approx(0.1708).margin(0.02));
  CHECK(q.std == Approx(0.2799).margin(5e-4));
  CHECK(q.min == Approx(0.0).margin(1e-12));
  CHECK(q.max == Approx(0.9198).margin(5e-4));
  CHECK(q.max == Approx(0.9221).margin(0.01));
  CHECK(q.inverted == 0);
  // The flat corners of the table (its Min 0.0000) make those hexes degenerate; counted
  // independently from the printed coordinates.
  std::size_t flat = 0;
  for (const auto& h : r.hexes) {
    bool ok = true;
    for (int v : h) ok = ok && r.has_coords.at(v);
    if (ok && has_flat_triple(r, h)) ++flat;
  }
  CHECK(flat > 0);
  CHECK(q.degenerate == flat);
  CHECK(q.zero_length == 0);
  for (HexId h : t.complete) CHECK(hex_volume(t.mesh.hex_points(h)) > 0);
}

TEST_CASE("two-concave table reads topologically", "[core][node_table]") {
  const NodeTable t = read_node_table(two);
  CHECK(t.mesh.n_hexes() == 21);
  CHECK(t.mesh.n_vertices() == 54);
  CHECK(t.mesh.n_faces() == 39 + 48);
  CHECK(t.mesh.n_boundary_faces() == 48);
  CHECK(t.complete.empty());  // no hex has all 8 of nodes 43-54
  CHECK(t.nodes_without_coordinates == 42);
  CHECK(quality_table(t.mesh).undefined == 21);
}

TEST_CASE("the reader mends mirrored hexes and a mirrored table", "[core][node_table]") {
  // Two unit cubes side by side along x; the second is written mirrored (x flipped).
  const std::string nodes =
      "nodes 12\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n5 0 0 1\n6 1 0 1\n7 1 1 1\n8 0 1 1\n"
      "9 2 0 0\n10 2 1 0\n11 2 0 1\n12 2 1 1\n";
  SECTION("one mirrored hex") {
    const auto p = write_temp("mirror1.txt", "# two hexes\n" + nodes + "hexes 2\n1 1 2 3 4 5 6 7 8\n2 9 2 3 10 11 6 7 12\n");
    const NodeTable t = read_node_table(p);
    CHECK(t.flipped_hexes == 1);
    CHECK_FALSE(t.flipped_globally);
    for (std::uint32_t h = 0; h < 2; ++h) CHECK(hex_volume(t.mesh.hex_points(HexId(h))) == Approx(1.0));
    CHECK(t.mesh.n_boundary_faces() == 10);
  }
  SECTION("all hexes mirrored") {
    const auto p = write_temp("mirror2.txt", nodes + "hexes 2\n1 2 1 4 3 6 5 8 7\n2 9 2 3 10 11 6 7 12\n");
    const NodeTable t = read_node_table(p);
    CHECK(t.flipped_hexes == 0);
    CHECK(t.flipped_globally);
    for (std::uint32_t h = 0; h < 2; ++h) CHECK(hex_volume(t.mesh.hex_points(HexId(h))) == Approx(1.0));
  }
}

TEST_CASE("node table errors name file and line", "[core][node_table]") {
  struct Case {
    const char* name;
    const char* text;
    std::size_t line;
    const char* words;
  };
  const Case cases[] = {
      {"e1.txt", "nodes 2\n1 0 0 0\n2 0 x 0\n", 3, "not a coordinate"},
      {"e2.txt", "nodes 1\n1 0 0\n", 2, "'id x y z'"},
      {"e3.txt", "# c\nnodes 1\n1 0 0 0\nhexes 1\n1 1 1 1 1 1 1 1 9\n", 5, "out of range"},
      {"e4.txt", "nodes 1\n1 0 0 0\n1 0 0 0\n", 3, "expected 'hexes COUNT'"},
      {"e5.txt", "nodes 2\n1 0 0 0\n1 0 0 0\n", 3, "given twice"},
      {"e6.txt", "points 2\n", 1, "expected 'nodes COUNT'"},
      {"e7.txt", "nodes 8\n1 0 0 0\n2 0 0 0\n3 0 0 0\n4 0 0 0\n5 0 0 0\n6 0 0 0\n7 0 0 0\n8 0 0 0\nhexes 1\n"
                 "1 1 2 3 4 5 6 7 7\n", 11, "repeated"},
  };
  for (const auto& c : cases) {
    INFO(c.name);
    const auto p = write_temp(c.name, c.text);
    try {
      (void)read_node_table(p);
      FAIL("no error");
    } catch (const ParseError& e) {
      CHECK(e.line() == c.line);
      CHECK(std::string(e.what()).find(p + ":" + std::to_string(c.line) + ": ") == 0);
      CHECK(std::string(e.what()).find(c.words) != std::string::npos);
    }
  }
}

TEST_CASE("read_any_mesh: a node table for .txt, a mesh file otherwise, a given format wins", "[core][node_table]") {
  // The table: what read_node_table reads (the three-concave table: 200 hexes, 177 with
  // all 8 positions, docs/thesis.md), its findings kept, its own mesh moved out.
  const AnyMesh t = read_any_mesh(three);
  REQUIRE(t.table);
  CHECK(t.mesh.n_hexes() == 200);
  CHECK(t.table->complete.size() == 177);
  CHECK(t.table->mesh.n_hexes() == 0);
  const NodeTable direct = read_node_table(three);
  CHECK(t.table->nodes_without_coordinates == direct.nodes_without_coordinates);
  CHECK(std::vector<HexCell>(t.mesh.cells().begin(), t.mesh.cells().end()) ==
        std::vector<HexCell>(direct.mesh.cells().begin(), direct.mesh.cells().end()));

  // A mesh file: read_mesh's mesh, no table (a 2x3x4 box grid: 24 hexes).
  const auto dir = std::filesystem::temp_directory_path() / ("hexdual_any_mesh_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string vtu = (dir / "m.vtu").string();
  write_mesh(box_grid({2, 3, 4}), vtu);
  const AnyMesh m = read_any_mesh(vtu);
  CHECK_FALSE(m.table);
  CHECK(m.mesh.n_hexes() == 24);

  // A format given: the .txt is read in that format, not as a table (and refused: it is
  // no VTU); a .txt copy of the VTU reads as VTU.
  CHECK_THROWS_AS(read_any_mesh(three, MeshFormat::Vtu), ParseError);
  const std::string txt = (dir / "m.txt").string();
  std::filesystem::copy_file(vtu, txt, std::filesystem::copy_options::overwrite_existing);
  const AnyMesh as_vtu = read_any_mesh(txt, MeshFormat::Vtu);
  CHECK_FALSE(as_vtu.table);
  CHECK(as_vtu.mesh.n_hexes() == 24);
  // An extension that names no format: FormatError (the CLI's exit 2).
  CHECK_THROWS_AS(read_any_mesh((dir / "m.dat").string()), FormatError);
  std::filesystem::remove_all(dir);
}
