// update_dual: the incremental dual after an edit must be, element by element, the dual
// compute_dual gives of the new mesh (the independent value here is compute_dual itself,
// whose counts the other dual tests pin to grid formulas), while recomputing only the
// sheets and chords the edit touched, counted by hand below.
#include <catch2/catch.hpp>

#include <algorithm>
#include <numeric>
#include <random>

#include "hexdual/core/error.hpp"
#include "hexdual/dual/dual.hpp"
#include "hexdual/dual/sheet_ops.hpp"
#include "test_dual_fixtures.hpp"

using namespace hexdual;

namespace {

std::uint32_t cell_id(int nx, int ny, int i, int j, int k) { return static_cast<std::uint32_t>(i + nx * (j + ny * k)); }

/// The whole DualStructure and, on a mismatch, which part differs first.
void require_same(const DualStructure& got, const DualStructure& want) {
  REQUIRE(got.n_sheets() == want.n_sheets());
  REQUIRE(got.n_chords() == want.n_chords());
  REQUIRE(got.n_hexes() == want.n_hexes());
  for (std::uint32_t s = 0; s < want.n_sheets(); ++s) {
    INFO("sheet " << s);
    REQUIRE(got.sheet(SheetId(s)) == want.sheet(SheetId(s)));
  }
  for (std::uint32_t c = 0; c < want.n_chords(); ++c) {
    INFO("chord " << c);
    REQUIRE(got.chord(ChordId(c)) == want.chord(ChordId(c)));
  }
  REQUIRE(got.classified() == want.classified());
  REQUIRE(got == want);  // labels and lists too
}

/// Checks the op's dual against a rebuild, and that every sheet the update carried over
/// (not in updated_sheets) is an old sheet with the same hexes, mapped.
void check_update(const DualStructure& dual_before, const SheetOpResult& r) {
  require_same(r.dual, compute_dual(r.mesh));
  std::vector<char> updated(r.dual.n_sheets(), 0);
  for (SheetId s : r.updated_sheets) updated[s.idx()] = 1;
  for (std::uint32_t s = 0; s < r.dual.n_sheets(); ++s) {
    if (updated[s]) continue;
    const auto hexes = r.dual.sheet_hexes(SheetId(s));
    const HexId o(r.origin_of_new[hexes.front().idx()]);
    int axis = 0;
    while (r.dual.sheet_of(hexes.front(), axis) != SheetId(s)) ++axis;
    const SheetId old = dual_before.sheet_of(o, axis);
    INFO("carried-over sheet " << s << " from old sheet " << old.idx());
    REQUIRE(dual_before.sheet_hexes(old).size() == hexes.size());
    for (HexId h : dual_before.sheet_hexes(old)) CHECK(r.new_hex_of_old[h.idx()] != kInvalidIndex);
  }
}

}  // namespace

TEST_CASE("update_dual after pillowing one hex of a 4x4x4 grid recomputes exactly the sheets and chords through it",
          "[dual][update]") {
  // A 4^3 grid has 4+4+4 = 12 sheets and 3*16 = 48 chords. Pillowing the interior hex
  // (1,1,1) touches the 3 sheets through it (each extended by the pillow hexes it
  // crosses) and adds the closed pillow sheet: 13 sheets, 4 recomputed, 9 carried over.
  // Chords: the 3 through the hex are lengthened by the 2 pillow hexes each passes, and
  // the 6 pillow hexes' tangential slots form 3 closed rings of 4 around the inner
  // cube: 51 chords, 6 recomputed.
  const HexMesh m = fixtures::grid(4, 4, 4);
  const DualStructure d = compute_dual(m);
  const std::vector<HexId> set{HexId(cell_id(4, 4, 1, 1, 1))};
  const SheetOpResult r = pillow(m, d, set);
  CHECK(r.dual.n_sheets() == 13);
  CHECK(r.updated_sheets.size() == 4);
  CHECK(r.dual.n_chords() == 51);
  CHECK(r.updated_chords.size() == 6);
  check_update(d, r);
  // The pillow sheet is among the recomputed ones and is a sphere.
  REQUIRE(r.new_sheets.size() == 1);
  CHECK(std::binary_search(r.updated_sheets.begin(), r.updated_sheets.end(), r.new_sheets[0]));
  CHECK(r.dual.sheet(r.new_sheets[0]).euler == 2);
  // Without the input's dual the result is the same dual, but nothing is reported updated.
  const SheetOpResult whole = pillow(m, set);
  CHECK(whole.updated_sheets.empty());
  require_same(whole.dual, r.dual);
}

