// refine_grid's fast paths against the direct computation: the stored scaled_jacobian
// (through ScaledJacobianMemo, an unchanged hex's carried from its parent) is bitwise
// scaled_jacobian of each result hex, and the result on two threads (the quality passes
// beside the topology work) is the one on one thread, array for array and report for
// report; on box grids, sheared DEM-like grids (every cell its own shape) and random
// grids with random regions and levels.
#include "refine_fixtures.hpp"

#include <cstring>

using namespace rfx;

namespace {

std::uint64_t bits_of(double x) {
  std::uint64_t b = 0;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

/// A grid whose columns are sheared and whose layers follow a rough ground (as a DEM's
/// terrain grid): no two cells have the same shape.
HexMesh sheared_grid(const GridDims& d, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::vector<double> ground(static_cast<std::size_t>((d[0] + 1) * (d[1] + 1)));
  for (double& g : ground) g = 4 * u(rng);
  std::vector<Vec3> pts;
  for (int k = 0; k <= d[2]; ++k)
    for (int j = 0; j <= d[1]; ++j)
      for (int i = 0; i <= d[0]; ++i) {
        const double top = 10 + ground[static_cast<std::size_t>(i + (d[0] + 1) * j)];
        pts.push_back({1.1 * i + 0.3 * j, 0.9 * j, top * k / d[2]});
      }
  return structured_grid(d, std::move(pts));
}

void check_fast_paths(const HexMesh& grid, const std::vector<RegionSpec>& regions, int levels) {
  RefineOptions o;
  o.regions = regions;
  o.levels = levels;
  o.threads = 1;
  const RefineResult one = refine_grid(grid, o);
  o.threads = 2;
  const RefineResult two = refine_grid(grid, o);
  const HexMesh& m = one.mesh;
  // The stored values are the direct ones, bit for bit.
  const auto sj = m.hex_attributes().get<double>("scaled_jacobian");
  REQUIRE(sj.size() == m.n_hexes());
  for (std::uint32_t h = 0; h < m.n_hexes(); ++h) {
    INFO("hex " << h);
    REQUIRE(bits_of(sj[h]) == bits_of(scaled_jacobian(m.hex_points(HexId(h)))));
  }
  // Two threads: the same mesh, attributes and reports.
  REQUIRE(two.mesh.n_hexes() == m.n_hexes());
  REQUIRE(two.mesh.n_vertices() == m.n_vertices());
  CHECK(std::equal(m.cells().begin(), m.cells().end(), two.mesh.cells().begin()));
  CHECK(std::equal(m.points().begin(), m.points().end(), two.mesh.points().begin()));
  for (const Attribute& a : m.hex_attributes().all()) {
    const Attribute* b = two.mesh.hex_attributes().find(a.name);
    REQUIRE(b != nullptr);
    CHECK(a.values == b->values);
  }
  REQUIRE(one.iterations.size() == two.iterations.size());
  for (std::size_t i = 0; i < one.iterations.size(); ++i) {
    const IterationReport &x = one.iterations[i], &y = two.iterations[i];
    INFO("iteration " << i);
    CHECK(x.quality.elements == y.quality.elements);
    CHECK(bits_of(x.quality.ave) == bits_of(y.quality.ave));
    CHECK(bits_of(x.quality.std) == bits_of(y.quality.std));
    CHECK(bits_of(x.quality.min) == bits_of(y.quality.min));
    CHECK(bits_of(x.quality.max) == bits_of(y.quality.max));
    CHECK(x.check.chords == y.check.chords);
    CHECK(x.check.inverted == y.check.inverted);
    CHECK(x.check.boundary_faces == y.check.boundary_faces);
    CHECK(x.check.boundary_euler == y.check.boundary_euler);
  }
  // The input's table (iteration 0) is that of its direct values.
  const QualityTable t0 = quality_table(scaled_jacobians(grid));
  CHECK(bits_of(one.iterations[0].quality.ave) == bits_of(t0.ave));
  CHECK(bits_of(one.iterations[0].quality.min) == bits_of(t0.min));
}

}  // namespace

TEST_CASE("fast paths: box grids (integer and non-dyadic spacing)", "[refine][fast]") {
  check_fast_paths(box_grid({12, 12, 12}, {12, 12, 12}), specs({"box:3-8,3-8,3-8"}), 1);
  check_fast_paths(box_grid_spacing({12, 10, 9}, {0.1, 0.3, 0.7}, {1e3, -2.5e2, 0.3}), specs({"box:2-6,3-7,1-5"}), 2);
}

TEST_CASE("fast paths: sheared DEM-like grids", "[refine][fast]") {
  std::mt19937 rng(20261215);
  check_fast_paths(sheared_grid({14, 12, 8}, rng), specs({"top:2"}), 1);
  check_fast_paths(sheared_grid({10, 11, 9}, rng), specs({"box:2-6,3-7,1-5"}), 2);
}

TEST_CASE("fast paths: random grids and regions", "[refine][fast]") {
  std::mt19937 rng(77);
  for (int t = 0; t < 12; ++t) {
    const RandomBox b = random_box(rng, 12);
    const int levels = t % 4 == 0 ? 2 : 1;
    INFO("grid " << b.dims[0] << "x" << b.dims[1] << "x" << b.dims[2] << ", " << b.spec << ", levels " << levels);
    const HexMesh grid = t % 2 ? sheared_grid(b.dims, rng)
                               : box_grid(b.dims, {double(b.dims[0]), double(b.dims[1]), double(b.dims[2])});
    try {
      check_fast_paths(grid, specs({b.spec.c_str()}), levels);
    } catch (const RefineError&) {
      // a region closure cannot fit in a small grid: nothing to compare
    }
  }
}

namespace {

/// The six trial orders of each box zone (marked by lattice position when the cells two
/// around the zone are all lattice cells, else on the plan's edge array) against the
/// marking that is kept: planning the same zones with each order fixed must count the
/// same hexes, and for the orders that tie on the fewest, the same placed quality.
void check_trials(const LatticeMesh& lm, const std::vector<CellBox>& zones) {
  const RefinementPlan chosen = plan_refinement(lm, zones);
  REQUIRE(chosen.zones.size() == zones.size());
  for (std::size_t zi = 0; zi < zones.size(); ++zi) {
    const Zone& z = chosen.zones[zi];
    REQUIRE(z.tried.size() == 6);
    std::size_t best = std::numeric_limits<std::size_t>::max();
    for (const Zone::Tried& t : z.tried) best = std::min(best, t.hexes);
    for (const Zone::Tried& t : z.tried) {
      INFO("zone " << zones[zi].str() << ", order " << t.order[0] << t.order[1] << t.order[2]);
      PlanOptions po;
      po.order = t.order;
      const RefinementPlan fixed = plan_refinement(lm, zones, po);
      const Zone& f = fixed.zones[zi];
      CHECK(f.output_hexes == t.hexes);
      // (the same up to rounding: a shape's value is computed at the first hex of that
      // shape met, which the other orders' shells can change)
      if (t.hexes == best) CHECK(f.min_template_quality == Approx(t.min_quality).margin(1e-12));
    }
  }
}

}  // namespace

TEST_CASE("plan: a zone whose transition leaves the finest cells is refused, named", "[refine][plan]") {
  // 8^3, box 2-5 refined once: at level 2 the children 4-11 are the finest cells; a zone
  // of all of them has its second and third families' regions one cell beyond, in the
  // level-1 transition templates.
  Level l = one_level(box_grid({8, 8, 8}, {8, 8, 8}), specs({"box:2-5,2-5,2-5"}));
  REQUIRE(l.problems.empty());
  const std::vector<CellBox> zones{CellBox{{4, 4, 4}, {11, 11, 11}}};
  try {
    (void)plan_refinement(l.output, zones);
    FAIL("planned");
  } catch (const Error& e) {
    const std::string what = e.what();
    CHECK(what.find("zone 4-11,4-11,4-11") != std::string::npos);
    CHECK(what.find("not a cell of the finest lattice") != std::string::npos);
  }
}

TEST_CASE("fast paths: trial orders count what the kept marking counts", "[refine][fast][plan]") {
  std::mt19937 rng(20261221);
  int lattice = 0, coarse = 0;
  for (int t = 0; t < 40 / kScale; ++t) {
    const RandomBox b = random_box(rng, 12);
    INFO("grid " << b.dims[0] << "x" << b.dims[1] << "x" << b.dims[2] << ", " << b.spec);
    const HexMesh grid = t % 2 ? sheared_grid(b.dims, rng)
                               : box_grid(b.dims, {double(b.dims[0]), double(b.dims[1]), double(b.dims[2])});
    Level l;
    try {
      l = one_level(grid, specs({b.spec.c_str()}));
    } catch (const RefineError&) {
      continue;  // a closure that cannot fit in a small grid
    }
    if (l.zones.empty()) continue;
    check_trials(l.input, l.zones);
    ++lattice;
    if (!l.problems.empty()) continue;
    // Level 2: the level-1 URZ's children less one cell on each side as zones (their
    // transition stays in the children, the cells two around them reach the transition
    // templates, which are no lattice cells: the general trials).
    std::vector<CellBox> inner;
    for (const CellBox& z : l.zones) {
      CellBox c;
      for (int a = 0; a < 3; ++a) {
        c.lo[a] = 2 * z.lo[a] + 1;
        c.hi[a] = 2 * z.hi[a];
      }
      if (!c.empty()) inner.push_back(c);
    }
    if (inner.size() != l.zones.size()) continue;
    check_trials(l.output, inner);
    ++coarse;
  }
  CHECK(lattice >= 10 / kScale);
  CHECK(coarse >= 5 / kScale);
}
