// Smoothing: hand-checked moves (a displaced node back on its lattice point, the
// back-off rounds), the frozen mask from "level", bad options, and properties over many
// random perturbed grids (the minimum scaled Jacobian never goes down, frozen nodes never
// move, boundary nodes stay on their box planes and lines), over random tangled meshes
// (no valid hex becomes invalid, counted here from the scaled Jacobians), a terrain grid
// (moved top nodes stay on the input terrain surface), and the same result for any number
// of threads.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <utility>
#include <random>
#include <vector>

#include "hexdual/core/dem.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/core/smooth.hpp"

using namespace hexdual;

namespace {

const std::string jacksboro = std::string(HEXDUAL_EXAMPLES) + "/jacksboro_fault_dem.asc";

double min_sj(const HexMesh& m) { return quality_table(m).min; }

/// Which of the box's 6 planes (x = 0, x = X, y = 0, ...) a lattice point (i,j,k) of a
/// grid of dims lies on, as a bit mask (bit 2a for the low side of axis a, 2a+1 high).
int box_sides(const GridDims& d, int i, int j, int k) {
  const int ijk[3] = {i, j, k};
  int mask = 0;
  for (int a = 0; a < 3; ++a) {
    if (ijk[a] == 0) mask |= 1 << (2 * a);
    if (ijk[a] == d[a]) mask |= 1 << (2 * a + 1);
  }
  return mask;
}

int popcount(int m) {
  int n = 0;
  for (; m; m &= m - 1) ++n;
  return n;
}

/// Hexes that are not valid, counted from the scaled Jacobians (quality.hpp's notion).
std::size_t count_invalid(const std::vector<double>& sj) {
  return static_cast<std::size_t>(std::count_if(sj.begin(), sj.end(), [](double q) { return !is_valid_hex(q); }));
}

/// A box grid of unit cells mapped onto a ball: each point, taken from the box's centre,
/// scaled from its max-norm to its Euclidean norm (the boundary is a sphere: its nodes are
/// surface nodes, and the hexes under the box's corners are squashed).
HexMesh ball_grid(const GridDims& d) {
  HexMesh m = box_grid(d, {double(d[0]), double(d[1]), double(d[2])});
  for (Vec3& p : m.points_mutable()) {
    const Vec3 c{(p.x - d[0] / 2.0) / d[0], (p.y - d[1] / 2.0) / d[1], (p.z - d[2] / 2.0) / d[2]};
    const double inf = std::max({std::fabs(c.x), std::fabs(c.y), std::fabs(c.z)}), two = std::sqrt(dot(c, c));
    p = two > 0 ? (inf / two) * c : c;
  }
  return m;
}

}  // namespace

TEST_CASE("smooth: a displaced interior node goes back to its lattice point", "[core][smooth]") {
  // 4x4x4 unit grid, node (2,2,2) displaced by (0.3, -0.2, 0.25): its 8 hexes are
  // distorted (scaled Jacobian < 1), all others are unit cubes. The mean of its 6 edge
  // neighbours (2 +- 1, 2, 2), ... is (2, 2, 2) exactly, and there every hex is a unit
  // cube again: scaled Jacobian 1 (det 1 over lengths 1), so the Laplacian move is kept.
  const GridDims d{4, 4, 4};
  HexMesh m = box_grid(d, {4, 4, 4});
  const std::uint32_t v = grid_vertex(d, 2, 2, 2);
  m.points_mutable()[v] = Vec3{2.3, 1.8, 2.25};
  REQUIRE(min_sj(m) < 0.95);

  SECTION("everything else frozen: one Laplacian move, exactly") {
    SmoothOptions o;
    o.frozen.assign(m.n_vertices(), 1);
    o.frozen[v] = 0;
    o.iterations = 1;
    const SmoothReport r = smooth(m, o);
    CHECK(m.point(VertexId(v)) == Vec3{2, 2, 2});
    CHECK(r.after.min == 1.0);
    CHECK(r.after.max == 1.0);
    CHECK(r.moved == 1);
    CHECK(r.frozen == m.n_vertices() - 1);
  }
  SECTION("nothing frozen: back to the unit grid") {
    const SmoothReport r = smooth(m);
    CHECK(r.after.min >= r.before.min);
    CHECK(r.after.min > 0.999);
    CHECK(norm(m.point(VertexId(v)) - Vec3{2, 2, 2}) < 1e-2);
  }
}

TEST_CASE("smooth: a unit grid is left as it is", "[core][smooth]") {
  // Every Laplacian target is the node itself (interior: mean of 6 lattice neighbours;
  // face: of its 4 boundary neighbours; edge: of its 2 line neighbours) and no hex is
  // below 1: nothing moves, and the run stops after one round.
  HexMesh m = box_grid({3, 4, 5}, {3, 4, 5});
  const std::vector<Vec3> before(m.points().begin(), m.points().end());
  const SmoothReport r = smooth(m);
  CHECK(r.moved == 0);
  CHECK(r.iterations == 1);
  CHECK(std::equal(before.begin(), before.end(), m.points().begin()));
  // Boundary classes of a 3x4x5 box: corners 8 fixed; edge-interior nodes 4*(2+3+4) = 36
  // on lines; face-interior nodes 2*(2*3 + 2*4 + 3*4) = 52 in planes.
  CHECK(r.boundary.fixed == 8);
  CHECK(r.boundary.line == 36);
  CHECK(r.boundary.plane == 52);
  CHECK(r.boundary.surface == 0);
}

TEST_CASE("smooth: an inverted hex is untangled", "[core][smooth]") {
  // 3x3x3 unit grid; interior node (1,1,1) pulled to (0.2, 0.2, 0.2), inside the hex
  // (0,0,0) whose corner 6 it is. There the vectors to corners 5, 7, 2 are a = (0.8,
  // -0.2, 0.8), b = (-0.2, 0.8, 0.8), c = (0.8, 0.8, -0.2); b x c = (-0.8, 0.6, -0.8) and
  // a.(b x c) = -1.4 < 0: that hex is inverted. The quality pass alone must untangle it.
  const GridDims d{3, 3, 3};
  HexMesh m = box_grid(d, {3, 3, 3});
  m.points_mutable()[grid_vertex(d, 1, 1, 1)] = Vec3{0.2, 0.2, 0.2};
  const QualityTable before = quality_table(m);
  REQUIRE(before.inverted > 0);
  SmoothOptions o;
  o.laplacian = false;  // the quality pass alone
  const SmoothReport r = smooth(m, o);
  CHECK(r.before.inverted == before.inverted);
  CHECK(r.after.inverted == 0);
  CHECK(r.after.min > 0.5);
}

