// Marking (region specs) and closure, including their refusals.
#include "refine_fixtures.hpp"

using namespace rfx;

namespace {

LatticeMesh grid_lm(int nx, int ny, int nz) { return lattice_of_grid(box_grid({nx, ny, nz}, {double(nx), double(ny), double(nz)})); }

std::size_t count(const std::vector<char>& m) {
  std::size_t n = 0;
  for (char c : m) n += c != 0;
  return n;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("region specs parse, and malformed ones are refused naming the spec", "[refine][region]") {
  const RegionSpec b = parse_region("box:1-3,0-0,2-5");
  CHECK(b.kind == RegionSpec::Kind::Box);
  CHECK(b.lo == Cell{1, 0, 2});
  CHECK(b.hi == Cell{3, 0, 5});
  CHECK(parse_region("box:2,3,4").hi == Cell{2, 3, 4});
  CHECK(parse_region("top:3").layers == 3);
  CHECK(parse_region("field:material").field == "material");
  for (const char* bad : {"", "box", "box:1-2,3-4", "box:1-2,3-4,5-6,7-8", "box:3-1,0-1,0-1", "box:a-b,0-1,0-1",
                          "box:-1-2,0-1,0-1", "box:1-2,,0-1", "top:0", "top:x", "top:", "field:", "sphere:1,2,3",
                          "box:1-2,0-1,0-1x", "top:99999999999999999999"}) {
    INFO(bad);
    const std::string e = error_of([&] { (void)parse_region(bad); });
    CHECK_FALSE(e.empty());
    CHECK(e.find(std::string("region '") + bad + "'") != std::string::npos);
  }
}

TEST_CASE("marking: box, top and field select the cells they say, unions add up", "[refine][region]") {
  LatticeMesh lm = grid_lm(6, 5, 4);
  CHECK(count(mark_region(lm, specs({"box:1-2,0-1,3-3"}))) == 2 * 2 * 1);
  CHECK(count(mark_region(lm, specs({"top:2"}))) == 6 * 5 * 2);
  // Union of a box inside the top layers and one outside: 60 + (3 x 1 x 1) = 63.
  CHECK(count(mark_region(lm, specs({"top:2", "box:0-2,0-0,3-3", "box:0-2,4-4,0-0"}))) == 60 + 3);
  // A field: hexes whose attribute is not zero (every third hex here).
  auto f = lm.mesh.hex_attributes().add<std::int32_t>("material", 1, 0);
  std::size_t expect = 0;
  for (std::size_t h = 0; h < f.size(); ++h) {
    f[h] = h % 3 == 0 ? 7 : 0;
    expect += f[h] != 0;
  }
  CHECK(count(mark_region(lm, specs({"field:material"}))) == expect);
}

TEST_CASE("marking refuses a box outside the grid, a missing field and an empty region", "[refine][region]") {
  LatticeMesh lm = grid_lm(4, 4, 4);
  std::string e = error_of([&] { (void)mark_region(lm, specs({"box:0-4,0-1,0-1"})); });
  CHECK(e.find("region 'box:0-4,0-1,0-1'") != std::string::npos);
  CHECK(e.find("outside the grid's cells 0-3") != std::string::npos);
  e = error_of([&] { (void)mark_region(lm, specs({"field:rock"})); });
  CHECK(e.find("no hex attribute 'rock'") != std::string::npos);
  CHECK(e.find("ijk") != std::string::npos);  // lists what the mesh has
  lm.mesh.hex_attributes().add<double>("zero", 1, 0.0);
  e = error_of([&] { (void)mark_region(lm, specs({"field:zero"})); });
  CHECK(e.find("selects no cell") != std::string::npos);
  e = error_of([&] { (void)mark_region(lm, specs({"top:5"})); });
  CHECK(e.find("only 4 cell layers") != std::string::npos);
}

TEST_CASE("closure: each rule, what it adds, and --no-closure refusing with the cells", "[refine][closure]") {
  LatticeMesh lm = grid_lm(10, 10, 10);
  ClosureReport rep;

  // box: an L of 3 cells (plus pairing) grows to its bounding box.
  auto marked = mark_region(lm, specs({"box:2-3,2-2,2-3", "box:2-2,3-3,2-3"}));  // 4 + 2 = 6 cells of a 2x2x2 box
  auto boxes = close_region(lm, marked, true, rep);
  REQUIRE(boxes.size() == 1);
  CHECK(boxes[0] == CellBox{{2, 2, 2}, {3, 3, 3}});
  CHECK(rep.marked == 6);
  CHECK(rep.refined == 8);
  CHECK(rep.added == 2);
  REQUIRE_FALSE(rep.steps.empty());
  CHECK(rep.steps[0].rule == ClosureRule::Box);
  CHECK(rep.steps[0].added == 2);
  std::string e = error_of([&] { (void)close_region(lm, marked, false, rep); });
  CHECK(e.find("closure rule 'box'") != std::string::npos);
  CHECK(e.find("cell 3,3,2") != std::string::npos);  // an unmarked cell of the bounding box

  // pairing: one interior cell grows to two along each axis (the high side).
  marked = mark_region(lm, specs({"box:4-4,4-4,4-4"}));
  boxes = close_region(lm, marked, true, rep);
  CHECK(boxes == std::vector<CellBox>{{{4, 4, 4}, {5, 5, 5}}});
  CHECK(rep.added == 7);
  CHECK(rep.steps.size() == 3);
  for (const auto& s : rep.steps) CHECK(s.rule == ClosureRule::Pairing);
  e = error_of([&] { (void)close_region(lm, marked, false, rep); });
  CHECK(e.find("closure rule 'pairing'") != std::string::npos);
  CHECK(e.find("box 4-4,4-4,4-4 has 1 cell layers along x") != std::string::npos);

  // An odd count against the domain boundary is kept: 3 layers from 0.
  marked = mark_region(lm, specs({"box:0-2,4-5,4-5"}));
  boxes = close_region(lm, marked, false, rep);
  CHECK(boxes == std::vector<CellBox>{{{0, 4, 4}, {2, 5, 5}}});
  CHECK(rep.added == 0);

  // merge: boxes whose two-layer zones share a cell (gap of 3 cells: zones 2 + 2 overlap).
  marked = mark_region(lm, specs({"box:0-1,0-1,0-1", "box:5-6,0-1,0-1"}));
  boxes = close_region(lm, marked, true, rep);
  CHECK(boxes == std::vector<CellBox>{{{0, 0, 0}, {6, 1, 1}}});
  CHECK(rep.steps.at(0).rule == ClosureRule::Merge);
  CHECK(rep.steps.at(0).added == 3 * 2 * 2);
  e = error_of([&] { (void)close_region(lm, marked, false, rep); });
  CHECK(e.find("closure rule 'merge'") != std::string::npos);
  // A gap of 4 cells keeps them apart: zones (two layers each) do not meet.
  marked = mark_region(lm, specs({"box:0-1,0-1,0-1", "box:6-7,0-1,0-1"}));
  boxes = close_region(lm, marked, false, rep);
  CHECK(boxes.size() == 2);
}

TEST_CASE("levels: nesting refines what the next level's transition needs", "[refine][closure][levels]") {
  // box 3-4 of a 10^3 grid, twice. Level 2 refines the fine cells 6-9 (the box's); its
  // families grow the region by one fine layer, 5-10, whose parents are cells 2-5: so
  // level 1 refines 2-5 (4 layers, even: no pairing growth) instead of 3-4.
  RefineOptions o;
  o.regions = specs({"box:3-4,3-4,3-4"});
  o.levels = 2;
  const RefineResult r = refine_grid(box_grid({10, 10, 10}, {10, 10, 10}), o);
  const IterationReport& l1 = r.iterations.at(1);
  REQUIRE(l1.plan.zones.size() == 1);
  CHECK(l1.plan.zones[0].urz == CellBox{{2, 2, 2}, {5, 5, 5}});
  CHECK(l1.closure.marked == 8);
  CHECK(l1.closure.added == 64 - 8);
  CHECK(l1.closure.steps.at(0).rule == ClosureRule::Nesting);
  const IterationReport& l2 = r.iterations.at(2);
  CHECK(l2.plan.zones.at(0).urz == CellBox{{6, 6, 6}, {9, 9, 9}});
  CHECK(l2.closure.added == 0);
  // With closure off the nesting is refused.
  o.closure = false;
  const std::string e = error_of([&] { (void)refine_grid(box_grid({10, 10, 10}, {10, 10, 10}), o); });
  CHECK(e.find("closure rule 'nesting'") != std::string::npos);
}
