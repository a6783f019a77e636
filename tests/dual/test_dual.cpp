// Sheets, chords and their classification against independently known numbers:
// grids (closed formulas), a pillowed hex, a twisted ring, a spiral band, the thesis's
// tables (against a brute-force count) and random renumberings.
#include <algorithm>
#include <catch2/catch.hpp>
#include <map>
#include <numeric>
#include <random>
#include <set>

#include "hexdual/dual/dual.hpp"
#include "test_dual_fixtures.hpp"

using namespace hexdual;

namespace {

std::size_t count_if_sheets(const DualStructure& d, auto pred) {
  return static_cast<std::size_t>(std::count_if(d.sheets().begin(), d.sheets().end(), pred));
}

/// Brute force, independent of the kernel's edge and face ids: edges as vertex pairs,
/// faces as sorted vertex quadruples, classes by repeated min-label relaxation (O(n^2)).
std::pair<std::size_t, std::size_t> brute_force_counts(const fixtures::Cells& g) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::size_t> edge_id;
  std::map<std::array<std::uint32_t, 4>, std::size_t> face_id;
  auto eid = [&](std::uint32_t a, std::uint32_t b) {
    const auto k = std::minmax(a, b);
    return edge_id.emplace(std::pair{k.first, k.second}, edge_id.size()).first->second;
  };
  auto fid = [&](const HexCell& c, int f) {
    std::array<std::uint32_t, 4> k{};
    for (int i = 0; i < 4; ++i) k[i] = c[hex::kFaceCorners[f][i]];
    std::sort(k.begin(), k.end());
    return face_id.emplace(k, face_id.size()).first->second;
  };
  std::vector<std::pair<std::size_t, std::size_t>> erel, frel;
  for (const HexCell& c : g.cells) {
    for (int f = 0; f < 6; ++f) {
      const auto& fc = hex::kFaceCorners[f];
      // The face's edges in order: 0-1, 1-2, 2-3, 3-0; opposite pairs (0,2) and (1,3).
      erel.emplace_back(eid(c[fc[0]], c[fc[1]]), eid(c[fc[2]], c[fc[3]]));
      erel.emplace_back(eid(c[fc[1]], c[fc[2]]), eid(c[fc[3]], c[fc[0]]));
    }
    for (int a = 0; a < 3; ++a) frel.emplace_back(fid(c, 2 * a), fid(c, 2 * a + 1));
  }
  auto classes = [](std::size_t n, const std::vector<std::pair<std::size_t, std::size_t>>& rel) {
    std::vector<std::size_t> lab(n);
    for (std::size_t i = 0; i < n; ++i) lab[i] = i;
    for (bool changed = true; changed;) {
      changed = false;
      for (auto [a, b] : rel) {
        const std::size_t m = std::min(lab[a], lab[b]);
        if (lab[a] != m || lab[b] != m) lab[a] = lab[b] = m, changed = true;
      }
    }
    return std::set<std::size_t>(lab.begin(), lab.end()).size();
  };
  return {classes(edge_id.size(), erel), classes(face_id.size(), frel)};
}