TEST_CASE("smooth: a hex with two flat corners at two free nodes is lifted", "[core][smooth]") {
  // 4x4x4 unit grid; H is the cell (1,1,1), corners (1,1,1) .. (2,2,2), all 8 of them
  // interior (free) nodes. Its corner 0, the node (1,1,1), goes to p0 = (1.25, 1.25, 1.5),
  // in the plane x + y + z = 4 of its three edge neighbours (2,1,1), (1,2,1), (1,1,2): the
  // vectors to them are a = (0.75, -0.25, -0.5), b = (-0.25, 0.75, -0.5), c = (-0.25,
  // -0.25, 0.5), b x c = (0.25, 0.25, 0.25), a.(b x c) = 0 exactly (dyadic numbers).
  // Its corner 6, the node (2,2,2), goes to the mirror image through H's centre,
  // p6 = (1.75, 1.75, 1.5), in the plane x + y + z = 5 of (1,2,2), (2,1,2), (2,2,1): flat
  // too. Every other hex is above 0 (0.6375 at least), so the mesh minimum is H's 0.
  //
  // The old rule (a move kept only if the minimum over the node's hexes rises) cannot
  // lift H: corner 0's term depends on the nodes of corners 0, 1, 3, 4 only, corner 6's on
  // 6, 5, 7, 2 only (and the centre's on all). No node is in both sets, so whatever one
  // node of H does, one of the two terms stays 0, H stays at or below 0, and the minimum
  // over that node's hexes (H among them) never rises: every move of every node of H is
  // refused. (Measured with the previous smoother: the two nodes alone moved nothing, min
  // 0; with every node free 7 nodes away from H moved and the min stayed 0.)
  //
  // The lexicographic rule counts a move of p0 that lifts corner 0 off 0 while H stays at
  // 0 (corner 6) as progress: the minimum does not go down and one term fewer of the node's
  // is at it. Then p6's move raises H itself. The Laplacian pass is off: it would move
  // both nodes straight back to their lattice points here (the mean of their neighbours,
  // where the minimum does not fall and the mean rises), which is not what is tested.
  const GridDims d{4, 4, 4};
  HexMesh m = box_grid(d, {4, 4, 4});
  const std::uint32_t v0 = grid_vertex(d, 1, 1, 1), v6 = grid_vertex(d, 2, 2, 2);
  const HexId h(grid_hex(d, 1, 1, 1));
  m.points_mutable()[v0] = Vec3{1.25, 1.25, 1.5};
  m.points_mutable()[v6] = Vec3{1.75, 1.75, 1.5};
  const ScaledJacobianTerms t = scaled_jacobian_terms(m.hex_points(h));
  REQUIRE_FALSE(t.degenerate);
  REQUIRE(t.term[1 + 0] == 0.0);
  REQUIRE(t.term[1 + 6] == 0.0);
  for (int c : {1, 2, 3, 4, 5, 7}) REQUIRE(t.term[static_cast<std::size_t>(1 + c)] > 0.8);
  REQUIRE(t.term[0] > 0.7);
  REQUIRE(min_sj(m) == 0.0);
  SmoothOptions o;
  o.laplacian = false;

  SECTION("only the two nodes free") {
    // With the other 62 nodes at their lattice points each of the two has its best
    // position at its own lattice point (every hex a unit cube there, 1); the compass
    // search gets near it (measured: min 0.8943, H 0.9653; the rule has no gradient for a
    // corner once it is off the minimum, so the first poll that lifts it is where it stays
    // until the hex itself can rise).
    o.frozen.assign(m.n_vertices(), 1);
    o.frozen[v0] = o.frozen[v6] = 0;
    const SmoothReport r = smooth(m, o);
    CHECK(r.moved == 2);
    CHECK(r.after.min > 0.85);
    CHECK(scaled_jacobian(m.hex_points(h)) > 0.9);
  }
  SECTION("every node free") {
    // The passes work on the hexes below optimise_below = 0.8 until a pass moves nothing,
    // so they stop once every hex is above 0.8 or none can rise (measured: 0.8470).
    const SmoothReport r = smooth(m, o);
    CHECK(r.after.min > 0.8);
    CHECK(r.after.inverted == 0);
  }
}

