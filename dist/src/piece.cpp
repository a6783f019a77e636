// make_piece (piece.hpp): the owned cells' templates, nodes named by half-lattice keys.
//
// Speed (issue 25: >= 5 M output hexes/s per rank): what does not depend on the cell is
// found once per mask (PlacedCell: each template point's half-lattice offset and the
// entity it lies on, the hexes' corners as template points, the 1-to-8 children's
// reordered along the lattice axes), the output arrays are sized exactly before they are
// filled (a first pass numbers the nodes in first-use order), and a node's position and
// key are computed once, by the first cell that uses it.
#include "hexdual/dist/piece.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <memory>

#include "hexdual/core/detail/huge_alloc.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/hex_tables.hpp"
#include "hexdual/refine/half_lattice.hpp"
#include "hexdual/refine/plan.hpp"

#include "placed_cells.hpp"

namespace hexdual::dist {

namespace {

using refine::Cell;
using refine::EdgeMask;

using impl::PlacedCell;
using impl::PlacedCells;

/// The piece of the cells `owned` (grid_hex ids, ascending), cell_of(h) each one's lattice
/// cell, mask_of(h, c) its mask, corners_of(h, c) its corners.
template <class CellOf, class MaskOf, class CornersOf>
Piece build_piece(const GridDims& dims, std::span<const std::uint32_t> owned, CellOf cell_of, MaskOf mask_of, CornersOf corners_of) {
  Piece out;
  if (owned.empty()) return out;
  PlacedCells placed;
  // Local ids by key over the half-lattice box of the owned cells: dense, as the cells of
  // one rank's stretch of the space-filling curve fill their box well. Sizes first.
  std::array<std::int64_t, 3> lo{std::numeric_limits<std::int64_t>::max(), std::numeric_limits<std::int64_t>::max(),
                                 std::numeric_limits<std::int64_t>::max()},
      hi{-1, -1, -1};
  std::size_t n_hexes = 0;
  for (std::uint32_t h : owned) {
    const Cell c = cell_of(h);
    for (std::size_t a = 0; a < 3; ++a) {
      lo[a] = std::min<std::int64_t>(lo[a], 2 * std::int64_t{c[a]});
      hi[a] = std::max<std::int64_t>(hi[a], 2 * std::int64_t{c[a]} + 2);
    }
    n_hexes += placed(mask_of(h, c), h).hexes.size();
  }
  const std::array<std::int64_t, 3> ext{hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1};
  // On huge pages (detail::BigVector: 1 fault per 2 MiB; 68 MB at 128^3 on one rank): its
  // block, kept for reuse when freed, is for the caller to hand back (release_retained_memory).
  detail::BigVector<std::uint32_t> local(static_cast<std::size_t>(ext[0] * ext[1] * ext[2]), kInvalidIndex);
  const auto sx = static_cast<std::size_t>(ext[0]), sxy = static_cast<std::size_t>(ext[0] * ext[1]);
  auto base_of = [&](const Cell& c) {  // the local slot of the cell's lowest half-lattice point
    return static_cast<std::size_t>(2 * std::int64_t{c[0]} - lo[0]) + sx * static_cast<std::size_t>(2 * std::int64_t{c[1]} - lo[1]) +
           sxy * static_cast<std::size_t>(2 * std::int64_t{c[2]} - lo[2]);
  };
  auto slot_of = [&](std::size_t base, const templates::LatticePoint& q) {
    return base + static_cast<std::size_t>(q[0]) + sx * static_cast<std::size_t>(q[1]) + sxy * static_cast<std::size_t>(q[2]);
  };
  // Pass 1: the nodes numbered in the order their first hex uses them.
  std::uint32_t n_points = 0;
  for (std::uint32_t h : owned) {
    const Cell c = cell_of(h);
    const PlacedCell& pc = placed(mask_of(h, c), h);
    const std::size_t base = base_of(c);
    for (const templates::LatticePoint& q : pc.offset) {
      std::uint32_t& slot = local[slot_of(base, q)];
      if (slot == kInvalidIndex) slot = n_points++;
    }
  }
  out.reserve(n_points, n_hexes);
  // Pass 2: the same order; a node is new when its id is the next point's.
  std::vector<std::uint32_t> ids;
  for (std::uint32_t h : owned) {
    const Cell c = cell_of(h);
    const PlacedCell& pc = placed(mask_of(h, c), h);
    const std::size_t base = base_of(c);
    ids.resize(pc.offset.size());
    bool have_corners = false;
    HexPoints hp{};
    for (std::size_t i = 0; i < pc.offset.size(); ++i) {
      const templates::LatticePoint& q = pc.offset[i];
      const std::uint32_t id = local[slot_of(base, q)];
      ids[i] = id;
      if (id != out.points.size()) continue;
      if (!have_corners) {
        hp = corners_of(h, c);
        have_corners = true;
      }
      out.points.push_back(refine::node_position(hp, pc.on[i]));
      out.keys.push_back(half_lattice_key(dims, 2 * std::int64_t{c[0]} + q[0], 2 * std::int64_t{c[1]} + q[1], 2 * std::int64_t{c[2]} + q[2]));
    }
    for (const HexCell& tc : pc.hexes) {
      HexCell cell{};
      for (std::size_t k = 0; k < 8; ++k) cell[k] = ids[tc[k]];
      out.cells.push_back(cell);
      out.level.push_back(pc.level);
      out.template_id.push_back(pc.template_id);
      out.source_cell.push_back(static_cast<std::int32_t>(h));
    }
  }
  return out;
}

}  // namespace

Piece make_piece(const refine::LatticeMesh& lm, const refine::RefinementPlan& plan, std::span<const std::uint32_t> owned) {
  const HexMesh& in = lm.mesh;
  if (lm.resolution != 0) throw refine::RefineError("dist: one level of a structured grid only (the lattice is at resolution " +
                                                    std::to_string(lm.resolution) + ")");
  if (plan.mask.size() != in.n_hexes()) throw refine::RefineError("dist: the plan is for another mesh");
  if (!plan.blocks.empty())
    throw refine::RefineError("dist: concave zones (block templates) are not refined in parallel yet");
  for (std::uint32_t h : owned)
    if (h >= in.n_hexes()) throw Error("dist: owned hex " + std::to_string(h) + " is not in the mesh");
  return build_piece(
      lm.base_dims, owned, [&](std::uint32_t h) { return lm.cell[h]; }, [&](std::uint32_t h, const Cell&) { return plan.mask[h]; },
      [&](std::uint32_t h, const Cell&) { return in.hex_points(HexId(h)); });
}

Piece make_piece(const GridDims& dims, const refine::CellCorners& corners, std::span<const EdgeMask> window_mask,
                 const refine::CellBox& window, std::span<const std::uint32_t> owned) {
  if (window_mask.size() != static_cast<std::size_t>(window.volume()))
    throw Error("dist: " + std::to_string(window_mask.size()) + " masks for window " + window.str() + " of " +
                std::to_string(window.volume()) + " cells");
  const auto nx = static_cast<std::uint32_t>(dims[0]), nxy = nx * static_cast<std::uint32_t>(dims[1]);
  auto cell_of = [&](std::uint32_t h) {
    return Cell{static_cast<std::int32_t>(h % nx), static_cast<std::int32_t>((h % nxy) / nx), static_cast<std::int32_t>(h / nxy)};
  };
  for (std::uint32_t h : owned)
    if (!window.contains(cell_of(h)))
      throw Error("dist: owned cell " + std::to_string(h) + " is outside the planned window " + window.str());
  return build_piece(
      dims, owned, cell_of, [&](std::uint32_t, const Cell& c) { return window_mask[window.offset(c)]; },
      [&](std::uint32_t, const Cell& c) { return corners(c); });
}

}  // namespace hexdual::dist
