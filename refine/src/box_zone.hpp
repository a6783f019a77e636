// Internal to refine/: the box planner, the sheet rule's fast path for a zone that is a
// box (sheet_rule.hpp: the rule and its steps, ZoneRegion): it marks by lattice position
// where it can, and finds the U-turn hexes from the rows' planes and the region's ring
// instead of the kernel's incidences. plan_refinement (plan.cpp) tries the six orders per
// zone with it and keeps one.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "hexdual/refine/plan.hpp"

#include "marker.hpp"

namespace hexdual::refine::impl {

/// The six family orders in the order ties are broken: xyz, xzy, yxz, yzx, zxy, zyx.
inline constexpr std::array<std::array<int, 3>, 6> kOrders{{{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};

/// One box zone planned with one order: its record, its output hexes and lowest template
/// quality (on the unit cube), the hexes around the URZ with their masks (for the
/// templates' quality as placed), and whether its pairing holds (else plan_refinement
/// reports the pairing problem).
struct ZoneResult {
  Zone zone;
  std::size_t hexes = 0;        // SIZE_MAX when some mask has no template
  double min_quality = 1;
  std::vector<std::pair<std::uint32_t, EdgeMask>> shell;  // hexes outside the URZ with a split edge
  bool pairing_ok = true;
};


/// The box of cells a zone's marks can reach: every hex this zone marks lies within two
/// cells of B (slabs in R, R at most one cell beyond B, U-turn hexes hold a node of R's
/// boundary). When that box is all cells of the finest lattice (always at level 1), they
/// are found by their cells, in cell order; otherwise (coarser hexes there) through the
/// kernel's vertex -> hex incidences.
struct ZoneNear {
  CellBox box;
  bool all_lattice = false;
};
/// B's near box (B grown by two, clipped to the domain), and whether it is all cells of
/// the finest lattice.
[[nodiscard]] ZoneNear near_of(const LatticeMesh& lm, const CellBox& B);

/// plan_zone's marks in the plan's Marker, over the mesh's edge ids: the final marking,
/// and the trials of zones whose near box holds hexes that are no lattice cells.
struct GlobalMarks {
  Marker& mk;
  void mark(const Cell&, HexId h, int e, std::uint32_t tok) { mk.mark(h, e, tok); }
  [[nodiscard]] std::uint32_t owner(const Cell&, HexId h, int e) const { return mk.owner(h, e); }
};

/// plan_zone's trial marks of one zone whose near box is all lattice cells: one byte per
/// lattice edge of that box, found by position. No edge-id loads and an array that stays
/// in cache, where the Marker touches the kernel's per-hex edge list and an array over all
/// the mesh's edges for each mark: the six trial orders cost a fraction of the marking
/// that is kept. Holds one zone's marks at a time (a trial sees no other zone's marks, so
/// which family split an edge does not matter to it, only that one did).
class NearMarks {
 public:
  explicit NearMarks(const CellBox& near)
      : lo_(near.lo),
        nx_(static_cast<std::size_t>(near.size(0)) + 1),
        nxy_(nx_ * (static_cast<std::size_t>(near.size(1)) + 1)),
        npts_(nxy_ * (static_cast<std::size_t>(near.size(2)) + 1)),
        split_(3 * npts_, 0),
        point_stamp_(npts_, 0) {
    // Local edge e of a lattice cell is parallel to axis e / 4, from its corner
    // kEdgeCorners[e][0] (the lower end) on: its index is the cell's point index plus a
    // constant per e.
    for (int e = 0; e < hex::kEdges; ++e) {
      const auto& k = hex::kCornerCoords[static_cast<std::size_t>(hex::kEdgeCorners[static_cast<std::size_t>(e)][0])];
      edge_offset_[static_cast<std::size_t>(e)] = static_cast<std::size_t>(e / 4) * npts_ + static_cast<std::size_t>(k[0]) +
                                                  nx_ * static_cast<std::size_t>(k[1]) + nxy_ * static_cast<std::size_t>(k[2]);
    }
  }
  void mark(const Cell& c, HexId, int e, std::uint32_t) { split_[point_index(c) + edge_offset_[static_cast<std::size_t>(e)]] = 1; }
  /// The split edges of cell c (all of this zone's).
  [[nodiscard]] EdgeMask mask_of(const Cell& c) const {
    const std::uint8_t* base = split_.data() + point_index(c);
    unsigned m = 0;
    for (std::size_t e = 0; e < 12; ++e) m |= (base[edge_offset_[e]] != 0 ? 1u : 0u) << e;
    return static_cast<EdgeMask>(m);
  }
  /// True the first time lattice point p is seen under `stamp` (new_stamp()).
  bool first_visit(const Cell& p, std::uint32_t stamp) {
    std::uint32_t& s = point_stamp_[point_index(p)];
    if (s == stamp) return false;
    s = stamp;
    return true;
  }
  std::uint32_t new_stamp() { return ++stamp_; }
  /// Undoes every mark (the next trial order starts clean).
  void clear() { std::fill(split_.begin(), split_.end(), std::uint8_t{0}); }

 private:
  [[nodiscard]] std::size_t point_index(const Cell& p) const {
    return static_cast<std::size_t>(p[0] - lo_[0]) + nx_ * static_cast<std::size_t>(p[1] - lo_[1]) +
           nxy_ * static_cast<std::size_t>(p[2] - lo_[2]);
  }
  Cell lo_;
  std::size_t nx_, nxy_, npts_;
  std::array<std::size_t, 12> edge_offset_{};
  std::vector<std::uint8_t> split_;  // per lattice edge of the box: 1 if split
  std::vector<std::uint32_t> point_stamp_;
  std::uint32_t stamp_ = 0;
};


/// The lowest scaled Jacobian of placement p's hexes placed in the hex with corners hp
/// (its points at the trilinear map of the template's uvw): the templates' quality as
/// placed, by which plan_refinement and order_box_zones (window_plan.hpp) break ties.
[[nodiscard]] double placed_quality(const HexPoints& hp, const templates::Placement& p);

/// Marks zone B's sheets with the family order `order` (zone_index its index in the plan;
/// into `marks`: the plan's Marker through GlobalMarks, or a trial's NearMarks when
/// nz.all_lattice), by the rule (sheet_rule.hpp mark_sheets over a BoxRegion), and
/// computes the masks of the hexes around its URZ. `mk` is the plan's Marker (its stamps
/// and, for non-lattice neighbourhoods, its touched list and the kernel's incidences are
/// used). Throws Error when a family's region leaves the finest lattice.
template <class Marks>
[[nodiscard]] ZoneResult plan_zone(const LatticeMesh& lm, const CellBox& B, const ZoneNear& nz, std::size_t zone_index,
                                   const std::array<int, 3>& order, Marker& mk, Marks& marks);

}  // namespace hexdual::refine::impl