TEST_CASE("property: smoothing random perturbed grids never lowers the minimum, keeps frozen and boundary nodes",
          "[core][smooth][property]") {
  // 150 grids of 2..5 cells per axis, every node displaced by up to `amp` of a cell
  // (interior nodes in 3-D, face nodes in their plane, edge nodes along their line,
  // corners not at all: the input is then a box with the same boundary planes), a
  // random fifth of the nodes frozen, random options. After smoothing: the minimum
  // scaled Jacobian is not below the input's; frozen nodes and corners are exactly where
  // they were; every node of a box plane still has that coordinate exactly (0 or the
  // box size): face nodes slide in their plane, edge nodes along their line.
  std::mt19937 rng(20261214);
  std::size_t boundary_moved = 0, interior_moved = 0, raised = 0, untangled = 0;
  for (int trial = 0; trial < 150; ++trial) {
    std::uniform_int_distribution<int> dim(2, 5);
    const GridDims d{dim(rng), dim(rng), dim(rng)};
    const Vec3 size{double(d[0]), double(d[1]) * 0.7, double(d[2]) * 1.3};
    HexMesh m = box_grid(d, size);
    const double amp = std::uniform_real_distribution<double>(0.05, 0.45)(rng);
    std::uniform_real_distribution<double> u(-amp, amp);
    const Vec3 cell{size.x / d[0], size.y / d[1], size.z / d[2]};
    auto pts = m.points_mutable();
    std::vector<int> sides(m.n_vertices());
    for (int k = 0; k <= d[2]; ++k)
      for (int j = 0; j <= d[1]; ++j)
        for (int i = 0; i <= d[0]; ++i) {
          const std::uint32_t v = grid_vertex(d, i, j, k);
          sides[v] = box_sides(d, i, j, k);
          for (int a = 0; a < 3; ++a)
            if (!(sides[v] & (3 << (2 * a)))) pts[v][a] += u(rng) * cell[a];
        }
    SmoothOptions o;
    o.frozen.assign(m.n_vertices(), 0);
    for (char& f : o.frozen) f = std::uniform_int_distribution<int>(0, 4)(rng) == 0 ? 1 : 0;
    o.iterations = std::uniform_int_distribution<int>(0, 4)(rng);
    o.laplacian = rng() % 4 != 0;
    o.boundary = rng() % 5 == 0 ? BoundaryMode::Fixed : BoundaryMode::Slide;
    o.search_evaluations = std::uniform_int_distribution<int>(1, 40)(rng);
    o.quality_passes = std::uniform_int_distribution<int>(1, 3)(rng);
    const std::vector<Vec3> before(pts.begin(), pts.end());
    const std::vector<HexCell> cells(m.cells().begin(), m.cells().end());
    const double min_before = min_sj(m);
    const std::size_t inverted_before = quality_table(m).inverted;

    const SmoothReport r = smooth(m, o);
    INFO("trial " << trial << " dims " << d[0] << "x" << d[1] << "x" << d[2] << " amp " << amp);
    const double min_after = min_sj(m);
    CHECK(min_after >= min_before);
    CHECK(r.before.min == min_before);
    CHECK(r.after.min == min_after);
    CHECK(std::equal(cells.begin(), cells.end(), m.cells().begin()));
    raised += min_after > min_before ? 1 : 0;
    untangled += inverted_before > 0 && r.after.inverted == 0 ? 1 : 0;
    std::size_t moved = 0;
    for (std::uint32_t v = 0; v < m.n_vertices(); ++v) {
      const Vec3 p = m.point(VertexId(v));
      const bool moved_v = !(p == before[v]);
      moved += moved_v ? 1 : 0;
      if (o.frozen[v] || popcount(sides[v]) == 3 || (sides[v] && o.boundary == BoundaryMode::Fixed)) {
        CHECK(p == before[v]);
        continue;
      }
      for (int a = 0; a < 3; ++a) {
        if (sides[v] & (1 << (2 * a))) CHECK(p[a] == 0.0);
        if (sides[v] & (2 << (2 * a))) CHECK(p[a] == size[a]);
      }
      if (moved_v) ++(sides[v] ? boundary_moved : interior_moved);
    }
    CHECK(r.moved == moved);
  }
  // The properties are not vacuous: boundary and interior nodes moved, minima rose and
  // inverted grids came out untangled (measured: 4,121 and 1,371 nodes, 120 minima, 14
  // untangled).
  CHECK(boundary_moved > 1000);
  CHECK(interior_moved > 500);
  CHECK(raised > 75);
  CHECK(untangled > 5);
}

TEST_CASE("smooth: terrain nodes stay on the input terrain surface", "[core][smooth][dem]") {
  // A 12x10x4 terrain grid of the bundled DEM, every node between the base and the top
  // displaced vertically at random by up to 15% of its two layers (wall nodes stay in
  // their wall). The grid's top faces project onto the rectangles of the column
  // lattice, so the input surface's height at (x, y) is the bilinear interpolation of the
  // four corner heights of the column containing (x, y) (computed here from the input
  // nodes). After smoothing, every top node either did not move or has exactly (to 1e-9
  // relative) that height at its new (x, y); side nodes keep their wall coordinate.
  const EsriGrid dem = read_esri_ascii(jacksboro);
  TerrainOptions to;
  to.columns_x = 12;
  to.columns_y = 10;
  to.layers = 4;
  TerrainGrid t = terrain_grid(dem, to);
  HexMesh& m = t.mesh;
  const GridDims d{12, 10, 4};
  std::mt19937 rng(5);
  auto pts = m.points_mutable();
  for (int k = 1; k < d[2]; ++k)
    for (int j = 0; j <= d[1]; ++j)
      for (int i = 0; i <= d[0]; ++i) {
        const std::uint32_t v = grid_vertex(d, i, j, k);
        const double layer = pts[grid_vertex(d, i, j, k + 1)].z - pts[grid_vertex(d, i, j, k - 1)].z;
        pts[v].z += std::uniform_real_distribution<double>(-0.15, 0.15)(rng) * layer;
      }
  const std::vector<Vec3> input(pts.begin(), pts.end());
  const double min_before = min_sj(m);
  const SmoothReport r = smooth(m);
  CHECK(min_sj(m) >= min_before);
  CHECK(r.boundary.surface > 0);

  // Column lattice lines in x and y, from the input top nodes.
  std::vector<double> xs, ys;
  for (int i = 0; i <= d[0]; ++i) xs.push_back(input[grid_vertex(d, i, 0, d[2])].x);
  for (int j = 0; j <= d[1]; ++j) ys.push_back(input[grid_vertex(d, 0, j, d[2])].y);
  auto height = [&](double x, double y) {
    const auto ci = std::min<std::ptrdiff_t>(std::upper_bound(xs.begin(), xs.end(), x) - xs.begin() - 1, d[0] - 1);
    const auto cj = std::min<std::ptrdiff_t>(std::upper_bound(ys.begin(), ys.end(), y) - ys.begin() - 1, d[1] - 1);
    const int i = static_cast<int>(std::max<std::ptrdiff_t>(ci, 0)), j = static_cast<int>(std::max<std::ptrdiff_t>(cj, 0));
    const double s = (x - xs[i]) / (xs[i + 1] - xs[i]), w = (y - ys[j]) / (ys[j + 1] - ys[j]);
    const auto z = [&](int a, int b) { return input[grid_vertex(d, a, b, d[2])].z; };
    return (1 - s) * (1 - w) * z(i, j) + s * (1 - w) * z(i + 1, j) + s * w * z(i + 1, j + 1) + (1 - s) * w * z(i, j + 1);
  };
  std::size_t top_moved = 0, wall_moved = 0;
  for (int k = 0; k <= d[2]; ++k)
    for (int j = 0; j <= d[1]; ++j)
      for (int i = 0; i <= d[0]; ++i) {
        const std::uint32_t v = grid_vertex(d, i, j, k);
        const Vec3 p = m.point(VertexId(v));
        if (p == input[v]) continue;
        if (i == 0 || i == d[0]) CHECK(p.x == input[v].x);
        if (j == 0 || j == d[1]) CHECK(p.y == input[v].y);
        if (k == 0) CHECK(p.z == input[v].z);
        if (k == d[2]) {
          ++top_moved;
          INFO("top node (" << i << "," << j << ") at " << p.x << " " << p.y << " " << p.z);
          CHECK(std::fabs(p.z - height(p.x, p.y)) <= 1e-9 * std::fabs(height(p.x, p.y)));
        } else if (i == 0 || j == 0 || i == d[0] || j == d[1]) {
          ++wall_moved;
        }
      }
  CHECK(top_moved > 20);
  CHECK(wall_moved > 20);
}

