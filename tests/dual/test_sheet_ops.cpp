// Sheet operations: every operation is followed by the conformity check and by sheet,
// chord and hex counts predicted independently (grid formulas, boundary quads of the
// shrink set counted here on the lattice), plus the refusals with their reasons.
#include <catch2/catch.hpp>

#include <algorithm>
#include <numeric>
#include <random>
#include <set>
#include <sstream>

#include "hexdual/core/quality.hpp"
#include "hexdual/dual/conformity.hpp"
#include "hexdual/dual/dual.hpp"
#include "hexdual/dual/sheet_ops.hpp"
#include "test_dual_fixtures.hpp"

using namespace hexdual;

namespace {

std::uint32_t cell_id(int nx, int ny, int i, int j, int k) { return static_cast<std::uint32_t>(i + nx * (j + ny * k)); }

/// The hexes (i, j, k) with lo <= i, j, k < hi of a 4x4x4 grid.
std::vector<HexId> block_of_4x4x4(int lo, int hi) {
  std::vector<HexId> set;
  for (int k = lo; k < hi; ++k)
    for (int j = lo; j < hi; ++j)
      for (int i = lo; i < hi; ++i) set.push_back(HexId(cell_id(4, 4, i, j, k)));
  return set;
}

std::size_t grid_sheets(int nx, int ny, int nz) { return static_cast<std::size_t>(nx + ny + nz); }
std::size_t grid_chords(int nx, int ny, int nz) { return static_cast<std::size_t>(nx * ny + ny * nz + nx * nz); }

void require_valid(const HexMesh& m) {
  const ConformityReport r = check_conformity(m);
  INFO("hanging " << r.hanging_nodes << " dangling " << r.dangling_chords << " nonmanifold " << r.nonmanifold_boundary()
                  << " inverted " << r.inverted);
  CHECK(r.conforming);
  CHECK(r.inverted == 0);
  CHECK(quality_table(m).invalid() == 0);  // neither inverted nor degenerate (quality.hpp)
  CHECK(r.boundary_euler == 2);
  CHECK(r.boundary_components == 1);
}

template <class F>
SheetOpError::Reason refusal(F&& f, std::string& message) {
  try {
    f();
  } catch (const SheetOpError& e) {
    message = e.what();
    return e.reason();
  }
  FAIL("no SheetOpError");
  return SheetOpError::Reason::InvalidResult;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("pillow one interior hex of a 3x3x3 grid", "[dual][sheet_ops]") {
  const HexMesh m = fixtures::grid(3, 3, 3);
  const HexId centre(cell_id(3, 3, 1, 1, 1));
  const SheetOpResult r = pillow(m, std::vector<HexId>{centre});
  CHECK(r.mesh.n_hexes() == 27 + 6);
  CHECK(r.mesh.n_vertices() == 64 + 8);
  CHECK(r.created.size() == 6);
  REQUIRE(r.dual.n_sheets() == grid_sheets(3, 3, 3) + 1);
  REQUIRE(r.new_sheets.size() == 1);
  const Sheet& s = r.dual.sheet(r.new_sheets[0]);
  CHECK(s.closed());
  CHECK(s.euler == 2);
  CHECK_FALSE(s.self_intersecting);
  CHECK(s.n_hexes == 6);
  require_valid(r.mesh);
  // The shrunk hex is the cube [4/3, 5/3]^3 (copies at 1/3 of the diagonal steps).
  const auto p = r.mesh.hex_points(centre);
  CHECK(p[0].x == Approx(4.0 / 3));
  CHECK(p[6].z == Approx(5.0 / 3));

  SECTION("extracting the pillowed sheet gives back the original counts") {
    const SheetOpResult back = extract_sheet(r.mesh, r.dual, r.new_sheets[0]);
    CHECK(back.mesh.n_hexes() == 27);
    CHECK(back.mesh.n_vertices() == 64);
    CHECK(back.dual.n_sheets() == grid_sheets(3, 3, 3));
    CHECK(back.dual.n_chords() == grid_chords(3, 3, 3));
    require_valid(back.mesh);
  }
}

TEST_CASE("pillow a 2x2x2 block inside a 4x4x4 grid", "[dual][sheet_ops]") {
  const HexMesh m = fixtures::grid(4, 4, 4);
  const std::vector<HexId> set = block_of_4x4x4(1, 3);
  const SheetOpResult r = pillow(m, set);
  // boundary quads of the block: 6 sides x 2x2 = 24
  CHECK(r.mesh.n_hexes() == 64 + 24);
  CHECK(r.dual.n_sheets() == grid_sheets(4, 4, 4) + 1);
  const Sheet& s = r.dual.sheet(r.new_sheets.at(0));
  CHECK(s.closed());
  CHECK(s.euler == 2);
  CHECK(s.n_hexes == 24);
  require_valid(r.mesh);
}

TEST_CASE("pillow a 2x2x2 block of flat cells: the copies move by a fraction of each cell's thickness",
          "[dual][sheet_ops]") {
  // Cells 2 x 2 x 0.25 (as terrain layers under wide columns). Moving the copies by 1/3 of
  // a mean edge length (~1.4) would cross a 0.25 layer and invert every new hex; moving
  // them by 1/3 of the thickness along each pillowed face's normal keeps all positive.
  HexMesh m = fixtures::grid(4, 4, 4);
  for (Vec3& p : m.points_mutable()) p = {2 * p.x, 2 * p.y, 0.25 * p.z};
  const std::vector<HexId> set = block_of_4x4x4(1, 3);
  const SheetOpResult r = pillow(m, set);
  CHECK(r.mesh.n_hexes() == 64 + 24);
  require_valid(r.mesh);
  for (std::uint32_t h = 0; h < r.mesh.n_hexes(); ++h) CHECK(is_valid_hex(scaled_jacobian(r.mesh.hex_points(HexId(h)))));
}

TEST_CASE("pillow placement commutes with scaling the axes, also at concave edges", "[dual][sheet_ops]") {
  // Each copy moves by a fraction of the thickness of the hex owning each pillowed face,
  // along that face's normal: scaling the grid by (2, 2, 1/4) scales every copy the same
  // way. One mean edge length per vertex does not (it mixes the axes: the 7/12 of the
  // slab test), nor does taking the thickness over every set hex at the vertex: at a
  // concave edge one of them has no extent inward and the mean came back (10 of 238
  // hexes inverted for the L below in x-z, against the unit grid's 4 flat ones).
  const Vec3 scale{2, 2, 0.25};
  const HexMesh unit = fixtures::grid(6, 6, 6);
  HexMesh flat = unit;
  for (Vec3& p : flat.points_mutable()) p = {scale.x * p.x, scale.y * p.y, scale.z * p.z};
  struct Case {
    const char* name;
    int skip_i, skip_j, skip_k;  // cells of the 2x2x2 block (i, j, k in {2, 3}) left out, -1: any
  };
  for (const Case& c : {Case{"2x2x2 block", -1, -1, -1}, Case{"L in x-y (concave edge along z)", 3, 3, -1},
                        Case{"L in x-z (concave edge along y)", 3, -1, 3}, Case{"block minus a corner", 3, 3, 3}}) {
    INFO(c.name);
    // Left out: the cells matching every given index (a column, a row or one cell).
    auto left_out = [&](int i, int j, int k) {
      if (c.skip_i < 0 && c.skip_j < 0 && c.skip_k < 0) return false;
      return (c.skip_i < 0 || i == c.skip_i) && (c.skip_j < 0 || j == c.skip_j) && (c.skip_k < 0 || k == c.skip_k);
    };
    std::vector<HexId> set;
    for (int k = 2; k < 4; ++k)
      for (int j = 2; j < 4; ++j)
        for (int i = 2; i < 4; ++i)
          if (!left_out(i, j, k)) set.push_back(HexId(cell_id(6, 6, i, j, k)));
    for (double shrink : {0.25, 1.0 / 3.0}) {
      PillowOptions o;
      o.shrink = shrink;
      const SheetOpResult a = pillow(unit, set, o), b = pillow(flat, set, o);
      REQUIRE(a.mesh.n_vertices() == b.mesh.n_vertices());
      double worst = 0;
      for (std::uint32_t v = 0; v < a.mesh.n_vertices(); ++v) {
        const Vec3 p = a.mesh.point(VertexId(v)), q = b.mesh.point(VertexId(v));
        worst = std::fmax(worst, norm(Vec3{scale.x * p.x, scale.y * p.y, scale.z * p.z} - q));
      }
      INFO("shrink " << shrink);
      CHECK(worst < 1e-12);
      if (shrink < 0.3) {
        // At 1/4 every new hex is valid on the unit grid, hence on the flat one.
        for (std::uint32_t h = 0; h < b.mesh.n_hexes(); ++h) CHECK(is_valid_hex(scaled_jacobian(b.mesh.hex_points(HexId(h)))));
      }
    }
  }
}

TEST_CASE("pillow backs off where the exact placement is flat: an L-shaped set at shrink 1/3", "[dual][sheet_ops]") {
  // 4x4x3 unit grid, set = cells (1,1,1), (2,1,1), (1,2,1): an L in x-y, one cell thick,
  // concave edge along z at x = y = 2. By hand, in the section z = const: the bend cell
  // (1,1,1) gets its y- face copy of (2,1) at (2, 1+s), its x- face copy of (1,2) at
  // (1+s, 2), and the concave-edge copy of (2,2) at (2-s, 2-s). For s = 1/3 the three lie
  // on x + y = 10/3: the cell is flat (scaled Jacobian 0). The placement must back off
  // there, and keep the exact positions away from the bend.
  const HexMesh m = fixtures::grid(4, 4, 3);
  const std::vector<HexId> set{HexId(cell_id(4, 4, 1, 1, 1)), HexId(cell_id(4, 4, 2, 1, 1)),
                               HexId(cell_id(4, 4, 1, 2, 1))};
  const SheetOpResult r = pillow(m, set);
  require_valid(r.mesh);
  double worst = 1;
  for (std::uint32_t h = 0; h < r.mesh.n_hexes(); ++h) worst = std::fmin(worst, scaled_jacobian(r.mesh.hex_points(HexId(h))));
  CHECK(worst > 0.05);
  // Away from the bend: the copy of the convex corner (3,1,1) of cell (2,1,1) sits one
  // third of a cell inward along each pillowed axis, exactly.
  const Vec3 expect{3 - 1.0 / 3, 1 + 1.0 / 3, 1 + 1.0 / 3};
  bool found = false;
  for (const Vec3& p : r.mesh.points()) found = found || norm(p - expect) < 1e-12;
  CHECK(found);
}

TEST_CASE("pillow a set on the domain boundary: the sheet meets it", "[dual][sheet_ops]") {
  const HexMesh m = fixtures::grid(3, 3, 3);
  SECTION("corner hex: 3 faces pillowed, open sheet") {
    const SheetOpResult r = pillow(m, std::vector<HexId>{HexId(0)});
    CHECK(r.mesh.n_hexes() == 27 + 3);
    CHECK(r.dual.n_sheets() == 10);
    const Sheet& s = r.dual.sheet(r.new_sheets.at(0));
    CHECK(s.open);
    CHECK(s.euler == 1);  // a disk
    CHECK(s.boundary_loops == 1);
    require_valid(r.mesh);
    // The domain stays the box: every vertex still in [0,3]^3, the copies on the
    // boundary planes stay on them.
    const auto p = r.mesh.hex_points(HexId(0));
    CHECK(p[0].x == 0.0);
    CHECK(p[6].x == Approx(2.0 / 3));
  }
  SECTION("with pillow_domain_boundary the sheet closes inside") {
    PillowOptions o;
    o.pillow_domain_boundary = true;
    const SheetOpResult r = pillow(m, std::vector<HexId>{HexId(0)}, o);
    CHECK(r.mesh.n_hexes() == 27 + 6);
    CHECK(r.dual.sheet(r.new_sheets.at(0)).closed());
    require_valid(r.mesh);
  }
}

TEST_CASE("pillow_faces on one hex: face, edge and vertex pillows", "[dual][sheet_ops]") {
  // The templates' constructions: a single hex whose other faces are domain boundary.
  // Along 1 face: 2 hexes; 2 adjacent faces: 3; the 3 faces at a corner: 4.
  const HexMesh m = fixtures::grid(1, 1, 1);
  const std::vector<HexId> set{HexId(0)};
  PillowOptions half;
  half.shrink = 0.5;
  struct Case {
    std::vector<int> faces;
    std::size_t hexes;
  };
  for (const Case& c : {Case{{1}, 2}, Case{{1, 3}, 3}, Case{{1, 3, 5}, 4}}) {
    std::vector<HalfFaceId> faces;
    for (int f : c.faces) faces.push_back(half_face(HexId(0), f));
    const SheetOpResult r = pillow_faces(m, set, faces, half);
    CHECK(r.mesh.n_hexes() == c.hexes);
    CHECK(r.dual.n_sheets() == 3 + 1);
    require_valid(r.mesh);
    // Half-lattice positions: the shrunk hex's far corner is at 1/2 along each pillowed axis.
    const auto p = r.mesh.hex_points(HexId(0));
    CHECK(p[6].x == Approx(0.5));
    CHECK(p[6].y == Approx(c.faces.size() >= 2 ? 0.5 : 1.0));
    CHECK(p[6].z == Approx(c.faces.size() >= 3 ? 0.5 : 1.0));
  }
}

TEST_CASE("pillow_faces on a 2-hex slab: the copies move by half of each pillowed edge", "[dual][sheet_ops]") {
  // The unit hex diced once along x: hexes A = [0,1/2]x[0,1]x[0,1] and B = [1/2,1]x[0,1]x[0,1]
  // (the first step of template e). Pillow faces y+ and z+ of both, shrink 1/2. By hand:
  // - the pillowed vertices are the 9 with y = 1 or z = 1 (x in {0, 1/2, 1});
  // - a vertex on the y+ faces only, (x, 1, 0), moves by 1/2 * (A's or B's edge along y,
  //   length 1) in -y: its copy is at (x, 1/2, 0); likewise (x, 0, 1) -> (x, 0, 1/2);
  // - a vertex on both, (x, 1, 1), moves by 1/2 in -y and 1/2 in -z: (x, 1/2, 1/2);
  // - no copy moves in x: x = 0 and x = 1 are unpillowed domain boundary (kept flat), and
  //   no pillowed face at x = 1/2 faces along x.
  // The hexes' edge lengths at a vertex are 1/2 (along x) and 1, 1; their mean is 5/6:
  // moving by 1/2 * 5/6 = 5/12 (one mean length for every direction) put the copies at
  // 7/12 instead of 1/2.
  const HexMesh unit = fixtures::grid(1, 1, 1);
  const HexMesh slab = dice(unit, compute_dual(unit).sheet_of(HexId(0), 0)).mesh;
  REQUIRE(slab.n_hexes() == 2);
  const std::vector<HexId> set{HexId(0), HexId(1)};
  std::vector<HalfFaceId> faces;
  for (HexId h : set)
    for (int f : {3, 5}) faces.push_back(half_face(h, f));  // y+, z+
  PillowOptions half;
  half.shrink = 0.5;
  const SheetOpResult r = pillow_faces(slab, set, faces, half);
  CHECK(r.mesh.n_hexes() == 2 + 4);
  require_valid(r.mesh);
  REQUIRE(r.mesh.n_vertices() == slab.n_vertices() + 9);
  std::vector<Vec3> expected;
  for (double x : {0.0, 0.5, 1.0})
    for (Vec3 p : {Vec3{x, 0.5, 0.0}, Vec3{x, 0.0, 0.5}, Vec3{x, 0.5, 0.5}}) expected.push_back(p);
  // The copies are the vertices after the slab's (numbered after the originals).
  for (std::uint32_t v = static_cast<std::uint32_t>(slab.n_vertices()); v < r.mesh.n_vertices(); ++v) {
    const Vec3 p = r.mesh.point(VertexId(v));
    INFO("copy " << v << " at (" << p.x << ", " << p.y << ", " << p.z << ")");
    CHECK(std::any_of(expected.begin(), expected.end(), [&](Vec3 e) { return norm(p - e) < 1e-12; }));
  }
  // And each expected position is taken (9 copies, 9 distinct positions).
  for (Vec3 e : expected) {
    INFO("expected (" << e.x << ", " << e.y << ", " << e.z << ")");
    bool found = false;
    for (std::uint32_t v = static_cast<std::uint32_t>(slab.n_vertices()); v < r.mesh.n_vertices(); ++v)
      found = found || norm(r.mesh.point(VertexId(v)) - e) < 1e-12;
    CHECK(found);
  }
}

TEST_CASE("extract a grid sheet", "[dual][sheet_ops]") {
  const HexMesh m = fixtures::grid(4, 4, 4);
  const DualStructure d = compute_dual(m);
  const SheetId s = d.sheet_of(HexId(cell_id(4, 4, 1, 2, 3)), 0);  // the x-layer i = 1
  REQUIRE(d.sheet_hexes(s).size() == 16);
  const SheetOpResult r = extract_sheet(m, d, s);
  CHECK(r.mesh.n_hexes() == 48);
  CHECK(r.dual.n_sheets() == grid_sheets(4, 4, 4) - 1);
  CHECK(r.dual.n_chords() == grid_chords(3, 4, 4));
  CHECK(r.new_hex_of_old[cell_id(4, 4, 1, 0, 0)] == kInvalidIndex);
  // Sheet map: the extracted sheet has no image, the 11 others map one-to-one.
  CHECK(r.new_sheet_of_old[s.idx()] == kInvalidIndex);
  std::set<std::uint32_t> images;
  for (std::uint32_t o = 0; o < d.n_sheets(); ++o)
    if (o != s.idx()) images.insert(r.new_sheet_of_old[o]);
  CHECK(images.size() == 11);
  CHECK(images.count(kInvalidIndex) == 0);
  require_valid(r.mesh);
}

TEST_CASE("dice a grid sheet", "[dual][sheet_ops]") {
  const HexMesh m = fixtures::grid(4, 4, 4);
  const DualStructure d = compute_dual(m);
  const SheetId s = d.sheet_of(HexId(cell_id(4, 4, 2, 0, 0)), 0);
  const SheetOpResult r = dice(m, d, s);
  CHECK(r.mesh.n_hexes() == 64 + 16);
  CHECK(r.created.size() == 16);
  // The result is a 5x4x4 grid topologically.
  CHECK(r.dual.n_sheets() == grid_sheets(5, 4, 4));
  CHECK(r.dual.n_chords() == grid_chords(5, 4, 4));
  REQUIRE(r.new_sheets.size() == 2);
  for (SheetId n : r.new_sheets) CHECK(r.dual.sheet_hexes(n).size() == 16);
  require_valid(r.mesh);

  SECTION("dice then extract one half: back to 4x4x4") {
    const SheetOpResult back = extract_sheet(r.mesh, r.dual, r.new_sheets[1]);
    CHECK(back.mesh.n_hexes() == 64);
    CHECK(back.dual.n_sheets() == grid_sheets(4, 4, 4));
    require_valid(back.mesh);
  }
}

TEST_CASE("collapse a chord of a grid", "[dual][sheet_ops]") {
  // The interior z-chord at (1,1) of a 3x3x3 grid: its 3 hexes go, the 4 hexes around
  // each level are glued in pairs; chords - 1; the two sheets crossing along it are
  // re-joined into two bent sheets: the sheet count is unchanged.
  const HexMesh m = fixtures::grid(3, 3, 3);
  const DualStructure d = compute_dual(m);
  const ChordId c = d.chord_of(HexId(cell_id(3, 3, 1, 1, 1)), 2);
  REQUIRE(d.chord(c).length == 3);
  const SheetOpResult r = collapse_chord(m, d, c);
  CHECK(r.mesh.n_hexes() == 27 - 3);
  CHECK(r.mesh.n_vertices() == 64 - 4);
  CHECK(r.dual.n_chords() == grid_chords(3, 3, 3) - 1);
  CHECK(r.dual.n_sheets() == grid_sheets(3, 3, 3));
  require_valid(r.mesh);
}

TEST_CASE("collapse chords on the boundary of a grid", "[dual][sheet_ops]") {
  const HexMesh m = fixtures::grid(3, 3, 3);
  const DualStructure d = compute_dual(m);
  SECTION("a chord on a boundary face: like the interior one") {
    const SheetOpResult r = collapse_chord(m, d, d.chord_of(HexId(cell_id(3, 3, 1, 0, 0)), 2), 0);
    CHECK(r.mesh.n_hexes() == 24);
    CHECK(r.dual.n_chords() == 26);
    CHECK(r.dual.n_sheets() == 9);
    require_valid(r.mesh);
  }
  SECTION("the corner column, along the diagonal avoiding the domain corner") {
    // Corners (1,0) and (0,1) of the column merge; hexes (1,0,k) and (0,1,k) are glued
    // through their x- and y- faces. Per level k the x-chord of row j = 0 runs on into
    // the y-chord of column i = 0: 3 fewer chords, and the collapsed one: 27 - 4 = 23.
    // The glued face identifies y-edges of (1,0,k) (sheet of layer j = 0) with x-edges of
    // (0,1,k) (sheet of layer i = 0): those two sheets become one, 9 - 1 = 8.
    const SheetOpResult r = collapse_chord(m, d, d.chord_of(HexId(0), 2), 1);
    CHECK(r.mesh.n_hexes() == 24);
    CHECK(r.dual.n_chords() == 23);
    CHECK(r.dual.n_sheets() == 8);
    // The two merged sheets (layers i = 0 and j = 0) have one image.
    CHECK(r.new_sheet_of_old[d.sheet_of(HexId(cell_id(3, 3, 0, 2, 0)), 0).idx()] ==
          r.new_sheet_of_old[d.sheet_of(HexId(cell_id(3, 3, 2, 0, 0)), 1).idx()]);
    require_valid(r.mesh);
  }
  SECTION("a boundary sheet extracted: a 2x3x3 grid") {
    const SheetOpResult r = extract_sheet(m, d, d.sheet_of(HexId(0), 0));
    CHECK(r.mesh.n_hexes() == 18);
    CHECK(r.dual.n_sheets() == grid_sheets(2, 3, 3));
    CHECK(r.dual.n_chords() == grid_chords(2, 3, 3));
    require_valid(r.mesh);
  }
}

TEST_CASE("dice the pillow sheet", "[dual][sheet_ops]") {
  // The pillow layer around the centre of 3x3x3 has 6 hexes; its tangential chords are
  // 3 closed rings of 4 hexes (one around each axis), doubled by dicing: chords 30 + 3.
  const HexMesh m = fixtures::grid(3, 3, 3);
  const SheetOpResult p = pillow(m, std::vector<HexId>{HexId(13)});
  REQUIRE(p.dual.n_chords() == 30);
  const SheetOpResult r = dice(p.mesh, p.dual, p.new_sheets.at(0));
  CHECK(r.mesh.n_hexes() == 33 + 6);
  CHECK(r.dual.n_sheets() == 11);
  CHECK(r.dual.n_chords() == 33);
  REQUIRE(r.new_sheets.size() == 2);
  for (SheetId s : r.new_sheets) CHECK(r.dual.sheet(s).closed());
  require_valid(r.mesh);
}

TEST_CASE("sheet operations refuse with the reason", "[dual][sheet_ops][errors]") {
  std::string msg;
  const HexMesh g = fixtures::grid(3, 3, 3);
  SECTION("extracting a self-intersecting sheet") {
    const HexMesh ring = fixtures::twisted_ring(4, 1).mesh();
    const DualStructure d = compute_dual(ring);
    SheetId bad;
    for (std::uint32_t s = 0; s < d.n_sheets(); ++s)
      if (d.sheet(SheetId(s)).self_intersecting) bad = SheetId(s);
    REQUIRE(bad.is_valid());
    CHECK(refusal([&] { (void)extract_sheet(ring, d, bad); }, msg) == SheetOpError::Reason::SelfIntersecting);
    CHECK(contains(msg, "self-intersecting"));
    CHECK(refusal([&] { (void)dice(ring, d, bad); }, msg) == SheetOpError::Reason::SelfIntersecting);
  }
  SECTION("extracting a self-touching sheet") {
    const HexMesh band = fixtures::spiral_band(4, 10).mesh();
    const DualStructure d = compute_dual(band);
    SheetId bad;
    for (std::uint32_t s = 0; s < d.n_sheets(); ++s)
      if (d.sheet(SheetId(s)).self_touching) bad = SheetId(s);
    REQUIRE(bad.is_valid());
    CHECK(refusal([&] { (void)extract_sheet(band, d, bad); }, msg) == SheetOpError::Reason::SelfTouching);
    CHECK(contains(msg, "self-touching"));
  }
  SECTION("collapsing a chord that closes with the other diagonal, or leaves nothing") {
    const HexMesh ring = fixtures::twisted_ring(6, 1).mesh();
    const DualStructure d = compute_dual(ring);
    ChordId closed;
    for (std::uint32_t c = 0; c < d.n_chords(); ++c)
      if (d.chord(ChordId(c)).closed) closed = ChordId(c);
    REQUIRE(closed.is_valid());
    CHECK(refusal([&] { (void)collapse_chord(ring, d, closed); }, msg) == SheetOpError::Reason::ChordTwisted);
    CHECK(contains(msg, "other diagonal"));
    const HexMesh column = fixtures::grid(1, 1, 3);
    const DualStructure dc = compute_dual(column);
    CHECK(refusal([&] { (void)collapse_chord(column, dc, dc.chord_of(HexId(0), 2)); }, msg) ==
          SheetOpError::Reason::InvalidResult);
    CHECK(contains(msg, "no hexes"));
  }
  SECTION("out-of-range sheet and chord") {
    CHECK(refusal([&] { (void)extract_sheet(g, SheetId(99)); }, msg) == SheetOpError::Reason::SheetOutOfRange);
    CHECK(contains(msg, "out of range"));
    CHECK(refusal([&] { (void)collapse_chord(g, ChordId(999)); }, msg) == SheetOpError::Reason::ChordOutOfRange);
  }
  SECTION("invalid shrink sets") {
    CHECK(refusal([&] { (void)pillow(g, std::vector<HexId>{}); }, msg) == SheetOpError::Reason::EmptySet);
    CHECK(contains(msg, "empty"));
    CHECK(refusal([&] { (void)pillow(g, std::vector<HexId>{HexId(27)}); }, msg) == SheetOpError::Reason::HexOutOfRange);
    CHECK(contains(msg, "hex 27 is out of range"));
    std::vector<HexId> all;
    for (std::uint32_t h = 0; h < 27; ++h) all.push_back(HexId(h));
    CHECK(refusal([&] { (void)pillow(g, all); }, msg) == SheetOpError::Reason::NothingToPillow);
    // Two hexes sharing only an edge: (0,0,1) and (1,1,1) share the z-edge at x = y = 1.
    CHECK(refusal([&] { (void)pillow(g, std::vector<HexId>{HexId(cell_id(3, 3, 0, 0, 1)), HexId(cell_id(3, 3, 1, 1, 1))}); },
                  msg) == SheetOpError::Reason::NonManifoldEdge);
    CHECK(contains(msg, "4 pillowed faces meet at edge"));
    // Two hexes sharing only a vertex: (0,0,0) and (1,1,1) share vertex (1,1,1).
    CHECK(refusal([&] { (void)pillow(g, std::vector<HexId>{HexId(0), HexId(cell_id(3, 3, 1, 1, 1))}); }, msg) ==
          SheetOpError::Reason::NonManifoldVertex);
    CHECK(contains(msg, "vertex 21 form 2 fans"));
    PillowOptions o;
    o.shrink = 1.5;
    CHECK(refusal([&] { (void)pillow(g, std::vector<HexId>{HexId(13)}, o); }, msg) == SheetOpError::Reason::BadParameter);
  }
  SECTION("pillow_faces: a face inside the set, an uncovered face") {
    const std::vector<HexId> two{HexId(0), HexId(1)};  // (0,0,0), (1,0,0)
    CHECK(refusal([&] { (void)pillow_faces(g, two, std::vector<HalfFaceId>{half_face(HexId(0), 1)}); }, msg) ==
          SheetOpError::Reason::FaceNotOnSetBoundary);
    // Hex 13 alone, only its x+ face: its y- face (towards hex 10) has pillowed vertices.
    CHECK(refusal([&] { (void)pillow_faces(g, std::vector<HexId>{HexId(13)}, std::vector<HalfFaceId>{half_face(HexId(13), 1)}); },
                  msg) == SheetOpError::Reason::UncoveredFace);
    CHECK(contains(msg, "is not pillowed"));
  }
}

TEST_CASE("property: random connected shrink sets in random grids", "[dual][sheet_ops][property]") {
  // A set is predicted valid when, at every lattice vertex, the set's cells around it
  // are face-connected among themselves and so are the grid cells around it outside
  // the set (the test's own criterion, on the lattice). Valid sets must pillow into a
  // conforming mesh with one more sheet per component of the pillowed surface (a set
  // spanning the grid can cut it: two components) and as many new hexes as the set has
  // faces towards non-set cells, no hex inverted unless the set has a saddle point;
  // the others must be refused as non-manifold. Every hex of a result is valid (the
  // validity rule of sheet_ops.hpp): at a saddle point, where no offset of the copy keeps
  // every new hex positive, the local repair must mend it or the pillow is refused
  // (InvalidHexes), and only there.
  std::mt19937 rng(20261213);
  int accepted = 0, refused = 0, saddles = 0, saddles_refused = 0;
  for (int trial = 0; trial < 400 && accepted < 30; ++trial) {
    std::uniform_int_distribution<int> dim(2, 4);
    const int n[3] = {dim(rng), dim(rng), dim(rng)};
    const int total = n[0] * n[1] * n[2];
    auto inside = [&](int i, int j, int k) { return i >= 0 && j >= 0 && k >= 0 && i < n[0] && j < n[1] && k < n[2]; };
    auto id = [&](int i, int j, int k) { return cell_id(n[0], n[1], i, j, k); };
    // Grow a random connected set by face neighbours.
    const int target = std::uniform_int_distribution<int>(1, std::min(8, total - 1))(rng);
    std::set<std::array<int, 3>> set;
    set.insert({std::uniform_int_distribution<int>(0, n[0] - 1)(rng), std::uniform_int_distribution<int>(0, n[1] - 1)(rng),
                std::uniform_int_distribution<int>(0, n[2] - 1)(rng)});
    static constexpr int dirs[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
    for (int guard = 0; static_cast<int>(set.size()) < target && guard < 200; ++guard) {
      auto it = set.begin();
      std::advance(it, std::uniform_int_distribution<int>(0, static_cast<int>(set.size()) - 1)(rng));
      const auto& d = dirs[std::uniform_int_distribution<int>(0, 5)(rng)];
      const std::array<int, 3> c{(*it)[0] + d[0], (*it)[1] + d[1], (*it)[2] + d[2]};
      if (inside(c[0], c[1], c[2])) set.insert(c);
    }
    auto in_set = [&](int i, int j, int k) { return set.count({i, j, k}) > 0; };
    // Boundary quads: set faces towards in-grid cells outside the set. Their lattice
    // vertices give the components of the pillowed surface (one new sheet each).
    std::size_t quads = 0;
    const int nvx = n[0] + 1, nvy = n[1] + 1;
    std::vector<int> comp(static_cast<std::size_t>(nvx * nvy * (n[2] + 1)), -1);
    std::vector<std::array<int, 4>> face_vertices;
    for (const auto& c : set)
      for (const auto& d : dirs) {
        const int i = c[0] + d[0], j = c[1] + d[1], k = c[2] + d[2];
        if (!inside(i, j, k) || in_set(i, j, k)) continue;
        ++quads;
        // The face's 4 lattice points: fixed coordinate along the direction's axis.
        std::array<int, 4> fv{};
        int q = 0;
        for (int a = 0; a < 2; ++a)
          for (int b = 0; b < 2; ++b) {
            int p[3] = {c[0], c[1], c[2]};
            const int axis = d[0] != 0 ? 0 : (d[1] != 0 ? 1 : 2);
            p[axis] += d[axis] > 0 ? 1 : 0;
            p[(axis + 1) % 3] += a;
            p[(axis + 2) % 3] += b;
            fv[static_cast<std::size_t>(q++)] = p[0] + nvx * (p[1] + nvy * p[2]);
          }
        face_vertices.push_back(fv);
      }
    // Components of the pillowed faces through shared lattice points (label propagation).
    std::vector<int> label(face_vertices.size());
    std::iota(label.begin(), label.end(), 0);
    for (bool changed = true; changed;) {
      changed = false;
      for (std::size_t a = 0; a < face_vertices.size(); ++a)
        for (std::size_t b = 0; b < face_vertices.size(); ++b) {
          bool share = false;
          for (int x : face_vertices[a])
            for (int y : face_vertices[b]) share = share || x == y;
          if (share && label[b] < label[a]) {
            label[a] = label[b];
            changed = true;
          }
        }
    }
    std::size_t components = 0;
    for (std::size_t a = 0; a < label.size(); ++a) components += label[a] == static_cast<int>(a) ? 1 : 0;
    // A saddle lattice point: pillowed faces at it facing opposite ways along one axis.
    // No single offset of the copy keeps every new hex there positive (see sheet_ops.hpp).
    bool saddle = false;
    // The lattice criterion.
    bool manifold = true;
    for (int k = 0; k <= n[2] && manifold; ++k)
      for (int j = 0; j <= n[1] && manifold; ++j)
        for (int i = 0; i <= n[0] && manifold; ++i) {
          std::vector<std::array<int, 3>> s_oct, o_oct;
          for (int c = 0; c < 8; ++c) {
            const int a = i - 1 + (c & 1), b = j - 1 + ((c >> 1) & 1), e = k - 1 + ((c >> 2) & 1);
            if (!inside(a, b, e)) continue;
            (in_set(a, b, e) ? s_oct : o_oct).push_back({a, b, e});
          }
          auto connected = [](const std::vector<std::array<int, 3>>& v) {
            if (v.empty()) return true;
            std::vector<char> seen(v.size(), 0);
            std::vector<std::size_t> stack{0};
            seen[0] = 1;
            while (!stack.empty()) {
              const std::size_t x = stack.back();
              stack.pop_back();
              for (std::size_t y = 0; y < v.size(); ++y) {
                const int diff = std::abs(v[x][0] - v[y][0]) + std::abs(v[x][1] - v[y][1]) + std::abs(v[x][2] - v[y][2]);
                if (!seen[y] && diff == 1) {
                  seen[y] = 1;
                  stack.push_back(y);
                }
              }
            }
            return std::all_of(seen.begin(), seen.end(), [](char s) { return s != 0; });
          };
          if (!s_oct.empty() && !o_oct.empty() && (!connected(s_oct) || !connected(o_oct))) manifold = false;
          int signs[3] = {0, 0, 0};
          for (const auto& a : s_oct)
            for (const auto& b : o_oct) {
              int diff = 0, axis = 0;
              for (int x = 0; x < 3; ++x)
                if (a[x] != b[x]) {
                  ++diff;
                  axis = x;
                }
              if (diff == 1) signs[axis] |= a[axis] > b[axis] ? 1 : 2;
            }
          for (int x : signs) saddle = saddle || x == 3;
        }
    const HexMesh m = fixtures::grid(n[0], n[1], n[2]);
    std::vector<HexId> hexes;
    for (const auto& c : set) hexes.push_back(HexId(id(c[0], c[1], c[2])));
    std::ostringstream cells_text;
    for (const auto& c : set) cells_text << ' ' << c[0] << ' ' << c[1] << ' ' << c[2];
    INFO("grid " << n[0] << "x" << n[1] << "x" << n[2] << ", set of " << set.size() << ", trial " << trial << ": cells"
                 << cells_text.str());
    if (!manifold) {
      std::string msg;
      const auto reason = refusal([&] { (void)pillow(m, hexes); }, msg);
      CHECK((reason == SheetOpError::Reason::NonManifoldEdge || reason == SheetOpError::Reason::NonManifoldVertex));
      ++refused;
      continue;
    }
    SheetOpResult r;
    try {
      r = pillow(m, hexes);
    } catch (const SheetOpError& e) {
      INFO(e.what());
      CHECK(e.reason() == SheetOpError::Reason::InvalidHexes);
      CHECK(saddle);
      ++saddles_refused;
      continue;
    }
    CHECK(r.mesh.n_hexes() == static_cast<std::size_t>(total) + quads);
    CHECK(r.dual.n_sheets() == grid_sheets(n[0], n[1], n[2]) + components);
    CHECK(r.new_sheets.size() == components);
    const ConformityReport c = check_conformity(r.mesh);
    CHECK(c.conforming);
    CHECK(c.boundary_euler == 2);
    CHECK(quality_table(r.mesh).invalid() == 0);
    saddles += saddle ? 1 : 0;
    ++accepted;
  }
  CHECK(accepted == 30);
  WARN("random grid pillows: " << accepted << " accepted (" << saddles << " with a saddle point), " << refused
                               << " refused as non-manifold, " << saddles_refused << " saddles refused as invalid");
  CHECK(refused > 0);
  CHECK(saddles > 0);  // the repair was put to the test
  CHECK(saddles < accepted);
}
