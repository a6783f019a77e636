// The thesis's concave templates (Appendices B and D) completed from their partial node
// tables (complete.hpp) and stored as block templates (block.hpp): topology and the
// table's positions unchanged, a valid hex mesh of the block, the dual signature, the
// quality beside the thesis's Table B-1, and the library, CLI and bad input.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "hexdual/core/error.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/node_table.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/dual/conformity.hpp"
#include "hexdual/dual/dual.hpp"
#include "hexdual/templates/block.hpp"
#include "hexdual/templates/checker.hpp"
#include "hexdual/templates/complete.hpp"
#include "../cli_run.hpp"

using namespace hexdual;
using namespace hexdual::templates;

namespace {

const std::string kTwo = std::string(HEXDUAL_EXAMPLES) + "/thesis-two-concave-template.txt";
const std::string kThree = std::string(HEXDUAL_EXAMPLES) + "/thesis-three-concave-template.txt";

std::vector<char> known_of(const HexMesh& m) {
  std::vector<char> k(m.n_vertices(), 0);
  for (std::size_t v = 0; v < k.size(); ++v) {
    const Vec3 p = m.points()[v];
    k[v] = std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
  }
  return k;
}

std::size_t count(const std::vector<char>& k) { return static_cast<std::size_t>(std::count(k.begin(), k.end(), 1)); }

// The bounding box of the table's known nodes.
BoundingBox known_box(const HexMesh& m, const std::vector<char>& known) {
  std::vector<Vec3> pts;
  for (std::size_t v = 0; v < known.size(); ++v)
    if (known[v]) pts.push_back(m.points()[v]);
  return bounding_box(pts);
}

// Every boundary face with its four nodes in one axis plane of the box.
bool boundary_on_box(const HexMesh& m, const BoundingBox& bb) {
  for (std::uint32_t h = 0; h < m.n_hexes(); ++h)
    for (int f = 0; f < 6; ++f) {
      const HalfFaceId hf = half_face(HexId(h), f);
      if (!m.is_boundary(hf)) continue;
      const auto fv = m.face_vertices(hf);
      bool on = false;
      for (int a = 0; a < 3 && !on; ++a)
        for (double side : {bb.min[a], bb.max[a]})
          on = on || std::all_of(fv.begin(), fv.end(), [&](VertexId v) { return std::abs(m.point(v)[a] - side) <= 1e-9; });
      if (!on) return false;
    }
  return true;
}

}  // namespace

TEST_CASE("two-concave table: completion keeps topology and the table's positions", "[templates][concave]") {
  const NodeTable table = read_node_table(kTwo);
  REQUIRE(table.flipped_hexes == 0);
  REQUIRE_FALSE(table.flipped_globally);
  const std::vector<char> known = known_of(table.mesh);
  REQUIRE(count(known) == 12);  // Table B-2 prints nodes 43-54 only
  HexMesh mesh = table.mesh;
  const CompletionReport rep = complete_positions(mesh, known);
  CHECK(rep.completed == 54 - 12);
  CHECK(rep.completed_by_planes[0] + rep.completed_by_planes[1] + rep.completed_by_planes[2] + rep.completed_by_planes[3] ==
        rep.completed);
  // The block's six planes are the known nodes' bounding box (the box [0,4]x[0,2]x[0,4]).
  const BoundingBox bb = known_box(table.mesh, known);
  REQUIRE(rep.planes.size() == 6);
  for (const BlockPlane& p : rep.planes) CHECK((p.value == bb.min[p.axis] || p.value == bb.max[p.axis]));
  // Connectivity cell for cell, the table's positions bit for bit.
  REQUIRE(mesh.n_hexes() == 21);
  for (std::uint32_t h = 0; h < 21; ++h) CHECK(mesh.cell(HexId(h)) == table.mesh.cell(HexId(h)));
  for (std::size_t v = 0; v < known.size(); ++v) {
    if (known[v]) {
      CHECK(mesh.points()[v] == table.mesh.points()[v]);
    } else {
      CHECK(std::isfinite(mesh.points()[v].x + mesh.points()[v].y + mesh.points()[v].z));
    }
  }
  // A valid hex mesh of its box: boundary faces on the box's planes, nothing inverted,
  // faces used at most twice, one closed boundary of Euler characteristic 2.
  CHECK(boundary_on_box(mesh, bb));
  const QualityTable q = quality_table(mesh);
  CHECK(q.elements == 21);
  CHECK(q.inverted == 0);
  CHECK(q.min > 0);
  const ConformityReport c = check_conformity(mesh);
  CHECK(c.conforming);
  CHECK(c.faces_over_shared == 0);
  CHECK(c.boundary_components == 1);
  CHECK(c.boundary_euler == 2);
  CHECK(c.hanging_nodes == 0);
  CHECK(c.dangling_chords == 0);
  // The dual is the table's (8 sheets, 24 chords: tests/templates/test_checker.cpp).
  const DualStructure before = compute_dual(table.mesh), after = compute_dual(mesh);
  CHECK(before.n_sheets() == 8);
  CHECK(before.n_chords() == 24);
  CHECK(after.n_sheets() == before.n_sheets());
  CHECK(after.n_chords() == before.n_chords());
  // Smoothing (step 4) raised the minimum above the Laplacian solve's.
  CHECK(rep.untangle.after.min >= rep.laplacian.min);
  CHECK(rep.untangle.after.min == Approx(q.min));
  // Deterministic: the same table gives the same positions, bit for bit.
  HexMesh again = table.mesh;
  (void)complete_positions(again, known);
  for (std::size_t v = 0; v < known.size(); ++v) CHECK(again.points()[v] == mesh.points()[v]);
}

