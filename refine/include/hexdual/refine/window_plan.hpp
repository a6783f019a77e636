// Planning a window of a structured grid without the grid (issue 25: each rank of the
// distributed refinement plans only the cells it owns). For box zones on an input grid
// (resolution 0), a cell's split mask is a function of its lattice position, the zone
// boxes and each zone's family order: plan_refinement marks a box zone by lattice position
// (box_zone.hpp, NearMarks), and closure keeps the zones' near boxes (a box grown by two
// cells, clipped to the domain) disjoint ("merge"), so only the zone whose near box holds
// a cell marks its edges. So:
//
//   order_box_zones   chooses each zone's order as plan_refinement does (the fewest output
//                     hexes over the six orders, by position; ties broken by the lowest
//                     scaled Jacobian of the templates as placed in the zone's transition
//                     hexes, read from `corners`; then the first of xyz, xzy, yxz, yzx,
//                     zxy, zyx). Needs the corners of the shell cells only (within two
//                     cells of a zone), which any process can generate for a --grid or
//                     --dem grid, so every rank chooses the same orders without talking.
//   window_masks      the masks of any box of cells, from the zones and their orders.
//
// Margin: none. A window's masks need no cell outside it: each zone whose near box meets
// the window is marked whole (its pairing and rows depend on its full extent, not on the
// window), by position over its near box, and only the window's cells are read. A rank
// whose window is its owned cells' bounding box has every mask its piece needs (the
// piece's nodes are keyed on the half lattice, so ghost cells need no mask).
//
// Cost: per zone meeting the window, its near box's lattice points (7 B each: the trial
// marks) and cells (16 B each: the cells' index the box planner looks hexes up by); its
// surface's time. Nothing over the whole grid.
#pragma once

#include <array>
#include <span>
#include <vector>

#include "hexdual/core/geometry.hpp"
#include "hexdual/refine/plan.hpp"
#include "hexdual/refine/region.hpp"

namespace hexdual::refine {

/// The closure's URZ boxes of `regions` on a grid of `dims` cells whose cells have these
/// corners, with no HexMesh: the marks (mark_region's corners form: field: refused) and
/// closure (close_region; with `concave`, close_region_concave, whose concave zones are
/// refused: RefineError naming the zone, which -o .pvtu does not refine) on a lattice view
/// of the cells alone (17 B per cell, freed on return). The same boxes, report and
/// Errors as close_region(start_refinement(grid), mark_region(...), ...) on the grid.
[[nodiscard]] std::vector<CellBox> grid_closure(const GridDims& dims, std::span<const RegionSpec> regions,
                                                const CellCorners& corners, bool allow_growth, bool concave,
                                                ClosureReport& report);

/// Closure to boxes only, on any lattice view (grid_closure's second half): close_region,
/// or with `concave` close_region_concave refusing a concave zone as grid_closure does.
[[nodiscard]] std::vector<CellBox> close_to_boxes(const LatticeMesh& lm, std::span<const char> marked, bool allow_growth,
                                                  bool concave, ClosureReport& report);

/// The box zones of one level with their family orders.
struct BoxZones {
  GridDims dims{};                       ///< the grid, in cells
  std::vector<CellBox> urz;              ///< the zones (closure's boxes)
  std::vector<std::array<int, 3>> order; ///< per zone: its families' axes f1, f2, f3
  std::vector<CellBox> near;             ///< per zone: urz grown by 2, clipped to the grid
  std::vector<std::size_t> output_hexes; ///< per zone: the hexes its templates make (SIZE_MAX: a mask no template fills)
};

/// Each zone's order: options.order if given, else the order plan_refinement(lm, zones,
/// options) chooses on the grid whose cells have these corners (the same order; placed
/// qualities within 1e-12 count as tied, as there). Preconditions (Error otherwise): every
/// zone non-empty and inside a grid of `dims` cells (each > 0), the zones' near boxes
/// pairwise disjoint (close_region's postcondition). `corners` is called for the cells
/// within two cells of a zone, and only when orders tie on the fewest hexes.
[[nodiscard]] BoxZones order_box_zones(const GridDims& dims, std::span<const CellBox> zones, const CellCorners& corners,
                                       const PlanOptions& options = {});

/// The masks of the cells of `window` (a box inside the grid, Error otherwise), in
/// window.offset(c) order (x fastest): plan_refinement's mask of each cell for these
/// zones and orders (kAllEdges inside a zone, 0 away from every zone).
[[nodiscard]] std::vector<EdgeMask> window_masks(const BoxZones& zones, const CellBox& window);

}  // namespace hexdual::refine
