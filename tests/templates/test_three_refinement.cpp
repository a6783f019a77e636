// The 3-refinement edge transition (Schneiders' 1-to-27 family: full, face and edge):
// a hex with one edge split in thirds whose two faces along that edge carry face-13's
// side-face subdivision, so that it meets its face-transition neighbours node to node.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <map>
#include <set>

#include "hexdual/core/hex_tables.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/dual/conformity.hpp"
#include "hexdual/templates/library.hpp"
#include "test_templates_common.hpp"

using namespace hexdual;
using namespace hexdual::templates;

namespace {

constexpr int kSplitEdge = 7;  // corners 5-6: x = 1, z = 1, along y

HexPoints unit_cell(int i, int j, int k) {
  HexPoints p{};
  for (int c = 0; c < hex::kCorners; ++c)
    p[static_cast<std::size_t>(c)] = Vec3{double(i + hex::kCornerCoords[static_cast<std::size_t>(c)][0]),
                                          double(j + hex::kCornerCoords[static_cast<std::size_t>(c)][1]),
                                          double(k + hex::kCornerCoords[static_cast<std::size_t>(c)][2])};
  return p;
}

using Quad = std::array<std::array<int, 2>, 4>;  // sorted corner keys in the face's plane

// The boundary quads of a piece lying on the plane `axis = value` (lattice units), each
// as its 4 corners projected into that plane, sorted (a quad is its vertex set here).
std::set<Quad> quads_on_plane(const Piece& p, int axis, int value) {
  std::map<std::array<std::uint32_t, 4>, int> uses;
  std::map<std::array<std::uint32_t, 4>, std::array<std::uint32_t, 4>> corners;
  for (const HexCell& h : p.hexes)
    for (const auto& fc : hex::kFaceCorners) {
      std::array<std::uint32_t, 4> f{};
      for (int i = 0; i < 4; ++i) f[static_cast<std::size_t>(i)] = h[static_cast<std::size_t>(fc[static_cast<std::size_t>(i)])];
      auto key = f;
      std::sort(key.begin(), key.end());
      ++uses[key];
      corners[key] = f;
    }
  std::set<Quad> out;
  const auto a = static_cast<std::size_t>(axis);
  for (const auto& [key, n] : uses) {
    if (n != 1) continue;
    bool on = true;
    Quad q{};
    for (int i = 0; i < 4; ++i) {
      const LatticePoint& l = p.local[key[static_cast<std::size_t>(i)]];
      on = on && l[a] == value;
      q[static_cast<std::size_t>(i)] = {l[(a + 1) % 3], l[(a + 2) % 3]};
    }
    if (!on) continue;
    std::sort(q.begin(), q.end());
    out.insert(q);
  }
  return out;
}

}  // namespace

TEST_CASE("edge-5: the 3-refinement edge transition loads and checks", "[templates][three-refinement]") {
  const auto lib = default_library();
  const Template* e = find_template(lib, "edge-5");
  REQUIRE(e != nullptr);
  CHECK(e->family == "3-refinement");
  CHECK(e->lattice == 12);
  CHECK(e->pattern.mask == EdgeMask(1u << kSplitEdge));
  CHECK(measured_pattern(*e) == e->pattern);
  CHECK(check_template(*e).empty());
  CHECK(e->hexes.size() == 5);
  CHECK(e->points.size() == 16);
  CHECK(find_template_for(lib, apply_symmetry(29, e->pattern), "3-refinement") == e);
  // Loading the directory again (load_library runs check_template on every file).
  const auto again = load_library(template_dir());
  CHECK(find_template(again, "edge-5") != nullptr);
}

