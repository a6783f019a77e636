// Planning a window without the grid (window_plan.hpp) against the one-process plan:
// plan_refinement on the whole grid's LatticeMesh is the truth, cell for cell.
#include "hexdual/refine/window_plan.hpp"

#include "refine_fixtures.hpp"

using namespace rfx;

namespace {

constexpr std::array<std::array<int, 3>, 6> kOrdersForTest{{{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};

/// The unit grid, or (perturbed) rfx::perturbed_grid: cells of many shapes, so that the
/// placed templates' quality breaks the ties.
HexMesh test_grid(const GridDims& d, bool perturbed, std::mt19937& rng) {
  if (!perturbed) return box_grid(d, {double(d[0]), double(d[1]), double(d[2])});
  return perturbed_grid(d, static_cast<unsigned>(rng()));
}

CellCorners corners_of(const LatticeMesh& lm) {
  return [&lm](const Cell& c) { return lm.mesh.hex_points(lm.hex_at(c)); };
}

/// Every cell of `window` has the plan's mask; returns the cells compared.
std::size_t compare_window(const LatticeMesh& lm, const RefinementPlan& plan, const BoxZones& bz, const CellBox& w) {
  const std::vector<EdgeMask> m = window_masks(bz, w);
  REQUIRE(m.size() == static_cast<std::size_t>(w.volume()));
  std::size_t n = 0;
  for (int k = w.lo[2]; k <= w.hi[2]; ++k)
    for (int j = w.lo[1]; j <= w.hi[1]; ++j)
      for (int i = w.lo[0]; i <= w.hi[0]; ++i) {
        const Cell c{i, j, k};
        INFO("window " << w.str() << ", cell " << i << "," << j << "," << k);
        REQUIRE(m[w.offset(c)] == plan.mask[lm.hex_at(c).idx()]);
        ++n;
      }
  return n;
}

CellBox random_window(std::mt19937& rng, const GridDims& d) {
  auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  CellBox w;
  for (std::size_t a = 0; a < 3; ++a) {
    w.lo[a] = pick(0, d[a] - 1);
    w.hi[a] = pick(w.lo[a], d[a] - 1);
  }
  return w;
}

}  // namespace

TEST_CASE("window plan: random windows of random grids and zones have the one-process plan's masks and orders",
          "[refine][window]") {
  std::mt19937 rng(2512);
  std::size_t cells = 0, tie_broken = 0, zones_seen = 0;
  const int cases = 400 / kScale;
  for (int t = 0; t < cases; ++t) {
    const GridDims d{std::uniform_int_distribution<int>(1, 14)(rng), std::uniform_int_distribution<int>(1, 14)(rng),
                     std::uniform_int_distribution<int>(1, 14)(rng)};
    const bool perturbed = t % 2 == 1;
    const LatticeMesh lm = start_refinement(test_grid(d, perturbed, rng));
    std::vector<std::string> texts = random_region(rng, d);
    if (t % 5 == 4) {  // a ball or a box by coordinates: marked by the cells' centroids
      const std::string x = std::to_string(0.5 * d[0]), y = std::to_string(0.4 + 0.3 * d[1]), z = std::to_string(0.6 * d[2]);
      texts.push_back(t % 10 == 4 ? "ball:" + x + "," + y + "," + z + ",1.5" : "aabb:0.4,0.4,0.4," + x + "," + y + "," + z);
    }
    std::vector<RegionSpec> regions;
    for (const std::string& s : texts) regions.push_back(parse_region(s));
    ClosureReport rep;
    const std::vector<CellBox> zones = close_region(lm, mark_region(lm, regions), true, rep);
    {
      // The closure without the grid: the same boxes from the same marks.
      ClosureReport by_corners;
      CHECK(grid_closure(d, regions, corners_of(lm), true, false, by_corners) == zones);
      CHECK(by_corners.marked == rep.marked);
      CHECK(by_corners.refined == rep.refined);
      CHECK(by_corners.steps.size() == rep.steps.size());
    }
    PlanOptions po;
    if (t % 8 == 7) po.order = kOrdersForTest[static_cast<std::size_t>(t / 8) % 6];
    const RefinementPlan plan = plan_refinement(lm, zones, po);
    INFO("case " << t << ": " << d[0] << "x" << d[1] << "x" << d[2] << (perturbed ? " perturbed" : ""));
    REQUIRE(validate_plan(lm, plan).empty());
    const BoxZones bz = order_box_zones(d, zones, corners_of(lm), po);
    REQUIRE(bz.order.size() == zones.size());
    for (std::size_t zi = 0; zi < zones.size(); ++zi) {
      CHECK(bz.order[zi] == plan.zones[zi].order);
      CHECK(bz.output_hexes[zi] == plan.zones[zi].output_hexes);
      ++zones_seen;
      // A tie on the fewest hexes broken away from the first such order: the placed
      // quality decided (counted, so that the test shows that path is taken).
      const auto& tried = plan.zones[zi].tried;
      for (const auto& tr : tried)
        if (tr.hexes == bz.output_hexes[zi]) {
          tie_broken += tr.order != bz.order[zi];
          break;
        }
    }
    cells += compare_window(lm, plan, bz, CellBox{{0, 0, 0}, {d[0] - 1, d[1] - 1, d[2] - 1}});
    for (int w = 0; w < 4; ++w) cells += compare_window(lm, plan, bz, random_window(rng, d));
  }
  CHECK(zones_seen >= static_cast<std::size_t>(cases));
  CHECK(tie_broken > 0);
  CHECK(cells > 0);
}

TEST_CASE("window plan: one-cell windows, a zone filling the grid, a one-cell grid", "[refine][window]") {
  std::mt19937 rng(7);
  for (const GridDims d : {GridDims{1, 1, 1}, GridDims{5, 4, 3}, GridDims{9, 1, 6}}) {
    const LatticeMesh lm = start_refinement(test_grid(d, false, rng));
    const std::vector<CellBox> zones{{{0, 0, 0}, {d[0] - 1, d[1] - 1, d[2] - 1}}};
    const RefinementPlan plan = plan_refinement(lm, zones);
    const BoxZones bz = order_box_zones(d, zones, corners_of(lm));
    for (int k = 0; k < d[2]; ++k)
      for (int j = 0; j < d[1]; ++j)
        for (int i = 0; i < d[0]; ++i) {
          const std::vector<EdgeMask> m = window_masks(bz, CellBox{{i, j, k}, {i, j, k}});
          REQUIRE(m.size() == 1);
          CHECK(m[0] == kAllEdges);  // every cell is in the zone
        }
    CHECK(bz.output_hexes[0] == static_cast<std::size_t>(8 * d[0] * d[1] * d[2]));
  }
  // No zone: every mask 0.
  const BoxZones none = order_box_zones({3, 3, 3}, {}, [](const Cell&) { return HexPoints{}; });
  for (EdgeMask m : window_masks(none, CellBox{{0, 0, 0}, {2, 2, 2}})) CHECK(m == 0);
  // 8^3 with the centred 4^3 box (2-5): a face-adjacent cell outside has the 4 edges of
  // its face on the box split (the box's surface), the cells two layers out are in the
  // U-turns or untouched, and the cells at the grid's corners (three cells from the box
  // along every axis) are beyond the near box: 0.
  const LatticeMesh lm = start_refinement(box_grid({8, 8, 8}, {8, 8, 8}));
  const std::vector<CellBox> zones{{{2, 2, 2}, {5, 5, 5}}};
  const BoxZones bz = order_box_zones({8, 8, 8}, zones, corners_of(lm));
  const auto face = window_masks(bz, CellBox{{1, 3, 3}, {1, 3, 3}});
  const int f = hex::face_of(0, 1);  // its +x face lies on the box
  for (int q = 0; q < 4; ++q) CHECK((face[0] >> hex::kFaceEdges[f][q]) & 1u);
  CHECK(window_masks(bz, CellBox{{0, 0, 0}, {0, 0, 0}})[0] == 0);
  CHECK(window_masks(bz, CellBox{{7, 7, 7}, {7, 7, 7}})[0] == 0);
}

TEST_CASE("window plan: bad input is refused naming the zone or the window", "[refine][window]") {
  const CellCorners none = [](const Cell&) { return HexPoints{}; };
  auto message = [](auto&& fn) {
    try {
      fn();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  CHECK_THAT(message([&] { (void)order_box_zones({4, 4, 4}, std::vector<CellBox>{{{2, 2, 2}, {4, 3, 3}}}, none); }),
             Catch::Contains("zone 2-4,2-3,2-3 is outside the grid"));
  CHECK_THAT(message([&] { (void)order_box_zones({4, 0, 4}, {}, none); }), Catch::Contains("no cell along y"));
  CHECK_THAT(message([&] {
               (void)order_box_zones({20, 4, 4}, std::vector<CellBox>{{{0, 0, 0}, {1, 1, 1}}, {{5, 0, 0}, {6, 1, 1}}}, none);
             }),
             Catch::Contains("zones 0-1,0-1,0-1 and 5-6,0-1,0-1 are within four cells"));
  ClosureReport rep;
  const std::vector<RegionSpec> field{parse_region("field:ijk[2]")};
  CHECK_THAT(message([&] { (void)grid_closure({4, 4, 4}, field, none, true, false, rep); }),
             Catch::Contains("region 'field:ijk[2]': field: needs the grid's hex attributes"));
  const std::vector<RegionSpec> outside{parse_region("box:0-4,0-0,0-0")};
  CHECK_THAT(message([&] { (void)grid_closure({4, 4, 4}, outside, none, true, false, rep); }),
             Catch::Contains("is outside the grid's cells 0-3"));
  // A concave zone (an L prism through the grid along z) is refused with --no-concave's hint.
  const std::vector<RegionSpec> ell{parse_region("box:0-1,0-3,0-3"), parse_region("box:2-3,0-1,0-3")};
  CHECK_THAT(message([&] { (void)grid_closure({6, 6, 4}, ell, none, true, true, rep); }),
             Catch::Contains("keeps a concave zone"));
  ClosureReport grown;
  CHECK(grid_closure({6, 6, 4}, ell, none, true, false, grown) == std::vector<CellBox>{{{0, 0, 0}, {3, 3, 3}}});
  const BoxZones bz = order_box_zones({4, 4, 4}, {}, none);
  CHECK_THAT(message([&] { (void)window_masks(bz, CellBox{{0, 0, 0}, {4, 0, 0}}); }),
             Catch::Contains("window 0-4,0-0,0-0 is not a box of the grid's cells"));
  CHECK_THAT(message([&] { (void)window_masks(bz, CellBox{}); }), Catch::Contains("is not a box"));
}

TEST_CASE("plan_last_level: its mesh and plan, instantiated, are refine_grid's result at levels 1-3", "[refine][window]") {
  // The truth is refine_grid itself: the last level's plan instantiated on the mesh before
  // it (instantiate_plan) must give the same points bit for bit and the same hexes in the
  // same order, and the same level attribute; the zones and orders as refine_grid reports.
  std::mt19937 rng(2506);
#ifdef HEXDUAL_TEST_SANITIZED
  const int trials = 6;
#else
  const int trials = 24;
#endif
  int compared = 0;
  for (int t = 0; t < trials; ++t) {
    auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
    const int levels = 1 + t % 3;
    const int cap = levels == 1 ? 9 : levels == 2 ? 7 : 5;
    const GridDims d{pick(2, cap), pick(2, cap), pick(2, cap)};
    RefineOptions o;
    for (const std::string& s : random_region(rng, d)) o.regions.push_back(parse_region(s));
    o.levels = levels;
    o.concave = false;
    o.threads = 1;
    const bool perturbed = t % 2 == 1;
    const unsigned seed = static_cast<unsigned>(rng());
    auto grid = [&] { return perturbed ? perturbed_grid(d, seed) : box_grid(d, {double(d[0]), double(d[1]), double(d[2])}); };
    INFO(d[0] << "x" << d[1] << "x" << d[2] << " levels " << levels << (perturbed ? " perturbed" : ""));
    std::optional<RefineResult> one;
    try {
      one = refine_grid(grid(), o);
    } catch (const Error&) {
      CHECK_THROWS(plan_last_level(grid(), o));  // refused alike
      continue;
    }
    const LastLevelPlan last = plan_last_level(grid(), o);
    REQUIRE(last.iterations.size() == one->iterations.size());
    CHECK(last.mesh.resolution == levels - 1);
    const RefinementPlan& want = one->iterations.back().plan;
    REQUIRE(last.plan.zones.size() == want.zones.size());
    for (std::size_t z = 0; z < want.zones.size(); ++z) {
      CHECK(last.plan.zones[z].urz == want.zones[z].urz);
      CHECK(last.plan.zones[z].order == want.zones[z].order);
    }
    const LatticeMesh got = instantiate_plan(last.mesh, last.plan, levels);
    REQUIRE(got.mesh.n_hexes() == one->mesh.n_hexes());
    REQUIRE(got.mesh.n_vertices() == one->mesh.n_vertices());
    CHECK(std::equal(got.mesh.cells().begin(), got.mesh.cells().end(), one->mesh.cells().begin()));
    bool same_points = true;
    for (std::size_t v = 0; v < got.mesh.n_vertices(); ++v) {
      const Vec3 a = got.mesh.points()[v], b = one->mesh.points()[v];
      same_points = same_points && a.x == b.x && a.y == b.y && a.z == b.z;
    }
    CHECK(same_points);
    const std::span<const std::int32_t> lv = got.mesh.hex_attributes().get(keys::level), lw = one->mesh.hex_attributes().get(keys::level);
    CHECK(std::equal(lv.begin(), lv.end(), lw.begin()));
    ++compared;
  }
  CHECK(compared >= trials / 2);
}