TEST_CASE("two-concave in the library: the completion, valid, beside Table B-1", "[templates][concave]") {
  const BlockTemplate* t = find_block_template(block_library(), "two-concave");
  REQUIRE(t != nullptr);
  CHECK(check_block_template(*t).empty());
  const NodeTable table = read_node_table(kTwo);
  const std::vector<char> known = known_of(table.mesh);
  // Cell for cell the thesis's Table B-3, node ids 0-based.
  REQUIRE(t->hexes.size() == table.mesh.n_hexes());
  for (std::uint32_t h = 0; h < t->hexes.size(); ++h) CHECK(t->hexes[h] == table.mesh.cell(HexId(h)));
  // The known points are the table's nodes 43-54, at the table's positions.
  std::vector<std::uint32_t> ids;
  for (std::uint32_t v = 0; v < known.size(); ++v)
    if (known[v]) ids.push_back(v);
  CHECK(t->known == ids);
  const HexMesh stored = t->table_mesh();
  for (std::uint32_t v : ids) {
    const Vec3 a = stored.points()[v], b = table.mesh.points()[v];
    CHECK(std::abs(a.x - b.x) + std::abs(a.y - b.y) + std::abs(a.z - b.z) <= 1e-12);
  }
  // The stored positions are what complete_positions computed from the table with the
  // smoother of commit 435a309 (its source line says so; kept because
  // refine places this template). complete_positions now finds another completion: the
  // same known nodes, every hex valid and above Table B-1's minimum, 0.5177 (measured: min
  // 0.6365 against the stored 0.6586).
  HexMesh mesh = table.mesh;
  (void)complete_positions(mesh, known);
  for (std::uint32_t v : ids) CHECK(mesh.points()[v] == table.mesh.points()[v]);
  CHECK(quality_table(mesh).min > 0.5177);
  CHECK(quality_table(stored).min > 0.5177);
  // The block: the known nodes' box over the cell size (2 table units per coarse cell).
  const BoundingBox bb = known_box(table.mesh, known);
  for (int a = 0; a < 3; ++a) CHECK(t->block[static_cast<std::size_t>(a)] == std::lround((bb.max[a] - bb.min[a]) / t->cell));
  CHECK(t->block[0] * t->block[1] * t->block[2] == 4);  // "four total hexes in a two by two by one arrangement"
  // The hand-template checker: a valid hex mesh of its 2x1x2 block (volume, boundary on and
  // covering the block, closed sphere, conforming, 0 inverted), but its Figure A-1 pattern
  // checks cannot judge it: smoothing slides boundary nodes in their planes off the half
  // lattice (as the thesis's own nodes 46 and 48 are), so every reason is a face pattern.
  CheckOptions opt;
  opt.block = t->block;
  const TemplateReport r = check_hand_template(t->mesh(), opt);
  CHECK(r.kernel_ok);
  CHECK(r.mesh_valid);
  CHECK(r.inverted.empty());
  CHECK(r.conformity.boundary_euler == 2);
  CHECK(r.sheets == 8);
  CHECK(r.chords == 24);
  CHECK_FALSE(r.valid);
  for (const std::string& why : r.reasons) CHECK(why.rfind("face ", 0) == 0);
  std::size_t off = 0;
  for (const BlockFaceReport& f : r.faces) off += f.off_lattice_nodes;
  CHECK(off > 0);
  // Quality: after smoothing, at least the thesis's Table B-1 minimum (0.5177), nothing
  // inverted; the smoothing raised the minimum of the Laplacian completion.
  const QualityTable q = quality_table(t->mesh());
  CHECK(q.inverted == 0);
  CHECK(q.min >= 0.5177);
  const CompletionReport rep = [&] {
    HexMesh m = table.mesh;
    return complete_positions(m, known);
  }();
  CHECK(q.min > rep.laplacian.min);
}

