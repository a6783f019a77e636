// The smoothing benchmark's inputs (bench_smooth.cpp), shared with smooth_digest.cpp, which
// hashes smooth()'s output on the same meshes. Header-only, for the tools in this folder.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "hexdual/core/error.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/hex_tables.hpp"
#include "hexdual/core/io.hpp"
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

/// Every hex of m split 1-to-8 at its edges' midpoints, its faces' centres (the mean of
/// their corners: the bilinear patch's point at (1/2, 1/2), so the new boundary faces lie on
/// m's bilinear boundary patches) and its centre (the mean of its corners: the trilinear
/// map's). m's vertices keep their ids; the new ones follow in the order the hexes first use
/// them (hex order, then each hex's 3x3x3 lattice in x, y, z order), so that nodes near each
/// other in the mesh are near in id. Hex h's children are hexes 8h .. 8h + 7, each with the
/// parent's orientation (corner q of the child of octant o at lattice point o + corner q).
inline HexMesh split_one_to_eight(const HexMesh& m) {
  std::vector<Vec3> pts(m.points().begin(), m.points().end());
  std::vector<std::uint32_t> edge_node(m.n_edges(), kInvalidIndex), face_node(m.n_faces(), kInvalidIndex);
  std::vector<HexCell> cells;
  cells.reserve(8 * m.n_hexes());
  for (const HexId h : m.hexes()) {
    const HexCell& c = m.cell(h);
    std::array<std::uint32_t, 27> lattice{};
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) {
          const int odd = (i == 1) + (j == 1) + (k == 1);
          // The corners of the parent's corner lattice the point is the mean of.
          std::array<int, 8> from{};
          std::size_t count = 0;
          for (int q = 0; q < 8; ++q) {
            const auto& cc = hex::kCornerCoords[static_cast<std::size_t>(q)];
            if ((i == 1 || 2 * cc[0] == i) && (j == 1 || 2 * cc[1] == j) && (k == 1 || 2 * cc[2] == k)) from[count++] = q;
          }
          std::uint32_t* slot = nullptr;
          std::uint32_t id = kInvalidIndex;
          if (odd == 0) {
            id = c[static_cast<std::size_t>(from[0])];
          } else if (odd == 1) {
            slot = &edge_node[m.edge(h, hex::edge_between(from[0], from[1])).idx()];
          } else if (odd == 2) {
            const int axis = i != 1 ? 0 : (j != 1 ? 1 : 2), side = (axis == 0 ? i : axis == 1 ? j : k) / 2;
            slot = &face_node[m.face(h, hex::face_of(axis, side)).idx()];
          }
          if (slot != nullptr && *slot != kInvalidIndex) id = *slot;
          if (id == kInvalidIndex) {
            Vec3 sum{};
            for (std::size_t f = 0; f < count; ++f) sum += m.point(VertexId(c[static_cast<std::size_t>(from[f])]));
            id = static_cast<std::uint32_t>(pts.size());
            pts.push_back((1.0 / static_cast<double>(count)) * sum);
            if (slot != nullptr) *slot = id;
          }
          lattice[static_cast<std::size_t>(i + 3 * (j + 3 * k))] = id;
        }
    for (int o = 0; o < 8; ++o) {
      const auto& oc = hex::kCornerCoords[static_cast<std::size_t>(o)];
      HexCell child{};
      for (std::size_t q = 0; q < 8; ++q) {
        const auto& cc = hex::kCornerCoords[q];
        child[q] = lattice[static_cast<std::size_t>((oc[0] + cc[0]) + 3 * ((oc[1] + cc[1]) + 3 * (oc[2] + cc[2])))];
      }
      cells.push_back(child);
    }
  }
  return HexMesh(std::move(pts), std::move(cells));
}

/// The curved case: tests/data/published/rockerarm.mesh (cinolib's polycube mesh of a CAD
/// part, 10,600 hexes, curved boundary) split 1-to-8 `splits` times (1: 84,800 hexes, 2:
/// 678,400), read from the source tree (HEXDUAL_PUBLISHED, a compile definition).
inline HexMesh rockerarm_case(int splits) {
#ifdef HEXDUAL_PUBLISHED
  HexMesh m = read_mesh(std::string(HEXDUAL_PUBLISHED) + "/rockerarm.mesh");
  for (int s = 0; s < splits; ++s) m = split_one_to_eight(m);
  return m;
#else
  (void)splits;
  throw Error("smooth_cases.hpp: built without HEXDUAL_PUBLISHED (the folder of rockerarm.mesh)");
#endif
}

/// The benchmark's case `which` on an n^3 grid of unit cells (seed 12345): 0 the grid with
/// its interior nodes displaced by up to 0.2 of a cell; 1 the grid mapped onto a ball,
/// interior nodes displaced by up to 0.1; 2 the grid displaced by up to 0.1, its central
/// (n/2)^3 block of cells pillowed; 3 rockerarm_case(n) (n: the number of 1-to-8 splits).
inline HexMesh smoothing_case(int which, int n) {
  if (which == 3) return rockerarm_case(n);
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
