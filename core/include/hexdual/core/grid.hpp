// Structured hex grids: box grids, grids from given node positions (terrain), and the
// recognition of a mesh read from a file as one structured block.
//
// Numbering (every grid built here): vertex (i,j,k) is i + (nx+1)*(j + (ny+1)*k), hex
// (i,j,k) is i + nx*(j + ny*k) (i fastest); hex corners are in VTK order with corner 1
// along +i, 3 along +j, 4 along +k, so a grid whose positions increase with i, j, k has
// positive volumes. Every grid carries the hex attribute "ijk" (3 int32 per hex).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <optional>
#include <span>
#include <vector>

#include "hexdual/core/geometry.hpp"
#include "hexdual/core/hex_mesh.hpp"

namespace hexdual {

using GridDims = std::array<int, 3>;

/// A cell (i, j, k) of a lattice (refine/'s Cell is the same type).
using GridCell = std::array<std::int32_t, 3>;

/// The cells of the box lo..hi of lattice cells (inclusive), i fastest, then j, then k: for
/// a whole grid (grid_cells) that is grid_hex order. For range-for with a structured
/// binding: `for (const auto& [i, j, k] : grid_cells(dims))`. Empty when hi < lo on an
/// axis. No storage: the iterator is the cell; its ++ steps i and carries into j and k.
class CellRange {
 public:
  /// The end: the layer above the box.
  struct sentinel {
    std::int32_t k_end = 0;
  };
  class iterator {
   public:
    using value_type = GridCell;
    using difference_type = std::ptrdiff_t;
    using iterator_concept = std::forward_iterator_tag;
    constexpr iterator() = default;
    /// At cell c of the box lo..hi (only lo[0], lo[1], hi[0], hi[1] are needed to step).
    constexpr iterator(GridCell c, const GridCell& lo, const GridCell& hi)
        : c_(c), lo0_(lo[0]), hi0_(hi[0]), lo1_(lo[1]), hi1_(hi[1]) {}
    constexpr const GridCell& operator*() const { return c_; }
    constexpr iterator& operator++() {
      if (++c_[0] > hi0_) {
        c_[0] = lo0_;
        if (++c_[1] > hi1_) {
          c_[1] = lo1_;
          ++c_[2];
        }
      }
      return *this;
    }
    constexpr iterator operator++(int) {
      iterator old = *this;
      ++*this;
      return old;
    }
    friend constexpr bool operator==(const iterator& a, const iterator& b) { return a.c_ == b.c_; }
    /// The loop's test: past the box once the layer index leaves it (one compare).
    friend constexpr bool operator==(const iterator& a, sentinel b) { return a.c_[2] == b.k_end; }

   private:
    GridCell c_{};
    std::int32_t lo0_ = 0, hi0_ = 0, lo1_ = 0, hi1_ = 0;
  };

  constexpr CellRange(GridCell lo, GridCell hi) : lo_(lo), hi_(hi) {}
  [[nodiscard]] constexpr bool empty() const { return hi_[0] < lo_[0] || hi_[1] < lo_[1] || hi_[2] < lo_[2]; }
  [[nodiscard]] constexpr iterator begin() const {
    return iterator(lo_, lo_, hi_);  // an empty box: at the sentinel already (k_end == lo[2])
  }
  [[nodiscard]] constexpr sentinel end() const { return {empty() ? lo_[2] : hi_[2] + 1}; }
  /// The number of cells.
  [[nodiscard]] constexpr std::size_t size() const {
    return empty() ? 0
                   : static_cast<std::size_t>(hi_[0] - lo_[0] + 1) * static_cast<std::size_t>(hi_[1] - lo_[1] + 1) *
                         static_cast<std::size_t>(hi_[2] - lo_[2] + 1);
  }

 private:
  GridCell lo_, hi_;
};

/// The cells of a grid of `dims` cells, in grid_hex order.
[[nodiscard]] constexpr CellRange grid_cells(const GridDims& dims) {
  return CellRange({0, 0, 0}, {dims[0] - 1, dims[1] - 1, dims[2] - 1});
}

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
/// Lattice point (i, j, k) of box_grid_spacing's grid: origin + (i, j, k) * spacing, the one
/// arithmetic for it (a process generating only some of the points gets the same bits).
[[nodiscard]] inline Vec3 box_grid_point(Vec3 spacing, Vec3 origin, std::int64_t i, std::int64_t j, std::int64_t k) {
  return {origin.x + static_cast<double>(i) * spacing.x, origin.y + static_cast<double>(j) * spacing.y,
          origin.z + static_cast<double>(k) * spacing.z};
}
/// box_grid's cell size: extent / dims per axis.
[[nodiscard]] inline Vec3 box_grid_cell_size(const GridDims& dims, Vec3 extent) {
  return {extent.x / dims[0], extent.y / dims[1], extent.z / dims[2]};
}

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