TEST_CASE("three-concave table: the capstone by symmetry, Table D-1, the stored smoothed template", "[templates][concave]") {
  const NodeTable table = read_node_table(kThree);
  const std::vector<char> known = known_of(table.mesh);
  REQUIRE(count(known) == 369 - 31);  // Table D-2 lacks nodes 330-360
  HexMesh mesh = table.mesh;
  const CompletionReport rep = complete_positions(mesh, known);
  CHECK(rep.by_symmetry + rep.completed == 31);
  CHECK(rep.by_symmetry > 0);
  // The copies: each copied node sits at the permuted position of a given node.
  const std::array<int, 3> perm = rep.symmetry;
  std::size_t copies = 0;
  for (std::size_t v = 0; v < known.size(); ++v) {
    if (known[v]) continue;
    const Vec3 p = mesh.points()[v];
    const Vec3 q{p[perm[0]], p[perm[1]], p[perm[2]]};
    for (std::size_t u = 0; u < known.size(); ++u)
      if (known[u] && table.mesh.points()[u] == q) {
        ++copies;
        break;
      }
  }
  CHECK(copies >= rep.by_symmetry);
  // Topology and the table's positions unchanged; the dual is the table's.
  for (std::uint32_t h = 0; h < mesh.n_hexes(); ++h) CHECK(mesh.cell(HexId(h)) == table.mesh.cell(HexId(h)));
  for (std::size_t v = 0; v < known.size(); ++v)
    if (known[v]) CHECK(mesh.points()[v] == table.mesh.points()[v]);
  const DualStructure d = compute_dual(mesh);
  CHECK(d.n_sheets() == 24);
  CHECK(d.n_chords() == 144);
  // A valid hex mesh of its tripod: faces used at most twice, one closed boundary of
  // Euler characteristic 2, nothing inverted, every boundary face on a block plane.
  const ConformityReport c = check_conformity(mesh);
  CHECK(c.conforming);
  CHECK(c.faces_over_shared == 0);
  CHECK(c.boundary_components == 1);
  CHECK(c.boundary_euler == 2);
  CHECK(c.hanging_nodes == 0);
  const QualityTable q = quality_table(mesh);
  CHECK(q.elements == 200);
  CHECK(q.inverted == 0);
  // Table D-1 (before smoothing, 200 hexes): Ave 0.1708, Std Dev 2.92E-01, Min 0, Max 0.9221.
  CHECK(q.ave == Approx(0.1708).margin(0.005));
  CHECK(q.std == Approx(0.292).margin(0.005));
  CHECK(q.min == Approx(0.0).margin(1e-9));
  CHECK(q.max == Approx(0.9221).margin(0.005));

  // The library's three-concave: this completion, the table's positions kept (so that its
  // faces sit on the half lattice to the table's two decimals, and refine can fit it
  // there: refine/src/concave.cpp).
  const BlockTemplate* t = find_block_template(block_library(), "three-concave");
  REQUIRE(t != nullptr);
  CHECK(check_block_template(*t).empty());
  REQUIRE(t->hexes.size() == 200);
  for (std::uint32_t h = 0; h < 200; ++h) CHECK(t->hexes[h] == table.mesh.cell(HexId(h)));
  const HexMesh stored = t->table_mesh();
  for (std::size_t v = 0; v < known.size(); ++v) {
    const Vec3 a = stored.points()[v], b = mesh.points()[v];
    CHECK(std::abs(a.x - b.x) + std::abs(a.y - b.y) + std::abs(a.z - b.z) <= 1e-12);
  }
  // Smoothing every node (--smooth-all) raises the average and keeps the minimum (0: the
  // hexes the block's planes force flat cannot be smoothed in the template alone).
  CompletionOptions all;
  all.smooth_all = true;
  HexMesh smoothed = table.mesh;
  const CompletionReport rs = complete_positions(smoothed, known, all);
  const QualityTable qs = quality_table(smoothed);
  CHECK(qs.inverted == 0);
  CHECK(qs.ave > q.ave);
  CHECK(qs.min >= q.min - 1e-12);
  CHECK(rs.smoothed.after.ave == Approx(qs.ave));
  std::size_t flat = 0;
  for (double v : scaled_jacobians(t->mesh())) flat += std::abs(v) <= 1e-12 ? 1 : 0;
  CHECK(forced_flat_hexes(t->mesh()).size() <= flat);
  CHECK_FALSE(forced_flat_hexes(t->mesh()).empty());
  // The hand-template checker: its block is a box, the tripod fills part of it.
  CheckOptions opt;
  opt.block = t->block;
  const TemplateReport r = check_hand_template(t->mesh(), opt);
  CHECK(r.kernel_ok);
  CHECK_FALSE(r.valid);
  CHECK(r.volume < r.block_volume);
}