/// (u, v) in [0, 1]^2 with the bilinear patch q's point nearest p, found independently of
/// the smoother's Gauss-Newton: p and q in the plane of q's diagonals (normal n), the 2-D
/// inverse of the bilinear map in closed form (the quadratic in v), clamped to the square;
/// returns the 3-D distance from p to that point of the patch. For a point of a nearly
/// planar patch (all that the test below asks it about) this is the distance to the patch.
double distance_to_patch(const std::array<Vec3, 4>& q, Vec3 p) {
  const Vec3 n = cross(q[2] - q[0], q[3] - q[1]);
  const double nn = std::sqrt(dot(n, n));
  const Vec3 e3{n.x / nn, n.y / nn, n.z / nn};
  const Vec3 a = q[1] - q[0];
  const double la = std::sqrt(dot(a, a));
  const Vec3 e1{a.x / la, a.y / la, a.z / la};
  const Vec3 e2 = cross(e3, e1);
  const auto flat = [&](Vec3 x) { return std::array<double, 2>{dot(x - q[0], e1), dot(x - q[0], e2)}; };
  const auto c2 = [](std::array<double, 2> x, std::array<double, 2> y) { return x[0] * y[1] - x[1] * y[0]; };
  const auto A = flat(q[0]), B = flat(q[1]), C = flat(q[2]), D = flat(q[3]), P = flat(p);
  const std::array<double, 2> e{B[0] - A[0], B[1] - A[1]}, f{D[0] - A[0], D[1] - A[1]},
      g{A[0] - B[0] + C[0] - D[0], A[1] - B[1] + C[1] - D[1]}, h{P[0] - A[0], P[1] - A[1]};
  const double k2 = c2(g, f), k1 = c2(e, f) + c2(h, g), k0 = c2(h, e);
  std::vector<double> vs;
  if (std::fabs(k2) < 1e-14 * std::fabs(k1)) {
    vs.push_back(-k0 / k1);
  } else {
    const double disc = std::sqrt(std::max(0.0, k1 * k1 - 4 * k0 * k2));
    vs.push_back((-k1 + disc) / (2 * k2));
    vs.push_back((-k1 - disc) / (2 * k2));
  }
  double best = HUGE_VAL;
  for (double v : vs) {
    const double den0 = e[0] + g[0] * v, den1 = e[1] + g[1] * v;
    double u = std::fabs(den0) > std::fabs(den1) ? (h[0] - f[0] * v) / den0 : (h[1] - f[1] * v) / den1;
    u = std::clamp(u, 0.0, 1.0);
    v = std::clamp(v, 0.0, 1.0);
    const Vec3 x = (1 - u) * (1 - v) * q[0] + u * (1 - v) * q[1] + u * v * q[2] + (1 - u) * v * q[3];
    best = std::min(best, std::sqrt(dot(x - p, x - p)));
  }
  return best;
}

TEST_CASE("smooth: surface nodes of a curved boundary stay on their input faces and 1 and 2 threads agree",
          "[core][smooth]") {
  // A 16x16x16 ball grid (a sphere of bilinear faces: its boundary nodes are surface
  // nodes; 4,913 nodes, so that smooth() starts its second thread, from 4,096), interior
  // nodes displaced by up to 0.1 of a cell, smoothed one round with 1 and with 2 threads. Every boundary node that moved lies on one of the input
  // boundary faces at it (distance_to_patch, an independent inverse of the bilinear map,
  // within 1e-9 of the ball's radius), and the two results are equal bit for bit.
  const GridDims d{16, 16, 16};
  HexMesh input = ball_grid(d);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> jitter(-0.1 / 16, 0.1 / 16);
  for (int k = 1; k < d[2]; ++k)
    for (int j = 1; j < d[1]; ++j)
      for (int i = 1; i < d[0]; ++i) {
        Vec3& p = input.points_mutable()[grid_vertex(d, i, j, k)];
        p = p + Vec3{jitter(rng), jitter(rng), jitter(rng)};
      }
  // The input boundary faces at each node.
  std::vector<std::vector<std::array<Vec3, 4>>> faces_at(input.n_vertices());
  for (const HexId h : input.hexes())
    for (int f = 0; f < 6; ++f) {
      const HalfFaceId hf = half_face(h, f);
      if (!input.is_boundary(hf)) continue;
      const auto fv = input.face_vertices(hf);
      const std::array<Vec3, 4> q{input.point(fv[0]), input.point(fv[1]), input.point(fv[2]), input.point(fv[3])};
      for (const VertexId v : fv) faces_at[v.idx()].push_back(q);
    }
  std::vector<std::vector<Vec3>> results;
  for (const int threads : {1, 2}) {
    HexMesh m = input;
    SmoothOptions o;
    o.iterations = 1;
    o.threads = threads;
    const SmoothReport r = smooth(m, o);
    CHECK(r.boundary.surface > 1000);
    CHECK(r.min_score_after >= r.min_score_before);
    std::size_t moved = 0;
    for (const VertexId v : m.vertices()) {
      if (faces_at[v.idx()].empty() || m.point(v) == input.point(v)) continue;
      ++moved;
      double nearest = HUGE_VAL;
      for (const auto& q : faces_at[v.idx()]) nearest = std::min(nearest, distance_to_patch(q, m.point(v)));
      INFO("boundary node " << v.idx());
      CHECK(nearest <= 1e-9);
    }
    CHECK(moved > 500);
    results.emplace_back(m.points().begin(), m.points().end());
  }
  CHECK(results[0] == results[1]);
}

