// Smoothing pillowed meshes (core/smooth.hpp on the results of dual/'s pillow): over many
// random pillowed grids the minimum scaled Jacobian never goes down, no valid hex becomes
// invalid, frozen nodes never move and boundary nodes stay on the box's planes; the
// L-shaped set, whose pillowing backs off to 0.51, comes out better; and the terrain block
// of docs/limits.md's known limits, which pillowing's placement alone leaves with 4
// inverted hexes, comes out untangled. (pillow() mends such hexes itself, sheet_ops.hpp
// "Validity"; these tests smooth the placement alone, repair off.)
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <set>

#include "hexdual/core/dem.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/core/smooth.hpp"
#include "hexdual/dual/conformity.hpp"
#include "hexdual/dual/sheet_ops.hpp"
#include "test_dual_fixtures.hpp"

using namespace hexdual;

namespace {

std::uint32_t cell_id(int nx, int ny, int i, int j, int k) { return static_cast<std::uint32_t>(i + nx * (j + ny * k)); }

}  // namespace

TEST_CASE("property: smoothing random pillowed grids never lowers the minimum", "[dual][smooth][property]") {
  // 80 pillowed meshes: a grid of 2..4 cells per axis and cell sizes 1 x 0.6 x 1.4, its
  // interior nodes displaced at random (up to `amp` of a cell; none on the box planes, so
  // the boundary is still the box), a random face-connected set of up to 8 cells
  // pillowed at a random shrink, placement alone (sets that pillow refuses are skipped),
  // or with its domain-boundary faces too. Then smoothed with a random tenth of the nodes
  // frozen and random options. Checked: the minimum scaled Jacobian is not below the
  // pillowed mesh's; no hex valid after pillowing is invalid after smoothing; the topology
  // is unchanged; frozen nodes did not move; every node that lay on a box plane (x = 0,
  // x = X, ...: pillowing keeps copies on the flat domain boundary) is still on it.
  std::mt19937 rng(20261215);
  int meshes = 0, raised = 0, untangled = 0, with_inverted = 0;
  std::size_t boundary_moved = 0;
  for (int trial = 0; trial < 400 && meshes < 80; ++trial) {
    std::uniform_int_distribution<int> dim(2, 4);
    const int n[3] = {dim(rng), dim(rng), dim(rng)};
    const Vec3 cell{1.0, 0.6, 1.4};
    fixtures::Cells g = fixtures::grid_cells(n[0], n[1], n[2]);
    const double amp = std::uniform_real_distribution<double>(0.0, 0.4)(rng);
    std::uniform_real_distribution<double> u(-amp, amp);
    for (int k = 0; k <= n[2]; ++k)
      for (int j = 0; j <= n[1]; ++j)
        for (int i = 0; i <= n[0]; ++i) {
          Vec3& p = g.points[static_cast<std::size_t>(i + (n[0] + 1) * (j + (n[1] + 1) * k))];
          const bool interior = i > 0 && j > 0 && k > 0 && i < n[0] && j < n[1] && k < n[2];
          p = Vec3{p.x * cell.x, p.y * cell.y, p.z * cell.z};
          if (interior) p = p + Vec3{u(rng) * cell.x, u(rng) * cell.y, u(rng) * cell.z};
        }
    const HexMesh grid = g.mesh();
    const Vec3 size{n[0] * cell.x, n[1] * cell.y, n[2] * cell.z};
    // A random face-connected set.
    std::set<std::array<int, 3>> set;
    set.insert({std::uniform_int_distribution<int>(0, n[0] - 1)(rng), std::uniform_int_distribution<int>(0, n[1] - 1)(rng),
                std::uniform_int_distribution<int>(0, n[2] - 1)(rng)});
    const int target = std::uniform_int_distribution<int>(1, std::min(8, n[0] * n[1] * n[2] - 1))(rng);
    static constexpr int dirs[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
    for (int guard = 0; static_cast<int>(set.size()) < target && guard < 200; ++guard) {
      auto it = set.begin();
      std::advance(it, std::uniform_int_distribution<int>(0, static_cast<int>(set.size()) - 1)(rng));
      const auto& d = dirs[std::uniform_int_distribution<int>(0, 5)(rng)];
      const std::array<int, 3> c{(*it)[0] + d[0], (*it)[1] + d[1], (*it)[2] + d[2]};
      if (c[0] >= 0 && c[1] >= 0 && c[2] >= 0 && c[0] < n[0] && c[1] < n[1] && c[2] < n[2]) set.insert(c);
    }
    std::vector<HexId> hexes;
    for (const auto& c : set) hexes.push_back(HexId(cell_id(n[0], n[1], c[0], c[1], c[2])));
    PillowOptions po;
    po.shrink = std::uniform_real_distribution<double>(0.2, 0.45)(rng);
    po.pillow_domain_boundary = rng() % 4 == 0;
    po.repair = false;  // the placement alone, inverted hexes and all: what smoothing must untangle
    po.allow_invalid = true;
    HexMesh m;
    try {
      m = pillow(grid, hexes, po).mesh;
    } catch (const SheetOpError&) {
      continue;  // a non-manifold set
    }
    ++meshes;
    SmoothOptions o;
    o.frozen.assign(m.n_vertices(), 0);
    for (char& f : o.frozen) f = std::uniform_int_distribution<int>(0, 9)(rng) == 0 ? 1 : 0;
    o.iterations = std::uniform_int_distribution<int>(1, 4)(rng);
    o.laplacian = rng() % 4 != 0;
    o.search_evaluations = std::uniform_int_distribution<int>(8, 64)(rng);
    const std::vector<Vec3> before(m.points().begin(), m.points().end());
    const std::vector<HexCell> cells(m.cells().begin(), m.cells().end());
    const QualityTable q0 = quality_table(m);

    const std::vector<double> sj0 = scaled_jacobians(m);
    const SmoothReport r = smooth(m, o);
    INFO("trial " << trial << ": grid " << n[0] << "x" << n[1] << "x" << n[2] << ", set of " << set.size() << ", shrink "
                  << po.shrink << ", amp " << amp);
    const QualityTable q1 = quality_table(m);
    CHECK(q1.min >= q0.min);
    // No valid hex becomes invalid (hex_validity of each hex's scaled Jacobian, before and
    // after), so the invalid count does not rise.
    const std::vector<double> sj1 = scaled_jacobians(m);
    std::size_t turned = 0, invalid0 = 0, invalid1 = 0;
    for (std::size_t h = 0; h < sj0.size(); ++h) {
      turned += is_valid_hex(sj0[h]) && !is_valid_hex(sj1[h]) ? 1 : 0;
      invalid0 += is_valid_hex(sj0[h]) ? 0 : 1;
      invalid1 += is_valid_hex(sj1[h]) ? 0 : 1;
    }
    CHECK(turned == 0);
    CHECK(invalid1 <= invalid0);
    CHECK(r.after.invalid() == invalid1);
    CHECK(std::equal(cells.begin(), cells.end(), m.cells().begin()));
    raised += q1.min > q0.min ? 1 : 0;
    with_inverted += q0.inverted > 0 ? 1 : 0;
    untangled += q0.inverted > 0 && q1.inverted == 0 ? 1 : 0;
    // Pillowing puts the copies on a box plane up to rounding (1e-17 off x = 0 was seen),
    // and a node slides in the plane of its input faces: on the plane to 1e-12 of the box.
    const double tol = 1e-12 * std::max({size.x, size.y, size.z});
    for (std::uint32_t v = 0; v < m.n_vertices(); ++v) {
      const Vec3 p = m.point(VertexId(v));
      if (o.frozen[v]) CHECK(p == before[v]);
      bool on_box = false;
      for (int a = 0; a < 3; ++a)
        for (const double plane : {0.0, size[a]})
          if (std::fabs(before[v][a] - plane) <= tol) {
            CHECK(std::fabs(p[a] - plane) <= tol);
            on_box = true;
          }
      boundary_moved += on_box && !(p == before[v]) ? 1 : 0;
    }
    CHECK(r.after.min == q1.min);
  }
  CHECK(meshes == 80);
  // Not vacuous: minima rose, inverted pillowings (saddle points, strong displacements)
  // came out untangled, boundary nodes moved.
  // (Measured: 80 raised, 10 of 10 inverted untangled, 2,151 boundary nodes moved.)
  CHECK(raised > 60);
  CHECK(with_inverted > 5);
  CHECK(untangled > 5);
  CHECK(boundary_moved > 1000);
}

TEST_CASE("smoothing the pillowed L-shaped set raises it above the back-off's 0.51", "[dual][smooth]") {
  // The set of test_sheet_ops' back-off case: cells (1,1,1), (2,1,1), (1,2,1) of a 4x4x3
  // unit grid. Pillowing backs the bend hex off to scaled Jacobian 0.5094; smoothing may
  // only raise the minimum, and here raises it (measured 0.645).
  const HexMesh grid = fixtures::grid(4, 4, 3);
  const std::vector<HexId> set{HexId(cell_id(4, 4, 1, 1, 1)), HexId(cell_id(4, 4, 2, 1, 1)),
                               HexId(cell_id(4, 4, 1, 2, 1))};
  HexMesh m = pillow(grid, set).mesh;
  const double before = quality_table(m).min;
  CHECK(before == Approx(0.5094).epsilon(1e-3));
  const SmoothReport r = smooth(m);
  CHECK(r.after.min > 0.6);
  const ConformityReport c = check_conformity(m);
  CHECK(c.conforming);
  CHECK(c.inverted == 0);
}

TEST_CASE("smoothing untangles the terrain block of the known limits", "[dual][smooth][dem]") {
  // The 40x34x10 terrain grid of the bundled DEM (as the quick start builds it) with the
  // 2x2x2 block of cells i 30-31, j 25-26, k 6-7 pillowed, placement alone: 4 hexes
  // inverted, min -0.094 (6 inverted, min -0.18, before pillowing's back-off); pillow()'s
  // own repair leaves every hex valid. Two rounds of smoothing must
  // leave none inverted (measured: min 0.18 after 2 rounds, 0.67 after the default 10;
  // two keep this test short under the sanitizers).
  const EsriGrid dem = read_esri_ascii(std::string(HEXDUAL_EXAMPLES) + "/jacksboro_fault_dem.asc");
  TerrainOptions to;
  to.columns_x = 40;
  to.columns_y = 34;
  to.layers = 10;
  const TerrainGrid t = terrain_grid(dem, to);
  std::vector<HexId> set;
  for (int k = 6; k < 8; ++k)
    for (int j = 25; j < 27; ++j)
      for (int i = 30; i < 32; ++i) set.push_back(HexId(cell_id(40, 34, i, j, k)));
  // pillow() itself mends it (sheet_ops.hpp, "Validity"): every hex valid.
  const QualityTable mended = quality_table(pillow(t.mesh, set).mesh);
  CHECK(mended.invalid() == 0);
  PillowOptions raw;
  raw.repair = false;  // the placement alone
  raw.allow_invalid = true;
  HexMesh m = pillow(t.mesh, set, raw).mesh;
  const QualityTable q0 = quality_table(m);
  CHECK(q0.inverted == 4);
  CHECK(q0.min == Approx(-0.094).margin(0.001));
  SmoothOptions o;
  o.iterations = 2;
  const SmoothReport r = smooth(m, o);
  CHECK(r.after.inverted == 0);
  CHECK(r.after.min > 0.1);
  CHECK(r.after.ave >= q0.ave);
}
