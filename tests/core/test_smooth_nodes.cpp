// smooth_nodes (core/smooth.hpp): smoothing a few nodes on the submesh around them is
// smooth() of the whole mesh with every other node frozen. Checked bitwise against that
// whole-mesh smooth() where the two must agree exactly (the deterministic Laplacian pass,
// free nodes that share no hex, so the order they are visited in cannot matter; interior,
// plane and line nodes: the boundary classification must come out the same on the
// submesh), then that it untangles a folded node moving nothing else, and its bad input.
#include <catch2/catch.hpp>

#include <random>

#include "hexdual/core/grid.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/core/smooth.hpp"

using namespace hexdual;

TEST_CASE("smooth_nodes: the same as smooth() with every other node frozen", "[core][smooth]") {
  const GridDims d{5, 5, 5};
  HexMesh grid = box_grid(d, {5, 5, 5});
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  // Displace every node within its planes (box corners stay, edge nodes along the edge,
  // face nodes in the face), so the boundary is still the box.
  for (int k = 0; k <= 5; ++k)
    for (int j = 0; j <= 5; ++j)
      for (int i = 0; i <= 5; ++i) {
        Vec3& p = grid.points_mutable()[grid_vertex(d, i, j, k)];
        const int ijk[3] = {i, j, k};
        for (int a = 0; a < 3; ++a)
          if (ijk[a] > 0 && ijk[a] < 5) p[a] += u(rng);
      }
  // Free nodes no two of which share a hex (lattice steps of at least 2 along some axis):
  // interior ones, one in the plane x = 0, one on the edge y = 0, z = 0.
  const std::vector<std::uint32_t> free{grid_vertex(d, 1, 1, 1), grid_vertex(d, 3, 1, 1), grid_vertex(d, 1, 3, 3),
                                        grid_vertex(d, 3, 3, 3), grid_vertex(d, 0, 2, 3),  grid_vertex(d, 3, 0, 0)};
  SmoothOptions o;
  o.iterations = 3;
  o.optimise_below = -10;  // no hex below: the quality pass (random directions) moves nothing
  HexMesh whole = grid, local = grid;
  SmoothOptions frozen = o;
  frozen.frozen.assign(grid.n_vertices(), 1);
  for (std::uint32_t v : free) frozen.frozen[v] = 0;
  const SmoothReport rw = smooth(whole, frozen);
  const SmoothReport rl = smooth_nodes(local, free, o);
  REQUIRE(rw.moved == free.size());  // every free node moved: the comparison is not vacuous
  CHECK(rl.moved == rw.moved);
  CHECK(rl.boundary.plane == 1);
  CHECK(rl.boundary.line == 1);
  for (std::uint32_t v = 0; v < grid.n_vertices(); ++v) {
    INFO("vertex " << v);
    CHECK(local.point(VertexId(v)) == whole.point(VertexId(v)));
  }
  CHECK(local.point(VertexId(grid_vertex(d, 0, 2, 3))).x == 0.0);
  CHECK(local.point(VertexId(grid_vertex(d, 3, 0, 0))).y == 0.0);
  CHECK(local.point(VertexId(grid_vertex(d, 3, 0, 0))).z == 0.0);
}

TEST_CASE("smooth_nodes: a folded node untangled, nothing else moved", "[core][smooth]") {
  // A 3x3x3 grid of the unit cube with the interior node (1,1,1) pushed past (2,2,2): its hexes are
  // inverted; freeing that one node (and only it) makes them valid, and the minimum over
  // the submesh does not go down.
  const GridDims d{3, 3, 3};
  HexMesh m = box_grid(d);
  const std::uint32_t v = grid_vertex(d, 1, 1, 1);
  m.points_mutable()[v] = Vec3{0.75, 0.75, 0.75};  // beyond the lattice point (2/3, 2/3, 2/3)
  const std::vector<Vec3> before(m.points().begin(), m.points().end());
  const QualityTable q0 = quality_table(m);
  REQUIRE(q0.inverted > 0);
  const std::vector<std::uint32_t> free{v, v};  // duplicates ignored
  const SmoothReport r = smooth_nodes(m, free);
  CHECK(r.before.elements == 8);  // the submesh: the node's 8 hexes
  CHECK(r.moved == 1);
  CHECK(quality_table(m).invalid() == 0);
  CHECK(r.after.min >= r.before.min);
  for (std::uint32_t w = 0; w < m.n_vertices(); ++w)
    if (w != v) CHECK(m.point(VertexId(w)) == before[w]);
}

TEST_CASE("smooth_nodes: bad input", "[core][smooth][errors]") {
  HexMesh m = box_grid({2, 2, 2});
  const std::vector<Vec3> before(m.points().begin(), m.points().end());
  const std::vector<std::uint32_t> none;
  const SmoothReport r = smooth_nodes(m, none);
  CHECK(r.moved == 0);
  CHECK(std::equal(before.begin(), before.end(), m.points().begin()));
  const std::vector<std::uint32_t> out_of_range{27};
  CHECK_THROWS_WITH(smooth_nodes(m, out_of_range), Catch::Contains("smooth_nodes: vertex 27 out of range (27 vertices)"));
  SmoothOptions o;
  o.frozen.assign(m.n_vertices(), 0);
  const std::vector<std::uint32_t> one{13};
  CHECK_THROWS_WITH(smooth_nodes(m, one, o), Catch::Contains("options.frozen must be empty"));
  SmoothOptions bad;
  bad.iterations = -1;
  CHECK_THROWS_WITH(smooth_nodes(m, one, bad), Catch::Contains("iterations must be >= 0"));
}
