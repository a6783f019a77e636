// The pillowing baseline: counts derived by hand, and random boxes through the dual/ checks.
#include "refine_fixtures.hpp"

#include <random>

using namespace rfx;

namespace {

RefineResult pillowed(GridDims d, const char* region, Method m) {
  RefineOptions o;
  o.regions = specs({region});
  o.method = m;
  return refine_grid(box_grid(d, {double(d[0]), double(d[1]), double(d[2])}), o);
}

}  // namespace

TEST_CASE("pillowing baseline: hand counts", "[refine][pillow]") {
  // One cell, the whole grid: each axis a lone layer with both faces on the boundary, its
  // low face pillowed at half the thickness: 1 -> 2 -> 4 -> 8 cubes.
  const RefineResult one = pillowed({1, 1, 1}, "box:0-0,0-0,0-0", Method::Pillow1);
  CHECK(one.mesh.n_hexes() == 8);
  CHECK(one.iterations[1].quality.min == Approx(1.0));
  // 2x2x2, all of it: each axis one pair, pillowed on its two boundary faces along the
  // axis (each layer split in two): 8 x 8 = 64 cubes.
  CHECK(pillowed({2, 2, 2}, "box:0-1,0-1,0-1", Method::Pillow1).mesh.n_hexes() == 64);
  // 4x1x1, cells 0-1: x: the pair pillowed on x = 0 and x = 2: cells 0, 1 in two each, 6
  // hexes. y: the lone layer grown by one cell along x (cells 0-2, 5 hexes) pillowed on
  // its low y faces (5) and on cell 2's face x = 3 (1): 12. z: that set (11 hexes) on its
  // low z faces (11) and the face x = 3 (1): 24.
  CHECK(pillowed({4, 1, 1}, "box:0-1,0-0,0-0", Method::Pillow1).mesh.n_hexes() == 24);
}

TEST_CASE("pillowing baseline: random boxes, one and two transition layers, pass the checks", "[refine][pillow][property]") {
  std::mt19937 rng(5);
  for (int t = 0; t < 40; ++t) {
    auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
    const GridDims d{pick(1, 8), pick(1, 8), pick(1, 8)};
    Cell lo{}, hi{};
    for (int a = 0; a < 3; ++a) {
      lo[a] = pick(0, d[a] - 1);
      hi[a] = pick(lo[a], d[a] - 1);
    }
    const std::string box = "box:" + std::to_string(lo[0]) + "-" + std::to_string(hi[0]) + "," + std::to_string(lo[1]) +
                            "-" + std::to_string(hi[1]) + "," + std::to_string(lo[2]) + "-" + std::to_string(hi[2]);
    const Method m = t % 2 ? Method::Pillow2 : Method::Pillow1;
    INFO(d[0] << "x" << d[1] << "x" << d[2] << " " << box << " " << method_name(m));
    const RefineResult r = pillowed(d, box.c_str(), m);  // the dual/ checks run inside
    CHECK(total_volume(r.mesh) == Approx(d[0] * d[1] * d[2]).epsilon(1e-12));
    CHECK(r.iterations[1].quality.inverted == 0);
    CHECK(r.iterations[1].quality.min > 0);
  }
}

TEST_CASE("pillowing a cell set: every region cell into 8, boxes as zone by zone, a set not pair-closed refused", "[refine][pillow]") {
  const GridDims d{6, 5, 4};
  const LatticeMesh lm = start_refinement(box_grid(d, {6.0, 5.0, 4.0}));
  const CellBox box{{1, 1, 0}, {4, 2, 1}};  // 4 x 2 x 2, on the low z boundary
  std::vector<char> region(lm.mesh.n_hexes(), 0);
  std::size_t n_region = 0;
  for (std::uint32_t h = 0; h < region.size(); ++h)
    if (box.contains(lm.cell[h])) region[h] = 1, ++n_region;
  REQUIRE(n_region == 16);
  std::size_t pillows_set = 0, pillows_box = 0;
  const LatticeMesh by_set = refine_by_pillowing(lm, region, 1, 1, pillows_set);
  const CellBox zones[] = {box};
  const LatticeMesh by_box = refine_by_pillowing(lm, zones, 1, 1, pillows_box);
  // One pillow per pair of layers and axis: 2 along x, 1 along y, 1 along z.
  CHECK(pillows_set == 4);
  CHECK(pillows_box == pillows_set);
  CHECK(by_set.mesh.n_hexes() == by_box.mesh.n_hexes());
  // Each region cell holds 8 hexes of an eighth of its volume (unit cells: cubes of 1/8).
  const auto src = by_set.mesh.hex_attributes().get<std::int32_t>("source_cell");
  std::vector<int> children(lm.mesh.n_hexes(), 0);
  for (std::uint32_t h = 0; h < by_set.mesh.n_hexes(); ++h) {
    ++children[static_cast<std::size_t>(src[h])];
    if (region[static_cast<std::size_t>(src[h])])
      CHECK(scaled_jacobian(by_set.mesh.hex_points(HexId(h))) == Approx(1.0));
  }
  for (std::uint32_t h = 0; h < region.size(); ++h)
    if (region[h]) CHECK(children[h] == 8);
  CHECK(total_volume(by_set.mesh) == Approx(120.0).epsilon(1e-12));
  // A lone layer inside the domain has no partner along x: refused.
  std::vector<char> odd(lm.mesh.n_hexes(), 0);
  for (std::uint32_t h = 0; h < odd.size(); ++h) {
    const Cell& c = lm.cell[h];
    odd[h] = c[0] >= 1 && c[0] <= 3 && c[1] >= 1 && c[1] <= 2 && c[2] <= 1;  // 3 layers along x
  }
  std::size_t unused = 0;
  CHECK_THROWS_WITH(refine_by_pillowing(lm, odd, 1, 1, unused), Catch::Contains("not pair-closed along x"));
}
