// The conformity checker on fixtures whose counts are worked out by hand in the comments:
// grids, a 4x4x4 grid with one hex refined 1-to-8 (interior and corner), 1-to-27, a
// coincident (duplicated-node) interface, a 2x1 split (no pattern), a face used three
// times, orientation conflicts, inverted hexes and edge-/vertex-only contacts.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <span>

#include "hexdual/core/error.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/dual/conformity.hpp"
#include "test_dual_fixtures.hpp"
#include "../validity_truth.hpp"

using namespace hexdual;

namespace {

struct Cells {
  std::vector<Vec3> pts;
  std::vector<HexCell> cells;
};

// An nx*ny*nz unit lattice (fixtures::grid_cells: vertex (i,j,k) -> i + (nx+1)*(j +
// (ny+1)*k), hex (i,j,k) -> i + nx*(j + ny*k)).
Cells lattice(int nx, int ny, int nz) {
  fixtures::Cells g = fixtures::grid_cells(nx, ny, nz);
  return {std::move(g.points), std::move(g.cells)};
}

// Replaces hex h (an axis-aligned cell) by n^3 hexes of a uniform subdivision; new
// nodes are made for every sub-lattice point that is not a corner of h. The neighbours
// are not touched, so the result is non-conforming.
void subdivide(Cells& c, std::size_t h, int n) {
  const HexCell old = c.cells[h];
  const Vec3 o = c.pts[old[0]], d = c.pts[old[6]] - c.pts[old[0]];
  std::vector<std::uint32_t> id(static_cast<std::size_t>((n + 1) * (n + 1) * (n + 1)));
  auto at = [&](int a, int b, int k) -> std::uint32_t& {
    return id[static_cast<std::size_t>(a + (n + 1) * (b + (n + 1) * k))];
  };
  for (int k = 0; k <= n; ++k)
    for (int b = 0; b <= n; ++b)
      for (int a = 0; a <= n; ++a) {
        const bool corner = (a == 0 || a == n) && (b == 0 || b == n) && (k == 0 || k == n);
        if (corner) {
          at(a, b, k) = old[hex::corner_at(a == n, b == n, k == n)];
        } else {
          at(a, b, k) = static_cast<std::uint32_t>(c.pts.size());
          c.pts.push_back({o.x + d.x * a / n, o.y + d.y * b / n, o.z + d.z * k / n});
        }
      }
  c.cells.erase(c.cells.begin() + static_cast<std::ptrdiff_t>(h));
  for (int k = 0; k < n; ++k)
    for (int b = 0; b < n; ++b)
      for (int a = 0; a < n; ++a) {
        HexCell s{};
        for (int corner = 0; corner < 8; ++corner) {
          const auto& cc = hex::kCornerCoords[corner];
          s[corner] = at(a + cc[0], b + cc[1], k + cc[2]);
        }
        c.cells.push_back(s);
      }
}

std::size_t grid_hex(int n, int i, int j, int k) { return static_cast<std::size_t>(i + n * (j + n * k)); }

ConformityReport check(const Cells& c) { return check_conformity(HexMesh(c.pts, c.cells)); }

}  // namespace

TEST_CASE("a grid is conforming", "[dual][conformity]") {
  const auto r = check(lattice(4, 3, 2));
  CHECK(r.conforming);
  CHECK(r.dangling_chords == 0);
  CHECK(r.hanging_nodes == 0);
  CHECK(r.interface_faces == 0);
  CHECK(r.nonmanifold_boundary() == 0);
  CHECK(r.boundary_euler == 2);
  CHECK(r.boundary_components == 1);
  CHECK(r.domain_boundary_euler == 2);
  CHECK(r.inverted == 0);
  // chords of a grid: nx*ny + ny*nz + nx*nz
  CHECK(r.chords == 4 * 3 + 3 * 2 + 4 * 2);
  CHECK(r.boundary_faces == 2 * (4 * 3 + 3 * 2 + 4 * 2));
}