TEST_CASE("repeat_slab lengthens and shortens the three-concave template's legs", "[templates][concave]") {
  // The tripod (6^3 block): a 2^3 centre at 0-2 and along each axis t a leg (2-4 along
  // t, 0-2 along the others) and a capstone (4-6). The leg's two faces, toward the centre
  // and toward the capstone, are the same quad mesh (8 quads, 15 nodes), so the leg can
  // be repeated: refine/ does so along concave edges longer than 4 (thesis Section 3.3).
  // Expected counts from the pieces, counted here by the hexes' centroids: with c copies
  // of leg t the template has 200 + (c - 1) * leg_t hexes and 369 + (c - 1) * (the leg's
  // points not on its face toward the centre) points.
  const BlockTemplate base = fit_to_half_lattice(*find_block_template(block_library(), "three-concave"), {true, true, true});
  REQUIRE(base.hexes.size() == 200);
  REQUIRE(base.points.size() == 369);
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, e = (a + 2) % 3;
    std::vector<char> in_leg(base.points.size(), 0), below(base.points.size(), 0);
    std::size_t leg_hexes = 0;
    for (const HexCell& h : base.hexes) {
      Vec3 c{};
      for (auto v : h) c = c + base.points[v] * 0.125;
      const bool leg = c[a] > 2 && c[a] < 4 && c[b] < 2 && c[e] < 2;
      leg_hexes += leg ? 1 : 0;
      for (auto v : h) {
        if (leg) in_leg[v] = 1;
        if (c[a] < 2) below[v] = 1;  // the centre and the other arms
      }
    }
    std::size_t leg_points = 0;
    for (std::size_t v = 0; v < base.points.size(); ++v) leg_points += in_leg[v] && !below[v] ? 1 : 0;
    INFO("axis " << a << ": leg of " << leg_hexes << " hexes, " << leg_points << " own points");
    CHECK(leg_hexes >= 30);
    for (int copies = 0; copies <= 3; ++copies) {
      INFO(copies << " copies");
      const BlockTemplate t = repeat_slab(base, a, 2, 4, copies);
      CHECK(check_block_template(t).empty());
      CHECK(static_cast<std::ptrdiff_t>(t.hexes.size()) == 200 + (copies - 1) * static_cast<std::ptrdiff_t>(leg_hexes));
      CHECK(static_cast<std::ptrdiff_t>(t.points.size()) == 369 + (copies - 1) * static_cast<std::ptrdiff_t>(leg_points));
      CHECK(t.block[static_cast<std::size_t>(a)] == 6 + 2 * (copies - 1));
      CHECK(t.block[static_cast<std::size_t>(b)] == 6);
      // The capstone moved with the legs: its far face is at the block's end.
      double far = 0;
      for (const Vec3& p : t.points) far = std::max(far, p[a]);
      CHECK(far == Approx(6 + 2 * (copies - 1)));
    }
  }
  // Legs of three lengths at once, as refine/ places them (each axis in turn).
  const BlockTemplate t = repeat_slab(repeat_slab(repeat_slab(base, 0, 2, 4, 0), 1, 2, 4, 3), 2, 2, 4, 2);
  CHECK(check_block_template(t).empty());
  CHECK(t.block == std::array<int, 3>{4, 10, 8});
  // What it refuses: a slab with nothing below it (no face to weld to), bad arguments.
  CHECK_THROWS_AS(repeat_slab(base, 0, 0, 2, 2), Error);
  CHECK_THROWS_AS(repeat_slab(base, 3, 2, 4, 2), Error);
  CHECK_THROWS_AS(repeat_slab(base, 0, 4, 2, 2), Error);
  CHECK_THROWS_AS(repeat_slab(base, 0, 2, 4, -1), Error);
}

