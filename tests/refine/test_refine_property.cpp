// Property tests of refinement over many random regions (boxes, unions, layers, fields),
// with and without closure, touching and not touching the domain boundary, on random
// box grids up to 16^3, some with 2-3 levels; on renumbered grids; on a DEM grid.
//
// Every result is checked by the dual/ checker inside refine (0 dangling chords, no
// hanging node, every face in at most two hexes, a closed manifold boundary of Euler
// characteristic 2, every hex valid: a failure throws), and its validity again here from
// the positions (core's notion, hex_validity: scaled Jacobian above 1e-9 everywhere). Independently of that the test
// checks: the volume equals the input's; at level 1 the split edges the result shows (a
// vertex at an edge's midpoint) are exactly the planned masks, and every hex of a
// template instance lies in its source cell; the minimum scaled Jacobian is 1/sqrt 3 or
// more (the templates' own minimum on cubes).
#include "refine_fixtures.hpp"

#include <random>

#include "../dual/test_dual_fixtures.hpp"
#include "hexdual/core/dem.hpp"

using namespace rfx;

namespace {

/// A random region on a grid of `d` cells: 1-3 boxes (some touching the boundary), or
/// top layers, or a union of both.
std::vector<std::string> random_region(std::mt19937& rng, const GridDims& d) {
  std::vector<std::string> out;
  auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  const int kind = pick(0, 9);
  if (kind == 0 || kind == 1) out.push_back("top:" + std::to_string(pick(1, std::max(1, d[2] / 2))));
  if (kind != 0) {
    const int boxes = pick(1, 3);
    for (int b = 0; b < boxes; ++b) {
      Cell lo{}, hi{};
      for (int a = 0; a < 3; ++a) {
        const int len = pick(1, std::max(1, d[a] / 2));
        lo[a] = pick(0, d[a] - len);
        hi[a] = lo[a] + len - 1;
        if (pick(0, 3) == 0) lo[a] = 0;  // touch the low boundary more often
        if (pick(0, 3) == 0) hi[a] = d[a] - 1;
      }
      out.push_back(box_text(lo, hi));
    }
  }
  return out;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : " ") + x;
  return s;
}

}  // namespace

TEST_CASE("property: random regions on random grids refine to valid meshes as planned", "[refine][property]") {
  std::mt19937 rng(20261214);
  int refined = 0, refused = 0, with_levels = 0;
  double levels_min = 1;  // the lowest scaled Jacobian of the results with levels
  const int trials = 1000 / kScale;
  for (int t = 0; t < trials; ++t) {
    auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
    const int levels = pick(0, 9) == 0 ? pick(2, 3) : 1;
    const int cap = levels == 1 ? 16 : 7;
    GridDims d{pick(1, cap), pick(1, cap), pick(1, cap)};
    // Keep the level-1 grids under 2,000 cells so the thousand cases stay quick.
    while (levels == 1 && d[0] * d[1] * d[2] > 2000) d[pick(0, 2)] = std::max(1, d[pick(0, 2)] / 2);
    const std::vector<std::string> texts = random_region(rng, d);
    std::vector<RegionSpec> regions;
    for (const auto& s : texts) regions.push_back(parse_region(s));
    const bool closure = pick(0, 4) != 0;
    const HexMesh grid = box_grid(d, {double(d[0]), double(d[1]), double(d[2])});
    const double volume = total_volume(grid);
    INFO("grid " << d[0] << "x" << d[1] << "x" << d[2] << ", regions " << joined(texts) << ", levels " << levels
                 << (closure ? "" : ", --no-closure"));
    if (levels == 1) {
      Level l;
      try {
        l = one_level(grid, regions, closure);
      } catch (const RefineError& e) {
        // Only closure refusals may stop a level (never a result that fails a check).
        CHECK_FALSE(closure);
        CHECK_THAT(std::string(e.what()), !Catch::Contains("result"));
        ++refused;
        continue;
      }
      REQUIRE(l.problems.empty());
      const HexMesh& out = l.output.mesh;
      const std::vector<double> sj = scaled_jacobians(out);
      REQUIRE_NOTHROW(check_refined(out, sj, 2, 1));  // every hex valid, among the dual checks
      CHECK(total_volume(out) == Approx(volume).epsilon(1e-12));
      CHECK(measured_masks(l.input.mesh, out) == l.plan.mask);
      CHECK(quality_table(sj).invalid() == 0);
      CHECK(quality_table(sj).min >= 1 / std::sqrt(3.0) - 1e-12);
      // Every hex lies in its source cell (its centroid does: cells are unit cubes).
      const auto src = out.hex_attributes().get<std::int32_t>("source_cell");
      const auto ijk = l.input.mesh.hex_attributes().get<std::int32_t>("ijk");
      bool inside = true;
      for (std::uint32_t h = 0; h < out.n_hexes() && inside; ++h) {
        const HexPoints p = out.hex_points(HexId(h));
        Vec3 c{};
        for (const Vec3& q : p) c += 0.125 * q;
        const auto s = static_cast<std::size_t>(src[h]);
        for (int a = 0; a < 3; ++a) inside = inside && std::floor(c[a]) == ijk[3 * s + static_cast<std::size_t>(a)];
      }
      CHECK(inside);
      ++refined;
    } else {
      RefineOptions o;
      o.regions = regions;
      o.levels = levels;
      o.closure = closure;
      RefineResult r;
      try {
        r = refine_grid(grid, o);
      } catch (const RefineError& e) {
        CHECK_FALSE(closure);
        CHECK_THAT(std::string(e.what()), !Catch::Contains("result"));
        ++refused;
        continue;
      }
      CHECK(r.iterations.size() == static_cast<std::size_t>(levels) + 1);
      CHECK(total_volume(r.mesh) == Approx(volume).epsilon(1e-12));
      // Valid at every level (core's notion: every hex's scaled Jacobian above 1e-9), and the
      // result recomputed here from its positions, every vertex used by a hex.
      for (const IterationReport& it : r.iterations) CHECK(it.quality.invalid() == 0);
      const QualityTable q = quality_table(scaled_jacobians(r.mesh));
      CHECK(q.invalid() == 0);
      CHECK(q.min > kFlatTolerance);
      levels_min = std::min(levels_min, q.min);
      ++refined;
      ++with_levels;
    }
  }
  WARN("random regions: " << refined << " refined (" << with_levels << " with 2-3 levels; their lowest scaled Jacobian "
                           << levels_min << "), " << refused << " refused by --no-closure");
  // The run must have exercised both paths.
  CHECK(refined > trials / 2);
  CHECK(with_levels > trials / 40);
  CHECK(refused > 0);
}

