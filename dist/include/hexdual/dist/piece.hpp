// One rank's piece of a one-level 2-refinement of a structured grid: the templates of the
// cells it owns, with every node named by its exact key on the global half lattice, so
// that pieces made by different processes meet without a tolerance or a merge pass.
//
// Node key: after one level every node of a template a-f lies on the half lattice of its
// parent cell (refine/src/instantiate.cpp: a corner, an edge midpoint, a face centre or
// the centre of the parent). For input cell (i,j,k) and template point (a,b,c) in
// {0,1,2}^3 the node is lattice point (2i+a, 2j+b, 2k+c) of the grid's half lattice, and
// its key is x + (2nx+1) * (y + (2ny+1) * z): the parent entity and the offset in it,
// written once, which two cells sharing that entity compute alike.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "hexdual/core/detail/huge_alloc.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/refine/plan.hpp"
#include "hexdual/refine/window_plan.hpp"

namespace hexdual::dist {

/// The key of point (x, y, z) of the lattice of `scale` points per cell and axis over a
/// grid of `dims` cells (0 <= x <= scale nx, ...): x + (scale nx + 1) (y + (scale ny + 1) z).
/// After L levels every node lies at a dyadic point of the grid's index space (each new
/// node is the mean of 2, 4 or 8 corners of its parent: at most 3 more binary digits a
/// level); with scale = 2^D for the finest denominator 2^D present its key is exact.
[[nodiscard]] constexpr std::uint64_t lattice_key(const GridDims& dims, std::uint64_t scale, std::int64_t x, std::int64_t y,
                                                  std::int64_t z) {
  const std::uint64_t sx = scale * static_cast<std::uint64_t>(dims[0]) + 1, sy = scale * static_cast<std::uint64_t>(dims[1]) + 1;
  return static_cast<std::uint64_t>(x) + sx * (static_cast<std::uint64_t>(y) + sy * static_cast<std::uint64_t>(z));
}
/// One more than the largest key of that lattice (UINT64_MAX when it does not fit).
[[nodiscard]] constexpr std::uint64_t lattice_keys(const GridDims& dims, std::uint64_t scale) {
  std::uint64_t n = 1;
  for (int a = 0; a < 3; ++a) {
    const auto cells = static_cast<std::uint64_t>(dims[a]);
    if (cells != 0 && scale > (UINT64_MAX - 1) / cells) return UINT64_MAX;
    const std::uint64_t side = scale * cells + 1;
    if (n > UINT64_MAX / side) return UINT64_MAX;
    n *= side;
  }
  return n;
}
/// The key of half-lattice point (x, y, z) of a grid of `dims` cells (0 <= x <= 2 nx, ...):
/// lattice_key with scale 2, the nodes of one level.
[[nodiscard]] constexpr std::uint64_t half_lattice_key(const GridDims& dims, std::int64_t x, std::int64_t y, std::int64_t z) {
  return lattice_key(dims, 2, x, y, z);
}
/// One more than the largest key of the grid's half lattice.
[[nodiscard]] constexpr std::uint64_t half_lattice_keys(const GridDims& dims) { return lattice_keys(dims, 2); }
/// Keys are written as Float64 above kInt32Keys; exact only below 2^53 (Float64's
/// integers): a lattice with more keys is refused.
inline constexpr std::uint64_t kFloat64Keys = std::uint64_t{1} << 53;
/// Keys up to this are written as Int32 point data (global_node_id), larger ones as
/// Float64, which holds every integer below 2^53 exactly (hexdual's attributes are int32
/// or float64); every piece of one grid uses the same type.
inline constexpr std::uint64_t kInt32Keys = std::uint64_t{1} << 31;

/// The piece as arrays: points (in the order their first hex uses them) with their keys,
/// hexes over those points, and per hex the attributes of refine_grid's result that do
/// not need the whole mesh. The arrays are big (a rank's share of the output: 100 B a hex
/// and more), so they live on huge pages (detail::BigVector): filled once, their fresh
/// 4 KiB pages would cost a fault each, on a virtual machine more than make_piece's work.
struct Piece {
  detail::BigVector<Vec3> points;
  detail::BigVector<std::uint64_t> keys;    ///< per point: its half-lattice key
  detail::BigVector<HexCell> cells;
  detail::BigVector<std::int32_t> level;        ///< 0 for a cell left unchanged, else the level
  detail::BigVector<std::int32_t> template_id;  ///< 0 unchanged, else 1 + the default_library() index
  detail::BigVector<std::int32_t> source_cell;  ///< the input hex (grid_hex order)

  /// Room for `n_points` points (and keys) and `n_hexes` hexes (and their cell data), for
  /// a piece built in two passes: counted first, then filled without growth by doubling.
  void reserve(std::size_t n_points, std::size_t n_hexes) {
    points.reserve(n_points);
    keys.reserve(n_points);
    cells.reserve(n_hexes);
    level.reserve(n_hexes);
    template_id.reserve(n_hexes);
    source_cell.reserve(n_hexes);
  }
};

/// The templates of the hexes `owned` (ids of lm.mesh, ascending) under `plan`, level 1.
/// Preconditions: lm is a structured grid at resolution 0 (refine::start_refinement), the
/// plan is for it, validate_plan(lm, plan) is empty, and the plan has no block templates
/// (concave zones): RefineError otherwise. Postconditions: the union over any partition of
/// the hexes into `owned` sets is refine::instantiate_cells(lm, plan, 1)'s mesh: the same
/// hexes with the same corners in the same order (the points there, bit for bit: the same
/// arithmetic on the same corners), and a point's key is the same in every piece that has
/// it. Hexes come in the order of `owned`, a template's in its placement's order.
[[nodiscard]] Piece make_piece(const refine::LatticeMesh& lm, const refine::RefinementPlan& plan,
                               std::span<const std::uint32_t> owned);

/// The same for a grid of `dims` cells given by its cells' corners (no HexMesh: the
/// distributed refinement of a --grid or --dem grid), the masks of the cells of `window`
/// in window.offset order (refine::window_masks). Preconditions: every owned cell (a
/// grid_hex id, ascending) lies in the window (Error otherwise), every non-zero mask is
/// filled by a template (RefineError otherwise). Postcondition: make_piece(lm, plan,
/// owned)'s piece when corners are lm's cells' and the masks plan's.
[[nodiscard]] Piece make_piece(const GridDims& dims, const refine::CellCorners& corners, std::span<const refine::EdgeMask> window_mask,
                               const refine::CellBox& window, std::span<const std::uint32_t> owned);

}  // namespace hexdual::dist