TEST_CASE("extract_block, mirror_block and glue_blocks make the three-concave template's arm", "[templates][concave]") {
  // refine/ caps a concave edge that ends inside the grid with the tripod's arm: its
  // capstone mirrored, L / 2 legs, its capstone. Expected from the pieces counted here
  // by centroids: 2 capstones + n legs hexes, a (4 + 2n) x 2 x 2 block, every point on the
  // block's planes on the half lattice (so that it welds to the one-hex templates).
  const BlockTemplate base = fit_to_half_lattice(*find_block_template(block_library(), "three-concave"), {true, true, true});
  auto half = [](double x) { return std::abs(2 * x - std::round(2 * x)) < 1e-9; };
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, e = (a + 2) % 3;
    std::size_t leg = 0, cap = 0;
    for (const HexCell& h : base.hexes) {
      Vec3 c{};
      for (auto v : h) c = c + base.points[v] * 0.125;
      if (c[b] > 2 || c[e] > 2) continue;
      leg += c[a] > 2 && c[a] < 4 ? 1 : 0;
      cap += c[a] > 4 ? 1 : 0;
    }
    std::array<int, 3> lo{0, 0, 0}, hi{2, 2, 2};
    lo[static_cast<std::size_t>(a)] = 4;
    hi[static_cast<std::size_t>(a)] = 6;
    const BlockTemplate capstone = extract_block(base, lo, hi);
    lo[static_cast<std::size_t>(a)] = 2;
    hi[static_cast<std::size_t>(a)] = 4;
    const BlockTemplate one_leg = extract_block(base, lo, hi);
    CHECK(capstone.hexes.size() == cap);
    CHECK(one_leg.hexes.size() == leg);
    const BlockTemplate mirrored = mirror_block(capstone, a);
    CHECK(check_block_template(mirrored).empty());
    const BlockTemplate arm1 = glue_blocks(glue_blocks(mirrored, one_leg, a), capstone, a);
    for (int n = 1; n <= 3; ++n) {
      INFO("axis " << a << ", " << n << " legs");
      const BlockTemplate arm = n == 1 ? arm1 : repeat_slab(arm1, a, 2, 4, n);
      CHECK(check_block_template(arm).empty());
      CHECK(arm.hexes.size() == 2 * cap + static_cast<std::size_t>(n) * leg);
      CHECK(arm.block[static_cast<std::size_t>(a)] == 4 + 2 * n);
      CHECK(arm.block[static_cast<std::size_t>(b)] == 2);
      std::size_t off = 0;
      for (const Vec3& p : arm.points) {
        bool on_plane = false;
        for (std::size_t k = 0; k < 3; ++k) on_plane = on_plane || std::abs(p[static_cast<int>(k)]) < 1e-12 || std::abs(p[static_cast<int>(k)] - arm.block[k]) < 1e-12;
        if (on_plane && !(half(p.x) && half(p.y) && half(p.z))) ++off;
      }
      CHECK(off == 0);
    }
    // What glue_blocks refuses: faces that differ (a capstone's outer end against the
    // leg's 8-quad face) and blocks that differ across the axis.
    CHECK_THROWS_AS(glue_blocks(capstone, one_leg, a), Error);
    CHECK_THROWS_AS(glue_blocks(arm1, capstone, b), Error);
  }
  CHECK_THROWS_AS(extract_block(base, {4, 4, 4}, {6, 6, 6}), Error);  // no hex of the tripod there
  CHECK_THROWS_AS(mirror_block(base, 3), Error);
}