TEST_CASE("edge-5 is a conforming mesh of the cube: 12 boundary quads, no inversion", "[templates][three-refinement]") {
  const Template& e = *find_template(default_library(), "edge-5");
  const HexMesh mesh = e.mesh();
  const ConformityReport r = templates_test::check_refinement_result(mesh);
  // The two faces along the split edge carry 4 quads each (face-13's side face), the others 1.
  CHECK(r.boundary_faces == 2 * 4 + 4 * 1);
  const QualityTable q = quality_table(mesh);
  CHECK(q.inverted == 0);
  CHECK(q.degenerate == 0);
  // Recorded in docs/thesis.md; above the thesis's 0.3077 for the common 3-refinement
  // templates (face-13's 4/13).
  CHECK(q.min == Approx(0.47266).epsilon(1e-4));
  CHECK(q.ave == Approx(0.58998).epsilon(1e-4));
  CHECK(q.min > 4.0 / 13.0);
}

TEST_CASE("edge-5's faces along the split edge are exactly face-13's side faces", "[templates][three-refinement]") {
  const auto lib = default_library();
  const Template& e = *find_template(lib, "edge-5");
  const Template& face = *find_template(lib, "face-13");
  const Piece pe = instantiate(e, 0, unit_cell(0, 0, 0));
  // Neighbour across x+: face-13 as stored (refined face z+), its x- face on the shared plane.
  const Piece fx = instantiate(face, 0, unit_cell(1, 0, 0));
  // Neighbour across z+: face-13 with its refined face x+ (toward the refined diagonal cell).
  const Piece fz = instantiate(face, SplitPattern(face_mask(kAllEdges, 1)), unit_cell(0, 0, 1));
  REQUIRE(fz.pattern.mask == face_mask(kAllEdges, 1));
  const int n = e.lattice;
  const std::set<Quad> ex = quads_on_plane(pe, 0, n), fxq = quads_on_plane(fx, 0, 0);
  const std::set<Quad> ez = quads_on_plane(pe, 2, n), fzq = quads_on_plane(fz, 2, 0);
  CHECK(ex.size() == 4);
  CHECK(ez.size() == 4);
  CHECK(ex == fxq);
  CHECK(ez == fzq);
  // The faces off the split edge are single quads.
  for (const auto& [axis, side] : {std::pair{0, 0}, std::pair{1, 0}, std::pair{1, n}, std::pair{2, 0}})
    CHECK(quads_on_plane(pe, axis, side).size() == 1);
}

TEST_CASE("edge-5 welds with two face-13 neighbours and a full-27 into a conforming block",
          "[templates][three-refinement]") {
  // The octree situation: cell (1,0,1) refined 1-to-27, its face neighbours (1,0,0) and
  // (0,0,1) face transitions toward it, the edge neighbour (0,0,0) the edge transition.
  const auto lib = default_library();
  const Template& e = *find_template(lib, "edge-5");
  const Template& face = *find_template(lib, "face-13");
  const Template& full = *find_template(lib, "full-27");
  PieceWelder w(e.lattice);
  w.add(instantiate(e, 0, unit_cell(0, 0, 0)), {0, 0, 0});
  w.add(instantiate(face, SplitPattern(face_mask(kAllEdges, 5)), unit_cell(1, 0, 0)), {1, 0, 0});
  w.add(instantiate(face, SplitPattern(face_mask(kAllEdges, 1)), unit_cell(0, 0, 1)), {0, 0, 1});
  // full-27 is stored on lattice 3: the same piece on lattice 12 (points scaled by 4).
  Piece pf = instantiate(full, 0, unit_cell(1, 0, 1));
  REQUIRE(e.lattice % pf.lattice == 0);
  const int scale = e.lattice / pf.lattice;
  for (LatticePoint& l : pf.local)
    for (auto& c : l) c *= scale;
  pf.lattice = e.lattice;
  w.add(pf, {1, 0, 1});
  const HexMesh mesh = w.build();
  CHECK(mesh.n_hexes() == 5 + 13 + 13 + 27);
  (void)templates_test::check_refinement_result(mesh);
  const QualityTable q = quality_table(mesh);
  CHECK(q.inverted == 0);
  CHECK(q.min == Approx(4.0 / 13.0).epsilon(1e-6));  // the face transitions' worst hex
}