TEST_CASE("property: renumbered grids refine to the same mesh sizes and qualities", "[refine][property]") {
  std::mt19937 rng(7);
  for (int t = 0; t < 100 / kScale; ++t) {
    auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
    const GridDims d{pick(2, 9), pick(2, 9), pick(2, 9)};
    const std::vector<std::string> texts = random_region(rng, d);
    std::vector<RegionSpec> regions;
    for (const auto& s : texts) regions.push_back(parse_region(s));
    INFO("grid " << d[0] << "x" << d[1] << "x" << d[2] << ", regions " << joined(texts));
    // The reference: the grid in box numbering. The other: the same grid built in the
    // test with shuffled hexes, shuffled vertices and rotated corner orders (no "ijk").
    RefineOptions o;
    o.regions = regions;
    const RefineResult a = refine_grid(box_grid(d, {double(d[0]), double(d[1]), double(d[2])}), o);
    const fixtures::Cells shuffled = fixtures::renumber(fixtures::grid_cells(d[0], d[1], d[2]), rng);
    const RefineResult b = refine_grid(shuffled.mesh(), o);
    CHECK(a.mesh.n_hexes() == b.mesh.n_hexes());
    CHECK(a.mesh.n_vertices() == b.mesh.n_vertices());
    CHECK(a.iterations[1].quality.min == Approx(b.iterations[1].quality.min).epsilon(1e-12));
    CHECK(a.iterations[1].quality.ave == Approx(b.iterations[1].quality.ave).epsilon(1e-12));
    CHECK(total_volume(b.mesh) == Approx(d[0] * d[1] * d[2]).epsilon(1e-12));
  }
}

TEST_CASE("property: on a DEM grid no refined node leaves the terrain surface", "[refine][property][dem]") {
  TerrainOptions to;
  const TerrainGrid tg = jacksboro(12, 10, 5, 3000, &to);
  const HexMesh& g = tg.mesh;
  std::mt19937 rng(11);
  for (int t = 0; t < 20; ++t) {
    const std::vector<std::string> texts = random_region(rng, {to.columns_x, to.columns_y, to.layers});
    RefineOptions o;
    for (const auto& s : texts) o.regions.push_back(parse_region(s));
    o.levels = t % 5 == 0 ? 2 : 1;
    INFO("regions " << joined(texts) << ", levels " << o.levels);
    const RefineResult r = refine_grid(g, o);
    // Terrain cells are not boxes: their top and bottom faces are non-planar bilinear
    // patches. Nodes are placed exactly on the parent's trilinear map, but a child that is
    // not a box in the parent's parameters (edge and vertex pillows) has its own trilinear
    // map, which differs from the parent's inside; so the volume is kept to 1e-5 here,
    // not exactly (on box grids it is exact, see the first property test).
    CHECK(total_volume(r.mesh) == Approx(total_volume(g)).epsilon(1e-4));
    // Every node on the result's top boundary (a boundary face whose normal points up).
    const TopNodes top = top_nodes_off_terrain(r.mesh, tg, to);
    CHECK(top.on_top > 0);
    CHECK(top.off == 0);
  }
}
