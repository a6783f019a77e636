// The plan's validation before any hex is replaced, and the checks after: each must be
// able to fail, with the place named.
#include "refine_fixtures.hpp"

using namespace rfx;

namespace {

bool has_rule(const std::vector<PlanProblem>& ps, const std::string& rule, const std::string& where_part = "") {
  for (const PlanProblem& p : ps)
    if (p.rule == rule && p.where.find(where_part) != std::string::npos) return true;
  return false;
}

LatticeMesh grid_lm(int nx, int ny, int nz) {
  return start_refinement(box_grid({nx, ny, nz}, {double(nx), double(ny), double(nz)}));
}

}  // namespace

TEST_CASE("plan: a sound plan validates, and every piece is paired", "[refine][plan]") {
  const LatticeMesh lm = grid_lm(8, 8, 8);
  const std::vector<CellBox> zones{{{2, 2, 2}, {5, 5, 5}}};
  const RefinementPlan p = plan_refinement(lm, zones);
  CHECK(validate_plan(lm, p).empty());
  // 4 pieces per family, rows at planes 3 and 5 (between the pairs 2|3 and 4|5).
  for (const SheetFamily& f : p.zones.at(0).families) {
    CHECK(f.pieces == std::vector<int>{2, 3, 4, 5});
    REQUIRE(f.rows.size() == 2);
    CHECK(f.rows[0].plane == 3);
    CHECK(f.rows[1].plane == 5);
    CHECK_FALSE(f.rows[0].on_domain_boundary);
  }
  // The first family's rows turn in the first layer on all four border faces: closed loops.
  CHECK(p.zones[0].families[0].rows[0].closed);
}

TEST_CASE("plan: a removed row leaves its pieces dangling, named by family, plane and cell", "[refine][plan]") {
  const LatticeMesh lm = grid_lm(8, 8, 8);
  RefinementPlan p = plan_refinement(lm, std::vector<CellBox>{{{2, 2, 2}, {5, 5, 5}}});
  SheetFamily& f = p.zones[0].families[1];
  const std::string axis(1, "xyz"[f.axis]);
  f.on[3 - 2] = 0;  // plane 3: pieces 2 and 3 lose their U-turn
  const auto problems = validate_plan(lm, p);
  CHECK(has_rule(problems, "dangling", "family " + axis + ", piece at plane 2+1/2"));
  CHECK(has_rule(problems, "dangling", "family " + axis + ", piece at plane 3+1/2"));
  CHECK_FALSE(has_rule(problems, "dangling", "piece at plane 4+1/2"));
}

TEST_CASE("plan: an unfillable mask is named by hex and cell, and instantiation refuses it", "[refine][plan]") {
  const LatticeMesh lm = grid_lm(4, 4, 4);
  RefinementPlan p = plan_refinement(lm, std::vector<CellBox>{{{0, 0, 0}, {1, 1, 1}}});
  const HexId h = lm.hex_at({3, 3, 3});
  p.mask[h.idx()] = 1;  // one split edge: faces with one split edge, no template
  const auto problems = validate_plan(lm, p);
  CHECK(has_rule(problems, "template", "hex " + std::to_string(h.idx()) + " (cell 3,3,3)"));
  CHECK_THROWS_AS(instantiate_plan(lm, p, 1), RefineError);
}

TEST_CASE("plan: boxes planned too close (no closure) split edges twice or leave masks unfillable", "[refine][plan]") {
  // Two 2x2x2 boxes one cell apart: their transitions overlap. Closure would merge them;
  // planned as they are, the validation must object.
  const LatticeMesh lm = grid_lm(8, 4, 4);
  const std::vector<CellBox> zones{{{0, 0, 0}, {1, 1, 1}}, {{3, 0, 0}, {4, 1, 1}}};
  const auto problems = validate_plan(lm, plan_refinement(lm, zones));
  CHECK_FALSE(problems.empty());
  CHECK((has_rule(problems, "two families") || has_rule(problems, "template")));
}

