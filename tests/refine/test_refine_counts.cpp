// Element counts of 2-refinement against numbers derived by hand, the thesis's Table 4-1,
// and the project's design (its planning rule checked outside the code:
// docs/design.md#reference-counts).
#include "refine_fixtures.hpp"

using namespace rfx;

TEST_CASE("one-directional refinement of the top layer: n (8 + 6 + 3 + 1) hexes", "[refine][counts]") {
  // The top layer is the URZ (1 to 8, template f: 8 hexes); the layer under it is the
  // first transition (every hex gets one "on" row edge of the first boundary: 1 to 6,
  // template e: 6 hexes); the next layer the second (one "on" edge of the second
  // boundary each: edge pillow, template b: 3 hexes); deeper layers are untouched (1).
  // So a grid of n columns and nz >= 3 layers gives n (8 + 6 + 3 + (nz - 3)) hexes:
  //   20 x 12 x 4: 240 (8 + 6 + 3 + 1) = 4,320 (the thesis's Table 4-1, 960 -> 4,320)
  //   3 x 3 x 3:     9 (8 + 6 + 3)     = 153
  //   5 x 7 x 6:    35 (8 + 6 + 3 + 3) = 700
  CHECK(refined_hexes({20, 12, 4}, {"top:1"}) == 4320);
  CHECK(refined_hexes({3, 3, 3}, {"top:1"}) == 153);
  CHECK(refined_hexes({5, 7, 6}, {"top:1"}) == 700);
  // Two URZ layers in a 4-layer grid: per column 2 x 8 + 6 + 3 and nothing untouched:
  // 240 x 25 = 6,000.
  CHECK(refined_hexes({20, 12, 4}, {"top:2"}) == 6000);
}

TEST_CASE("three-directional refinement of a 2x2x2 corner block of 4x4x4: 236 hexes", "[refine][counts]") {
  // Family order x, y, z; B = cells 0-1 in each axis, touching the domain boundary at 0.
  // Each family has 2 pieces, paired by one row at plane 1.
  //   x: region B; its row (x = 1 on B's faces y = 2 and z = 2) turns in the first layer.
  //   y: region B grown to k = 2 (z = 2 is used by x), so cells (0-1,0-1,2) are y slabs;
  //      its row y = 1 lies on the region's faces x = 2 and z = 3.
  //   z: region B grown to i = 2 and j = 2 (x = 2 used by y, y = 2 by x): 10 slab cells;
  //      its row z = 1 lies on the faces x = 3 and y = 3.
  // The hexes' templates, k = 0 and k = 1 (rows j = 3 .. 0, columns i = 0 .. 3):
  //     b b b c       (0-1,3): z's row on y = 3: edge pillows; (3,3) its corner: vertex pillow
  //     e e a b       (0-1,2): z slab + x's U-turn = 1 to 6; (2,2): z slab alone = face pillow
  //     f f e b       (2,0-1): z slab + y's U-turn = 1 to 6; (3,0-2): z's row on x = 3
  //     f f e b
  // k = 2:  - - - -  /  c c - -  /  e e b -  /  e e b -   (over B: y slab + x's U-turn; (2,0-1):
  //         y's row on x = 2; (0-1,2): the corner of x's row loop)
  // k = 3:  - - - -  /  - - - -  /  b b c -  /  b b c -   (y's row on z = 3 and its corner)
  // Counts: f 8 x 8 = 64, e 12 x 6 = 72, a 2 x 2 = 4, b 18 x 3 = 54, c 6 x 4 = 24, and 18
  // hexes unchanged: 64 + 72 + 4 + 54 + 24 + 18 = 236 (the design note's number).
  Level l = one_level(box_grid({4, 4, 4}, {4, 4, 4}), specs({"box:0-1,0-1,0-1"}), true, {std::array<int, 3>{0, 1, 2}});
  REQUIRE(l.problems.empty());
  CHECK(l.output.mesh.n_hexes() == 236);
  const auto lib = templates::default_library();
  std::map<std::string, std::size_t> uses;
  for (std::size_t i = 0; i < lib.size(); ++i)
    if (l.plan.template_uses[i]) uses[lib[i].label] = l.plan.template_uses[i];
  CHECK(uses == std::map<std::string, std::size_t>{{"a", 2}, {"b", 18}, {"c", 6}, {"e", 12}, {"f", 8}});
  // The families as data.
  const Zone& z = l.plan.zones.at(0);
  CHECK(z.families[0].region == CellBox{{0, 0, 0}, {1, 1, 1}});
  CHECK(z.families[1].region == CellBox{{0, 0, 0}, {1, 1, 2}});
  CHECK(z.families[2].region == CellBox{{0, 0, 0}, {2, 2, 1}});
  CHECK(z.families[1].slab_cells == 4);
  CHECK(z.families[2].slab_cells == 10);
  for (const SheetFamily& f : z.families) {
    REQUIRE(f.rows.size() == 1);
    CHECK(f.rows[0].plane == 1);
    CHECK(f.pieces == std::vector<int>{0, 1});
  }
  // Hexes with a U-turn: x 10 (cells i 0-1 with j = 2 or k = 2), y 12, z 14 (hand count
  // of the cells outside each region that hold a node of its row).
  CHECK(z.families[0].uturn_hexes == 10);
  CHECK(z.families[1].uturn_hexes == 12);
  CHECK(z.families[2].uturn_hexes == 14);
}

