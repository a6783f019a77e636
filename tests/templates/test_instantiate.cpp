// Instantiation of the library templates into hexes of distorted grids under all 48
// symmetries, and welding of neighbouring pieces whose shared faces carry the same
// pattern into conforming blocks.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <set>

#include "hexdual/core/error.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/dual/conformity.hpp"
#include "hexdual/templates/library.hpp"

using namespace hexdual;
using namespace hexdual::templates;

namespace {

// A box grid whose nodes are moved by a smooth, deterministic field: cells stay convex
// but no two are alike and no face is planar.
HexMesh distorted_grid(const GridDims& dims, double amount) {
  HexMesh g = box_grid(dims, {double(dims[0]), double(dims[1]), double(dims[2])});
  for (Vec3& p : g.points_mutable()) {
    const Vec3 q = p;
    p.x += amount * std::sin(1.7 * q.y + 0.3 * q.z + 0.5 * q.x);
    p.y += amount * std::sin(1.1 * q.z + 0.9 * q.x + 0.2);
    p.z += amount * std::cos(1.3 * q.x + 0.7 * q.y + 0.4 * q.z);
  }
  return g;
}

HexPoints cell_points(const HexMesh& g, const GridDims& dims, int i, int j, int k) {
  return g.hex_points(HexId(grid_hex(dims, i, j, k)));
}

// The lattice points of a piece on local face f (axis a at side s) keyed in the face's
// plane, so that the two sides of a shared face can be compared.
std::set<std::array<int, 2>> face_nodes(const Piece& p, int f) {
  const int a = hex::face_axis(f), side = hex::face_side(f) * p.lattice;
  std::set<std::array<int, 2>> out;
  for (const auto& q : p.local)
    if (q[static_cast<std::size_t>(a)] == side)
      out.insert({q[static_cast<std::size_t>((a + 1) % 3)], q[static_cast<std::size_t>((a + 2) % 3)]});
  return out;
}

// The pattern of face f as the mask of the matching face of the neighbour across it: a
// neighbour's face f^1 carries the same split edges when these masks agree.
EdgeMask across(EdgeMask m, int f) {
  const int a = hex::face_axis(f);
  EdgeMask out = 0;
  for (int i = 0; i < 4; ++i) {
    const int e = hex::kFaceEdges[f][static_cast<std::size_t>(i)];
    if (!is_split(m, e)) continue;
    int c[2][3];
    for (int k = 0; k < 2; ++k)
      for (int x = 0; x < 3; ++x) c[k][x] = hex::kCornerCoords[hex::kEdgeCorners[e][k]][x];
    c[0][a] = c[1][a] = 1 - c[0][a];
    const int g = hex::edge_between(hex::corner_at(c[0][0], c[0][1], c[0][2]), hex::corner_at(c[1][0], c[1][1], c[1][2]));
    out = static_cast<EdgeMask>(out | (1u << g));
  }
  return out;
}

// Geometrically distinct placements of a template: (symmetry, piece) with one entry per
// distinct set of hexes in lattice coordinates.
std::vector<int> distinct_symmetries(const Template& t) {
  std::set<std::vector<std::array<LatticePoint, 8>>> seen;
  std::vector<int> out;
  const HexPoints unit = [] {
    HexPoints u{};
    for (int c = 0; c < 8; ++c)
      u[static_cast<std::size_t>(c)] = {double(hex::kCornerCoords[c][0]), double(hex::kCornerCoords[c][1]),
                                        double(hex::kCornerCoords[c][2])};
    return u;
  }();
  for (int s = 0; s < hex::kSymmetries; ++s) {
    const Piece p = instantiate(t, s, unit);
    std::vector<std::array<LatticePoint, 8>> hexes;
    for (const auto& c : p.hexes) {
      std::array<LatticePoint, 8> h{};
      for (std::size_t k = 0; k < 8; ++k) h[k] = p.local[c[k]];
      std::sort(h.begin(), h.end());
      hexes.push_back(h);
    }
    std::sort(hexes.begin(), hexes.end());
    if (seen.insert(hexes).second) out.push_back(s);
  }
  return out;
}

}  // namespace