TEST_CASE("4x4x4 grid with an interior hex split 1-to-8", "[dual][conformity]") {
  // Hex (1,1,1) becomes 8 half-size hexes on 27 lattice points: its 8 corners plus
  // 12 edge midpoints, 6 face centres and the centre.
  //  * hanging nodes: every edge midpoint lies on an edge of the unrefined face
  //    neighbours' (now boundary) faces, every face centre inside one of them; the centre
  //    is interior: 12 + 6 = 18.
  //  * each of the 6 faces of the old hex: one coarse face covered by 2x2 fine faces:
  //    6 pairings, 6 + 24 = 30 interface faces, none unmatched.
  //  * dangling chords: fine chords through the refined block, 3 axes x 2x2 = 12, each
  //    ending on two interfaces (counted once each); coarse chords: the row through the
  //    old hex along each axis is cut into two chords, each running from the domain
  //    boundary to an interface: 3 x 2 = 6. Total 18.
  //  * chords: 48 in the grid; the 3 rows through the hex become 6 (+3); +12 fine: 63.
  //  * boundary surface: outer sphere (chi 2) + cavity sphere (6 quads, chi 2) + refined
  //    block's sphere (24 quads, chi 2), the last two sharing 8 vertices and no edge:
  //    chi = 2 + 2 + 2 - 8 = -2; components (by shared vertices): 2; the 8 shared
  //    vertices have two fans each: 8 non-manifold vertices, 0 non-manifold edges.
  //    The domain boundary is the outer sphere: chi 2, 1 component.
  Cells c = lattice(4, 4, 4);
  subdivide(c, grid_hex(4, 1, 1, 1), 2);
  const auto r = check(c);
  CHECK_FALSE(r.conforming);
  CHECK(r.hexes == 64 - 1 + 8);
  CHECK(r.hanging_nodes == 18);
  CHECK(r.patterns_2x2 == 6);
  CHECK(r.patterns_3x3 == 0);
  CHECK(r.interface_faces == 30);
  CHECK(r.unmatched_faces == 0);
  CHECK(r.dangling_chords == 18);
  CHECK(r.chords == 63);
  CHECK(r.boundary_euler == -2);
  CHECK(r.boundary_components == 2);
  CHECK(r.nonmanifold_vertices == 8);
  CHECK(r.nonmanifold_edges == 0);
  CHECK(r.domain_boundary_euler == 2);
  CHECK(r.domain_boundary_components == 1);
  CHECK(r.inverted == 0);
  CHECK(r.faces_over_shared == 0);
  for (const auto& p : r.pairings) {
    CHECK(p.pattern == 2);
    CHECK(p.fine.size() == 4);
  }
  // The raw entry point agrees.
  const auto raw = check_cells(c.pts, c.cells);
  CHECK(raw.hanging_nodes == r.hanging_nodes);
  CHECK(raw.dangling_chords == r.dangling_chords);
  CHECK(raw.boundary_euler == r.boundary_euler);
  CHECK(raw.nonmanifold_vertices == r.nonmanifold_vertices);
  CHECK(raw.chords == r.chords);
  CHECK(raw.dangling_chord_ends == r.dangling_chord_ends);
}

