// Concave prisms through the domain (concave.hpp): the two-concave template along every
// concave edge, 2 x 2 cells per layer, its faces across the edge checked against the
// sheets the rule marks (thesis Section 3.2, Appendices B and C).
#include <algorithm>
#include <limits>
#include <map>

#include "hexdual/core/error.hpp"

#include "concave_blocks.hpp"
#include "sheet_rule.hpp"

namespace hexdual::refine::impl {

const templates::BlockTemplate& placed_two_concave() {
  // The template's concave edge runs along its y axis (block 2 x 1 x 2); its faces across
  // the edge (normal to x and z) meet the one-hex templates, those along it the next block.
  static const templates::BlockTemplate t = templates::fit_to_half_lattice(library_block("two-concave"), {true, false, true});
  return t;
}

std::size_t two_concave_index() {
  static const std::size_t index = block_index(placed_two_concave());
  return index;
}

namespace {

const std::vector<OuterEdge>& outer_edges() {
  static const std::vector<OuterEdge> edges = make_outer_edges(placed_two_concave(), {true, false, true});
  return edges;
}

/// A concave corner of the prism's cross-section: the node (a, b) along the border axes
/// (u, v), and the side of its free quadrant along each (+1: the cells at a, b; -1: at
/// a - 1, b - 1).
struct PrismCorner {
  int a, b, su, sv;
};

/// The concave corners of the cross-section (U is the same in every layer along e), in
/// node order. Refused: two parts touching only along an edge.
std::optional<Refusal> find_prism_corners(const CellSet& U, const CellBox& bounds, int e, const GridDims& D,
                                          std::vector<PrismCorner>& corners) {
  const int u = border_axes(e)[0], v = border_axes(e)[1];
  for (int a = std::max(1, bounds.lo[u]); a <= std::min(D[u] - 1, bounds.hi[u] + 1); ++a)
    for (int b = std::max(1, bounds.lo[v]); b <= std::min(D[v] - 1, bounds.hi[v] + 1); ++b) {
      Cell node{};  // the edge along e through (a, b), in layer 0
      node[u] = a;
      node[v] = b;
      const EdgeCells around = edge_cells(U, node, e);
      if (around.diagonal) return Refusal(ConcaveReason::PrismTouch).with_axis(e).with_node(node);
      if (!around.free) continue;
      const Cell& f = *around.free;
      corners.push_back({a, b, f[u] == a ? 1 : -1, f[v] == b ? 1 : -1});
    }
  return std::nullopt;
}

/// One block to place: its corner, its layer along e, its 2 x 2 cells.
struct PendingBlock {
  std::size_t corner;
  int layer;
  std::vector<std::uint32_t> hexes;
};

/// Every corner's 2 x 2 block of cells in every layer along e, outside U (into
/// `block_cell`: hex -> block). Refused: a cell outside the domain, in U or no cell of the
/// finest lattice; two blocks sharing a cell.
std::optional<Refusal> prism_blocks(const LatticeMesh& lm, const CellSet& U, const std::vector<PrismCorner>& corners, int e,
                                    std::vector<PendingBlock>& pending, std::map<std::uint32_t, std::size_t>& block_cell) {
  const GridDims D = lm.dims();
  const int u = border_axes(e)[0], v = border_axes(e)[1];
  for (std::size_t ci = 0; ci < corners.size(); ++ci) {
    const PrismCorner& k = corners[ci];
    for (int t = 0; t < D[e]; ++t) {
      PendingBlock p{ci, t, {}};
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) {
          Cell c{};
          c[e] = t;
          c[u] = k.su > 0 ? k.a + i : k.a - 1 - i;
          c[v] = k.sv > 0 ? k.b + j : k.b - 1 - j;
          Cell node{};
          node[u] = k.a;
          node[v] = k.b;
          node[e] = t;
          const HexId h = in_domain(c, D) ? lm.hex_at(c) : HexId();
          if (!h.is_valid() || U.has(c)) return Refusal(ConcaveReason::PrismNoRoom).with_axis(e).with_node(node).with_cell(c);
          if (!block_cell.emplace(h.idx(), pending.size()).second) return Refusal(ConcaveReason::PrismBlocksOverlap).with_cell(c);
          p.hexes.push_back(h.idx());
        }
      pending.push_back(std::move(p));
    }
  }
  return std::nullopt;
}

/// Block p placed at its corner: its "on" face (the template's y = 1, family e's
/// first-layer U-turn) on family e's on plane (`off_parity`: the parity of e's off planes),
/// so consecutive blocks are mirror images; its faces across the edge (the template's
/// concave edge is x = 2, z = 0, its cells toward x = 0 and z = 2) turned to the one of
/// the two ways that splits exactly the edges the marks split. Refused: no on plane or two
/// beside the layer, the faces matching neither way.
std::optional<Refusal> place_prism_block(const LatticeMesh& lm, const Marker& mk, const PrismCorner& k, const PendingBlock& p,
                                         int e, int off_parity, std::uint32_t first_edge, BlockPlacement& bp) {
  const int u = border_axes(e)[0], v = border_axes(e)[1];
  Cell node{};
  node[u] = k.a;
  node[v] = k.b;
  node[e] = p.layer;
  const templates::BlockTemplate& tmpl = placed_two_concave();
  bp.tmpl = &tmpl;
  bp.library_index = two_concave_index();
  bp.hexes = p.hexes;
  bp.edge = first_edge + static_cast<std::uint32_t>(p.corner);
  auto on_e = [&](int r) { return ((r - off_parity) & 1) != 0; };
  const bool upper = on_e(p.layer + 1), lower = on_e(p.layer);
  if (upper == lower) return Refusal(ConcaveReason::PrismOnPlane).with_axis(e).with_node(node).with_count(p.layer).with_both(upper);
  bp.axis[1] = e;
  bp.sign[1] = upper ? 1 : -1;
  bp.origin[e] = upper ? p.layer : p.layer + 1;
  for (int swap = 0; swap < 2; ++swap) {
    const int ax = swap ? v : u, az = swap ? u : v;
    const int sx = swap ? k.sv : k.su, sz = swap ? k.su : k.sv;
    const int cx = swap ? k.b : k.a, cz = swap ? k.a : k.b;
    bp.axis[0] = ax;
    bp.sign[0] = -sx;
    bp.origin[ax] = cx + 2 * sx;
    bp.axis[2] = az;
    bp.sign[2] = sz;
    bp.origin[az] = cz;
    bool match = true;
    for (const OuterEdge& oe : outer_edges()) {
      const auto [hh, local] = placed_edge(lm, bp, oe, p.hexes);
      if (!hh.is_valid()) throw Error("plan_concave_zone: a block edge outside its cells");
      if (mk.split(hh, local) != oe.split) {
        match = false;
        break;
      }
    }
    if (match) return std::nullopt;
  }
  return Refusal(ConcaveReason::PrismFaces).with_axis(e).with_node(node);
}

}  // namespace

