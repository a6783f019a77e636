// The kernel build (core/src/hex_mesh.cpp) on pillowed grids, whose edges have
// valence 3 and 5 where the new sheet turns: the arrays of a kernel rebuilt from the
// result's cells (renumbered, shuffled and locally rotated too) must equal the naive
// model of tests/core/kernel_reference.hpp.
#include <catch2/catch.hpp>

#include <algorithm>
#include <numeric>
#include <random>

#include "../core/kernel_reference.hpp"
#include "hexdual/dual/sheet_ops.hpp"
#include "test_dual_fixtures.hpp"

using namespace hexdual;

namespace {

void check_against_model(std::size_t nv, const std::vector<HexCell>& cells) {
  const testing::RefKernel r = testing::reference_kernel(nv, cells);
  REQUIRE_FALSE(r.error.has_value());
  const HexMesh m(std::vector<Vec3>(nv), cells);
  REQUIRE(m.n_faces() == r.face_primary.size());
  REQUIRE(m.n_edges() == r.edge_anchor.size());
  CHECK(m.n_boundary_faces() == r.n_boundary);
  std::size_t diffs = 0;
  for (std::uint32_t hf = 0; hf < m.n_half_faces(); ++hf) {
    diffs += m.opposite(HalfFaceId(hf)).idx() != r.opposite[hf];
    diffs += m.face(HalfFaceId(hf)).idx() != r.face_of[hf];
  }
  for (std::uint32_t h = 0; h < m.n_hexes(); ++h)
    for (int e = 0; e < 12; ++e) diffs += m.edge(HexId(h), e).idx() != r.hex_edge[12 * h + static_cast<std::uint32_t>(e)];
  for (std::uint32_t e = 0; e < m.n_edges(); ++e) {
    const HexEdge a = m.edge_anchor(EdgeId(e));
    diffs += 12 * std::size_t{a.hex.idx()} + static_cast<std::size_t>(a.local_edge) != r.edge_anchor[e];
  }
  CHECK(diffs == 0);
}

}  // namespace

TEST_CASE("kernel build: pillowed grids (valence-3 and -5 edges) equal the model", "[dual][core][build]") {
  const HexMesh g = fixtures::grid_cells(5, 5, 5).mesh();
  // A 2x2x2 block in the middle, and an L of blocks touching the domain boundary.
  std::vector<HexId> block, ell;
  for (std::uint32_t k = 0; k < 5; ++k)
    for (std::uint32_t j = 0; j < 5; ++j)
      for (std::uint32_t i = 0; i < 5; ++i) {
        const HexId h(i + 5 * (j + 5 * k));
        if (i >= 1 && i < 3 && j >= 1 && j < 3 && k >= 1 && k < 3) block.push_back(h);
        if (k < 2 && ((i < 2 && j < 4) || (j < 2 && i < 4))) ell.push_back(h);
      }
  std::mt19937 rng(3);
  std::vector<int> proper;
  for (int s = 0; s < hex::kSymmetries; ++s)
    if (hex::kCubeSymmetries[s].preserves_orientation) proper.push_back(s);
  for (const auto* set : {&block, &ell}) {
    const SheetOpResult p = pillow(g, *set);
    const auto hist = testing::reference_valence_histogram(
        testing::reference_kernel(p.mesh.n_vertices(), std::vector<HexCell>(p.mesh.cells().begin(), p.mesh.cells().end())));
    // At a convex edge of the set the sheet turns: the shrunk copy of the edge has the
    // set hex and 2 pillow hexes (3), the original the 3 hexes outside and 2 pillow hexes (5).
    CHECK(hist.contains(3));
    CHECK(hist.contains(5));
    std::vector<HexCell> cells(p.mesh.cells().begin(), p.mesh.cells().end());
    check_against_model(p.mesh.n_vertices(), cells);
    for (int trial = 0; trial < 4; ++trial) {
      std::vector<std::uint32_t> perm(p.mesh.n_vertices());
      std::iota(perm.begin(), perm.end(), 0u);
      std::shuffle(perm.begin(), perm.end(), rng);
      std::vector<HexCell> c2 = cells;
      for (HexCell& c : c2) {
        const auto& s = hex::kCubeSymmetries[proper[rng() % proper.size()]];
        HexCell r{};
        for (int i = 0; i < 8; ++i) r[i] = perm[c[s.corner[i]]];
        c = r;
      }
      std::shuffle(c2.begin(), c2.end(), rng);
      check_against_model(p.mesh.n_vertices(), c2);
    }
  }
}
