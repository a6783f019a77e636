// The half-face kernel on small meshes whose counts are known by hand.
#include <catch2/catch.hpp>

#include "hexdual/core/error.hpp"
#include "hexdual/core/hex_mesh.hpp"

using namespace hexdual;

namespace {
// An nx*ny*nz lattice built here independently of core/grid (vertex (i,j,k) ->
// i + (nx+1)*(j + (ny+1)*k)).
HexMesh lattice(int nx, int ny, int nz) {
  std::vector<Vec3> pts;
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) pts.push_back({double(i), double(j), double(k)});
  auto id = [&](int i, int j, int k) { return static_cast<std::uint32_t>(i + (nx + 1) * (j + (ny + 1) * k)); };
  std::vector<HexCell> cells;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        cells.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                         id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
  return HexMesh(std::move(pts), std::move(cells));
}
}  // namespace

TEST_CASE("lattice counts", "[core][mesh]") {
  const int nx = 3, ny = 4, nz = 5;
  const HexMesh m = lattice(nx, ny, nz);
  CHECK(m.n_hexes() == 60);
  CHECK(m.n_vertices() == 4 * 5 * 6);
  // faces normal to x: (nx+1)*ny*nz, etc.
  CHECK(m.n_faces() == std::size_t((nx + 1) * ny * nz + nx * (ny + 1) * nz + nx * ny * (nz + 1)));
  CHECK(m.n_edges() == std::size_t(nx * (ny + 1) * (nz + 1) + (nx + 1) * ny * (nz + 1) + (nx + 1) * (ny + 1) * nz));
  CHECK(m.n_boundary_faces() == std::size_t(2 * (nx * ny + ny * nz + nx * nz)));
}

TEST_CASE("half-face adjacency is an involution and faces are shared", "[core][mesh]") {
  const HexMesh m = lattice(3, 3, 3);
  for (std::uint32_t hf = 0; hf < m.n_half_faces(); ++hf) {
    const HalfFaceId h(hf);
    if (m.is_boundary(h)) continue;
    CHECK(m.opposite(m.opposite(h)) == h);
    CHECK(m.face(h) == m.face(m.opposite(h)));
    CHECK(local_face_of(m.opposite(h)) == hex::opposite_face(local_face_of(h)));
  }
  for (std::uint32_t f = 0; f < m.n_faces(); ++f) CHECK(m.face(m.face_half_face(FaceId(f))) == FaceId(f));
}

TEST_CASE("edge fans: interior edges have 4 hexes in a cycle, boundary edges open fans", "[core][mesh]") {
  const HexMesh m = lattice(3, 3, 3);
  std::size_t interior = 0;
  for (std::uint32_t e = 0; e < m.n_edges(); ++e) {
    const EdgeId id(e);
    const auto fan = m.edge_fan(id);
    CHECK(fan.size() == m.edge_valence(id));
    for (const auto& s : fan) CHECK(m.edge(s.hex, s.local_edge) == id);
    if (!m.is_boundary(id)) {
      ++interior;
      CHECK(fan.size() == 4);
    }
  }
  // interior edges of a 3^3 lattice: parallel to x: 3 * 2 * 2, times 3 axes
  CHECK(interior == 36);
}

TEST_CASE("build errors name the offending hex", "[core][mesh][errors]") {
  std::vector<Vec3> pts(12);
  SECTION("id out of range") {
    try {
      HexMesh m(pts, {{0, 1, 2, 3, 4, 5, 6, 12}});
      FAIL("no error");
    } catch (const TopologyError& e) {
      CHECK(e.kind() == TopologyError::Kind::IdOutOfRange);
      CHECK(std::string(e.what()).find("hex 0") != std::string::npos);
    }
  }
  SECTION("repeated node") {
    try {
      HexMesh m(pts, {{0, 1, 2, 3, 4, 5, 6, 7}, {0, 1, 2, 3, 4, 5, 6, 6}});
      FAIL("no error");
    } catch (const TopologyError& e) {
      CHECK(e.kind() == TopologyError::Kind::RepeatedNode);
      CHECK(e.hex() == 1);
    }
  }
  SECTION("face used three times") {
    std::vector<Vec3> p(16);
    try {
      // Hexes 1 and 2 both sit on the top face of hex 0.
      HexMesh m(p, {{0, 1, 2, 3, 4, 5, 6, 7}, {4, 5, 6, 7, 8, 9, 10, 11}, {4, 5, 6, 7, 12, 13, 14, 15}});
      FAIL("no error");
    } catch (const TopologyError& e) {
      CHECK(e.kind() == TopologyError::Kind::FaceOverShared);
    }
  }
  SECTION("inconsistent orientation") {
    try {
      // Hex 1 lies above hex 0 but lists its nodes mirrored (top face first).
      HexMesh m(pts, {{0, 1, 2, 3, 4, 5, 6, 7}, {8, 9, 10, 11, 4, 5, 6, 7}});
      FAIL("no error");
    } catch (const TopologyError& e) {
      CHECK(e.kind() == TopologyError::Kind::InconsistentOrientation);
    }
  }
}