TEST_CASE("every template under all 48 symmetries in a distorted hex", "[templates][instantiate]") {
  const GridDims dims{3, 3, 3};
  const HexMesh g = distorted_grid(dims, 0.12);
  const HexPoints cell = cell_points(g, dims, 1, 1, 1);
  REQUIRE(scaled_jacobian(cell) > 0.5);
  for (const Template& t : default_library()) {
    INFO(t.name);
    for (int s = 0; s < hex::kSymmetries; ++s) {
      INFO("symmetry " << s);
      const Piece p = instantiate(t, s, cell);
      CHECK(p.pattern == apply_symmetry(s, t.pattern));
      // The mapped lattice points show exactly the mapped pattern.
      Template mapped = t;
      mapped.points = p.local;
      mapped.hexes = p.hexes;
      mapped.pattern = p.pattern;
      CHECK(measured_pattern(mapped) == p.pattern);
      CHECK(check_template(mapped).empty());
      // Directional entities travel with the pattern (thesis: the shaded edges and nodes
      // that orient a template): b and e split the edges touching their directional edge,
      // c the edges at its directional node, a the edges touching exactly one of its two.
      if (t.name == "edge-pillow" || t.name == "one-to-six") {
        REQUIRE(p.directional_edges.size() == 1);
        const int e = p.directional_edges[0];
        CHECK((p.pattern.mask & edges_touching(e)) == edges_touching(e));
        CHECK(p.pattern.split(e) == (t.name == "one-to-six"));
      }
      if (t.name == "vertex-pillow") {
        REQUIRE(p.directional_nodes.size() == 1);
        CHECK(p.pattern.mask == corner_edges(p.directional_nodes[0]));
      }
      if (t.name == "face-pillow") {
        REQUIRE(p.directional_edges.size() == 2);
        CHECK(p.pattern.mask == (edges_touching(p.directional_edges[0]) ^ edges_touching(p.directional_edges[1])));
      }
      // Placed: positive, and the corners of the cube land on the hex's corners.
      const HexMesh m(p.points, p.hexes);
      const QualityTable q = quality_table(m);
      CHECK(q.inverted == 0);
      CHECK(q.min > (t.family == "2-refinement" ? 0.4 : 0.15));
      for (std::size_t i = 0; i < p.local.size(); ++i) {
        const auto& l = p.local[i];
        if ((l[0] % t.lattice) || (l[1] % t.lattice) || (l[2] % t.lattice)) continue;
        const int c = hex::corner_at(l[0] / t.lattice, l[1] / t.lattice, l[2] / t.lattice);
        CHECK(norm(p.points[i] - cell[static_cast<std::size_t>(c)]) < 1e-12);
      }
      const ConformityReport r = check_conformity(m);
      CHECK(r.conforming);
    }
  }
}

TEST_CASE("instantiation by target pattern finds the symmetry or refuses", "[templates][instantiate]") {
  const auto lib = default_library();
  const Template& e = *find_template(lib, "one-to-six");
  const HexPoints cell = cell_points(distorted_grid({1, 1, 1}, 0.05), {1, 1, 1}, 0, 0, 0);
  // The 1-to-6 with its directional edge on edge 11 (z-edge at x=1, y=1).
  const SplitPattern target(static_cast<EdgeMask>(parallel_edges(2) | edges_touching(11)));
  const Piece p = instantiate(e, target, cell);
  CHECK(p.pattern == target);
  CHECK(hex::kCubeSymmetries[static_cast<std::size_t>(p.symmetry)].preserves_orientation);
  CHECK(p.hexes.size() == 6);
  try {
    (void)instantiate(e, SplitPattern(parallel_edges(0)), cell);
    FAIL("no error");
  } catch (const Error& err) {
    CHECK(std::string(err.what()).find("no cube symmetry") != std::string::npos);
  }
}

TEST_CASE("adjacent pieces with matching shared-face patterns weld into conforming blocks", "[templates][instantiate]") {
  const GridDims dims{2, 1, 1};
  const HexMesh g = distorted_grid(dims, 0.1);
  const HexPoints a = cell_points(g, dims, 0, 0, 0), b = cell_points(g, dims, 1, 0, 0);
  const auto lib = default_library();
  std::vector<std::pair<const Template*, int>> placements;
  for (const Template& t : lib)
    if (t.family == "2-refinement")
      for (int s : distinct_symmetries(t)) placements.emplace_back(&t, s);
  // a-f have 3 + 12 + 8 + 3 + 12 + 1 distinct placements: their patterns' orbit sizes.
  CHECK(placements.size() == 39);
  int matched = 0, mismatched = 0;
  for (const auto& [ta, sa] : placements) {
    const Piece pa = instantiate(*ta, sa, a);
    for (const auto& [tb, sb] : placements) {
      const Piece pb = instantiate(*tb, sb, b);
      // Face x+ (1) of a against face x- (0) of b.
      const bool match = across(face_mask(pa.pattern.mask, 1), 1) == face_mask(pb.pattern.mask, 0);
      PieceWelder w(2);
      w.add(pa, {0, 0, 0});
      w.add(pb, {1, 0, 0});
      if (match) {
        ++matched;
        INFO(ta->name << " s" << sa << " | " << tb->name << " s" << sb);
        REQUIRE(face_nodes(pa, 1) == face_nodes(pb, 0));
        const HexMesh m = w.build();
        CHECK(m.n_hexes() == pa.hexes.size() + pb.hexes.size());
        CHECK(m.n_vertices() == pa.points.size() + pb.points.size() - face_nodes(pa, 1).size());
        const int shared = face_quads(face_pattern(pa.pattern.mask, 1));
        CHECK(m.n_boundary_faces() == static_cast<std::size_t>(pa.pattern.boundary_quads() + pb.pattern.boundary_quads() - 2 * shared));
        const ConformityReport r = check_conformity(m);
        CHECK(r.conforming);
        CHECK(r.dangling_chords == 0);
        CHECK(r.inverted == 0);
        CHECK(r.domain_boundary_euler == 2);
      } else if (mismatched++ % 7 == 0) {
        // Different split edges on the shared face: hanging nodes, never a conforming mesh.
        bool conforming = false;
        try {
          conforming = check_conformity(w.build()).conforming;
        } catch (const TopologyError&) {
        }
        CHECK_FALSE(conforming);
      }
    }
  }
  CHECK(matched > 0);
  CHECK(mismatched > 0);
}