TEST_CASE("plan: an odd interior box breaks the pairing rule (an odd cycle)", "[refine][plan]") {
  const LatticeMesh lm = grid_lm(6, 6, 6);
  const auto problems = validate_plan(lm, plan_refinement(lm, std::vector<CellBox>{{{2, 2, 2}, {2, 3, 3}}}));
  CHECK(has_rule(problems, "pairing", "family x"));
  CHECK_FALSE(has_rule(problems, "pairing", "family y"));
}

TEST_CASE("check_refined: a non-conforming result is refused with what fails", "[refine][check]") {
  // One interior hex of a 4x4x4 grid split 1 to 8 and nothing else: hanging nodes and
  // dangling chords (18 and 18, the conformity tests' hand count).
  const LatticeMesh lm = grid_lm(4, 4, 4);
  RefinementPlan p = plan_refinement(lm, std::vector<CellBox>{{{1, 1, 1}, {2, 2, 2}}});
  std::fill(p.mask.begin(), p.mask.end(), EdgeMask{0});
  p.mask[lm.hex_at({1, 1, 1}).idx()] = kAllEdges;
  const LatticeMesh out = instantiate_plan(lm, p, 1);
  const std::vector<double> sj = scaled_jacobians(out.mesh);
  try {
    (void)check_refined(out.mesh, sj, 2, 1);
    FAIL("check_refined accepted a mesh with hanging nodes");
  } catch (const RefineError& e) {
    const std::string w = e.what();
    CHECK(w.find("18 dangling chords") != std::string::npos);
    CHECK(w.find("18 hanging nodes") != std::string::npos);
  }
  // An inverted hex is named.
  HexMesh bad = box_grid({2, 1, 1});
  bad.points_mutable()[grid_vertex({2, 1, 1}, 1, 0, 0)] = {2.2, 0, 0};  // past hex 1's far side: hex 1 folds
  const std::vector<double> sjb = scaled_jacobians(bad);
  try {
    (void)check_refined(bad, sjb, 2, 1);
    FAIL("check_refined accepted an inverted hex");
  } catch (const RefineError& e) {
    CHECK(std::string(e.what()).find("; 1 inverted hex (first: hex 1 inverted)") != std::string::npos);
  }
  // With allow_invalid inverted hexes alone are no failure; a hanging node still is. The
  // interior node (1,1,1) of 3 x 2 x 2 unit cells moved to x = 2.5, beyond the far face of
  // its 4 cells x = 1-2 (inverted); its 4 cells x = 0-1 only stretch.
  HexMesh folded = box_grid({3, 2, 2}, {3, 2, 2});
  folded.points_mutable()[grid_vertex({3, 2, 2}, 1, 1, 1)].x = 2.5;
  const std::vector<double> sjf = scaled_jacobians(folded);
  CHECK_THROWS_WITH(check_refined(folded, sjf, 2, 1), Catch::Contains("4 inverted hexes (first: hex 1 inverted, hex 4 inverted, hex 7 inverted, hex 10 inverted)"));
  const ConformityReport fr = check_refined(folded, sjf, 2, 1, true);
  CHECK(fr.conforming);
  CHECK(fr.inverted == 4);
  CHECK_THROWS_AS(check_refined(out.mesh, sj, 2, 1, true), RefineError);
  // A flat hex is as invalid as an inverted one (core's notion: degenerate): hex 1 of
  // 2 x 1 x 1 squashed to zero thickness (its far face moved onto x = 1), and a hex flat at
  // one corner only: its corner 6 moved into the plane of its three neighbours.
  HexMesh flat = box_grid({2, 1, 1}, {2, 1, 1});
  for (int j = 0; j <= 1; ++j)
    for (int k = 0; k <= 1; ++k) flat.points_mutable()[grid_vertex({2, 1, 1}, 2, j, k)].x = 1;
  try {
    (void)check_refined(flat, scaled_jacobians(flat), 2, 1);
    FAIL("check_refined accepted a hex of zero thickness");
  } catch (const RefineError& e) {
    CHECK(std::string(e.what()).find("1 degenerate hex (first: hex 1 degenerate)") != std::string::npos);
  }
  HexMesh corner = box_grid({1, 1, 1});
  // Corner 6 = (1,1,1); its neighbours (0,1,1), (1,0,1), (1,1,0) span the plane x + y + z = 2.
  corner.points_mutable()[grid_vertex({1, 1, 1}, 1, 1, 1)] = {2.0 / 3, 2.0 / 3, 2.0 / 3};
  const std::vector<double> sjc = scaled_jacobians(corner);
  REQUIRE(hex_validity(sjc[0]) == HexValidity::Degenerate);
  CHECK_THROWS_WITH(check_refined(corner, sjc, 2, 1), Catch::Contains("1 degenerate hex (first: hex 0 degenerate)"));
  CHECK(check_refined(corner, sjc, 2, 1, true).conforming);
}