ConcavePlan plan_prism_zone(const LatticeMesh& lm, const ConcaveRegion& region, std::size_t zone_index,
                            const std::array<int, 3>& order, Marker& mk, std::uint32_t first_edge) {
  const GridDims D = lm.dims();
  ConcavePlan out;
  Zone& z = out.zone;
  const int e = region.axis;
  const ZoneCells zc = zone_cells(region, D, 3);
  const CellBox& bounds = zc.bounds;
  const CellSet& U = zc.U;
  begin_zone(out, region, order, bounds);
  auto fail = [&](const Refusal& why) {
    refuse(out, why);
    return out;
  };
  if (order[0] != e) return fail(Refusal(ConcaveReason::FamilyOrder).with_axis(e));
  // The concave corners and their 2 x 2 blocks of cells, outside U.
  std::vector<PrismCorner> corners;
  if (const std::optional<Refusal> why = find_prism_corners(U, bounds, e, D, corners)) return fail(*why);
  z.concave_edges = corners.size();
  std::map<std::uint32_t, std::size_t> block_cell;  // hex -> block placement
  std::vector<PendingBlock> pending;
  if (const std::optional<Refusal> why = prism_blocks(lm, U, corners, e, pending, block_cell)) return fail(*why);
  // The sheets, then the blocks placed against them.
  const std::size_t first_touched = mk.n_touched();
  std::array<int, 3> end_parity{0, 0, 0};  // per axis: the parity of the off planes
  if (const std::optional<Refusal> why = mark_set_sheets(lm, U, bounds, zone_index, order, mk, z, end_parity)) return fail(*why);
  for (const PendingBlock& p : pending) {
    BlockPlacement bp;
    if (const std::optional<Refusal> why =
            place_prism_block(lm, mk, corners[p.corner], p, e, end_parity[static_cast<std::size_t>(e)], first_edge, bp))
      return fail(*why);
    out.blocks.push_back(std::move(bp));
  }
  // Masks of the hexes around U, except the blocks' cells.
  const Shell sh = shell_hexes(lm, mk, first_touched, U, block_cell);
  if (sh.unfillable) return fail(Refusal(ConcaveReason::Unfillable).with_count(static_cast<std::int64_t>(sh.unfillable)));
  const templates::BlockTemplate& tmpl = placed_two_concave();
  const templates::Placement* full = refinement_table().find(kAllEdges);
  const std::size_t hexes = sh.hexes + zc.cells * full->hexes.size() + out.blocks.size() * tmpl.hexes.size();
  double qmin = std::min(sh.min_quality, template_quality()[full->index]);
  if (!out.blocks.empty()) {
    static const double block_quality = quality_table(tmpl.mesh()).min;
    qmin = std::min(qmin, block_quality);
  }
  out.hexes = hexes;
  out.min_quality = qmin;
  z.output_hexes = hexes;
  z.min_template_quality = qmin;
  return out;
}

}  // namespace hexdual::refine::impl