TEST_CASE("property: smoothing never makes a valid hex invalid, over random tangled meshes",
          "[core][smooth][property]") {
  // 300 meshes, a third of each kind: box grids of 3..6 cells per axis with every interior
  // node displaced by up to 0.25..0.5 of a cell (many inverted hexes); the same at up to
  // 0.05..0.3 with one node pushed through its neighbours (a few inverted hexes beside
  // barely valid ones: the case of the issue, where a hex at +eps fell to -8e-5 while the
  // minimum rose); and balls (curved boundary, surface nodes) displaced by up to 0.2..0.45
  // of a cell. Random options. The scaled Jacobian of every hex is computed here before
  // and after: every hex valid before is valid after (quality.hpp's hex_validity), so the
  // invalid count does not rise; the minimum does not go down (no hex has a zero-length
  // edge: random positions); the report's counts are these counts.
  std::mt19937 rng(20261224);
  std::size_t tangled = 0, repaired = 0, fewer = 0, beside = 0;
#ifdef HEXDUAL_TEST_SANITIZED
  constexpr int kTrials = 30;  // the checks are the same; fewer meshes keep it short
#else
  constexpr int kTrials = 300;
#endif
  for (int trial = 0; trial < kTrials; ++trial) {
    const int kind = trial % 3;
    std::uniform_int_distribution<int> dim(3, 6);
    const GridDims d{dim(rng), dim(rng), dim(rng)};
    HexMesh m = kind == 2 ? ball_grid(d) : box_grid(d, {double(d[0]), double(d[1]), double(d[2])});
    const double lo[3] = {0.25, 0.05, 0.2}, hi[3] = {0.5, 0.3, 0.45};
    const double amp = std::uniform_real_distribution<double>(lo[kind], hi[kind])(rng);
    const double cell = kind == 2 ? 1.0 / std::max({d[0], d[1], d[2]}) : 1.0;
    std::uniform_real_distribution<double> u(-amp * cell, amp * cell);
    auto pts = m.points_mutable();
    for (int k = 1; k < d[2]; ++k)
      for (int j = 1; j < d[1]; ++j)
        for (int i = 1; i < d[0]; ++i) pts[grid_vertex(d, i, j, k)] += Vec3{u(rng), u(rng), u(rng)};
    if (kind == 1) {
      std::uniform_real_distribution<double> push(-1.0, 1.0);
      const std::uint32_t v = grid_vertex(d, std::uniform_int_distribution<int>(1, d[0] - 1)(rng),
                                          std::uniform_int_distribution<int>(1, d[1] - 1)(rng),
                                          std::uniform_int_distribution<int>(1, d[2] - 1)(rng));
      pts[v] += Vec3{push(rng), push(rng), push(rng)};
    }
    SmoothOptions o;
    o.iterations = std::uniform_int_distribution<int>(1, 6)(rng);
    o.laplacian = rng() % 4 != 0;
    o.boundary = rng() % 5 == 0 ? BoundaryMode::Fixed : BoundaryMode::Slide;
    o.search_evaluations = std::uniform_int_distribution<int>(8, 64)(rng);
    o.quality_passes = std::uniform_int_distribution<int>(1, 3)(rng);
    if (rng() % 3 == 0) {
      o.frozen.assign(m.n_vertices(), 0);
      for (char& f : o.frozen) f = std::uniform_int_distribution<int>(0, 9)(rng) == 0 ? 1 : 0;
    }
    const std::vector<double> sj0 = scaled_jacobians(m);
    const std::size_t invalid0 = count_invalid(sj0);
    const double min0 = *std::min_element(sj0.begin(), sj0.end());
    // The situation: a valid hex sharing a node with an invalid one.
    bool valid_beside_invalid = false;
    for (std::uint32_t h = 0; h < m.n_hexes() && !valid_beside_invalid; ++h)
      if (!is_valid_hex(sj0[h]))
        for (std::uint32_t v : m.cell(HexId(h)))
          for (std::uint32_t g : m.vertex_hexes(VertexId(v))) valid_beside_invalid = valid_beside_invalid || is_valid_hex(sj0[g]);

    const SmoothReport r = smooth(m, o);
    INFO("trial " << trial << " kind " << kind << " dims " << d[0] << "x" << d[1] << "x" << d[2] << " amp " << amp);
    const std::vector<double> sj1 = scaled_jacobians(m);
    const std::size_t invalid1 = count_invalid(sj1);
    std::size_t turned = 0;
    for (std::size_t h = 0; h < sj0.size(); ++h) turned += is_valid_hex(sj0[h]) && !is_valid_hex(sj1[h]) ? 1 : 0;
    CHECK(turned == 0);
    CHECK(invalid1 <= invalid0);
    CHECK(*std::min_element(sj1.begin(), sj1.end()) >= min0);
    CHECK(r.before.invalid() == invalid0);
    CHECK(r.after.invalid() == invalid1);
    tangled += invalid0 > 0 ? 1 : 0;
    beside += valid_beside_invalid ? 1 : 0;
    fewer += invalid1 < invalid0 ? 1 : 0;
    repaired += invalid0 > 0 && invalid1 == 0 ? 1 : 0;
  }
  // Not vacuous: most meshes start tangled, with valid hexes beside invalid ones, and the
  // smoother repairs them (measured: 218 tangled, all with a valid hex beside an invalid
  // one, 217 left with fewer invalid hexes, 214 with none).
  CHECK(tangled > 180 * kTrials / 300);
  CHECK(beside > 180 * kTrials / 300);
  CHECK(fewer > 170 * kTrials / 300);
  CHECK(repaired > 150 * kTrials / 300);
}

