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
    CHECK(std::string(e.what()).find("inverted hexes (first: hex 1)") != std::string::npos);
  }
}
