// Internal to refine/: what the concave planners (concave_prism.cpp, concave_notch.cpp)
// share: the block library's templates by name, their outer edges as placed, the masks of
// the one-hex templates around a zone, and how a zone's plan starts and is refused.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "hexdual/core/hex_tables.hpp"

#include "cell_set.hpp"
#include "concave.hpp"
#include "marker.hpp"

namespace hexdual::refine::impl {

/// The block library's template `name` (Error if it has none).
[[nodiscard]] const templates::BlockTemplate& library_block(const char* name);

/// A unit edge on the template's outer faces (those normal to the axes it is fitted on),
/// and whether the template splits it (has a node at its midpoint).
struct OuterEdge {
  std::array<int, 3> p;  ///< lower end, block units
  int axis;
  bool split;
};
/// The outer edges of `t` on its faces normal to the axes `outer_axes` says.
[[nodiscard]] std::vector<OuterEdge> make_outer_edges(const templates::BlockTemplate& t, std::array<bool, 3> outer_axes);

/// The lattice edge of a block's outer edge under placement bp: a hex of `cells` holding
/// it and its local edge (hex invalid when none of them holds it).
[[nodiscard]] std::pair<HexId, int> placed_edge(const LatticeMesh& lm, const BlockPlacement& bp, const OuterEdge& oe,
                                                std::span<const std::uint32_t> cells);

/// The output hexes of the one-hex templates around U (every hex holding an edge marked
/// since `first_touched`, outside U and the blocks), their lowest template quality, and
/// how many have a mask no template fills.
struct Shell {
  std::size_t hexes = 0;
  double min_quality = 1;
  std::size_t unfillable = 0;
};
template <class Blocks>
Shell shell_hexes(const LatticeMesh& lm, Marker& mk, std::size_t first_touched, const CellSet& U, const Blocks& block_cell) {
  Shell out;
  const std::uint32_t hs = mk.new_stamp();
  auto& hstamp = mk.hstamp();
  const auto& table = refinement_table();
  const auto& tq = template_quality();
  for (std::size_t i = first_touched; i < mk.n_touched(); ++i)
    for (std::uint32_t hh : lm.mesh.vertex_hexes(mk.touched_vertex(i))) {
      if (hstamp[hh] == hs) continue;
      hstamp[hh] = hs;
      const Cell& c = lm.cell[hh];
      if ((c[0] != kNoCell && U.has(c)) || block_cell.count(hh)) continue;
      EdgeMask m = 0;
      for (int edge = 0; edge < hex::kEdges; ++edge)
        if (mk.split(HexId(hh), edge)) m = static_cast<EdgeMask>(m | (1u << edge));
      if (m == 0) continue;
      const templates::Placement* pl = table.find(m);
      if (!pl) {
        ++out.unfillable;
        continue;
      }
      out.hexes += pl->hexes.size();
      out.min_quality = std::min(out.min_quality, tq[pl->index]);
    }
  return out;
}

/// The start of a concave zone's plan: its zone named after the region.
void begin_zone(ConcavePlan& out, const ConcaveRegion& region, const std::array<int, 3>& order, const CellBox& bounds);
/// A refusal recorded: the zone cannot be built (hexes SIZE_MAX).
void refuse(ConcavePlan& out, const Refusal& why);

/// plan_concave_zone for a prism through the domain along region.axis (concave_prism.cpp).
[[nodiscard]] ConcavePlan plan_prism_zone(const LatticeMesh& lm, const ConcaveRegion& region, std::size_t zone_index,
                                          const std::array<int, 3>& order, Marker& mk, std::uint32_t first_edge);
/// plan_concave_zone for a union with three-concave corners or arms, axis -1 (concave_notch.cpp).
[[nodiscard]] ConcavePlan plan_notched_zone(const LatticeMesh& lm, const ConcaveRegion& region, std::size_t zone_index,
                                            const std::array<int, 3>& order, Marker& mk, NotchCache* cache);

}  // namespace hexdual::refine::impl
