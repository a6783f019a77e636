// The lattice view refinement works on: a hex mesh whose finest cells are known as cells
// of a regular lattice, so that regions, URZ boxes, sheets and rows are boxes and planes
// of integer lattice coordinates.
//
// Resolution r: a lattice cell is 2^-r of an input grid cell along each axis; the
// domain is base_dims * 2^r lattice cells. At r = 0 every hex of a structured grid is a
// lattice cell; after a refinement the cells of the 1-to-8 templates (the URZ) are the
// lattice cells of resolution r + 1 and every other hex (transition templates, untouched
// coarser cells) is not a cell of the finest lattice.
//
// Invariant: a hex that is a lattice cell lists its corners in VTK order along the lattice
// axes (corner c at cell + kCornerCoords[c]), so its local edge e is parallel to lattice
// axis e / 4 and its local face f is normal to axis f / 2.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <unordered_map>
#include <vector>

#include "hexdual/core/grid.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/hex_tables.hpp"

namespace hexdual::refine {

using Cell = std::array<std::int32_t, 3>;

/// A box of lattice cells, inclusive index ranges lo..hi along each axis.
struct CellBox {
  Cell lo{0, 0, 0}, hi{-1, -1, -1};

  [[nodiscard]] bool empty() const { return hi[0] < lo[0] || hi[1] < lo[1] || hi[2] < lo[2]; }
  [[nodiscard]] std::int64_t size(int a) const { return std::int64_t{hi[a]} - lo[a] + 1; }
  [[nodiscard]] std::int64_t volume() const { return empty() ? 0 : size(0) * size(1) * size(2); }
  [[nodiscard]] bool contains(const Cell& c) const {
    return c[0] >= lo[0] && c[0] <= hi[0] && c[1] >= lo[1] && c[1] <= hi[1] && c[2] >= lo[2] && c[2] <= hi[2];
  }
  /// Position of cell c (inside the box) in an array over the box's cells, x fastest.
  [[nodiscard]] std::size_t offset(const Cell& c) const {
    return static_cast<std::size_t>(c[0] - lo[0]) +
           static_cast<std::size_t>(size(0)) *
               (static_cast<std::size_t>(c[1] - lo[1]) + static_cast<std::size_t>(size(1)) * static_cast<std::size_t>(c[2] - lo[2]));
  }
  /// This box grown by d cells on every side (not clipped).
  [[nodiscard]] CellBox grown(int d) const {
    return {{lo[0] - d, lo[1] - d, lo[2] - d}, {hi[0] + d, hi[1] + d, hi[2] + d}};
  }
  [[nodiscard]] CellBox clipped(const GridDims& dims) const;
  [[nodiscard]] bool intersects(const CellBox& o) const;
  /// The smallest box holding both.
  [[nodiscard]] CellBox joined(const CellBox& o) const;
  /// "i0-i1,j0-j1,k0-k1" (the box: SPEC form).
  [[nodiscard]] std::string str() const;
  friend bool operator==(const CellBox&, const CellBox&) = default;
};

inline constexpr std::int32_t kNoCell = -1;

/// The corners of input cell c of a structured grid, corner k at lattice point
/// c + hex::kCornerCoords[k] (VTK order along the grid's axes: the invariant below), for
/// the planning that needs no HexMesh of the grid (window_plan.hpp).
using CellCorners = std::function<HexPoints(const Cell& c)>;
/// Cell c's corners from a function of the grid's lattice points, point(i, j, k).
template <class Point>
[[nodiscard]] HexPoints cell_corners(const Cell& c, const Point& point) {
  HexPoints hp{};
  for (std::size_t k = 0; k < 8; ++k) {
    const auto& d = hex::kCornerCoords[k];
    hp[k] = point(std::int64_t{c[0]} + d[0], std::int64_t{c[1]} + d[1], std::int64_t{c[2]} + d[2]);
  }
  return hp;
}

/// A hex mesh under refinement with its finest lattice.
struct LatticeMesh {
  HexMesh mesh;
  GridDims base_dims{};  ///< cell counts of the input grid
  int resolution = 0;    ///< finest lattice: 2^resolution cells per input cell and axis
  /// Per hex: its cell of the finest lattice, or {kNoCell, ..} if it is none (huge-page
  /// storage, as the mesh's arrays).
  detail::BigVector<Cell> cell;
  /// The domain in cells of the finest lattice: base_dims * 2^resolution.
  [[nodiscard]] GridDims dims() const {
    return {base_dims[0] << resolution, base_dims[1] << resolution, base_dims[2] << resolution};
  }
  [[nodiscard]] bool is_cell(HexId h) const { return cell[h.idx()][0] != kNoCell; }

  /// The hex filling lattice cell c, or an invalid id (no such cell of the finest lattice).
  [[nodiscard]] HexId hex_at(const Cell& c) const {
    // Inline: planning and instantiation look cells up by the million.
    if (!bounds_.contains(c)) return HexId();
    if (dense_.empty()) return sparse_hex_at(c);
    const std::uint32_t h = dense_[bounds_.offset(c)];
    return h == kInvalidIndex ? HexId() : HexId(h);
  }
  /// Rebuilds the cell -> hex index (after `cell` changed).
  void index_cells();
  /// Number of hexes that are cells of the finest lattice.
  [[nodiscard]] std::size_t n_cells() const { return n_cells_; }
  /// Bounding box of the finest lattice's cells.
  [[nodiscard]] const CellBox& cell_bounds() const { return bounds_; }

 private:
  [[nodiscard]] HexId sparse_hex_at(const Cell& c) const;

  CellBox bounds_;
  std::size_t n_cells_ = 0;
  detail::BigVector<std::uint32_t> dense_;  // over bounds_, when compact enough (huge pages)
  std::unordered_map<std::uint64_t, std::uint32_t> sparse_;
};

/// The lattice view of a structured grid (resolution 0). The grid is recognised as one
/// structured block (core/grid.hpp: structured_block); when its hexes do not already list
/// their corners along the grid's axes, the mesh is rebuilt with cells that do (hex ids
/// are kept: hex h of the result is hex h of the input, its attributes carried).
/// Throws Error naming `what` (e.g. the file) when the mesh is not one structured block.
[[nodiscard]] LatticeMesh lattice_of_grid(HexMesh grid, const std::string& what = "the mesh");

}  // namespace hexdual::refine