void check_grid(int nx, int ny, int nz, const DualStructure& d) {
  REQUIRE(d.n_sheets() == static_cast<std::size_t>(nx + ny + nz));
  REQUIRE(d.n_chords() == static_cast<std::size_t>(nx * ny + ny * nz + nx * nz));
  for (const Sheet& s : d.sheets()) {
    CHECK(s.open);
    CHECK(s.euler == 1);
    CHECK(s.genus == 0);
    CHECK(s.boundary_loops == 1);
    CHECK(s.orientable);
    CHECK(s.manifold);
    CHECK_FALSE(s.self_intersecting);
    CHECK_FALSE(s.self_touching);
  }
  const int dims[3] = {nx, ny, nz};
  std::map<std::uint32_t, int> chord_lengths;  // length -> count
  for (const Chord& c : d.chords()) {
    CHECK_FALSE(c.closed);
    CHECK_FALSE(c.self_intersecting);
    ++chord_lengths[c.length];
  }
  // Per axis: sheets and chords along that axis.
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    std::set<std::uint32_t> sheets_a;
    for (std::uint32_t h = 0; h < d.n_hexes(); ++h) sheets_a.insert(d.sheet_of(HexId(h), a).idx());
    CHECK(sheets_a.size() == static_cast<std::size_t>(dims[a]));
    for (std::uint32_t s : sheets_a) {
      const Sheet& sh = d.sheet(SheetId(s));
      CHECK(sh.n_hexes == static_cast<std::uint32_t>(dims[b] * dims[c]));
      CHECK(sh.n_edges == static_cast<std::uint32_t>((dims[b] + 1) * (dims[c] + 1)));
      CHECK(sh.n_faces == static_cast<std::uint32_t>(dims[b] * (dims[c] + 1) + (dims[b] + 1) * dims[c]));
    }
    std::set<std::uint32_t> chords_a;
    for (std::uint32_t h = 0; h < d.n_hexes(); ++h) chords_a.insert(d.chord_of(HexId(h), a).idx());
    CHECK(chords_a.size() == static_cast<std::size_t>(dims[b] * dims[c]));
    for (std::uint32_t ch : chords_a) CHECK(d.chord(ChordId(ch)).length == static_cast<std::uint32_t>(dims[a]));
  }
}

}  // namespace

TEST_CASE("grid sheets and chords follow the closed formulas", "[dual]") {
  for (auto [nx, ny, nz] : {std::array{1, 1, 1}, std::array{2, 3, 4}, std::array{1, 1, 5}, std::array{3, 3, 3},
                            std::array{5, 2, 1}}) {
    INFO(nx << "x" << ny << "x" << nz);
    const HexMesh m = fixtures::grid(nx, ny, nz);
    const DualStructure d = compute_dual(m);
    check_grid(nx, ny, nz, d);
  }
}

TEST_CASE("sheet and chord lists are consistent with the per-hex labels", "[dual]") {
  const HexMesh m = fixtures::grid(2, 3, 4);
  const DualStructure d = compute_dual(m);
  std::size_t edges = 0, quads = 0;
  for (std::uint32_t s = 0; s < d.n_sheets(); ++s) {
    const SheetId sid(s);
    for (EdgeId e : d.sheet_edges(sid)) CHECK(d.sheet_of(e) == sid);
    for (HexId h : d.sheet_hexes(sid))
      CHECK((d.sheet_of(h, 0) == sid || d.sheet_of(h, 1) == sid || d.sheet_of(h, 2) == sid));
    for (FaceId f : d.sheet_faces(sid)) {
      const auto two = d.sheets_of(m.face_half_face(f));
      CHECK((two[0] == sid || two[1] == sid));
    }
    CHECK(std::is_sorted(d.sheet_edges(sid).begin(), d.sheet_edges(sid).end()));
    CHECK(std::is_sorted(d.sheet_hexes(sid).begin(), d.sheet_hexes(sid).end()));
    CHECK(std::is_sorted(d.sheet_faces(sid).begin(), d.sheet_faces(sid).end()));
    edges += d.sheet_edges(sid).size();
    quads += d.sheet(sid).n_quads;
  }
  CHECK(edges == m.n_edges());
  CHECK(quads == 3 * m.n_hexes());
  // Each sheet's lowest edge numbers it.
  for (std::uint32_t s = 1; s < d.n_sheets(); ++s)
    CHECK(d.sheet_edges(SheetId(s - 1)).front() < d.sheet_edges(SheetId(s)).front());
  std::size_t steps = 0;
  for (std::uint32_t c = 0; c < d.n_chords(); ++c) {
    const ChordId cid(c);
    const auto entries = d.chord_entries(cid);
    steps += entries.size();
    const auto ends = d.chord_ends(cid);
    CHECK(m.is_boundary(ends[0]));
    CHECK(m.is_boundary(ends[1]));
    for (std::size_t i = 0; i < entries.size(); ++i) {
      CHECK(d.chord_of(entries[i]) == cid);
      if (i + 1 < entries.size()) CHECK(m.opposite(HalfFaceId(entries[i].idx() ^ 1u)) == entries[i + 1]);
    }
    // The chord lies in its two sheets all along.
    for (HalfFaceId hf : entries) {
      auto two = d.sheets_of(hf);
      if (two[1] < two[0]) std::swap(two[0], two[1]);
      CHECK(two == d.chord(cid).sheets);
    }
  }
  CHECK(steps == 3 * m.n_hexes());
}