TEST_CASE("4x4x4 grid with a corner hex split 1-to-8", "[dual][conformity]") {
  // Hex (0,0,0): its faces x-, y-, z- lie on the domain boundary, x+, y+, z+ against
  // unrefined neighbours.
  //  * hanging nodes: the 3 centres of the interior faces. Of the 12 edge midpoints, the
  //    3 on the edges at corner (0,0,0) belong to no other hex (no coarse face there);
  //    the other 9 lie on edges of the neighbours' faces: 9. The 3 centres of the
  //    domain-boundary faces lie on no coarse face. 3 + 9 = 12.
  //  * 3 coarse faces, each 2x2: 3 + 12 = 15 interface faces.
  //  * dangling chords: fine 3 x 4 = 12 (domain boundary at one end, interface at the
  //    other); coarse: the row through the corner along each axis now starts at the
  //    interface: 3. Total 15. Chords: 48 (rows shortened, not cut) + 12 = 60.
  //  * boundary: the boundary of (grid minus the corner hex) is a sphere (chi 2), the
  //    refined block's another; they share the 7 corners other than (0,0,0):
  //    chi = 2 + 2 - 7 = -3, 1 component, 7 non-manifold vertices.
  Cells c = lattice(4, 4, 4);
  subdivide(c, grid_hex(4, 0, 0, 0), 2);
  const auto r = check(c);
  CHECK_FALSE(r.conforming);
  CHECK(r.hanging_nodes == 12);
  CHECK(r.patterns_2x2 == 3);
  CHECK(r.interface_faces == 15);
  CHECK(r.unmatched_faces == 0);
  CHECK(r.dangling_chords == 15);
  CHECK(r.chords == 60);
  CHECK(r.boundary_euler == -3);
  CHECK(r.boundary_components == 1);
  CHECK(r.nonmanifold_vertices == 7);
  CHECK(r.nonmanifold_edges == 0);
  // Domain boundary (a quad set with T-junctions): V = 98 + 19 - 7 = 110 (the 26
  // vertices of the refined block's surface minus the 7 already on the outer surface,
  // minus 7 vertices only on interfaces: (1,1,1), 3 face centres, 3 edge midpoints),
  // E = 192 + 48 - 3 - 18 = 219 (the 3 coarse edges at (0,0,0) gone; 18 fine edges and
  // 3 coarse edges only on interfaces are not counted, 3 coarse interface edges are
  // not in 219 either: 192 - 3 + 3 + 48 = 240 all, minus 3 + 18), F = 96 - 3 + 12 = 105.
  CHECK(r.domain_boundary_euler == 110 - 219 + 105);
}

TEST_CASE("interior hex split 1-to-27 gives 3x3 patterns", "[dual][conformity]") {
  // Hanging: per face 4 interior points (6 x 4 = 24), per edge 2 points (12 x 2 = 24): 48.
  // Dangling: fine 3 axes x 3x3 = 27, coarse 3 x 2 = 6: 33.
  Cells c = lattice(3, 3, 3);
  subdivide(c, grid_hex(3, 1, 1, 1), 3);
  const auto r = check(c);
  CHECK(r.patterns_3x3 == 6);
  CHECK(r.patterns_2x2 == 0);
  CHECK(r.hanging_nodes == 48);
  CHECK(r.dangling_chords == 33);
  CHECK(r.interface_faces == 6 + 54);
  CHECK(r.unmatched_faces == 0);
}

TEST_CASE("duplicated nodes: a coincident interface", "[dual][conformity]") {
  // Two unit hexes side by side in x, the second with its own copies of the 4 shared
  // nodes: one 1x1 pair, 2 interface faces, the two x-chords dangle (one each), no
  // hanging node.
  Cells c = lattice(1, 1, 1);
  Cells d = lattice(1, 1, 1);
  const auto off = static_cast<std::uint32_t>(c.pts.size());
  for (Vec3 p : d.pts) c.pts.push_back(p + Vec3{1, 0, 0});
  HexCell h2 = d.cells[0];
  for (auto& v : h2) v += off;
  c.cells.push_back(h2);
  const auto r = check(c);
  CHECK(r.coincident_pairs == 1);
  CHECK(r.pairings.size() == 1);
  CHECK(r.interface_faces == 2);
  CHECK(r.unmatched_faces == 0);
  CHECK(r.hanging_nodes == 0);
  CHECK(r.dangling_chords == 2);
  CHECK_FALSE(r.conforming);
}