TEST_CASE("refine_grid: an invalid result throws naming its hexes unless allow_invalid, for every method", "[refine][check]") {
  // 8 x 2 x 2 unit cells refined in the 2^3 block at x = 0-1: every method's transition
  // stays in x <= 3. The cells x = 7 are made invalid by hand: flat (the x = 8 face moved
  // onto x = 7: zero thickness) or inverted (the interior node (7,1,1) moved to x = 8.5,
  // beyond their far face; the cells x = 6 only stretch). No method touches them, so each
  // result has exactly those 4 invalid hexes, children of the cells grid_hex(7, j, k).
  const GridDims dims{8, 2, 2};
  for (const Method m : {Method::TwoRefinement, Method::ThreeRefinement, Method::Pillow1, Method::Pillow2})
    for (const bool flat : {true, false}) {
      INFO(method_name(m) << (flat ? " flat" : " inverted"));
      HexMesh g = box_grid(dims, {8, 2, 2});
      const auto p = g.points_mutable();
      if (flat) {
        for (auto& q : p)
          if (q.x == 8) q.x = 7;
      } else {
        p[grid_vertex(dims, 7, 1, 1)].x = 8.5;
      }
      RefineOptions o;
      o.method = m;
      o.regions = specs({"box:0-1,0-1,0-1"});
      REQUIRE_FALSE(o.allow_invalid);  // the default
      // The message names the input (`what`), as every refine error does.
      CHECK_THROWS_WITH(refine_grid(g, o, "flat.vtk"), Catch::Contains(std::string("refine of flat.vtk: level 1 result has 4 ") +
                                                                       (flat ? "degenerate" : "inverted") + " hexes (first: hex "));
      o.allow_invalid = true;
      const RefineResult r = refine_grid(g, o);
      const QualityTable& q = r.iterations[1].quality;
      CHECK((flat ? q.degenerate : q.inverted) == 4);
      CHECK(q.invalid() == 4);
      CHECK(r.iterations[1].check.conforming);
      CHECK(r.iterations[1].closure.steps.empty());  // no fallback for the input's own hexes
      // Recomputed from the positions: the invalid hexes are the untouched cells x = 7.
      const std::vector<double> sj = scaled_jacobians(r.mesh);
      const auto src = r.mesh.hex_attributes().get<std::int32_t>("source_cell");
      const auto level = r.mesh.hex_attributes().get<std::int32_t>("level");
      std::size_t invalid = 0, at_x7 = 0;
      for (std::uint32_t h = 0; h < r.mesh.n_hexes(); ++h) {
        if (is_valid_hex(sj[h])) continue;
        ++invalid;
        at_x7 += static_cast<std::uint32_t>(src[h]) % 8 == 7 && level[h] == 0;
      }
      CHECK(invalid == 4);
      CHECK(at_x7 == 4);
      // The level's report names them as the checker does on the written mesh.
      const ConformityReport full = check_conformity(r.mesh, sj);
      CHECK(r.iterations[1].check.inverted_list == full.inverted_list);
      CHECK(r.iterations[1].check.degenerate_list == full.degenerate_list);
      CHECK(r.iterations[1].check.invalid() == 4);
    }
}