TEST_CASE("AttributeSet::adopt moves a full array in and refuses a wrong size or a taken name", "[core][mesh][errors]") {
  AttributeSet set;
  set.resize(3);
  AttributeValues<double> v{0.5, 1.5, 2.5};
  const double* storage = v.data();
  const auto got = set.adopt("q", 1, std::move(v));
  CHECK(got.data() == storage);  // moved, not copied
  CHECK(set.get<double>("q")[2] == 2.5);
  AttributeValues<std::int32_t> two{1, 2, 3, 4, 5, 6};
  CHECK(set.adopt("pair", 2, std::move(two)).size() == 6);
  AttributeValues<double> taken{0, 0, 0};
  CHECK_THROWS_WITH(set.adopt("q", 1, std::move(taken)), Catch::Matchers::Contains("exists already"));
  AttributeValues<double> short_one{0, 0};
  CHECK_THROWS_WITH(set.adopt("r", 1, std::move(short_one)), Catch::Matchers::Contains("2 values for 3 entities"));
  CHECK(set.find("r") == nullptr);
}

TEST_CASE("replace_hexes keeps hex attributes and rebuilds topology", "[core][mesh]") {
  HexMesh m = lattice(2, 1, 1);
  auto level = m.hex_attributes().add<std::int32_t>("level");
  level[0] = 7;
  level[1] = 9;
  const auto remap = m.replace_hexes(std::vector<HexId>{HexId(0)}, std::vector<HexCell>{m.cell(HexId(0))});
  CHECK(remap[0] == kInvalidIndex);
  CHECK(remap[1] == 0);
  CHECK(m.n_hexes() == 2);
  CHECK(m.hex_attributes().get<std::int32_t>("level")[0] == 9);
  CHECK(m.hex_attributes().get<std::int32_t>("level")[1] == 0);
  CHECK(m.n_faces() == 11);
}

TEST_CASE("editing carries side sets and node sets with the hexes and vertices they name", "[core][mesh][side_sets]") {
  HexMesh m = lattice(2, 1, 1);  // hexes 0 and 1 side by side in x: 12 points
  m.side_sets().push_back({7, "ends", {half_face(HexId(0), 0), half_face(HexId(1), 1)}});
  m.node_sets().push_back({3, "far", {VertexId(2), VertexId(11)}});
  // Hex 0 removed, its copy appended: hex 1 becomes 0, the copy (in no side set) 1.
  (void)m.replace_hexes(std::vector<HexId>{HexId(0)}, std::vector<HexCell>{m.cell(HexId(0))});
  REQUIRE(m.side_sets().size() == 1);
  CHECK(m.side_sets()[0].id == 7);
  CHECK(m.side_sets()[0].name == "ends");
  CHECK(m.side_sets()[0].faces == std::vector<HalfFaceId>{half_face(HexId(0), 1)});
  CHECK(m.node_sets()[0].vertices == std::vector<VertexId>{VertexId(2), VertexId(11)});
  // A point no hex uses, in the node set: compaction drops it there too.
  const VertexId extra = m.add_vertex({5, 5, 5});
  m.node_sets()[0].vertices.push_back(extra);
  const auto remap = m.remove_unused_vertices();
  CHECK(remap[extra.idx()] == kInvalidIndex);
  CHECK(m.node_sets()[0].vertices == std::vector<VertexId>{VertexId(2), VertexId(11)});
  CHECK(m.side_sets()[0].faces == std::vector<HalfFaceId>{half_face(HexId(0), 1)});
}