TEST_CASE("a 2x1 split is no pattern: unmatched", "[dual][conformity]") {
  // Coarse hex [0,1]^3; fine side: [1,2]x[0,.5]x[0,1] and [1,2]x[.5,1]x[0,1], sharing
  // (1,0,0),(1,0,1),(1,1,0),(1,1,1) with it and adding (1,.5,0),(1,.5,1) on its face's
  // edges. Unmatched: the coarse face and the 2 fine faces; hanging: 2; dangling: the
  // coarse x-chord and the two fine x-chords: 3.
  Cells c;
  c.pts = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1},   // 0-7
           {2, 0, 0}, {2, .5, 0}, {2, 1, 0}, {2, 0, 1}, {2, .5, 1}, {2, 1, 1},                     // 8-13
           {1, .5, 0}, {1, .5, 1}};                                                                 // 14-15
  c.cells = {{0, 1, 2, 3, 4, 5, 6, 7}, {1, 8, 9, 14, 5, 11, 12, 15}, {14, 9, 10, 2, 15, 12, 13, 6}};
  const auto r = check(c);
  CHECK(r.unmatched_faces == 3);
  CHECK(r.pairings.size() == 1);
  CHECK(r.pairings[0].pattern == 0);
  CHECK(r.hanging_nodes == 2);
  CHECK(r.dangling_chords == 3);
  CHECK_FALSE(r.conforming);
}

TEST_CASE("a face used by three hexes", "[dual][conformity][raw]") {
  // Hex A = [0,1]^3, B on top of it, and C, a hex on A's top face leaning to +x: the
  // face (a4 a5 a6 a7) is used 3 times. Boundary faces: 5 + 5 + 5 = 15 (the shared face is
  // not boundary).
  Cells c = lattice(1, 1, 2);  // A and B; vertices 0-11
  const std::uint32_t n = static_cast<std::uint32_t>(c.pts.size());
  const HexCell a = c.cells[0];
  for (int i = 4; i < 8; ++i) c.pts.push_back(c.pts[a[i]] + Vec3{2, 0, 1});
  c.cells.push_back({a[4], a[5], a[6], a[7], n, n + 1, n + 2, n + 3});
  CHECK_THROWS_AS(HexMesh(c.pts, c.cells), TopologyError);
  const auto r = check_cells(c.pts, c.cells);
  CHECK(r.faces_over_shared == 1);
  CHECK(r.over_shared_list.size() == 1);
  CHECK(r.boundary_faces == 15);
  CHECK_FALSE(r.conforming);
}

TEST_CASE("orientation conflict and inverted hexes", "[dual][conformity][raw]") {
  SECTION("mirrored neighbour") {
    // B above A with its nodes mirrored in x: the shared face is seen with the same
    // orientation from both (1 conflict), and B has negative volume (1 inverted).
    Cells c = lattice(1, 1, 2);
    HexCell b = c.cells[1], m{};
    for (int i = 0; i < 8; ++i) m[i] = b[hex::kMirrorX[i]];
    c.cells[1] = m;
    CHECK_THROWS_AS(HexMesh(c.pts, c.cells), TopologyError);
    const auto r = check_cells(c.pts, c.cells);
    CHECK(r.orientation_conflicts == 1);
    CHECK(r.faces_over_shared == 0);
    CHECK(r.inverted == 1);
    CHECK(r.inverted_list == std::vector<HexId>{HexId(1)});
    CHECK_FALSE(r.conforming);
  }
  SECTION("an inverted hex is reported but is not a conformity failure") {
    // A 2x2x2 grid whose centre node (1,1,1) is pushed to z = 2.5, above the top face
    // of the 4 upper hexes: their bottom corner is now above their top, so they are
    // inverted; the 4 lower hexes are only stretched (every corner determinant > 0).
    Cells c = lattice(2, 2, 2);
    c.pts[13] = {1, 1, 2.5};  // (1,1,1) -> above the top face
    const auto r = check(c);
    CHECK(r.conforming);
    CHECK(r.inverted_list == std::vector<HexId>{HexId(4), HexId(5), HexId(6), HexId(7)});
  }
}

