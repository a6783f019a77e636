// Structured hex grids: box grids, grids from given node positions (terrain), and the
// recognition of a mesh read from a file as one structured block.
//
// Numbering (every grid built here): vertex (i,j,k) is i + (nx+1)*(j + (ny+1)*k), hex
// (i,j,k) is i + nx*(j + ny*k) (i fastest); hex corners are in VTK order with corner 1
// along +i, 3 along +j, 4 along +k, so a grid whose positions increase with i, j, k has
// positive volumes. Every grid carries the hex attribute "ijk" (3 int32 per hex).
#pragma once

#include <array>
#include <optional>
#include <span>
#include <vector>

#include "hexdual/core/geometry.hpp"
#include "hexdual/core/hex_mesh.hpp"

namespace hexdual {

using GridDims = std::array<int, 3>;

/// Vertex index of lattice point (i,j,k) in a grid of `dims` cells.
[[nodiscard]] constexpr std::uint32_t grid_vertex(const GridDims& dims, int i, int j, int k) {
  return static_cast<std::uint32_t>(i) +
         static_cast<std::uint32_t>(dims[0] + 1) *
             (static_cast<std::uint32_t>(j) + static_cast<std::uint32_t>(dims[1] + 1) * static_cast<std::uint32_t>(k));
}
/// Hex index of cell (i,j,k).
[[nodiscard]] constexpr std::uint32_t grid_hex(const GridDims& dims, int i, int j, int k) {
  return static_cast<std::uint32_t>(i) +
         static_cast<std::uint32_t>(dims[0]) *
             (static_cast<std::uint32_t>(j) + static_cast<std::uint32_t>(dims[1]) * static_cast<std::uint32_t>(k));
}

/// A grid of dims[0] x dims[1] x dims[2] cells whose (dims+1)^3-style lattice points are
/// given in grid_vertex order. Throws Error on non-positive dims, a wrong point count, or
/// more vertices/hexes than 32-bit ids hold.
[[nodiscard]] HexMesh structured_grid(const GridDims& dims, std::vector<Vec3> points);

/// An axis-aligned box [origin, origin + extent] split into dims cells (extent > 0).
[[nodiscard]] HexMesh box_grid(const GridDims& dims, Vec3 extent = {1, 1, 1}, Vec3 origin = {0, 0, 0});
/// The same with the cell size given instead of the extent.
[[nodiscard]] HexMesh box_grid_spacing(const GridDims& dims, Vec3 spacing, Vec3 origin = {0, 0, 0});

/// If the mesh is one structured block (isomorphic to a box grid: every hex a cell, every
/// lattice point one vertex), its cell counts along the three block directions, else
/// nullopt. O(n): a mesh numbered as structured_grid numbers it (hex attribute "ijk",
/// vertices and corners in grid order, as `hexdual grid` writes it) is recognised from
/// that numbering at once; any other walks from a corner hex along the three directions
/// across half-faces and checks every hex's corners against the lattice. The directions are matched to
/// the coordinate axes when the geometry allows (so a box grid read back gives its own
/// dims), otherwise dims are known up to axis order.
[[nodiscard]] std::optional<GridDims> recognise_structured(const HexMesh& mesh);

/// The dims when the mesh is numbered as structured_grid numbers it (hex attribute "ijk",
/// vertex ids grid_vertex(ijk + corner), corners along the grid's axes): then hex h is
/// cell ijk(h) with its own corners in the grid's VTK order, and no structured_block copy
/// is needed. nullopt otherwise (the mesh may still be a structured block). O(n).
[[nodiscard]] std::optional<GridDims> numbered_as_grid(const HexMesh& mesh);

/// A structured block seen as a grid: for each cell (i,j,k), in grid_hex order, the mesh
/// hex that fills it and that hex's vertices at the cell's lattice corners, in VTK order
/// of the block's axes (corner c at (i,j,k) + kCornerCoords[c]). Axes are matched to the
/// coordinate axes as recognise_structured does (so dims are its dims), and the corner
/// lists keep the hexes' own orientation. A box_grid gives hex[id] == id and corners ==
/// its own cells. nullopt when the mesh is not one structured block.
struct StructuredBlock {
  GridDims dims{};
  // Huge-page storage (huge_alloc.hpp): per-cell arrays of a big grid on fresh 4 KiB
  // pages cost more to touch than to fill.
  detail::BigVector<std::uint32_t> hex;  ///< per cell: the hex id
  detail::BigVector<HexCell> corners;    ///< per cell: vertex ids in the grid's VTK order
};
[[nodiscard]] std::optional<StructuredBlock> structured_block(const HexMesh& mesh);

/// recognise_structured, and on success stores the hex attribute "ijk" (3 int32 per hex,
/// replacing an existing one) in the recognised directions.
std::optional<GridDims> assign_structured_ijk(HexMesh& mesh);

}  // namespace hexdual