TEST_CASE("a pillowed hex adds one closed sphere sheet", "[dual]") {
  // 3x3x3 grid, centre hex pillowed: 33 hexes, sheets 9 + 1, chords 27 + 3 closed rings
  // (the pillow sheet meets each of the 3 central sheets in a ring of 4 pillow hexes).
  const fixtures::Cells g = fixtures::pillowed_centre();
  const HexMesh m = g.mesh();
  REQUIRE(m.n_hexes() == 33);
  for (std::uint32_t h = 0; h < m.n_hexes(); ++h) REQUIRE(hex_volume(m.hex_points(HexId(h))) > 0);
  const DualStructure d = compute_dual(m);
  REQUIRE(d.n_sheets() == 10);
  std::size_t closed = 0;
  for (const Sheet& s : d.sheets()) {
    CHECK_FALSE(s.self_intersecting);
    CHECK_FALSE(s.self_touching);
    CHECK(s.orientable);
    if (s.closed()) {
      ++closed;
      CHECK(s.euler == 2);
      CHECK(s.genus == 0);
      CHECK(s.boundary_loops == 0);
      CHECK(s.n_hexes == 6);
      CHECK(s.n_edges == 8);
      CHECK(s.n_faces == 12);
    } else {
      CHECK(s.euler == 1);
      CHECK(s.boundary_loops == 1);
    }
  }
  CHECK(closed == 1);
  REQUIRE(d.n_chords() == 30);
  std::size_t closed_chords = 0;
  for (const Chord& c : d.chords()) {
    if (c.closed) {
      ++closed_chords;
      CHECK(c.length == 4);
    }
  }
  CHECK(closed_chords == 3);
  // The 3 chords through the old centre now pass 5 hexes.
  for (int a = 0; a < 3; ++a) CHECK(d.chord(d.chord_of(HexId(26), a)).length == 5);

  const EdgeValences v = edge_valences(m);
  // 12 old centre-cube edges of valence 5, 12 inner-cube edges and 8 connecting edges of
  // valence 3 in the interior; on the boundary only the box's corner edges (valence 1).
  REQUIRE(v.interior_histogram.size() >= 6);
  CHECK(v.interior_histogram[3] == 20);
  CHECK(v.interior_histogram[5] == 12);
  CHECK(v.boundary_histogram[1] == 36);
  CHECK(v.singular.size() == 20 + 12 + 36);
}

TEST_CASE("a twisted ring has one self-intersecting sheet", "[dual]") {
  for (int n : {3, 4, 6}) {
    INFO("ring of " << n);
    const HexMesh m = fixtures::twisted_ring(n, 1).mesh();
    for (std::uint32_t h = 0; h < m.n_hexes(); ++h) REQUIRE(hex_volume(m.hex_points(HexId(h))) > 0);
    const DualStructure d = compute_dual(m);
    REQUIRE(d.n_sheets() == static_cast<std::size_t>(n + 1));
    CHECK(count_if_sheets(d, [](const Sheet& s) { return s.self_intersecting; }) == 1);
    CHECK(count_if_sheets(d, [](const Sheet& s) { return s.self_touching; }) == 0);
    for (const Sheet& s : d.sheets()) {
      if (s.self_intersecting) {
        CHECK(s.n_hexes == static_cast<std::uint32_t>(n));
        CHECK(s.n_quads == static_cast<std::uint32_t>(2 * n));
        CHECK(s.n_edges == static_cast<std::uint32_t>(4 * n));
        CHECK(s.euler == 0);
        CHECK(s.boundary_loops == 1);
        CHECK_FALSE(s.orientable);
        CHECK(s.crosscaps == 1);
      } else {
        CHECK(s.n_hexes == 1);
        CHECK(s.euler == 1);
        CHECK(s.orientable);
      }
    }
    REQUIRE(d.n_chords() == static_cast<std::size_t>(2 * n + 1));
    std::size_t closed = 0;
    for (const Chord& c : d.chords()) {
      CHECK_FALSE(c.self_intersecting);
      if (c.closed) {
        ++closed;
        CHECK(c.length == static_cast<std::uint32_t>(n));
        CHECK(c.sheets[0] == c.sheets[1]);  // the chord where the sheet meets itself
      }
    }
    CHECK(closed == 1);
  }
}