TEST_CASE("update_dual takes in an old class that a new hex is glued onto", "[dual][update]") {
  // Old: two disjoint unit hexes (6 sheets, 6 chords). New: the same two hexes sharing a
  // face (a 2x1x1 grid: 2+1+1 = 4 sheets, 2+2+1 = 5 chords). Hex 0 keeps its vertices
  // (clean, and its old sheets and chords are untouched by any deleted or unclean hex);
  // hex 1 is rebuilt on hex 0's x+ face. Hex 0's y and z sheets and its x chord are
  // joined by hex 1: the update must take them in (3 sheets and 3 chords recomputed:
  // hex 1's x sheet, the joined y and z sheets; the joined x chord, hex 1's y and z
  // chords) and carry hex 0's x sheet and y, z chords.
  const auto a = fixtures::grid_cells(1, 1, 1);
  const auto b = fixtures::grid_cells(1, 1, 1, Vec3{5, 0, 0});
  const HexMesh old_mesh = fixtures::disjoint_union(a, b).mesh();
  const HexMesh new_mesh = fixtures::grid(2, 1, 1);
  // grid(2,1,1): vertex (i,j,k) = i + 3(j + 2k); hex 0 = (0..1), hex 1 = (1..2) in x.
  // Old hex 0 vertex (i,j,k) = i + 2(j + 2k) -> new i + 3(j + 2k); old hex 1's vertices
  // are gone (new hex 1 is not their image).
  std::vector<std::uint32_t> hex_map{0, 1}, vertex_map(16, kInvalidIndex);
  for (std::uint32_t k = 0; k < 2; ++k)
    for (std::uint32_t j = 0; j < 2; ++j)
      for (std::uint32_t i = 0; i < 2; ++i) vertex_map[i + 2 * (j + 2 * k)] = i + 3 * (j + 2 * k);
  const DualStructure old_dual = compute_dual(old_mesh);
  REQUIRE(old_dual.n_sheets() == 6);
  const DualUpdate u = update_dual(old_dual, old_mesh, new_mesh, MeshChange{hex_map, vertex_map});
  require_same(u.dual, compute_dual(new_mesh));
  CHECK(u.dual.n_sheets() == 4);
  CHECK(u.dual.n_chords() == 5);
  CHECK(u.updated_sheets.size() == 3);
  CHECK(u.updated_chords.size() == 3);
  CHECK_FALSE(std::binary_search(u.updated_sheets.begin(), u.updated_sheets.end(), u.dual.sheet_of(HexId(0), 0)));
}

TEST_CASE("update_dual refuses a change that does not fit the meshes", "[dual][update]") {
  const HexMesh m = fixtures::grid(2, 2, 2);
  const DualStructure d = compute_dual(m);
  std::vector<std::uint32_t> hexes(8), verts(27);
  std::iota(hexes.begin(), hexes.end(), 0u);
  std::iota(verts.begin(), verts.end(), 0u);
  const auto message = [&](std::vector<std::uint32_t> h, std::vector<std::uint32_t> v) -> std::string {
    try {
      (void)update_dual(d, m, m, MeshChange{h, v});
    } catch (const Error& e) {
      return e.what();
    }
    return "accepted";
  };
  CHECK(message(hexes, verts) == "accepted");  // the identity edit
  CHECK_THAT(message({0, 1, 2}, verts), Catch::Contains("maps 3 hexes"));
  auto twice = hexes;
  twice[3] = 2;
  CHECK_THAT(message(twice, verts), Catch::Contains("old hex 3 maps to new hex 2, which another old hex maps to"));
  auto far = hexes;
  far[5] = 99;
  CHECK_THAT(message(far, verts), Catch::Contains("out of range"));
  auto vfar = verts;
  vfar[0] = 1000;
  CHECK_THAT(message(hexes, vfar), Catch::Contains("vertex 1000, out of range"));
  // The identity edit recomputes nothing.
  const DualUpdate u = update_dual(d, m, m, MeshChange{hexes, verts});
  CHECK(u.updated_sheets.empty());
  CHECK(u.updated_chords.empty());
  require_same(u.dual, d);
}