TEST_CASE("non-manifold boundary: edge-only and vertex-only contact", "[dual][conformity]") {
  SECTION("two hexes sharing only an edge") {
    // A = [0,1]^3, B = [1,2]x[1,2]x[0,1]: the edge (1,1,z) lies in 4 boundary faces
    // (1 non-manifold edge), its 2 ends have two fans each (2 vertices).
    // chi = V - E + F = (8 + 8 - 2) - (12 + 12 - 1) + 12 = 3.
    Cells c = lattice(2, 2, 1);
    c.cells = {c.cells[0], c.cells[3]};
    const auto r = check(c);
    CHECK(r.nonmanifold_edges == 1);
    CHECK(r.nonmanifold_vertices == 2);
    CHECK(r.boundary_euler == 3);
    CHECK(r.boundary_components == 1);
    CHECK(r.hanging_nodes == 0);
    CHECK(r.dangling_chords == 0);
    CHECK_FALSE(r.conforming);
  }
  SECTION("two hexes sharing only a vertex") {
    // chi = (8 + 8 - 1) - 24 + 12 = 3, one non-manifold vertex.
    Cells c = lattice(2, 2, 2);
    c.cells = {c.cells[0], c.cells[7]};
    const auto r = check(c);
    CHECK(r.nonmanifold_edges == 0);
    CHECK(r.nonmanifold_vertices == 1);
    CHECK(r.nonmanifold_vertex_list == std::vector<VertexId>{VertexId(13)});
    CHECK(r.boundary_euler == 3);
    CHECK(r.boundary_components == 1);
    CHECK_FALSE(r.conforming);
  }
}

TEST_CASE("check_cells refuses cells that are not hexes", "[dual][conformity][raw]") {
  std::vector<Vec3> pts(8);
  std::vector<HexCell> bad{{0, 1, 2, 3, 4, 5, 6, 9}};
  CHECK_THROWS_AS(check_cells(pts, bad), TopologyError);
  std::vector<HexCell> rep{{0, 1, 2, 3, 4, 5, 6, 6}};
  CHECK_THROWS_AS(check_cells(pts, rep), TopologyError);
}

TEST_CASE("thesis template tables: closed manifold boundaries", "[dual][conformity][thesis]") {
  // Both tables are hex meshes of a ball (tools/examples/README.md): boundary chi 2, one
  // component, every face used at most twice; nodes without coordinates (nan) take part
  // in the topology only and never make a hanging node.
  for (const char* name : {"two", "three"}) {
    const std::string path = std::string(HEXDUAL_EXAMPLES) + "/thesis-" + name + "-concave-template.txt";
    const fixtures::Cells g = fixtures::read_thesis_table(path);
    const auto r = check_cells(g.points, g.cells);
    INFO(name);
    CHECK(r.faces_over_shared == 0);
    CHECK(r.orientation_conflicts == 0);
    CHECK(r.boundary_euler == 2);
    CHECK(r.boundary_components == 1);
    CHECK(r.nonmanifold_boundary() == 0);
    CHECK(r.hanging_nodes == 0);
    CHECK(r.dangling_chords == 0);
    CHECK(r.conforming);
  }
}

namespace {

// A unit cube with corner 0 at `o`, its 8 points appended to c.pts and its cell to c.cells.
std::size_t add_cube(Cells& c, Vec3 o) {
  const auto base = static_cast<std::uint32_t>(c.pts.size());
  HexCell cell{};
  for (int k = 0; k < 8; ++k) {
    const auto& cc = hex::kCornerCoords[static_cast<std::size_t>(k)];
    c.pts.push_back({o.x + cc[0], o.y + cc[1], o.z + cc[2]});
    cell[static_cast<std::size_t>(k)] = base + static_cast<std::uint32_t>(k);
  }
  c.cells.push_back(cell);
  return c.cells.size() - 1;
}

}  // namespace