TEST_CASE("a half-twisted ring has two Moebius sheets", "[dual]") {
  // Turning the section by 180 degrees maps sides 0,2 onto 2,0 and 1,3 onto 3,1: two
  // sheets, each a Moebius band (V = 2n, E = 3n, F = n, one boundary loop), not
  // self-intersecting.
  const int n = 4;
  const HexMesh m = fixtures::twisted_ring(n, 2).mesh();
  const DualStructure d = compute_dual(m);
  REQUIRE(d.n_sheets() == static_cast<std::size_t>(n + 2));
  CHECK(count_if_sheets(d, [](const Sheet& s) { return s.self_intersecting || s.self_touching; }) == 0);
  CHECK(count_if_sheets(d, [](const Sheet& s) {
          return !s.orientable && s.euler == 0 && s.boundary_loops == 1 && s.n_hexes == 4;
        }) == 2);
  CHECK(count_if_sheets(d, [](const Sheet& s) { return s.orientable; }) == static_cast<std::size_t>(n));
}

TEST_CASE("a spiral band has one self-touching sheet", "[dual]") {
  const int per_turn = 4, quads = 10;
  const HexMesh m = fixtures::spiral_band(per_turn, quads).mesh();
  for (std::uint32_t h = 0; h < m.n_hexes(); ++h) REQUIRE(hex_volume(m.hex_points(HexId(h))) > 0);
  const DualStructure d = compute_dual(m);
  // Rung sheet + vertical-edge sheet + per_turn rail sheets.
  REQUIRE(d.n_sheets() == static_cast<std::size_t>(2 + per_turn));
  CHECK(count_if_sheets(d, [](const Sheet& s) { return s.self_intersecting; }) == 0);
  REQUIRE(count_if_sheets(d, [](const Sheet& s) { return s.self_touching; }) == 1);
  for (const Sheet& s : d.sheets()) {
    CHECK(s.orientable);
    CHECK(s.manifold);
    CHECK(s.open);
    if (s.self_touching) {
      CHECK(s.n_hexes == static_cast<std::uint32_t>(quads));
      CHECK(s.n_edges == static_cast<std::uint32_t>(2 * (quads + 1)));
      CHECK(s.euler == 1);  // a disk: V = 2(q+1), E = 3q+1, F = q
    }
  }
  // Chords: q vertical ones of length 1, the winding one, per_turn across the turns.
  CHECK(d.n_chords() == static_cast<std::size_t>(quads + 1 + per_turn));
}

TEST_CASE("thesis template tables: sheet and chord counts", "[dual][thesis]") {
  for (const char* name : {"two", "three"}) {
    const std::string path = std::string(HEXDUAL_EXAMPLES) + "/thesis-" + name + "-concave-template.txt";
    const fixtures::Cells g = fixtures::read_thesis_table(path);
    const HexMesh m = g.mesh();
    const DualStructure d = compute_dual(m);
    const auto [bs, bc] = brute_force_counts(g);
    WARN(name << "-concave template: " << m.n_hexes() << " hexes, " << d.n_sheets() << " sheets ("
              << count_if_sheets(d, [](const Sheet& s) { return s.closed(); }) << " closed), " << d.n_chords()
              << " chords (" << std::count_if(d.chords().begin(), d.chords().end(), [](const Chord& c) { return c.closed; })
              << " closed); brute force: " << bs << " sheets, " << bc << " chords");
    CHECK(d.n_sheets() == bs);
    CHECK(d.n_chords() == bc);
    std::size_t quads = 0;
    for (const Sheet& s : d.sheets()) quads += s.n_quads;
    CHECK(quads == 3 * m.n_hexes());
    // Every sheet that is a manifold orientable surface has a consistent genus.
    for (const Sheet& s : d.sheets())
      if (s.orientable) CHECK((2 - s.euler - s.boundary_loops) % 2 == 0);
  }
}

