// Internal to dist/: what one split mask's template puts into a hex, found once per mask
// (make_piece's cells at level 1, and the last level's hexes of several: dist_levels.cpp).
#pragma once

#include <algorithm>
#include <array>
#include <memory>
#include <vector>

#include "hexdual/core/error.hpp"
#include "hexdual/core/hex_tables.hpp"
#include "hexdual/refine/half_lattice.hpp"
#include "hexdual/refine/plan.hpp"

namespace hexdual::dist::impl {

using refine::EdgeMask;

/// What one mask's template puts into a cell, in the cell's half-lattice offsets.
struct PlacedCell {
  std::vector<templates::LatticePoint> offset;  // per template point: its half-lattice offset in {0,1,2}^3
  std::vector<refine::NodeRef> on;              // per template point: the entity of the parent it lies on
  std::vector<HexCell> hexes;                   // corners as template points, in the order one process lists them
  std::int32_t level = 0, template_id = 0;      // the hexes' cell data
};

/// PlacedCell per mask, made on first use (4096 masks at most, a few dozen in a plan).
class PlacedCells {
 public:
  const PlacedCell& operator()(EdgeMask m, std::uint32_t h) {
    std::unique_ptr<PlacedCell>& slot = cache_[m & templates::kAllEdges];
    if (!slot) slot = make(m, h);
    return *slot;
  }

 private:
  static std::unique_ptr<PlacedCell> make(EdgeMask m, std::uint32_t h) {
    auto out = std::make_unique<PlacedCell>();
    if (m == 0) {  // an unchanged cell: its corners, as one hex
      HexCell c{};
      for (std::size_t k = 0; k < 8; ++k) {
        const auto& d = hex::kCornerCoords[k];
        out->offset.push_back({2 * d[0], 2 * d[1], 2 * d[2]});
        out->on.push_back({refine::On::Corner, static_cast<std::int8_t>(k)});
        c[k] = static_cast<std::uint32_t>(k);
      }
      out->hexes.push_back(c);
      return out;
    }
    const templates::Placement* p = refine::refinement_table().find(m);
    if (!p) throw refine::RefineError("refine: hex " + std::to_string(h) + " has split mask " +
                                      templates::to_bits(templates::SplitPattern(m)) + ", which no template fills");
    out->level = 1;
    out->template_id = static_cast<std::int32_t>(p->index) + 1;
    out->offset = p->local;
    for (const templates::LatticePoint& q : p->local) out->on.push_back(refine::classify(q));
    for (const HexCell& tc : p->hexes) {
      HexCell cell = tc;
      if (m == templates::kAllEdges) {
        // A child of the URZ lists its corners along the lattice axes, as one process
        // does (the finest lattice's invariant): corner k at its lowest point + kCornerCoords[k].
        templates::LatticePoint low{2, 2, 2};
        for (std::uint32_t v : tc)
          for (std::size_t a = 0; a < 3; ++a) low[a] = std::min(low[a], p->local[v][a]);
        for (std::size_t k = 0; k < 8; ++k) {
          const templates::LatticePoint want{low[0] + hex::kCornerCoords[k][0], low[1] + hex::kCornerCoords[k][1],
                                             low[2] + hex::kCornerCoords[k][2]};
          const auto it = std::find_if(tc.begin(), tc.end(), [&](std::uint32_t v) { return p->local[v] == want; });
          if (it == tc.end()) throw Error("dist: the 1-to-8 template's hexes are not the 8 octants");
          cell[k] = *it;
        }
      }
      out->hexes.push_back(cell);
    }
    return out;
  }
  std::array<std::unique_ptr<PlacedCell>, std::size_t{1} << hex::kEdges> cache_;
};

}  // namespace hexdual::dist::impl