TEST_CASE("three-directional refinement of centred blocks: the design note's 568 and 1,888", "[refine][counts]") {
  CHECK(refined_hexes({6, 6, 6}, {"box:2-3,2-3,2-3"}, std::array<int, 3>{0, 1, 2}) == 568);
  CHECK(refined_hexes({8, 8, 8}, {"box:2-5,2-5,2-5"}, std::array<int, 3>{0, 1, 2}) == 1888);
}

TEST_CASE("two-directional refinement of a corner column of 3x3x3: 114 (xyz) or 99 (z first)", "[refine][counts]") {
  // Family order x, y, z: the design note's 114.
  CHECK(refined_hexes({3, 3, 3}, {"box:0-0,0-0,0-2"}, std::array<int, 3>{0, 1, 2}) == 114);
  // z first (the thesis's Section 3.2 order: the rows wrapping around the column first).
  // The URZ column: 3 x 8 = 24. z has 3 pieces, paired by the row z = 1, the third
  // leaving through the top (row z = 3 on the boundary); its rows turn in the first
  // layer: the two face neighbours (1,0,k), (0,1,k) get x (resp. y) slabs plus the turn:
  // 1 to 6 (6 hexes x 6 = 36); the diagonal column (1,1,k) holds the corners of the row
  // loops: vertex pillows (3 x 4 = 12). x and y have one piece each, against the domain
  // boundary at 0: their rows lie on the boundary planes x = 0 and y = 0, so only the
  // columns (0,2,k) and (2,0,k) turn them: edge pillows (6 x 3 = 18). The other 9 hexes
  // are untouched: 24 + 36 + 12 + 18 + 9 = 99. The design note gives 111 for this
  // order: it marks every second-boundary row as the thesis's figure does (15 hexes of
  // templates b and a); the plan pairs a lone piece with the domain boundary instead,
  // which the pairing rule allows, and saves 12 hexes at the same minimum quality.
  CHECK(refined_hexes({3, 3, 3}, {"box:0-0,0-0,0-2"}, std::array<int, 3>{2, 0, 1}) == 99);
  CHECK(refined_hexes({3, 3, 3}, {"box:0-0,0-0,0-2"}, std::array<int, 3>{2, 1, 0}) == 99);
  // Without an order, the planner takes the fewest hexes.
  CHECK(refined_hexes({3, 3, 3}, {"box:0-0,0-0,0-2"}) == 99);
}

TEST_CASE("repeated one-directional refinement reproduces the thesis's Table 4-1", "[refine][counts][levels]") {
  // 20 x 12 x 4 refined under its top three times: 960 -> 4,320 -> 17,760 -> 71,520.
  // Level 2 refines the top layer of the finest cells (40 x 24 of them). Its first
  // transition layer is the second fine layer (1 to 6), and its second transition layer
  // reaches into level 1's 1-to-6 templates: under each fine column lies one hex of such a
  // template (4 per coarse column), which gets an edge pillow. So level 2 adds
  // 960 (8 - 1) + 960 (6 - 1) + 960 (3 - 1) = 13,440: 4,320 + 13,440 = 17,760. Level 3 does
  // the same on 80 x 48 = 3,840 columns: 3,840 x 14 = 53,760: 17,760 + 53,760 = 71,520.
  RefineOptions o;
  o.regions = specs({"top:1"});
  o.levels = 3;
  const RefineResult r = refine_grid(box_grid({20, 12, 4}, {20, 12, 4}), o);
  REQUIRE(r.iterations.size() == 4);
  CHECK(r.iterations[0].quality.elements == 960);
  CHECK(r.iterations[1].quality.elements == 4320);
  CHECK(r.iterations[2].quality.elements == 17760);
  CHECK(r.iterations[3].quality.elements == 71520);
  for (const IterationReport& it : r.iterations) CHECK(it.quality.invalid() == 0);
  // Level 1's minimum is the 1-to-6 and edge pillow's 1/sqrt 2 on cubes; at levels 2 and
  // 3 the edge pillows sit in hexes of a 1-to-6 template, which are not cubes.
  CHECK(r.iterations[1].quality.min == Approx(1 / std::sqrt(2.0)).epsilon(1e-12));
  CHECK(r.iterations[2].quality.min > 0.3);
}

TEST_CASE("minimum scaled Jacobian of a level on box grids: 0.5774, one-directional 0.7071", "[refine][quality]") {
  RefineOptions o;
  o.regions = specs({"box:2-5,1-4,3-6"});
  const RefineResult three = refine_grid(box_grid({9, 8, 10}, {9, 8, 10}), o);
  CHECK(three.iterations[1].quality.min == Approx(1 / std::sqrt(3.0)).epsilon(1e-12));
  o.regions = specs({"top:2"});
  const RefineResult one = refine_grid(box_grid({7, 5, 6}, {7, 5, 6}), o);
  CHECK(one.iterations[1].quality.min == Approx(1 / std::sqrt(2.0)).epsilon(1e-12));
}
