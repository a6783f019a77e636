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
