// The 3-refinement baseline: counts derived by hand, its minimum quality against
// 2-refinement's on the same boxes (the thesis's Figure 3-1 / 3-2 point), and random boxes.
#include "refine_fixtures.hpp"

#include <random>

using namespace rfx;

namespace {

RefineResult three(GridDims d, std::initializer_list<const char*> regions) {
  RefineOptions o;
  o.regions = specs(regions);
  o.method = Method::ThreeRefinement;
  return refine_grid(box_grid(d, {double(d[0]), double(d[1]), double(d[2])}), o);
}

}  // namespace

TEST_CASE("3-refinement: 27 per URZ cell, 13 per face neighbour, 5 per edge neighbour", "[refine][three]") {
  // 2x2x2 corner block of 4x4x4: 8 x 27 = 216; face neighbours 3 faces x 4 = 12, x 13 =
  // 156; edge neighbours 3 inner rim edges x 2 = 6, x 5 = 30; the other 64 - 8 - 12 - 6 =
  // 38 unchanged: 216 + 156 + 30 + 38 = 440.
  CHECK(three({4, 4, 4}, {"box:0-1,0-1,0-1"}).mesh.n_hexes() == 440);
  // Centred 4x4x4 of 8x8x8: 64 x 27 = 1,728; 6 x 16 = 96 face neighbours x 13 = 1,248;
  // 12 x 4 = 48 edge neighbours x 5 = 240; 512 - 64 - 96 - 48 = 304: 3,520.
  CHECK(three({8, 8, 8}, {"box:2-5,2-5,2-5"}).mesh.n_hexes() == 3520);
  // No pairing rule: a single interior cell of 5x5x5: 27 + 6 x 13 + 12 x 5 + (125 - 1 - 6 - 12) = 271.
  CHECK(three({5, 5, 5}, {"box:2-2,2-2,2-2"}).mesh.n_hexes() == 271);
}

TEST_CASE("3-refinement's minimum is 4/13, 2-refinement's 1/sqrt 3, on the same boxes", "[refine][three]") {
  for (const char* box : {"box:0-1,0-1,0-1", "box:2-5,2-5,2-5", "box:1-6,0-2,3-3"}) {
    INFO(box);
    const RefineResult r3 = three({8, 8, 8}, {box});
    CHECK(r3.iterations[1].quality.min == Approx(4.0 / 13.0).epsilon(1e-12));
    RefineOptions o;
    o.regions = specs({box});
    const RefineResult r2 = refine_grid(box_grid({8, 8, 8}, {8, 8, 8}), o);
    CHECK(r2.iterations[1].quality.min == Approx(1 / std::sqrt(3.0)).epsilon(1e-12));
    // 3-refinement makes more hexes for the same box (27 against 8 per refined cell).
    CHECK(r3.mesh.n_hexes() > r2.mesh.n_hexes());
  }
}

TEST_CASE("3-refinement of random boxes passes the dual checks, volumes kept", "[refine][three][property]") {
  std::mt19937 rng(3);
  for (int t = 0; t < 60; ++t) {
    const RandomBox rb = random_box(rng, 9);
    const GridDims d = rb.dims;
    const std::string& box = rb.spec;
    INFO(d[0] << "x" << d[1] << "x" << d[2] << " " << box);
    RefineOptions o;
    o.regions = {parse_region(box)};
    o.method = Method::ThreeRefinement;
    const RefineResult r = refine_grid(box_grid(d, {double(d[0]), double(d[1]), double(d[2])}), o);  // checks inside
    CHECK(total_volume(r.mesh) == Approx(d[0] * d[1] * d[2]).epsilon(1e-12));
    CHECK(r.iterations[1].quality.min >= 4.0 / 13.0 - 1e-12);
  }
}