TEST_CASE("the hexes' validity by kind, and collapsed edges", "[dual][conformity][validity]") {
  // Six disjoint unit cubes, each made invalid in one way (values derived by hand):
  //  0 a cube: valid;
  //  1 corner 4 moved to corner 0 + (-1/2, -1/2, 5e-10): corner 0's term is
  //    5e-10 / |(-1/2, -1/2, 5e-10)| = 7.07e-10, within 1e-9 of 0: degenerate (flat);
  //  2 mirrored (corners permuted by kMirrorX): every term -1, inverted;
  //  3 corner 7 without a coordinate (NaN): undefined;
  //  4 corner 1 at corner 0's point: a zero-length edge (Verdict's 1e30): degenerate,
  //    and the collapsed edge 0-1 of that hex;
  //  5 corner 2 at corner 0's point: corner 2's edges run to (0,1,0), (1,0,0), (1,1,1)
  //    from the origin, determinant -1: inverted; corners 0 and 2 (a face diagonal, no
  //    edge) are a collapsed pair.
  Cells c;
  for (int i = 0; i < 6; ++i) add_cube(c, {3.0 * i, 0, 0});
  c.pts[8 + 4] = c.pts[8 + 0] + Vec3{-0.5, -0.5, 5e-10};
  {
    const HexCell h = c.cells[2];
    for (int i = 0; i < 8; ++i) c.cells[2][static_cast<std::size_t>(i)] = h[static_cast<std::size_t>(hex::kMirrorX[static_cast<std::size_t>(i)])];
  }
  c.pts[24 + 7].z = std::nan("");
  c.pts[32 + 1] = c.pts[32 + 0];
  c.pts[40 + 2] = c.pts[40 + 0];

  const HexMesh mesh(c.pts, c.cells);
  for (const ConformityReport& r : {check_conformity(mesh), check_cells(c.pts, c.cells)}) {
    CHECK(r.inverted_list == std::vector<HexId>{HexId(2), HexId(5)});
    CHECK(r.degenerate_list == std::vector<HexId>{HexId(1), HexId(4)});
    CHECK(r.undefined_list == std::vector<HexId>{HexId(3)});
    CHECK(r.inverted == 2);
    CHECK(r.degenerate == 2);
    CHECK(r.undefined == 1);
    CHECK(r.invalid() == 5);
    REQUIRE(r.collapsed_edges == 2);
    REQUIRE(r.collapsed_edge_list.size() == 2);
    CHECK(r.collapsed_edge_list[0].vertices == std::array<VertexId, 2>{VertexId(32), VertexId(33)});
    CHECK(r.collapsed_edge_list[0].hex == HexId(4));
    CHECK(r.collapsed_edge_list[0].edge);
    CHECK(r.collapsed_edge_list[1].vertices == std::array<VertexId, 2>{VertexId(40), VertexId(42)});
    CHECK(r.collapsed_edge_list[1].hex == HexId(5));
    CHECK_FALSE(r.collapsed_edge_list[1].edge);
    CHECK(r.hanging_nodes == 0);
    CHECK(r.boundary_contacts == 0);
  }
  // The two-part form (topology, then the values) gives the same lists: the collapsed
  // edges only with the mesh's positions. record_inverted is record_validity's former name.
  const std::vector<double> sj = scaled_jacobians(mesh);
  ConformityReport t = check_conformity_topology(mesh);
  CHECK(t.inverted + t.degenerate + t.undefined + t.collapsed_edges == 0);
  record_validity(t, sj);
  CHECK(t.inverted_list == std::vector<HexId>{HexId(2), HexId(5)});
  CHECK(t.degenerate_list == std::vector<HexId>{HexId(1), HexId(4)});
  CHECK(t.collapsed_edges == 0);
  record_validity(t, mesh, sj);
  CHECK(t.collapsed_edges == 2);
  CHECK(t.collapsed_edge_list[1].vertices == std::array<VertexId, 2>{VertexId(40), VertexId(42)});
  CHECK(check_conformity(mesh, sj).collapsed_edges == 2);
  ConformityReport u = check_conformity_topology(mesh);
  record_inverted(u, sj);
  CHECK(u.degenerate_list == t.degenerate_list);
  CHECK_THROWS_AS(record_validity(u, std::span<const double>(sj).first(3)), Error);
}

TEST_CASE("a collapsed edge shared by two hexes is named once and its ends are not hanging", "[dual][conformity][validity]") {
  // A 2x1x1 grid (vertex (i,j,k) = i + 3(j + 2k)) with vertex 7 = (1,0,1) moved onto
  // vertex 1 = (1,0,0): the edge 1-7 of both hexes has zero length.
  Cells c = lattice(2, 1, 1);
  c.pts[7] = c.pts[1];
  const ConformityReport r = check(c);
  CHECK(r.degenerate_list == std::vector<HexId>{HexId(0), HexId(1)});
  REQUIRE(r.collapsed_edge_list.size() == 1);
  CHECK(r.collapsed_edge_list[0].vertices == std::array<VertexId, 2>{VertexId(1), VertexId(7)});
  CHECK(r.collapsed_edge_list[0].hex == HexId(0));
  CHECK(r.hanging_nodes == 0);
  CHECK(r.boundary_contacts == 0);
  CHECK(r.conforming);  // the topology is a grid's; the degenerate hexes are reported beside it
}