TEST_CASE("concave templates on the command line", "[templates][concave][cli]") {
  const auto dir = cli_test::scratch("concave_cli");
  const BlockTemplate* t = find_block_template(block_library(), "two-concave");
  REQUIRE(t != nullptr);
  const QualityTable q = quality_table(t->mesh());
  char row[64];
  std::snprintf(row, sizeof row, "%.4f  %.4f", q.min, q.ave);
  const auto list = cli_test::run("templates list", dir);
  CHECK(list.code == 0);
  CHECK(cli_test::has(list.out, "two-concave"));
  CHECK(cli_test::has(list.out, row));
  // export as a mesh of the block, and as the block template's text.
  const auto vtu = cli_test::run("templates export two-concave -o " + (dir / "x.vtu").string(), dir);
  REQUIRE(vtu.code == 0);
  const HexMesh back = read_mesh((dir / "x.vtu").string());
  CHECK(back.n_hexes() == 21);
  CHECK(quality_table(back).min == Approx(q.min));
  REQUIRE(cli_test::run("templates export two-concave -o " + (dir / "x.tmpl").string(), dir).code == 0);
  const BlockTemplate again = load_block_template((dir / "x.tmpl").string());
  CHECK(again.points == t->points);
  CHECK(again.hexes == t->hexes);
  // complete reproduces the library's file from the thesis table, and prints the table.
  const auto done = cli_test::run("templates complete \"" + kTwo + "\" --name two-concave --cell 2 -o " +
                                      (dir / "c.tmpl").string(), dir);
  REQUIRE(done.code == 0);
  CHECK(cli_test::has(done.out, "Iteration  # Elements  Ave       Std Dev    Min       Max"));
  CHECK(cli_test::has(done.out, "42 positions completed"));
  // The same template but for the completed positions (the library's file came from the
  // smoother before its colour-parallel passes: the two-concave test above).
  const BlockTemplate made = load_block_template((dir / "c.tmpl").string());
  CHECK(made.points.size() == t->points.size());
  for (std::uint32_t v : t->known) CHECK(made.points[v] == t->points[v]);
  CHECK(made.hexes == t->hexes);
  CHECK(made.known == t->known);
  // Bad usage and bad input.
  CHECK(cli_test::run("templates complete \"" + kTwo + "\" --name x -o " + (dir / "y.tmpl").string(), dir).code == 2);
  CHECK(cli_test::run("templates complete \"" + kTwo + "\" --name x --cell -1 -o " + (dir / "y.tmpl").string(), dir).code == 2);
  const auto bad = cli_test::run("templates complete " + (dir / "missing.txt").string() + " --name x --cell 2 -o " +
                                     (dir / "y.tmpl").string(), dir);
  CHECK(bad.code == 1);
  CHECK(cli_test::has(bad.out, "missing.txt"));
}