TEST_CASE("one-directional column: 1-to-8 over 1-to-6 over edge pillow, 8+6+3 hexes", "[templates][instantiate]") {
  // The design's column of the one-directional refinement: the URZ cell on top, below it
  // the first and second transition layers; side faces are on the domain boundary, so
  // only the shared faces and the unrefined bottom constrain the placements.
  const GridDims dims{1, 1, 3};
  const HexMesh g = distorted_grid(dims, 0.1);
  const auto lib = default_library();
  const Template* f = find_template(lib, "one-to-eight");
  const Template* e = find_template(lib, "one-to-six");
  const Template* b = find_template(lib, "edge-pillow");
  int columns = 0;
  for (int se = 0; se < hex::kSymmetries; ++se) {
    const EdgeMask me = apply_symmetry(se, e->pattern.mask);
    if (face_pattern(me, 5) != FacePattern::All) continue;  // meets the 1-to-8 above
    for (int sb = 0; sb < hex::kSymmetries; ++sb) {
      const EdgeMask mb = apply_symmetry(sb, b->pattern.mask);
      if (across(face_mask(me, 4), 4) != face_mask(mb, 5) || face_pattern(mb, 4) != FacePattern::None) continue;
      PieceWelder w(2);
      w.add(instantiate(*b, sb, cell_points(g, dims, 0, 0, 0)), {0, 0, 0});
      w.add(instantiate(*e, se, cell_points(g, dims, 0, 0, 1)), {0, 0, 1});
      w.add(instantiate(*f, 0, cell_points(g, dims, 0, 0, 2)), {0, 0, 2});
      const HexMesh m = w.build();
      CHECK(m.n_hexes() == 17);
      const ConformityReport r = check_conformity(m);
      CHECK(r.conforming);
      CHECK(r.inverted == 0);
      ++columns;
    }
  }
  CHECK(columns > 0);
}

TEST_CASE("welder keys are exact lattice keys", "[templates][instantiate]") {
  const GridDims dims{2, 2, 1};
  const HexMesh g = distorted_grid(dims, 0.0);
  PieceWelder w(2);
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) w.add_hex(cell_points(g, dims, i, j, 0), {i, j, 0});
  CHECK(w.n_vertices() == 18);
  CHECK(w.build().n_hexes() == 4);
  PieceWelder w3(3);
  const Piece p = instantiate(*find_template(default_library(), "face-pillow"), 0, cell_points(g, dims, 0, 0, 0));
  CHECK_THROWS_AS(w3.add(p, {0, 0, 0}), Error);
}

TEST_CASE("placement table: every mask of the a-f orbits, placed as instantiate does", "[templates][instantiate]") {
  const auto lib = default_library();
  const PlacementTable table(lib);
  // Orbit sizes 3 + 12 + 8 + 3 + 12 + 1.
  CHECK(table.size() == 39);
  const HexPoints cell = cell_points(distorted_grid({3, 3, 3}, 0.12), {3, 3, 3}, 1, 1, 1);
  std::size_t found = 0;
  for (unsigned mm = 0; mm <= kAllEdges; ++mm) {
    const auto m = static_cast<EdgeMask>(mm);
    const Placement* p = table.find(m);
    const Template* t = find_template_for(lib, SplitPattern(m));
    CHECK((p != nullptr) == (t != nullptr && m != 0));
    if (!p) continue;
    ++found;
    INFO(to_bits(SplitPattern(m)));
    CHECK(p->pattern.mask == m);
    CHECK(p->tmpl == t);
    REQUIRE(p->index < lib.size());
    CHECK(lib[p->index].name == t->name);  // the template's id: its place in the library
    CHECK(hex::kCubeSymmetries[static_cast<std::size_t>(p->symmetry)].preserves_orientation);
    const Piece ref = instantiate(*t, p->symmetry, cell);
    std::vector<Vec3> pts(p->uvw.size());
    PlacementTable::place(*p, cell, pts);
    for (std::size_t i = 0; i < pts.size(); ++i) CHECK(norm(pts[i] - ref.points[i]) < 1e-12);
    CHECK(p->hexes == ref.hexes);
    CHECK(p->local == ref.local);
  }
  CHECK(found == 39);
  CHECK(table.find(0x001) == nullptr);
}
