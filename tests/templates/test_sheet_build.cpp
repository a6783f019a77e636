// The a-f templates are the sheet rewrites the design says they are: rebuilt here from
// one unit hex with the dual layer's pillow_faces and dice (new nodes at edge midpoints,
// shrink 1/2), each gives exactly the stored template's hexes.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "hexdual/dual/dual.hpp"
#include "hexdual/dual/sheet_ops.hpp"
#include "hexdual/templates/library.hpp"

using namespace hexdual;
using namespace hexdual::templates;

namespace {

using HexKey = std::array<LatticePoint, 8>;

HexMesh unit_hex() {
  std::vector<Vec3> p;
  for (int c = 0; c < 8; ++c) p.push_back({double(hex::kCornerCoords[c][0]), double(hex::kCornerCoords[c][1]), double(hex::kCornerCoords[c][2])});
  return HexMesh(p, {HexCell{0, 1, 2, 3, 4, 5, 6, 7}});
}

// The hexes as sorted sets of half-lattice points: equal for the same cells whatever the
// node numbering. Every node must be exactly on the half lattice.
std::vector<HexKey> lattice_hexes(const HexMesh& m) {
  std::vector<HexKey> out;
  for (const HexCell& c : m.cells()) {
    HexKey k{};
    for (std::size_t i = 0; i < 8; ++i) {
      const Vec3 p = m.point(VertexId(c[i]));
      for (int a = 0; a < 3; ++a) {
        const double v = 2 * p[a];
        REQUIRE(std::fabs(v - std::round(v)) < 1e-12);
        k[i][static_cast<std::size_t>(a)] = static_cast<std::int32_t>(std::lround(v));
      }
    }
    std::sort(k.begin(), k.end());
    out.push_back(k);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<HexKey> stored(const std::string& name) {
  const Template* t = find_template(default_library(), name);
  REQUIRE(t != nullptr);
  REQUIRE(t->lattice == 2);
  return lattice_hexes(t->mesh());
}

PillowOptions half() {
  PillowOptions o;
  o.shrink = 0.5;
  return o;
}

HexMesh pillow_local_faces(const HexMesh& m, std::vector<HexId> set, const std::vector<int>& local_faces) {
  std::vector<HalfFaceId> faces;
  for (HexId h : set)
    for (int f : local_faces) faces.push_back(half_face(h, f));
  return pillow_faces(m, set, faces, half()).mesh;
}

// Dices the sheet of hex 0's edges along `axis`.
HexMesh dice_axis(const HexMesh& m, int axis) {
  const DualStructure d = compute_dual(m);
  return dice(m, d, d.sheet_of(HexId(0), axis)).mesh;
}

}  // namespace

TEST_CASE("a: pillowing one face of a hex is the face pillow", "[templates][sheets]") {
  CHECK(lattice_hexes(pillow_local_faces(unit_hex(), {HexId(0)}, {1})) == stored("face-pillow"));
  // Dicing the x-sheet gives the same two hexes.
  CHECK(lattice_hexes(dice_axis(unit_hex(), 0)) == stored("face-pillow"));
}

TEST_CASE("b: pillowing the two faces at edge 3 wraps a sheet around edge 0", "[templates][sheets]") {
  CHECK(lattice_hexes(pillow_local_faces(unit_hex(), {HexId(0)}, {3, 5})) == stored("edge-pillow"));
}

TEST_CASE("c: pillowing the three faces at corner 6 wraps a sheet around corner 0", "[templates][sheets]") {
  CHECK(lattice_hexes(pillow_local_faces(unit_hex(), {HexId(0)}, {1, 3, 5})) == stored("vertex-pillow"));
}

TEST_CASE("d: dicing two sheets gives the two slabs", "[templates][sheets]") {
  CHECK(lattice_hexes(dice_axis(dice_axis(unit_hex(), 0), 1)) == stored("two-slabs"));
}

TEST_CASE("e: an edge pillow diced along its directional edge is the 1-to-6", "[templates][sheets]") {
  // The design's "slab whose two halves are each edge-pillowed around their half of e":
  // the same cells are reached by pillowing first (one sheet around edge 0) and then
  // dicing the sheet of the x-edges, which runs through all three hexes.
  const HexMesh b = pillow_local_faces(unit_hex(), {HexId(0)}, {3, 5});
  REQUIRE(b.n_hexes() == 3);
  CHECK(lattice_hexes(dice_axis(b, 0)) == stored("one-to-six"));
}

TEST_CASE("e: the design's order, a slab whose two halves are each edge-pillowed, is the 1-to-6",
          "[templates][sheets]") {
  // Dice the x-sheet (two hexes x <= 1/2, x >= 1/2), then pillow the y+ and z+ faces of
  // both halves at once (one sheet around the halves of edge 0). Each copy moves by 1/2
  // of the half's edge along each pillowed normal, so every node lands on the half
  // lattice (a single mean edge length of 5/6 put them at 7/12).
  const HexMesh slab = dice_axis(unit_hex(), 0);
  REQUIRE(slab.n_hexes() == 2);
  const HexMesh e = pillow_local_faces(slab, {HexId(0), HexId(1)}, {3, 5});
  REQUIRE(e.n_hexes() == 6);
  CHECK(lattice_hexes(e) == stored("one-to-six"));
}

TEST_CASE("f: dicing the three sheets gives the 1-to-8", "[templates][sheets]") {
  CHECK(lattice_hexes(dice_axis(dice_axis(dice_axis(unit_hex(), 0), 1), 2)) == stored("one-to-eight"));
}