TEST_CASE("smooth: a tangled 3x3x3 grid gets no new invalid hex (the issue's symptom)", "[core][smooth]") {
  // A 3x3x3 unit grid whose 8 interior nodes sit where a random perturbation with pushes put
  // them (one, (1,1,2), pushed outside the box): 7 inverted hexes. The smoother before the
  // validity rule, with 7 rounds, left 8 (a valid hex next to the inverted ones fell below
  // 0 while the minimum rose from -0.989 to -0.0046), the symptom of the issue ("inverted:
  // 3 -> 4"). Now every hex valid before is valid after.
  const GridDims d{3, 3, 3};
  HexMesh m = box_grid(d, {3, 3, 3});
  const std::pair<std::array<int, 3>, Vec3> moved[] = {
      {{1, 1, 1}, {0.44174834055083234, 1.5278619982162072, 2.1430514809166676}},
      {{2, 1, 1}, {2.0960491520511706, 1.1080510927762086, 0.92415287056903894}},
      {{1, 2, 1}, {0.98837457688272279, 1.9745525310058456, 0.95454359871096595}},
      {{2, 2, 1}, {2.0219700909639235, 1.9321866196427273, 0.90941390221714147}},
      {{1, 1, 2}, {-0.14732803121026905, 0.8306379427089956, 0.78636331392013781}},
      {{2, 1, 2}, {1.9060707934019747, 0.97824593336638355, 1.9776341694414836}},
      {{1, 2, 2}, {0.41514694843994315, 2.7690262120028928, 2.6941245299007659}},
      {{2, 2, 2}, {1.978225699189806, 2.1064119696069166, 1.8943545396869208}},
  };
  for (const auto& [ijk, p] : moved) m.points_mutable()[grid_vertex(d, ijk[0], ijk[1], ijk[2])] = p;
  const std::vector<double> sj0 = scaled_jacobians(m);
  REQUIRE(count_invalid(sj0) == 7);
  SmoothOptions o;
  o.iterations = 7;
  const SmoothReport r = smooth(m, o);
  const std::vector<double> sj1 = scaled_jacobians(m);
  for (std::size_t h = 0; h < sj0.size(); ++h)
    if (is_valid_hex(sj0[h])) CHECK(is_valid_hex(sj1[h]));
  CHECK(count_invalid(sj1) <= 7);
  CHECK(r.after.inverted == count_invalid(sj1));
  CHECK(r.after.min >= r.before.min);
}

TEST_CASE("smooth: the result is the same for 1, 2 and 3 threads, bit for bit", "[core][smooth]") {
  // A 16^3 grid (4,913 nodes: enough for the smoother to start its threads) with every
  // interior node displaced by up to 0.45 of a cell (inverted hexes: every kind of move),
  // and a ball (surface nodes). Smoothed with each thread count from the same input: the
  // positions must be equal bit for bit (the nodes of one colour share no hex, so the order
  // they are visited in does not matter).
#ifdef HEXDUAL_TEST_SANITIZED
  const std::vector<bool> kinds{false};  // the grid only: the ball's searches are slow there
  const std::vector<int> thread_counts{1, 2};
#else
  const std::vector<bool> kinds{false, true};
  const std::vector<int> thread_counts{1, 2, 3};
#endif
  for (const bool ball : kinds) {
    const GridDims d{16, 16, 16};
    HexMesh input = ball ? ball_grid(d) : box_grid(d, {16, 16, 16});
    std::mt19937 rng(ball ? 7 : 3);
    const double amp = ball ? 0.02 : 0.45;
    std::uniform_real_distribution<double> u(-amp, amp);
    auto pts = input.points_mutable();
    for (int k = 1; k < 16; ++k)
      for (int j = 1; j < 16; ++j)
        for (int i = 1; i < 16; ++i) pts[grid_vertex(d, i, j, k)] += Vec3{u(rng), u(rng), u(rng)};
    REQUIRE(quality_table(input).inverted > 0);
    std::vector<std::vector<Vec3>> results;
    std::vector<SmoothReport> reports;
    for (const int threads : thread_counts) {
      HexMesh m = input;
      SmoothOptions o;
      o.iterations = ball ? 1 : 2;
      o.threads = threads;
      reports.push_back(smooth(m, o));
      results.emplace_back(m.points().begin(), m.points().end());
    }
    INFO((ball ? "ball" : "grid"));
    CHECK(reports[0].moved > 1000);
    for (std::size_t t = 1; t < results.size(); ++t) {
      CHECK(reports[t].moved == reports[0].moved);
      CHECK(reports[t].after.min == reports[0].after.min);
      CHECK(std::memcmp(results[t].data(), results[0].data(), results[0].size() * sizeof(Vec3)) == 0);
    }
  }
}

TEST_CASE("smooth: renumbered nodes, some moved to the end of the ids: the same for 1, 2 and 3 threads", "[core][smooth]") {
  // A pass runs its colours in tiles of node ids, a tile of a colour once the tiles of the
  // lower colours it reaches are done (core/src/smooth.cpp, sweep): with 2 or 3 threads the
  // tiles run in an order that depends on timing, with 1 in a fixed one, so any pair of nodes
  // sharing a hex left out of the order would show as a difference. Nodes moved to the end
  // of the ids (as pillowing adds its nodes) share hexes with nodes of every tile; a random
  // renumbering puts neighbours in far tiles everywhere. 16^3 cells displaced by up to 0.45
  // of a cell (inverted hexes: every kind of move).
  const GridDims d{16, 16, 16};
  HexMesh grid = box_grid(d, {16, 16, 16});
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.45, 0.45);
  {
    auto pts = grid.points_mutable();
    for (int k = 1; k < 16; ++k)
      for (int j = 1; j < 16; ++j)
        for (int i = 1; i < 16; ++i) pts[grid_vertex(d, i, j, k)] += Vec3{u(rng), u(rng), u(rng)};
  }
  const std::size_t nv = grid.n_vertices();
  for (const bool shuffle_all : {false, true}) {
    // order[new id] = old id.
    std::vector<std::uint32_t> order(nv);
    for (std::uint32_t v = 0; v < nv; ++v) order[v] = v;
    if (shuffle_all) {
      std::shuffle(order.begin(), order.end(), rng);
    } else {  // every 16th node to the end
      std::stable_partition(order.begin(), order.end(), [](std::uint32_t v) { return v % 16 != 0; });
    }
    std::vector<std::uint32_t> new_id(nv);
    for (std::uint32_t v = 0; v < nv; ++v) new_id[order[v]] = v;
    std::vector<Vec3> pts(nv);
    for (std::uint32_t v = 0; v < nv; ++v) pts[v] = grid.points()[order[v]];
    std::vector<HexCell> cells;
    for (const HexId h : grid.hexes()) {
      HexCell c = grid.cell(h);
      for (auto& x : c) x = new_id[x];
      cells.push_back(c);
    }
    const HexMesh input(std::move(pts), std::move(cells));
    REQUIRE(quality_table(input).inverted > 0);
    std::vector<std::vector<Vec3>> results;
    std::vector<SmoothReport> reports;
    for (const int threads : {1, 2, 3, 2}) {
      HexMesh m = input;
      SmoothOptions o;
      o.iterations = 2;
      o.threads = threads;
      reports.push_back(smooth(m, o));
      results.emplace_back(m.points().begin(), m.points().end());
    }
    INFO((shuffle_all ? "shuffled" : "every 16th node at the end"));
    CHECK(reports[0].moved > 1000);
    CHECK(reports[0].after.invalid() <= reports[0].before.invalid());
    for (std::size_t t = 1; t < results.size(); ++t) {
      CHECK(reports[t].moved == reports[0].moved);
      CHECK(std::memcmp(results[t].data(), results[0].data(), results[0].size() * sizeof(Vec3)) == 0);
    }
  }
}

