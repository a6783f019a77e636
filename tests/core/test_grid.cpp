// Box grids (counts, ijk, volumes) and the recognition of structured blocks, including
// shuffled numberings and rotated corner orders, and non-blocks that must be rejected.
#include <catch2/catch.hpp>

#include <algorithm>
#include <numeric>
#include <random>

#include "hexdual/core/grid.hpp"
#include "hexdual/core/hex_tables.hpp"

using namespace hexdual;

namespace {

std::size_t sz(long v) { return static_cast<std::size_t>(v); }

// Renumbers hexes and vertices randomly and rotates each hex's corner order by a random
// orientation-preserving cube symmetry; returns old hex of each new hex.
HexMesh shuffled(const HexMesh& m, std::mt19937& rng, std::vector<std::uint32_t>& old_of_new) {
  std::vector<std::uint32_t> vperm(m.n_vertices());
  std::iota(vperm.begin(), vperm.end(), 0u);
  std::shuffle(vperm.begin(), vperm.end(), rng);  // new id of old vertex v: vperm[v]
  std::vector<Vec3> pts(m.n_vertices());
  for (std::size_t v = 0; v < pts.size(); ++v) pts[vperm[v]] = m.points()[v];
  old_of_new.resize(m.n_hexes());
  std::iota(old_of_new.begin(), old_of_new.end(), 0u);
  std::shuffle(old_of_new.begin(), old_of_new.end(), rng);
  std::vector<int> rotations;
  for (int s = 0; s < hex::kSymmetries; ++s)
    if (hex::kCubeSymmetries[s].preserves_orientation) rotations.push_back(s);
  REQUIRE(rotations.size() == 24);
  std::uniform_int_distribution<std::size_t> pick(0, rotations.size() - 1);
  std::vector<HexCell> cells(m.n_hexes());
  for (std::size_t h = 0; h < cells.size(); ++h) {
    const HexCell& old = m.cell(HexId(old_of_new[h]));
    const auto& s = hex::kCubeSymmetries[rotations[pick(rng)]];
    for (int c = 0; c < 8; ++c) cells[h][c] = vperm[old[s.corner[c]]];
  }
  return HexMesh(std::move(pts), std::move(cells));
}

}  // namespace

TEST_CASE("box grid counts", "[core][grid]") {
  const std::vector<GridDims> sizes{{1, 1, 1}, {1, 5, 2}, {2, 2, 2}, {3, 4, 5}, {7, 1, 1}, {1, 1, 6}};
  for (const auto& d : sizes) {
    const long nx = d[0], ny = d[1], nz = d[2];
    INFO(nx << "x" << ny << "x" << nz);
    const HexMesh m = box_grid(d, {2.0, 3.0, 4.0}, {-1, 0, 10});
    CHECK(m.n_hexes() == sz(nx * ny * nz));
    CHECK(m.n_vertices() == sz((nx + 1) * (ny + 1) * (nz + 1)));
    CHECK(m.n_faces() == sz((nx + 1) * ny * nz + nx * (ny + 1) * nz + nx * ny * (nz + 1)));
    CHECK(m.n_edges() == sz(nx * (ny + 1) * (nz + 1) + (nx + 1) * ny * (nz + 1) + (nx + 1) * (ny + 1) * nz));
    CHECK(m.n_boundary_faces() == sz(2 * (nx * ny + ny * nz + nx * nz)));
    const auto ijk = m.hex_attributes().get<std::int32_t>("ijk");
    REQUIRE(ijk.size() == 3 * m.n_hexes());
    const double cell = (2.0 / d[0]) * (3.0 / d[1]) * (4.0 / d[2]);
    for (std::uint32_t h = 0; h < m.n_hexes(); ++h) {
      CHECK(hex_volume(m.hex_points(HexId(h))) == Approx(cell));
      // i fastest, and corner 0 of the hex sits at its (i,j,k) lattice point
      CHECK(h == grid_hex(d, ijk[3 * h], ijk[3 * h + 1], ijk[3 * h + 2]));
      CHECK(m.cell(HexId(h))[0] == grid_vertex(d, ijk[3 * h], ijk[3 * h + 1], ijk[3 * h + 2]));
    }
    const auto bb = bounding_box(m.points());
    CHECK(bb.min == Vec3{-1, 0, 10});
    CHECK(bb.max.x == Approx(1.0));
    CHECK(bb.max.z == Approx(14.0));
  }
}