TEST_CASE("random renumbering leaves the counts invariant", "[dual][property]") {
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> dim(1, 6);
  for (int trial = 0; trial < 50; ++trial) {
    const int nx = dim(rng), ny = dim(rng), nz = dim(rng);
    INFO("trial " << trial << ": " << nx << "x" << ny << "x" << nz);
    const fixtures::Cells g = fixtures::grid_cells(nx, ny, nz);
    const fixtures::Cells r = fixtures::renumber(g, rng);
    const DualStructure d0 = compute_dual(g.mesh());
    const DualStructure d1 = compute_dual(r.mesh());
    check_grid(nx, ny, nz, d0);
    REQUIRE(d1.n_sheets() == d0.n_sheets());
    REQUIRE(d1.n_chords() == d0.n_chords());
    auto profile = [](const DualStructure& d) {
      std::multiset<std::tuple<std::uint32_t, std::uint32_t, std::uint32_t, std::int64_t, bool>> p;
      for (const Sheet& s : d.sheets()) p.emplace(s.n_edges, s.n_faces, s.n_hexes, s.euler, s.open);
      return p;
    };
    CHECK(profile(d0) == profile(d1));
    std::multiset<std::uint32_t> l0, l1;
    for (const Chord& c : d0.chords()) l0.insert(c.length);
    for (const Chord& c : d1.chords()) l1.insert(c.length);
    CHECK(l0 == l1);
  }
}

TEST_CASE("extraction without classification gives the same labels", "[dual]") {
  const HexMesh m = fixtures::pillowed_centre().mesh();
  const DualStructure a = compute_dual(m), b = compute_dual(m, DualOptions{.classify = false});
  REQUIRE(a.n_sheets() == b.n_sheets());
  REQUIRE(a.n_chords() == b.n_chords());
  for (std::uint32_t h = 0; h < m.n_hexes(); ++h)
    for (int ax = 0; ax < 3; ++ax) {
      CHECK(a.sheet_of(HexId(h), ax) == b.sheet_of(HexId(h), ax));
      CHECK(a.chord_of(HexId(h), ax) == b.chord_of(HexId(h), ax));
    }
}

TEST_CASE("grid edge valences", "[dual]") {
  const HexMesh m = fixtures::grid(2, 3, 4);
  const EdgeValences v = edge_valences(m);
  // Only the box's 12 corner edges (split into 4*(2+3+4) = 36 segments) are singular.
  CHECK(v.singular.size() == 36);
  CHECK(v.boundary_histogram[1] == 36);
  REQUIRE(v.interior_histogram.size() == 5);
  CHECK(v.interior_histogram[4] == m.n_edges() - std::accumulate(v.boundary_histogram.begin(), v.boundary_histogram.end(), std::uint64_t{0}));
}

TEST_CASE("an empty mesh has no sheets and no chords", "[dual]") {
  const HexMesh m;
  const DualStructure d = compute_dual(m);
  CHECK(d.n_sheets() == 0);
  CHECK(d.n_chords() == 0);
  CHECK(edge_valences(m).singular.empty());
}

TEST_CASE("a single hex: three disk sheets, three chords of length 1", "[dual]") {
  const HexMesh m = fixtures::grid(1, 1, 1);
  const DualStructure d = compute_dual(m);
  REQUIRE(d.n_sheets() == 3);
  REQUIRE(d.n_chords() == 3);
  for (const Sheet& s : d.sheets()) {
    CHECK(s.n_edges == 4);
    CHECK(s.n_faces == 4);
    CHECK(s.n_hexes == 1);
    CHECK(s.euler == 1);
  }
  for (std::uint32_t c = 0; c < 3; ++c) {
    const auto ends = d.chord_ends(ChordId(c));
    CHECK(hex::opposite_face(local_face_of(ends[0])) == local_face_of(ends[1]));
    CHECK(d.chord_hexes(ChordId(c)) == std::vector<HexId>{HexId(0)});
  }
}