TEST_CASE("smooth: the report's quality is the mesh's scaled Jacobian, bit for bit", "[core][smooth]") {
  // The smoother keeps every hex's terms in a cache and recomputes only the ones a move
  // changes, several hexes at once, with partial sums and squared lengths shared between
  // terms; its report (before, after, min_score_*) comes from that cache. quality.cpp
  // computes the same scaled Jacobians one hex at a time from the positions: the two must
  // agree to the bit, value for value, on every kind of node and move (a tangled grid:
  // interior, plane and line nodes, inverted hexes; a ball: surface nodes and the search's
  // batched trials; a corner term exactly 0; zero-length edges).
  struct Case {
    const char* name;
    HexMesh mesh;
    int iterations;
  };
#ifdef HEXDUAL_TEST_SANITIZED
  constexpr int kGrid = 6, kBall = 5;  // the same checks on smaller meshes
#else
  constexpr int kGrid = 12, kBall = 10;
#endif
  // Every interior node of an n^3 grid's mesh displaced by up to amp per axis.
  const auto perturbed = [](HexMesh m, int n, double amp, unsigned seed) {
    const GridDims d{n, n, n};
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-amp, amp);
    auto pts = m.points_mutable();
    for (int k = 1; k < n; ++k)
      for (int j = 1; j < n; ++j)
        for (int i = 1; i < n; ++i) pts[grid_vertex(d, i, j, k)] += Vec3{u(rng), u(rng), u(rng)};
    return m;
  };
  std::vector<Case> cases;
  cases.push_back({"tangled grid", perturbed(box_grid({kGrid, kGrid, kGrid}, {kGrid, kGrid, kGrid}), kGrid, 0.45, 11), 3});
  cases.push_back({"ball", perturbed(ball_grid({kBall, kBall, kBall}), kBall, 0.02, 12), 2});
  // A 3x3x3 unit grid whose node (2,2,2) sits at (1.5, 1.5, 2): in the centre cell its
  // vectors to (1,2,2) and (2,1,2) are opposite, so that corner's term is exactly 0. The
  // same grid with nodes (2,2,2) and (1,2,2) moved down onto (2,2,1) and (1,2,1):
  // zero-length edges (Verdict's 1e30, the smoother's degenerate score).
  const GridDims d3{3, 3, 3};
  const std::pair<const char*, std::vector<std::pair<std::array<int, 3>, Vec3>>> small[] = {
      {"flat corner", {{{2, 2, 2}, {1.5, 1.5, 2}}}},
      {"zero-length edges", {{{2, 2, 2}, {2, 2, 1}}, {{1, 2, 2}, {1, 2, 1}}}},
  };
  for (const auto& [name, moves] : small) {
    HexMesh m = box_grid(d3, {3, 3, 3});
    for (const auto& [ijk, p] : moves) m.points_mutable()[grid_vertex(d3, ijk[0], ijk[1], ijk[2])] = p;
    cases.push_back({name, std::move(m), 4});
  }
  for (Case& c : cases) {
    INFO(c.name);
    const QualityTable before = quality_table(c.mesh);
    if (c.mesh.n_hexes() == 27) CHECK(before.degenerate > 0);  // the flat cases are flat
    SmoothOptions o;
    o.iterations = c.iterations;
    const SmoothReport r = smooth(c.mesh, o);
    const QualityTable after = quality_table(c.mesh);
    const std::vector<double> sj = scaled_jacobians(c.mesh);
    CHECK(r.moved > 0);
    for (const auto& [mine, theirs] : {std::pair{r.before, before}, std::pair{r.after, after}}) {
      CHECK(mine.elements == theirs.elements);
      CHECK(mine.scored == theirs.scored);
      CHECK(mine.inverted == theirs.inverted);
      CHECK(mine.degenerate == theirs.degenerate);
      CHECK(mine.zero_length == theirs.zero_length);
      CHECK(std::memcmp(&mine.min, &theirs.min, sizeof(double)) == 0);
      CHECK(std::memcmp(&mine.max, &theirs.max, sizeof(double)) == 0);
      CHECK(std::memcmp(&mine.ave, &theirs.ave, sizeof(double)) == 0);
      CHECK(std::memcmp(&mine.std, &theirs.std, sizeof(double)) == 0);
    }
    if (after.zero_length == 0) {
      const double lowest = *std::min_element(sj.begin(), sj.end());
      CHECK(std::memcmp(&r.min_score_after, &lowest, sizeof(double)) == 0);
    }
  }
}