TEST_CASE("completion and block templates refuse bad input", "[templates][concave]") {
  const NodeTable table = read_node_table(kTwo);
  HexMesh mesh = table.mesh;
  CHECK_THROWS_AS(complete_positions(mesh, std::vector<char>(3, 1)), Error);
  CHECK_THROWS_WITH(complete_positions(mesh, std::vector<char>(mesh.n_vertices(), 0)), Catch::Contains("no vertex has a known position"));
  std::vector<char> all_known(mesh.n_vertices(), 1);
  CHECK_THROWS_WITH(complete_positions(mesh, all_known), Catch::Contains("non-finite"));
  // A known node off every plane of the block: one of the box's corners pulled inside.
  HexMesh moved = table.mesh;
  std::vector<char> known = known_of(moved);
  moved.points_mutable()[42] = {0.5, 0.5, 0.5};  // node 43, the corner (0,0,0)
  CHECK_THROWS_AS(complete_positions(moved, known), Error);

  const BlockTemplate* t = find_block_template(block_library(), "two-concave");
  REQUIRE(t != nullptr);
  BlockTemplate b = *t;
  b.points[0] = {5, 0, 0};
  CHECK_FALSE(check_block_template(b).empty());
  std::string text = format_block_template(*t);
  CHECK_NOTHROW(parse_block_template(text, "ok"));
  CHECK_THROWS_AS(parse_block_template("hexdual-template 1\n", "bad"), ParseError);
  CHECK_THROWS_WITH(parse_block_template(text.substr(0, text.find("hexes")), "cut"), Catch::Contains("missing 'hexes'"));
  std::string flipped = text;
  const auto at = flipped.find("\nhexes 21\n") + 10;
  const auto eol = flipped.find('\n', at);
  std::string first = flipped.substr(at, eol - at);  // reverse the first hex's two faces
  std::vector<std::string> ids;
  std::istringstream is(first);
  for (std::string s; is >> s;) ids.push_back(s);
  flipped.replace(at, eol - at, ids[4] + " " + ids[5] + " " + ids[6] + " " + ids[7] + " " + ids[0] + " " + ids[1] + " " + ids[2] +
                                    " " + ids[3]);
  CHECK_THROWS_AS(parse_block_template(flipped, "flipped"), ParseError);
}

TEST_CASE("forced_flat_corners: a corner and its three neighbours on one boundary plane, found corner by corner", "[templates][concave]") {
  // A unit cube: no corner's three neighbours lie in one axis plane with it.
  const std::vector<Vec3> cube{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const std::vector<HexCell> one{{0, 1, 2, 3, 4, 5, 6, 7}};
  CHECK(forced_flat_corners(HexMesh(cube, one)).empty());
  // Corner 4 moved into the plane z = 0 of corner 0 and its other neighbours 1 and 3: corner
  // 0 is flat on that plane (axis z). No other corner is: 4's neighbours 0, 5, 7 and those
  // of 1 (0, 2, 5), 3 (0, 2, 7) span no axis plane with them.
  std::vector<Vec3> moved = cube;
  moved[4] = {0.5, 0.5, 0};
  const auto corners = forced_flat_corners(HexMesh(moved, one));
  REQUIRE(corners.size() == 1);
  CHECK(corners[0].hex == HexId(0));
  CHECK(corners[0].corner == 0);
  CHECK(corners[0].axis == 2);
  CHECK(forced_flat_hexes(HexMesh(moved, one)) == std::vector<HexId>{HexId(0)});
  // The three-concave template: forced_flat_hexes is the set of hexes with such a corner,
  // 108 of its 200 (templates/README), and every corner listed has its four nodes on its
  // plane.
  const BlockTemplate* t = find_block_template(block_library(), "three-concave");
  REQUIRE(t);
  const HexMesh m = t->mesh();
  const auto all = forced_flat_corners(m);
  std::vector<HexId> hexes;
  for (const ForcedFlatCorner& c : all) {
    if (hexes.empty() || hexes.back() != c.hex) hexes.push_back(c.hex);
    const HexCell& cell = m.cell(c.hex);
    const double x = m.point(VertexId(cell[static_cast<std::size_t>(c.corner)]))[c.axis];
    for (int i = 0; i < 3; ++i)
      CHECK(m.point(VertexId(cell[static_cast<std::size_t>(hex::corner_along(c.corner, i))]))[c.axis] == Approx(x).margin(1e-9));
  }
  CHECK(hexes == forced_flat_hexes(m));
  CHECK(hexes.size() == 108);
}