TEST_CASE("a vertex at the point of a collapsed boundary edge is at a corner, not hanging", "[dual][conformity][validity]") {
  // Hex A = [0,1]^3 with corner 1 moved onto corner 0: its faces y- and z- have a
  // zero-length edge, so their bilinear patches map the whole edge v = 0 to the origin.
  // Hex B = [-1,0]^3 touches A there with its corner 6 (another vertex at the origin). B's
  // corner is at the position of A's corners 0 and 1, not inside A's faces.
  Cells c;
  add_cube(c, {0, 0, 0});
  add_cube(c, {-1, -1, -1});
  c.pts[1] = c.pts[0];
  const ConformityReport r = check_cells(c.pts, c.cells);
  CHECK(r.hanging_nodes == 0);
  CHECK(r.boundary_contacts == 0);
  CHECK(r.interface_faces == 0);
  REQUIRE(r.collapsed_edge_list.size() == 1);
  CHECK(r.collapsed_edge_list[0].vertices == std::array<VertexId, 2>{VertexId(0), VertexId(1)});
  CHECK(r.degenerate_list == std::vector<HexId>{HexId(0)});
}

TEST_CASE("overlapping blocks: boundary contacts, not hanging nodes", "[dual][conformity][validity]") {
  // A = [0,1]^3 (vertices 0-7) and B = [0.5,1.5]x[0.5,1.5]x[0,1] (8-15) overlap. B's
  // corners 0 and 4, at (0.5,0.5,0) and (0.5,0.5,1), lie inside A's bottom and top faces,
  // A's corners 2 and 6, at (1,1,0) and (1,1,1), inside B's. The faces at each of them
  // have normals along -z or +z (as the face it lies on), x and y: none faces the face
  // (opposite normals), so these are where the boundary crosses itself, not an interface.
  Cells c;
  add_cube(c, {0, 0, 0});
  add_cube(c, {0.5, 0.5, 0});
  const ConformityReport r = check_cells(c.pts, c.cells);
  CHECK(r.boundary_contact_list == std::vector<VertexId>{VertexId(2), VertexId(6), VertexId(8), VertexId(12)});
  CHECK(r.boundary_contacts == 4);
  CHECK(r.hanging_nodes == 0);
  CHECK(r.interface_faces == 0);
  CHECK_FALSE(r.conforming);
  CHECK(r.invalid() == 0);
}

TEST_CASE("two corners of a hex at one point that its scaled Jacobian does not see", "[dual][conformity][validity]") {
  // Corners 0 and 6 (a body diagonal) at one point, the others placed so that all nine
  // terms are positive (found by a random search; the minimum is 0.395, recounted by the
  // tests' own determinant code): the hex is valid by the scaled Jacobian, yet two of its
  // corners coincide. The checker names the pair.
  const std::vector<Vec3> pts{{-0.77, -0.81, 2.14}, {0.32, 0.67, 0.82}, {-1.45, -0.93, 0.12}, {-1.0, -0.8, -0.18},
                              {-0.99, 1.63, 0.26},  {0.27, 0.68, 0.79}, {-0.77, -0.81, 2.14}, {0.83, -1.33, -0.78}};
  const std::vector<HexCell> cells{{0, 1, 2, 3, 4, 5, 6, 7}};
  REQUIRE(validity_truth::count(pts, cells).total() == 0);
  const ConformityReport r = check_cells(pts, cells);
  CHECK(r.invalid() == 0);
  REQUIRE(r.collapsed_edge_list.size() == 1);
  CHECK(r.collapsed_edge_list[0].vertices == std::array<VertexId, 2>{VertexId(0), VertexId(6)});
  CHECK_FALSE(r.collapsed_edge_list[0].edge);
}