TEST_CASE("smooth: progress goes from 0 to 1 and never back", "[core][smooth]") {
  HexMesh m = box_grid({6, 6, 6}, {6, 6, 6});
  m.points_mutable()[grid_vertex({6, 6, 6}, 3, 3, 3)] += Vec3{0.4, -0.3, 0.2};
  std::vector<double> seen;
  SmoothOptions o;
  o.progress = [&](double f) { seen.push_back(f); };
  (void)smooth(m, o);
  REQUIRE(seen.size() >= 2);
  CHECK(std::is_sorted(seen.begin(), seen.end()));
  CHECK(seen.front() >= 0.0);
  CHECK(seen.back() == 1.0);
}

TEST_CASE("unrefined_vertices: the nodes of level-0 hexes", "[core][smooth]") {
  // A 3x1x1 row of hexes with level {0, 1, 1}: hex 0's 8 nodes are frozen, the 4 nodes at
  // x = 2 and x = 3 are not (x = 1 belongs to hex 0 too).
  HexMesh m = box_grid({3, 1, 1}, {3, 1, 1});
  auto level = m.hex_attributes().add<std::int32_t>("level");
  level[1] = level[2] = 1;
  const std::vector<char> f = unrefined_vertices(m);
  REQUIRE(f.size() == m.n_vertices());
  std::size_t n = 0;
  for (std::uint32_t v = 0; v < m.n_vertices(); ++v) {
    CHECK(static_cast<bool>(f[v]) == (m.point(VertexId(v)).x <= 1.0));
    n += f[v] ? 1 : 0;
  }
  CHECK(n == 8);
  SECTION("as float64 cell data, as a file may give it") {
    m.hex_attributes().remove("level");
    auto lv = m.hex_attributes().add<double>("level");
    lv[0] = 1;
    lv[1] = 0;
    lv[2] = 1;
    const std::vector<char> g = unrefined_vertices(m);
    CHECK(std::count(g.begin(), g.end(), 1) == 8);
  }
  SECTION("no level attribute: refused") {
    m.hex_attributes().remove("level");
    CHECK_THROWS_WITH(unrefined_vertices(m), Catch::Contains("no hex attribute 'level'"));
  }
}

TEST_CASE("smooth: bad options are refused", "[core][smooth][errors]") {
  HexMesh m = box_grid({2, 2, 2});
  SmoothOptions o;
  o.frozen.assign(5, 0);
  CHECK_THROWS_WITH(smooth(m, o), Catch::Contains("frozen mask has 5 entries, the mesh 27 vertices"));
  o.frozen.clear();
  o.iterations = -1;
  CHECK_THROWS_WITH(smooth(m, o), Catch::Contains("iterations must be >= 0"));
  o.iterations = 1;
  o.search_evaluations = 0;
  CHECK_THROWS_WITH(smooth(m, o), Catch::Contains("search_evaluations"));
  o.search_evaluations = 8;
  o.feature_angle_degrees = 180;
  CHECK_THROWS_WITH(smooth(m, o), Catch::Contains("feature_angle_degrees"));
  o.feature_angle_degrees = 30;
  o.threads = 0;
  CHECK_THROWS_WITH(smooth(m, o), Catch::Contains("threads must be >= 1, got 0"));
  o.threads = 2;
  m.points_mutable()[13].y = std::nan("");
  CHECK_THROWS_WITH(smooth(m, o), Catch::Contains("vertex 13 has a non-finite coordinate"));
}

TEST_CASE("back_off_flat: copies move halfway back while that helps", "[core][smooth]") {
  // One unit cube whose corner 6 (anchor (1,1,1)) sits at (0.3,0.3,0.3): the hex is
  // folded. Each round moves it halfway to the anchor: 0.65, 0.825, 0.9125, ... while its
  // scaled Jacobian is below 0.05 and the round raised it. The expected position is found
  // here by evaluating the scaled Jacobian at those points.
  const std::vector<Vec3> cube{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const std::vector<HexCell> one{{0, 1, 2, 3, 4, 5, 6, 7}};
  auto sj_at = [&](Vec3 p) {
    HexPoints h{};
    for (int i = 0; i < 8; ++i) h[i] = cube[i];
    h[6] = p;
    return scaled_jacobian(h);
  };
  Vec3 p{0.3, 0.3, 0.3};
  int rounds = 0;
  for (double q = sj_at(p); q < 0.05 && rounds < 8; ++rounds) {
    const Vec3 next = 0.5 * (p + Vec3{1, 1, 1});
    if (sj_at(next) <= q) break;
    p = next;
    q = sj_at(p);
  }
  REQUIRE(rounds >= 2);  // the test exercises more than one round

  std::vector<Vec3> pts = cube;
  pts[6] = Vec3{0.3, 0.3, 0.3};
  HexMesh m(pts, one);
  const std::vector<std::uint32_t> vertices{6}, watched{0};
  const std::vector<Vec3> anchors{{1, 1, 1}};
  CHECK(back_off_flat(m, vertices, anchors, watched) == rounds);
  CHECK(m.point(VertexId(6)) == p);
  CHECK(scaled_jacobian(m.hex_points(HexId(0))) >= 0.05);

  SECTION("a vertex that does not help is not moved") {
    // The cube flattened by corner 0 (a vertex not listed); the listed corner 6 moving
    // towards its anchor (2,2,2) does not raise the hex, so the round is undone.
    std::vector<Vec3> q = cube;
    q[0] = Vec3{0.9, 0.9, 0.9};
    HexMesh f(q, one);
    const double sj0 = scaled_jacobian(f.hex_points(HexId(0)));
    const std::vector<Vec3> far{{2, 2, 2}};
    const int kept = back_off_flat(f, vertices, far, watched);
    if (kept == 0) CHECK(f.point(VertexId(6)) == Vec3{1, 1, 1});
    CHECK(scaled_jacobian(f.hex_points(HexId(0))) >= sj0);
  }
  SECTION("bad arguments") {
    const std::vector<Vec3> two{{1, 1, 1}, {1, 1, 1}};
    CHECK_THROWS_WITH(back_off_flat(m, vertices, two, watched), Catch::Contains("1 vertices but 2 anchors"));
    const std::vector<std::uint32_t> bad{8};
    CHECK_THROWS_WITH(back_off_flat(m, bad, anchors, watched), Catch::Contains("vertex 8 out of range"));
    CHECK_THROWS_WITH(back_off_flat(m, vertices, anchors, bad), Catch::Contains("hex 8 out of range"));
  }
}