TEST_CASE("box grid from spacing, and bad arguments", "[core][grid]") {
  const HexMesh m = box_grid_spacing({2, 3, 1}, {0.5, 0.25, 2}, {1, 1, 1});
  CHECK(m.point(VertexId(grid_vertex({2, 3, 1}, 2, 3, 1))) == Vec3{2.0, 1.75, 3.0});
  CHECK_THROWS_AS(box_grid({0, 1, 1}), Error);
  CHECK_THROWS_AS(box_grid({1, 1, 1}, {1, -1, 1}), Error);
  CHECK_THROWS_AS(structured_grid({1, 1, 1}, std::vector<Vec3>(7)), Error);
}

TEST_CASE("recognise_structured on grids", "[core][grid]") {
  for (const GridDims& d : std::vector<GridDims>{{1, 1, 1}, {1, 5, 2}, {4, 3, 2}, {3, 3, 3}, {6, 1, 2}}) {
    INFO(d[0] << "x" << d[1] << "x" << d[2]);
    const HexMesh m = box_grid(d, {double(d[0]), double(d[1]), double(d[2])});
    const auto r = recognise_structured(m);
    REQUIRE(r);
    CHECK(*r == d);
  }
}

TEST_CASE("recognise_structured on shuffled numberings and corner orders", "[core][grid]") {
  std::mt19937 rng(7);
  for (const GridDims& d : std::vector<GridDims>{{4, 3, 2}, {1, 5, 2}, {2, 2, 2}, {5, 1, 1}}) {
    INFO(d[0] << "x" << d[1] << "x" << d[2]);
    const HexMesh grid = box_grid(d, {double(d[0]), double(d[1]), double(d[2])});
    const auto ijk0 = grid.hex_attributes().get<std::int32_t>("ijk");
    for (int trial = 0; trial < 3; ++trial) {
      std::vector<std::uint32_t> old_of_new;
      HexMesh m = shuffled(grid, rng, old_of_new);
      REQUIRE_FALSE(m.hex_attributes().has("ijk"));
      const auto r = recognise_structured(m);
      REQUIRE(r);
      GridDims sorted_r = *r, sorted_d = d;
      std::sort(sorted_r.begin(), sorted_r.end());
      std::sort(sorted_d.begin(), sorted_d.end());
      CHECK(sorted_r == sorted_d);  // the contract: dims up to axis order
      CHECK(*r == d);               // and, since the grid is axis-aligned, in its own order
      const auto a = assign_structured_ijk(m);
      REQUIRE(a);
      const auto ijk = m.hex_attributes().get<std::int32_t>("ijk");
      bool same = true;
      for (std::size_t h = 0; h < m.n_hexes(); ++h)
        for (int c = 0; c < 3; ++c) same = same && ijk[3 * h + c] == ijk0[3 * old_of_new[h] + c];
      CHECK(same);
    }
  }
}

TEST_CASE("numbered_as_grid: a grid as structured_grid numbers it, and nothing else", "[core][grid]") {
  std::mt19937 rng(5);
  for (const GridDims& d : std::vector<GridDims>{{1, 1, 1}, {4, 3, 2}, {1, 5, 2}}) {
    INFO(d[0] << "x" << d[1] << "x" << d[2]);
    const HexMesh grid = box_grid(d, {double(d[0]), double(d[1]), double(d[2])});
    const auto r = numbered_as_grid(grid);
    REQUIRE(r);
    CHECK(*r == d);
    // Renumbered hexes and vertices, corners rotated: still a block, not so numbered.
    std::vector<std::uint32_t> old_of_new;
    const HexMesh m = shuffled(grid, rng, old_of_new);
    CHECK_FALSE(numbered_as_grid(m));
    CHECK(recognise_structured(m));
  }
  // The ijk attribute kept but one hex's corners listed from another corner (the same
  // hex turned a quarter about z: bottom and top quads rotated alike): refused.
  const HexMesh grid = box_grid({3, 2, 2});
  std::vector<HexCell> cells(grid.cells().begin(), grid.cells().end());
  std::rotate(cells[4].begin(), cells[4].begin() + 1, cells[4].begin() + 4);
  std::rotate(cells[4].begin() + 4, cells[4].begin() + 5, cells[4].end());
  HexMesh turned(std::vector<Vec3>(grid.points().begin(), grid.points().end()), std::move(cells));
  turned.hex_attributes() = grid.hex_attributes();
  CHECK_FALSE(numbered_as_grid(turned));
}

