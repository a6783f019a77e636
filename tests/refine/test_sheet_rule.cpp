// One planning rule (docs/design.md#plan): the sheet rule read on a union of cells
// (refine/src/sheet_rule.hpp, the concave zones' planner) and the box planner
// (plan_refinement) are the same rule on boxes. Pinned here on random boxes, at level 1
// (the box planner's lattice fast path) and inside a refined region at level 2 (its
// incidence path): the same split mask for every hex, the same families, and a pairing
// problem exactly where the cell-set rule refuses two parities. And the concave corners of
// a cell set (refine/src/cell_set.hpp), counted by hand.
#include "refine_fixtures.hpp"

#include "../../refine/src/sheet_rule.hpp"  // internal: the rule on cell sets, tested here

using namespace rfx;
using namespace hexdual::refine::impl;

namespace {

constexpr std::array<std::array<int, 3>, 6> kOrders{{{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};

/// Plans box B of lm with `order` by both planners and compares them. Returns whether B
/// was pairable (no pairing problem, no refusal).
bool same_rule_on_box(const LatticeMesh& lm, const CellBox& B, const std::array<int, 3>& order) {
  INFO("box " << B.str() << ", order " << order_name(order) << ", resolution " << lm.resolution);
  PlanOptions po;
  po.order = order;
  const RefinementPlan box = plan_refinement(lm, std::vector<CellBox>{B}, po);
  const bool pairing_problem = std::any_of(box.conflicts.begin(), box.conflicts.end(),
                                           [](const PlanProblem& p) { return p.rule == PlanRule::Pairing; });
  // The same box as a set of cells, planned by the rule on cell sets.
  CellSet U(B.grown(3).clipped(lm.dims()));
  for (int k = B.lo[2]; k <= B.hi[2]; ++k)
    for (int j = B.lo[1]; j <= B.hi[1]; ++j)
      for (int i = B.lo[0]; i <= B.hi[0]; ++i) U.set({i, j, k});
  std::vector<PlanProblem> conflicts;
  Marker mk(lm, &conflicts);
  Zone z;
  std::array<int, 3> end_parity{0, 0, 0};
  const std::optional<Refusal> why = mark_set_sheets(lm, U, B, 0, order, mk, z, end_parity);
  CHECK(pairing_problem == why.has_value());
  if (why) {
    CHECK(why->reason == ConcaveReason::TwoParities);
    return false;
  }
  CHECK(conflicts.empty());
  // Every hex's mask: all 12 edges in B, else the edges the rule split.
  std::size_t differ = 0;
  for (std::uint32_t h = 0; h < lm.mesh.n_hexes(); ++h) {
    const Cell& c = lm.cell[h];
    EdgeMask m = 0;
    if (c[0] != kNoCell && B.contains(c)) {
      m = kAllEdges;
    } else {
      for (int e = 0; e < hex::kEdges; ++e)
        if (mk.split(HexId(h), e)) m = static_cast<EdgeMask>(m | (1u << e));
    }
    differ += m != box.mask[h] ? 1 : 0;
  }
  CHECK(differ == 0);
  // The families: regions, slabs, pieces, their colouring, U-turn hexes.
  for (std::size_t r = 0; r < 3; ++r) {
    const SheetFamily& a = box.zones.at(0).families[r];
    const SheetFamily& b = z.families[r];
    CHECK(a.axis == b.axis);
    CHECK(a.region == b.region);
    CHECK(a.slab_cells == b.slab_cells);
    CHECK(a.pieces == b.pieces);
    CHECK(a.on == b.on);
    CHECK(a.uturn_hexes == b.uturn_hexes);
  }
  return true;
}

CellBox box_of(const std::string& spec) {
  const RegionSpec s = parse_region(spec);
  return {s.lo, s.hi};
}

}  // namespace

TEST_CASE("sheet rule: the box planner and the rule on cell sets split the same edges of random boxes",
          "[refine][plan][property]") {
  std::mt19937 rng(20261231);
  auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  int pairable = 0, odd = 0, at_level2 = 0;
  // Level 1: random boxes on random grids up to 9^3 (the lattice fast path), every order.
  for (int t = 0; t < 150 / kScale; ++t) {
    const RandomBox rb = random_box(rng, 9);
    const LatticeMesh lm = start_refinement(box_grid(rb.dims, {double(rb.dims[0]), double(rb.dims[1]), double(rb.dims[2])}));
    for (const auto& o : kOrders) (same_rule_on_box(lm, box_of(rb.spec), o) ? pairable : odd) += 1;
  }
  // Level 2: a box inside the cells a first level refined, one fine cell from their edge,
  // so that its second transition layer lies in the first level's transition templates
  // (the box planner's path through the kernel's incidences).
  for (int t = 0; t < 80 / kScale; ++t) {
    const GridDims d{pick(4, 6), pick(4, 6), pick(4, 6)};
    const Level first = one_level(box_grid(d, {double(d[0]), double(d[1]), double(d[2])}),
                                  {parse_region(box_text({1, 1, 1}, {d[0] - 2, d[1] - 2, d[2] - 2}))});
    REQUIRE(first.problems.empty());
    CellBox B;
    for (int a = 0; a < 3; ++a) {
      const int lo = 3, hi = 2 * d[static_cast<std::size_t>(a)] - 4;  // the refined cells 2 .. 2d - 3, less one
      B.lo[a] = pick(lo, hi);
      B.hi[a] = pick(B.lo[a], hi);
    }
    for (const auto& o : {kOrders[static_cast<std::size_t>(pick(0, 5))], kOrders[static_cast<std::size_t>(pick(0, 5))]}) {
      (same_rule_on_box(first.output, B, o) ? pairable : odd) += 1;
      ++at_level2;
    }
  }
  // Both outcomes occurred (odd boxes inside the domain cannot pair: both planners say so).
  CHECK(pairable > 0);
  CHECK(odd > 0);
  CHECK(at_level2 > 0);
}

TEST_CASE("sheet rule: the concave edges and three-concave corners of a cell set, counted by hand", "[refine][plan]") {
  // An L in the plane z = 0 (cells x 0-1, y 0 and x 0, y 1): the node (1, 1) has three of
  // its four cells around the edge along z in the set, the free one is cell (1, 1, 0).
  CellSet L({{-1, -1, -1}, {3, 3, 1}});
  for (const Cell& c : {Cell{0, 0, 0}, Cell{1, 0, 0}, Cell{0, 1, 0}}) L.set(c);
  const EdgeCells at_corner = edge_cells(L, {1, 1, 0}, 2);
  CHECK(at_corner.in == 3);
  REQUIRE(at_corner.free);
  CHECK(*at_corner.free == Cell{1, 1, 0});
  CHECK_FALSE(at_corner.diagonal);
  // The edge through node (1, 0): cells (0, -1) and (1, -1) outside, two in, side by side.
  const EdgeCells along_side = edge_cells(L, {1, 0, 0}, 2);
  CHECK(along_side.in == 2);
  CHECK_FALSE(along_side.free);
  CHECK_FALSE(along_side.diagonal);
  // Two cells meeting only along the edge through node (1, 1): diagonal.
  CellSet touch({{-1, -1, -1}, {3, 3, 1}});
  touch.set({0, 0, 0});
  touch.set({1, 1, 0});
  CHECK(edge_cells(touch, {1, 1, 0}, 2).diagonal);
  CHECK_FALSE(edge_cells(touch, {1, 1, 0}, 2).free);
  // The 2^3 block minus its far cell (1, 1, 1): node (1, 1, 1) has 7 of its 8 cells, the
  // missing one is that cell; its neighbour node (1, 1, 0) has 4 of 8 (no corner).
  CellSet notch({{-1, -1, -1}, {3, 3, 3}});
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i)
        if (!(i == 1 && j == 1 && k == 1)) notch.set({i, j, k});
  REQUIRE(corner_cell(notch, {1, 1, 1}));
  CHECK(*corner_cell(notch, {1, 1, 1}) == Cell{1, 1, 1});
  CHECK_FALSE(corner_cell(notch, {1, 1, 0}));
  // The full block has no three-concave corner at its centre node.
  notch.set({1, 1, 1});
  CHECK_FALSE(corner_cell(notch, {1, 1, 1}));
}
