// Node sets through the formats that hold them: Gmsh physical groups of points (2.2 type-15
// elements with a physical tag; 4.1 point entities with a physical tag) and Exodus II node
// sets. Truths: the nodes of a 2x2x2 grid at z = 0 (9) and at the origin (1), found from
// the coordinates; a Gmsh 2.2 file typed here from the format's specification.
#include <algorithm>

#include "hexdual/core/grid.hpp"
#include "test_io_util.hpp"

using namespace iotest;

namespace {

// The 2x2x2 grid with node set 5 "bottom" (z = 0) and 8 "origin", and a side set.
HexMesh grid_with_node_sets() {
  HexMesh m = box_grid({2, 2, 2});
  NodeSet bottom{5, "bottom", {}}, origin{8, "origin", {}};
  for (std::uint32_t v = 0; v < m.n_vertices(); ++v) {
    const Vec3& p = m.point(VertexId(v));
    if (p.z == 0) bottom.vertices.push_back(VertexId(v));
    if (p.x == 0 && p.y == 0 && p.z == 0) origin.vertices.push_back(VertexId(v));
  }
  REQUIRE(bottom.vertices.size() == 9);
  REQUIRE(origin.vertices.size() == 1);
  m.node_sets() = {bottom, origin};
  m.side_sets() = {SideSet{2, "floor", {half_face(HexId(0), 4)}}};
  return m;
}

}  // namespace

TEST_CASE("Node sets round-trip msh2 -> msh4 -> binary msh4 -> Exodus -> msh2", "[core][io][gmsh][node_sets]") {
  const HexMesh m = grid_with_node_sets();
  for (const MeshFormat f : {MeshFormat::Gmsh22, MeshFormat::Gmsh41, MeshFormat::Exodus})
    for (const std::string& loss : attribute_losses(m, f)) CHECK(loss.find("node set") == std::string::npos);
  struct Step {
    const char* file;
    MeshFormat format;
    bool binary;
  };
  HexMesh cur = m;
  for (const Step& s : {Step{"ns.msh", MeshFormat::Gmsh22, false}, Step{"ns4.msh", MeshFormat::Gmsh41, false},
                        Step{"ns4b.msh", MeshFormat::Gmsh41, true}, Step{"ns.exo", MeshFormat::Exodus, false},
                        Step{"ns_back.msh", MeshFormat::Gmsh22, false}}) {
    INFO(s.file);
    WriteOptions o;
    o.format = s.format;
    o.binary = s.binary;
    write_mesh(cur, tmp(s.file), o);
    if (s.format != MeshFormat::Exodus) {
      const RawMesh raw = read_raw_mesh(tmp(s.file));
      CHECK(std::count(raw.notes.begin(), raw.notes.end(), "10 points became nodes of 2 node sets") == 1);
    }
    cur = read_mesh(tmp(s.file));
    REQUIRE(cur.n_vertices() == m.n_vertices());
    for (std::uint32_t v = 0; v < m.n_vertices(); ++v) REQUIRE(cur.point(VertexId(v)) == m.point(VertexId(v)));
    CHECK(cur.node_sets() == m.node_sets());
    REQUIRE(cur.side_sets().size() == 1);
    CHECK(cur.side_sets()[0].name == "floor");
  }
  // A node set of id 0 (meshio's first) has no Gmsh physical tag: said, and not written.
  HexMesh zero = m;
  zero.node_sets()[0].id = 0;
  const auto losses = attribute_losses(zero, MeshFormat::Gmsh41);
  CHECK(std::count(losses.begin(), losses.end(),
                   "node set 0 'bottom': Gmsh physical tags (the node sets' ids there) are positive: dropped") == 1);
  write_mesh(zero, tmp("zero.msh"));
  const HexMesh z = read_mesh(tmp("zero.msh"));
  REQUIRE(z.node_sets().size() == 1);
  CHECK(z.node_sets()[0].id == 8);
}

TEST_CASE("Gmsh 2.2: points of a physical group are a node set, other points are skipped", "[core][io][gmsh][node_sets]") {
  // One cube; element 2 a point on node 7 in physical group 3 "tip", element 3 a point on
  // node 1 with no physical group (tag 0), element 4 a second point of group 3 on node 8.
  const std::string path = tmp("points22.msh");
  write_text(path,
             "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n"
             "$PhysicalNames\n2\n0 3 \"tip\"\n3 1 \"solid\"\n$EndPhysicalNames\n"
             "$Nodes\n8\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n5 0 0 1\n6 1 0 1\n7 1 1 1\n8 0 1 1\n$EndNodes\n"
             "$Elements\n4\n1 5 2 1 1 1 2 3 4 5 6 7 8\n2 15 2 3 7 7\n3 15 2 0 1 1\n4 15 2 3 8 8\n$EndElements\n");
  const RawMesh raw = read_raw_mesh(path);
  CHECK(raw.notes == std::vector<std::string>{"skipped 1 point (not hexahedra or boundary quads)",
                                              "2 points became nodes of 1 node set"});
  const HexMesh m = read_mesh(path);
  REQUIRE(m.node_sets().size() == 1);
  CHECK(m.node_sets()[0].id == 3);
  CHECK(m.node_sets()[0].name == "tip");
  CHECK(m.node_sets()[0].vertices == std::vector<VertexId>{VertexId(6), VertexId(7)});
  // A point on a node the file does not define is an error naming it.
  const std::string bad = tmp("points22_bad.msh");
  write_text(bad,
             "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n"
             "$Nodes\n8\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n5 0 0 1\n6 1 0 1\n7 1 1 1\n8 0 1 1\n$EndNodes\n"
             "$Elements\n2\n1 5 2 1 1 1 2 3 4 5 6 7 8\n2 15 2 3 7 9\n$EndElements\n");
  try {
    (void)read_mesh(bad);
    FAIL("no error");
  } catch (const ParseError& e) {
    CHECK(std::string(e.what()).find("element refers to node 9, which is not defined") != std::string::npos);
  }
}
