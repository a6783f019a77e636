// Gmsh (2.2, 4.1) and MEDIT readers/writers: hand-written fixtures with entity blocks,
// sparse node tags, boundary elements and skipped keywords; round trips; malformed input.
#include "test_io_util.hpp"

using namespace iotest;

TEST_CASE("Gmsh 4.1 fixture: entities, entity blocks, sparse node tags, boundary quads", "[core][io][gmsh]") {
  const HexMesh m = read_mesh(fixture("two_hex_41.msh"));
  check_two_hex(m);
  const auto phys = m.hex_attributes().get<std::int32_t>("gmsh_physical");
  const auto ent = m.hex_attributes().get<std::int32_t>("gmsh_entity");
  CHECK(phys[0] == 100);
  CHECK(phys[1] == 200);
  CHECK(ent[0] == 1);
  CHECK(ent[1] == 2);
  const auto q = m.hex_attributes().get<double>("quality");
  CHECK(q[0] == 0.25);
  CHECK(q[1] == 0.75);
  const auto h = m.vertex_attributes().get<double>("height");
  for (int i = 0; i < 12; ++i) CHECK(h[i] == two_hex_point(i).z);
}

TEST_CASE("Gmsh 2.2 fixture: tags, a line and a quad skipped", "[core][io][gmsh]") {
  const HexMesh m = read_mesh(fixture("two_hex_22.msh"));
  check_two_hex(m);
  const auto phys = m.hex_attributes().get<std::int32_t>("gmsh_physical");
  const auto ent = m.hex_attributes().get<std::int32_t>("gmsh_entity");
  CHECK(phys[0] == 100);
  CHECK(phys[1] == 200);
  CHECK(ent[0] == 1);
  CHECK(ent[1] == 2);
}

TEST_CASE("MEDIT fixture: refs, skipped Corners/Edges/Quadrilaterals/Triangles", "[core][io][medit]") {
  const HexMesh m = read_mesh(fixture("two_hex.mesh"));
  check_two_hex(m);
  const auto href = m.hex_attributes().get<std::int32_t>("medit_ref");
  CHECK(href[0] == 7);
  CHECK(href[1] == -3);
  const auto vref = m.vertex_attributes().get<std::int32_t>("medit_ref");
  CHECK(vref[0] == 1);
  CHECK(vref[11] == 2);
}

TEST_CASE("Gmsh round trips (2.2 and 4.1) keep points, cells, tags and data", "[core][io][gmsh]") {
  HexMesh m = attributed_lattice(3, 3, 2);
  auto phys = m.hex_attributes().add<std::int32_t>("gmsh_physical");
  auto ent = m.hex_attributes().add<std::int32_t>("gmsh_entity");
  for (std::size_t h = 0; h < m.n_hexes(); ++h) {
    phys[h] = h < 5 ? 10 : 20;
    ent[h] = h < 5 ? 3 : (h % 2 ? 4 : 5);  // interleaved entities: several blocks per entity
  }
  for (MeshFormat f : {MeshFormat::Gmsh22, MeshFormat::Gmsh41}) {
    INFO("format " << int(f));
    WriteOptions o;
    o.format = f;
    const std::string path = tmp(f == MeshFormat::Gmsh22 ? "rt22.msh" : "rt41.msh");
    write_mesh(m, path, o);
    CHECK(read_text(path).rfind(f == MeshFormat::Gmsh22 ? "$MeshFormat\n2.2" : "$MeshFormat\n4.1", 0) == 0);
    const HexMesh r = read_mesh(path);
    check_same_geometry(m, r);
    check_attribute(m.hex_attributes(), r.hex_attributes(), "gmsh_physical");
    // Gmsh data is real-valued; int32 attributes travel as "NAME:int32" views and come
    // back as int32 with the same values (io.hpp).
    for (const char* a : {"material", "quality", "ijk"}) check_attribute(m.hex_attributes(), r.hex_attributes(), a);
    for (const char* a : {"temperature", "vid"}) check_attribute(m.vertex_attributes(), r.vertex_attributes(), a);
    const auto re = r.hex_attributes().get<std::int32_t>("gmsh_entity");
    for (std::size_t h = 0; h < m.n_hexes(); ++h) CHECK(re[h] == ent[h]);
  }
  // ".msh" writes 4.1 by default.
  const std::string path = tmp("default.msh");
  write_mesh(m, path);
  CHECK(read_text(path).rfind("$MeshFormat\n4.1", 0) == 0);
}

