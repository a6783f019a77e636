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
