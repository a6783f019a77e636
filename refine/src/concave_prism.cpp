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

}  // namespace

ConcavePlan plan_prism_zone(const LatticeMesh& lm, const ConcaveRegion& region, std::size_t zone_index,
                            const std::array<int, 3>& order, Marker& mk, std::uint32_t first_edge) {
  const GridDims D = lm.dims();
  ConcavePlan out;
  Zone& z = out.zone;
  const int e = region.axis;
  const int u = border_axes(e)[0], v = border_axes(e)[1];
  const ZoneCells zc = zone_cells(region, D, 3);
  const CellBox& bounds = zc.bounds;
  const CellSet& U = zc.U;
  const std::size_t n_urz = zc.cells;
  begin_zone(out, region, order, bounds);
  auto fail = [&](const Refusal& why) { refuse(out, why); };
  if (order[0] != e) {
    fail(Refusal(ConcaveReason::FamilyOrder).with_axis(e));
    return out;
  }

  // The concave corners of the cross-section (U is the same in every layer along e) and
  // their 2 x 2 blocks of cells, outside U.
  struct Corner {
    int a, b, su, sv;
  };
  std::vector<Corner> corners;
  for (int a = std::max(1, bounds.lo[u]); a <= std::min(D[u] - 1, bounds.hi[u] + 1); ++a)
    for (int b = std::max(1, bounds.lo[v]); b <= std::min(D[v] - 1, bounds.hi[v] + 1); ++b) {
      Cell node{};  // the edge along e through (a, b), in layer 0
      node[u] = a;
      node[v] = b;
      const EdgeCells around = edge_cells(U, node, e);
      if (around.diagonal) {
        fail(Refusal(ConcaveReason::PrismTouch).with_axis(e).with_node(node));
        return out;
      }
      if (!around.free) continue;
      const Cell& f = *around.free;
      corners.push_back({a, b, f[u] == a ? 1 : -1, f[v] == b ? 1 : -1});
    }
  z.concave_edges = corners.size();
  std::map<std::uint32_t, std::size_t> block_cell;  // hex -> block placement
  struct Pending {
    std::size_t corner;
    int layer;
    std::vector<std::uint32_t> hexes;
  };
  std::vector<Pending> pending;
  for (std::size_t ci = 0; ci < corners.size(); ++ci) {
    const Corner& k = corners[ci];
    for (int t = 0; t < D[e]; ++t) {
      Pending p{ci, t, {}};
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
          if (!h.is_valid() || U.has(c)) {
            fail(Refusal(ConcaveReason::PrismNoRoom).with_axis(e).with_node(node).with_cell(c));
            return out;
          }
          if (!block_cell.emplace(h.idx(), pending.size()).second) {
            fail(Refusal(ConcaveReason::PrismBlocksOverlap).with_cell(c));
            return out;
          }
          p.hexes.push_back(h.idx());
        }
      pending.push_back(std::move(p));
    }
  }

  const std::size_t first_touched = mk.n_touched();
  std::array<int, 3> end_parity{0, 0, 0};  // per axis: the parity of the off planes
  if (const std::optional<Refusal> why = mark_set_sheets(lm, U, bounds, zone_index, order, mk, z, end_parity)) {
    fail(*why);
    return out;
  }

  // The blocks: orientation, mirror, and the check of the edges on their faces across
  // the edge against the marks.
  const templates::BlockTemplate& tmpl = placed_two_concave();
  const std::size_t tmpl_index = block_index(tmpl);
  const auto& edges = outer_edges();
  auto on_e = [&](int r) { return ((r - end_parity[static_cast<std::size_t>(e)]) & 1) != 0; };
  for (const Pending& p : pending) {
    const Corner& k = corners[p.corner];
    Cell node{};
    node[u] = k.a;
    node[v] = k.b;
    node[e] = p.layer;
    BlockPlacement bp;
    bp.tmpl = &tmpl;
    bp.library_index = tmpl_index;
    bp.hexes = p.hexes;
    bp.edge = first_edge + static_cast<std::uint32_t>(p.corner);
    // The template's face y = 1 carries family e's first-layer U-turn: it goes on the on
    // plane, so the template is mirrored along the edge when the on plane is the lower one.
    const bool upper = on_e(p.layer + 1), lower = on_e(p.layer);
    if (upper == lower) {
      fail(Refusal(ConcaveReason::PrismOnPlane).with_axis(e).with_node(node).with_count(p.layer).with_both(upper));
      return out;
    }
    bp.axis[1] = e;
    bp.sign[1] = upper ? 1 : -1;
    bp.origin[e] = upper ? p.layer : p.layer + 1;
    bool placed = false;
    // The template's concave edge is x = 2, z = 0; its cells run towards x = 0 and z = 2.
    for (int swap = 0; swap < 2 && !placed; ++swap) {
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
      for (const OuterEdge& oe : edges) {
        const auto [hh, local] = placed_edge(lm, bp, oe, p.hexes);
        if (!hh.is_valid()) throw Error("plan_concave_zone: a block edge outside its cells");
        if (mk.split(hh, local) != oe.split) {
          match = false;
          break;
        }
      }
      placed = match;
    }
    if (!placed) {
      fail(Refusal(ConcaveReason::PrismFaces).with_axis(e).with_node(node));
      return out;
    }
    out.blocks.push_back(std::move(bp));
  }

  // Masks of the hexes around U, except the blocks' cells.
  const Shell sh = shell_hexes(lm, mk, first_touched, U, block_cell);
  const auto& table = refinement_table();
  const auto& tq = template_quality();
  if (sh.unfillable) {
    fail(Refusal(ConcaveReason::Unfillable).with_count(static_cast<std::int64_t>(sh.unfillable)));
    return out;
  }
  const templates::Placement* full = table.find(kAllEdges);
  const std::size_t hexes = sh.hexes + n_urz * full->hexes.size() + out.blocks.size() * tmpl.hexes.size();
  double qmin = std::min(sh.min_quality, tq[full->index]);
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