TEST_CASE("recognise_structured without geometry: dims up to axis order", "[core][grid]") {
  std::mt19937 rng(11);
  const HexMesh grid = box_grid({4, 3, 2});
  std::vector<std::uint32_t> old_of_new;
  HexMesh m = shuffled(grid, rng, old_of_new);
  for (Vec3& p : m.points_mutable()) p = Vec3{std::nan(""), std::nan(""), std::nan("")};
  const auto r = assign_structured_ijk(m);
  REQUIRE(r);
  GridDims s = *r;
  std::sort(s.begin(), s.end());
  CHECK(s == GridDims{2, 3, 4});
  // ijk is a bijection onto the cells of the block
  const auto ijk = m.hex_attributes().get<std::int32_t>("ijk");
  std::vector<int> hit(m.n_hexes(), 0);
  for (std::size_t h = 0; h < m.n_hexes(); ++h) ++hit[grid_hex(*r, ijk[3 * h], ijk[3 * h + 1], ijk[3 * h + 2])];
  CHECK(std::all_of(hit.begin(), hit.end(), [](int x) { return x == 1; }));
}

TEST_CASE("recognise_structured rejects non-blocks", "[core][grid]") {
  const HexMesh grid = box_grid({3, 3, 1});
  std::vector<Vec3> pts(grid.points().begin(), grid.points().end());
  std::vector<HexCell> all(grid.cells().begin(), grid.cells().end());

  SECTION("L-shape") {
    // keep the cells with i == 0 or j == 0
    std::vector<HexCell> cells;
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i)
        if (i == 0 || j == 0) cells.push_back(all[grid_hex({3, 3, 1}, i, j, 0)]);
    REQUIRE(cells.size() == 5);
    CHECK_FALSE(recognise_structured(HexMesh(pts, cells)));
  }
  SECTION("ring (a block with a hole)") {
    std::vector<HexCell> cells = all;
    cells.erase(cells.begin() + grid_hex({3, 3, 1}, 1, 1, 0));
    CHECK_FALSE(recognise_structured(HexMesh(pts, cells)));
  }
  SECTION("an extra hex on a boundary face") {
    // A pillow-like hex on top of cell (1,1,0): its bottom is that cell's top face.
    std::vector<Vec3> p2 = pts;
    std::vector<HexCell> cells = all;
    const HexCell& c = all[grid_hex({3, 3, 1}, 1, 1, 0)];
    HexCell extra{};
    for (int i = 0; i < 4; ++i) {
      extra[i] = c[4 + i];
      p2.push_back(pts[c[4 + i]] + Vec3{0, 0, 1});
      extra[4 + i] = static_cast<std::uint32_t>(p2.size() - 1);
    }
    cells.push_back(extra);
    const HexMesh m(p2, cells);
    CHECK(m.n_hexes() == 10);
    CHECK_FALSE(recognise_structured(m));
  }
  SECTION("two separate blocks") {
    std::vector<Vec3> p2 = pts;
    std::vector<HexCell> cells = all;
    const auto n = static_cast<std::uint32_t>(pts.size());
    for (const Vec3& q : pts) p2.push_back(q + Vec3{10, 0, 0});
    for (HexCell c : all) {
      for (auto& v : c) v += n;
      cells.push_back(c);
    }
    CHECK_FALSE(recognise_structured(HexMesh(p2, cells)));
  }
  SECTION("empty mesh") { CHECK_FALSE(recognise_structured(HexMesh())); }
}