TEST_CASE("update_dual equals compute_dual over random sheet operations on random meshes", "[dual][update][property]") {
  // Random grids (renumbered hexes and vertices, random corner orders), a twisted ring
  // (self-intersecting sheet) and a spiral band (self-touching sheet); on each, 6
  // random operations among pillow (random box or random hex set), dice, extract and
  // chord collapse, refused ones skipped. Each result's dual, updated from the input's,
  // must equal a rebuild, with and without classification.
  std::mt19937 rng(20261213);
  int done = 0, partial = 0;
  for (int trial = 0; trial < 60; ++trial) {
    fixtures::Cells cells;
    if (trial % 10 == 8) cells = fixtures::twisted_ring(8);
    else if (trial % 10 == 9) cells = fixtures::spiral_band(6, 20);
    else {
      std::uniform_int_distribution<int> dim(1, 5);
      cells = fixtures::renumber(fixtures::grid_cells(dim(rng), dim(rng), dim(rng)), rng);
    }
    HexMesh mesh = cells.mesh();
    DualStructure dual = compute_dual(mesh, DualOptions{.classify = trial % 3 != 0});
    for (int step = 0; step < 6; ++step) {
      INFO("trial " << trial << " step " << step << " hexes " << mesh.n_hexes());
      const std::size_t nh = mesh.n_hexes();
      std::uniform_int_distribution<std::uint32_t> pick_hex(0, static_cast<std::uint32_t>(nh - 1));
      std::uniform_int_distribution<int> pick_op(0, 4);
      try {
        SheetOpResult r;
        switch (pick_op(rng)) {
          case 0: {  // a connected blob: a hex and some of its face neighbours
            std::vector<HexId> set{HexId(pick_hex(rng))};
            for (int f = 0; f < 6; ++f)
              if (rng() % 3 == 0 && mesh.neighbour(set[0], f).is_valid()) set.push_back(mesh.neighbour(set[0], f));
            r = pillow(mesh, dual, set);
            break;
          }
          case 1: {  // random hexes, often not a valid shrink set
            std::vector<HexId> set;
            for (int i = 0; i < 3; ++i) set.push_back(HexId(pick_hex(rng)));
            r = pillow(mesh, dual, set, PillowOptions{.shrink = 0.25, .pillow_domain_boundary = rng() % 2 == 0});
            break;
          }
          case 2:
            r = dice(mesh, dual, SheetId(static_cast<std::uint32_t>(rng() % dual.n_sheets())));
            break;
          case 3:
            r = extract_sheet(mesh, dual, SheetId(static_cast<std::uint32_t>(rng() % dual.n_sheets())));
            break;
          default:
            r = collapse_chord(mesh, dual, ChordId(static_cast<std::uint32_t>(rng() % dual.n_chords())),
                               static_cast<int>(rng() % 2));
            break;
        }
        check_update(dual, r);
        // The same edit through update_dual directly, unclassified, and with either way
        // of labelling forced (incremental always / whole always): the same duals, and
        // the same touched sheets and chords.
        const MeshChange change{r.new_hex_of_old, r.new_vertex_of_old};
        const DualUpdate plain = update_dual(dual, mesh, r.mesh, change, DualOptions{.classify = false});
        require_same(plain.dual, compute_dual(r.mesh, DualOptions{.classify = false}));
        for (double above : {0.0, 1.0}) {
          INFO("update_relabel_above " << above);
          const DualUpdate forced = update_dual(dual, mesh, r.mesh, change, DualOptions{.update_relabel_above = above});
          require_same(forced.dual, r.dual);
          CHECK(forced.updated_sheets == r.updated_sheets);
          CHECK(forced.updated_chords == r.updated_chords);
        }
        if (r.updated_sheets.size() < r.dual.n_sheets()) ++partial;
        ++done;
        if (r.mesh.n_hexes() > 3000) break;  // keep the test fast
        mesh = std::move(r.mesh);
        dual = std::move(r.dual);
      } catch (const SheetOpError&) {
        // refused: nothing changed, try another
      }
    }
  }
  INFO(done << " operations, " << partial << " with sheets carried over");
  CHECK(done >= 150);
  CHECK(partial >= done / 2);  // the update is not a disguised rebuild
}
