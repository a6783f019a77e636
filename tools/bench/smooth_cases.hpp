// The smoothing benchmark's inputs (bench_smooth.cpp), shared with smooth_digest.cpp, which
// hashes smooth()'s output on the same meshes. Header-only, for the tools in this folder.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "hexdual/core/grid.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/dual/sheet_ops.hpp"

namespace hexdual::bench {

/// Displaces every interior node of a grid of dims d by up to `amp` per axis (x, y, z drawn
/// in that order, nodes in grid order).
inline void perturb_interior(HexMesh& m, const GridDims& d, double amp, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-amp, amp);
  auto pts = m.points_mutable();
  for (int k = 1; k < d[2]; ++k)
    for (int j = 1; j < d[1]; ++j)
      for (int i = 1; i < d[0]; ++i) {
        Vec3& p = pts[grid_vertex(d, i, j, k)];
        p = p + Vec3{u(rng), u(rng), u(rng)};
      }
}

/// Every point of m, taken from `centre`, scaled from its max-norm to its Euclidean norm:
/// a box grid mapped onto a ball (a curved boundary; squashed hexes under the box's corners).
inline void map_to_ball(HexMesh& m, Vec3 centre) {
  for (Vec3& p : m.points_mutable()) {
    const Vec3 c = p - centre;
    const double inf = std::max({std::fabs(c.x), std::fabs(c.y), std::fabs(c.z)}), two = std::sqrt(dot(c, c));
    p = two > 0 ? (inf / two) * c : c;
  }
}

/// The benchmark's case `which` on an n^3 grid of unit cells (seed 12345): 0 the grid with
/// its interior nodes displaced by up to 0.2 of a cell; 1 the grid mapped onto a ball,
/// interior nodes displaced by up to 0.1; 2 the grid displaced by up to 0.1, its central
/// (n/2)^3 block of cells pillowed.
inline HexMesh smoothing_case(int which, int n) {
  std::mt19937 rng(12345);
  const GridDims d{n, n, n};
  HexMesh m = box_grid(d, {double(n), double(n), double(n)});
  if (which == 1) {
    const double h = n / 2.0;
    map_to_ball(m, {h, h, h});
    perturb_interior(m, d, 0.1, rng);
    return m;
  }
  perturb_interior(m, d, which == 0 ? 0.2 : 0.1, rng);
  if (which == 0) return m;
  std::vector<HexId> block;
  for (int k = n / 4; k < n / 4 + n / 2; ++k)
    for (int j = n / 4; j < n / 4 + n / 2; ++j)
      for (int i = n / 4; i < n / 4 + n / 2; ++i) block.push_back(HexId(static_cast<std::uint32_t>(grid_hex(d, i, j, k))));
  return pillow(m, block).mesh;
}

}  // namespace hexdual::bench
