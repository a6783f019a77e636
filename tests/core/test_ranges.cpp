// The id and cell ranges (handles.hpp IdRange: HexMesh::hexes(), vertices(), faces(),
// edges(); grid.hpp CellRange: grid_cells): the ids 0..n-1 in ascending order, the cells
// of a box in grid_hex order, both checked against the index loops they replace.
#include <catch2/catch.hpp>

#include <iterator>
#include <ranges>
#include <vector>

#include "hexdual/core/grid.hpp"
#include "hexdual/core/hex_mesh.hpp"

using namespace hexdual;

static_assert(std::ranges::forward_range<IdRange<HexId>>);
static_assert(std::ranges::forward_range<CellRange>);
static_assert(std::is_same_v<std::ranges::range_value_t<IdRange<VertexId>>, VertexId>);

TEST_CASE("HexMesh id ranges: every id once, ascending, as the index loop", "[core][ranges]") {
  const HexMesh m = box_grid({3, 2, 4});  // 24 hexes, 60 vertices, 136 faces, 193 edges (counted below)
  std::vector<std::uint32_t> hexes, vertices, faces, edges;
  for (HexId h : m.hexes()) hexes.push_back(h.idx());
  for (VertexId v : m.vertices()) vertices.push_back(v.idx());
  for (FaceId f : m.faces()) faces.push_back(f.idx());
  for (EdgeId e : m.edges()) edges.push_back(e.idx());
  const auto iota = [](std::size_t n) {
    std::vector<std::uint32_t> out;
    for (std::uint32_t i = 0; i < n; ++i) out.push_back(i);
    return out;
  };
  // Independent counts of a 3x2x4 grid: hexes 3*2*4, vertices 4*3*5; faces normal to x
  // 4*2*4, to y 3*3*4, to z 3*2*5; edges along x 3*3*5, along y 4*2*5, along z 4*3*4.
  CHECK(hexes == iota(24));
  CHECK(vertices == iota(60));
  CHECK(faces == iota(32 + 36 + 30));
  CHECK(edges == iota(45 + 40 + 48));
  CHECK(m.hexes().size() == m.n_hexes());
  CHECK(m.vertices().size() == 60);

  const HexMesh empty;
  CHECK(empty.hexes().empty());
  CHECK(empty.hexes().begin() == empty.hexes().end());
  CHECK(std::ranges::distance(empty.vertices()) == 0);
}

TEST_CASE("grid_cells and CellRange: grid_hex order, boxes and empty boxes", "[core][ranges]") {
  const GridDims d{3, 4, 2};
  std::vector<std::uint32_t> ids;
  for (const auto& [i, j, k] : grid_cells(d)) ids.push_back(grid_hex(d, i, j, k));
  std::vector<std::uint32_t> expected;
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i) expected.push_back(grid_hex(d, i, j, k));
  CHECK(ids == expected);  // 0, 1, ..., 23: grid_hex order is i fastest
  CHECK(grid_cells(d).size() == 24);

  // A sub-box with negative corners, x fastest.
  std::vector<GridCell> cells_by_hand;
  for (const auto& c : CellRange({-1, 2, 5}, {0, 3, 5})) cells_by_hand.push_back(c);
  CHECK(cells_by_hand == std::vector<GridCell>{{-1, 2, 5}, {0, 2, 5}, {-1, 3, 5}, {0, 3, 5}});
  CHECK(CellRange({-1, 2, 5}, {0, 3, 5}).size() == 4);

  // Empty along any one axis: no cell, begin at the end.
  for (const auto& [lo, hi] : {std::pair<GridCell, GridCell>{{0, 0, 0}, {-1, 3, 3}}, {{0, 0, 0}, {3, -1, 3}},
                               {{0, 0, 0}, {3, 3, -1}}, {{2, 2, 2}, {1, 1, 1}}}) {
    const CellRange r(lo, hi);
    CHECK(r.empty());
    CHECK(r.size() == 0);
    CHECK(r.begin() == r.end());
    int n = 0;
    for ([[maybe_unused]] const auto& c : r) ++n;
    CHECK(n == 0);
  }
  const GridCell one{7, -3, 2};
  int n = 0;
  for (const auto& c : CellRange(one, one)) n += c == one ? 1 : 100;
  CHECK(n == 1);
}