TEST_CASE("MEDIT round trip keeps points, cells and refs", "[core][io][medit]") {
  HexMesh m = attributed_lattice(2, 3, 4);
  auto href = m.hex_attributes().add<std::int32_t>("medit_ref");
  for (std::size_t h = 0; h < m.n_hexes(); ++h) href[h] = static_cast<std::int32_t>(h % 4) - 1;
  auto vref = m.vertex_attributes().add<std::int32_t>("medit_ref");
  for (std::size_t v = 0; v < m.n_vertices(); ++v) vref[v] = static_cast<std::int32_t>(v % 3);
  const std::string path = tmp("rt.mesh");
  write_mesh(m, path);
  const HexMesh r = read_mesh(path);
  check_same_geometry(m, r);
  check_attribute(m.hex_attributes(), r.hex_attributes(), "medit_ref");
  check_attribute(m.vertex_attributes(), r.vertex_attributes(), "medit_ref");
}

namespace {
void bad_case(const std::string& ext, std::string text, const std::string& from, const std::string& to, const std::string& expect) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  text.replace(at, from.size(), to);
  const std::string path = tmp("bad" + ext);
  write_text(path, text);
  const std::string msg = expect_read_error(path, true);
  INFO(msg);
  CHECK(msg.find(path + ":") != std::string::npos);
  CHECK(msg.find(expect) != std::string::npos);
}
}  // namespace

TEST_CASE("Gmsh malformed and truncated input fails cleanly", "[core][io][gmsh][errors]") {
  const std::string v41 = read_text(fixture("two_hex_41.msh"));
  const std::string v22 = read_text(fixture("two_hex_22.msh"));
  truncation_sweep(v41, ".msh");
  truncation_sweep(v22, ".msh");
  // A block or element whose type's node count is not its rows' (hex rows as a tet, prism
  // or pyramid) is misread, and the next section's header is not where it should be.
  bad_case(".msh", v41, "3 2 5 1\n", "3 2 4 1\n", "expected '$EndElements'");  // a tet block
  bad_case(".msh", v41, "3 2 5 1\n", "3 2 6 1\n", "expected '$EndElements'");  // a prism block
  bad_case(".msh", v22, "4 5 3 200", "4 7 3 200", "expected '$EndElements'");  // a pyramid
  bad_case(".msh", v22, "4 5 3 200", "4 77 3 200", "not a known");
  bad_case(".msh", v41, "42 110 977", "42 110 978", "not defined");
  bad_case(".msh", v41, "2 12 5 977", "2 13 5 977", "nodes");
  bad_case(".msh", v41, "5 6 1 42", "5 6000000000000 1 42", "cannot fit");
  bad_case(".msh", v41, "4.1 0 8", "4.1 1 8", "binary");
  bad_case(".msh", v41, "4.1 0 8", "3.0 0 8", "unsupported");
  bad_case(".msh", v22, "70 0 0 1", "8 0 0 1", "twice");
  bad_case(".msh", v22, "$EndNodes", "$EndNodez", "$EndNodes");
  bad_case(".msh", v22, "$Elements\n4\n", "$Elementz\n4\n", "");
  bad_case(".msh", v41, "41 0.25", "41 zz", "number");
}

TEST_CASE("MEDIT malformed and truncated input fails cleanly", "[core][io][medit][errors]") {
  const std::string t = read_text(fixture("two_hex.mesh"));
  truncation_sweep(t, ".mesh");
  bad_case(".mesh", t, "2 3 6 5 8 9 12 11 -3", "2 3 6 5 8 9 13 11 -3", "out of range");
  bad_case(".mesh", t, "2 3 6 5 8 9 12 11 -3", "0 3 6 5 8 9 12 11 -3", "out of range");
  bad_case(".mesh", t, "Hexahedra\n2\n", "Hexahedra\n300000000\n", "cannot fit");
  bad_case(".mesh", t, "Triangles\n0", "Tetrahedra\n1\n1 2 3 4 0", "1 tetrahedron beside 2 hexahedra");
  bad_case(".mesh", t, "Corners", "Cornerz", "unknown keyword");
  bad_case(".mesh", t, "Dimension\n3", "Dimension\n2", "3-D");
  bad_case(".mesh", t, "\nEnd", "\n", "End");
  bad_case(".mesh", t, "0 0 1 2", "0 x 1 2", "number");
}
