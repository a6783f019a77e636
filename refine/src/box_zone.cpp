// The box planner (box_zone.hpp): a box zone as the sheet rule's zone, its steps by
// lattice position, and the masks of the hexes around it.
#include "box_zone.hpp"

#include <algorithm>
#include <limits>
#include <type_traits>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/bipartite.hpp>

#include "hexdual/core/error.hpp"

#include "sheet_rule.hpp"

namespace hexdual::refine::impl {

namespace {

/// The pairing of family axis f's planes lo..hi+1 of the URZ as a 2-colouring: planes in
/// a path, each interior end plane joined to a vertex standing for "on" (so it is off).
/// Returns false when the graph is not bipartite (an odd cycle: the pairing rule broken).
bool colour_planes(const CellBox& urz, int f, const GridDims& D, std::vector<char>& on) {
  using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS>;
  const int n = urz.hi[f] - urz.lo[f] + 1;  // pieces
  const int planes = n + 1;
  Graph g(static_cast<std::size_t>(planes + 1));
  const auto ground = static_cast<std::size_t>(planes);
  for (int p = 0; p + 1 < planes; ++p) boost::add_edge(static_cast<std::size_t>(p), static_cast<std::size_t>(p + 1), g);
  const bool lo_inside = urz.lo[f] > 0, hi_inside = urz.hi[f] + 1 < D[f];
  if (lo_inside) boost::add_edge(0, ground, g);
  if (hi_inside) boost::add_edge(static_cast<std::size_t>(planes - 1), ground, g);
  std::vector<boost::default_color_type> colour(static_cast<std::size_t>(planes + 1));
  const auto cmap = boost::make_iterator_property_map(colour.begin(), boost::get(boost::vertex_index, g));
  const bool ok = boost::is_bipartite(g, boost::get(boost::vertex_index, g), cmap);
  on.assign(static_cast<std::size_t>(planes), 0);
  if (!ok) {
    // Still give the planes a marking (rows at lo+1, lo+3, ...) so the plan can be reported.
    for (int p = 1; p < planes; p += 2) on[static_cast<std::size_t>(p)] = 1;
    return false;
  }
  if (lo_inside || hi_inside) {
    for (int p = 0; p < planes; ++p) on[static_cast<std::size_t>(p)] = colour[static_cast<std::size_t>(p)] == colour[ground];
  } else {
    // Both ends on the domain boundary: the end plane lo is off, so the rows lie between
    // pairs starting at lo (and, for an odd count, the last one on the boundary at hi + 1).
    for (int p = 0; p < planes; ++p) on[static_cast<std::size_t>(p)] = colour[static_cast<std::size_t>(p)] != colour[0];
  }
  return true;
}


/// Calls fn(c) for the cells c of `box` outside `inner`, in cell order.
template <class Fn>
void for_each_cell_around(const CellBox& box, const CellBox& inner, Fn&& fn) {
  for (int k = box.lo[2]; k <= box.hi[2]; ++k)
    for (int j = box.lo[1]; j <= box.hi[1]; ++j) {
      const bool row_in = j >= inner.lo[1] && j <= inner.hi[1] && k >= inner.lo[2] && k <= inner.hi[2];
      for (int i = box.lo[0]; i <= box.hi[0]; ++i) {
        if (row_in && i == inner.lo[0]) i = inner.hi[0] + 1;  // skip the inner box's cells of this row
        if (i > box.hi[0]) break;
        fn(Cell{i, j, k});
      }
    }
}


/// The side s of `box` along axis a is inside the domain of D cells.
bool side_inside(const CellBox& box, int a, int s, const GridDims& D) { return s == 0 ? box.lo[a] > 0 : box.hi[a] + 1 < D[a]; }

/// A box zone B as the rule's zone (sheet_rule.hpp ZoneRegion), marks into `Marks`: the
/// plan's Marker (GlobalMarks) or, for a trial whose near box is all lattice cells, a
/// NearMarks by position. Only B's surface and the transition shell are marked, never B's
/// volume (its edges are all split by definition), so a zone costs its surface.
template <class Marks>
class BoxRegion {
 public:
  static constexpr bool kTrial = std::is_same_v<Marks, NearMarks>;

  BoxRegion(const LatticeMesh& lm, const CellBox& B, const ZoneNear& nz, std::size_t zone_index, Marker& mk, Marks& marks)
      : lm_(lm), mesh_(lm.mesh), D_(lm.dims()), B_(B), nz_(nz), zone_(zone_index), mk_(mk), marks_(marks), R_(B) {
    if constexpr (kTrial) {
      if (!nz.all_lattice) throw Error("plan_zone: trial marks by position need a lattice neighbourhood");
    }
  }

  void mark_surface() {
    // Every edge of B is split (by the family of its axis); only those on B's faces inside
    // the domain are shared with hexes outside B.
    for (int a = 0; a < 3; ++a)
      for (int s = 0; s < 2; ++s) {
        if (!side_inside(B_, a, s, D_)) continue;
        CellBox layer = B_;
        layer.lo[a] = layer.hi[a] = s == 0 ? B_.lo[a] : B_.hi[a];
        const int f = hex::face_of(a, s);
        for (int k = layer.lo[2]; k <= layer.hi[2]; ++k)
          for (int j = layer.lo[1]; j <= layer.hi[1]; ++j)
            for (int i = layer.lo[0]; i <= layer.hi[0]; ++i) {
              const Cell c{i, j, k};
              const HexId h = kTrial ? HexId() : lm_.hex_at(c);
              for (int q = 0; q < 4; ++q) {
                const int e = hex::kFaceEdges[f][q];
                marks_.mark(c, h, e, Marker::token(zone_, hex::edge_axis(e)));
              }
            }
      }
  }

  [[nodiscard]] bool face_inside(int x, int s) const { return side_inside(B_, x, s, D_); }

  std::optional<Refusal> family_region(int f, const GrowSides& grow, SheetFamily& fam) {
    R_ = B_;
    for (int x : border_axes(f))
      for (int s = 0; s < 2; ++s)
        if (grow[static_cast<std::size_t>(x)][static_cast<std::size_t>(s)]) (s == 0 ? R_.lo[x] : R_.hi[x]) += s == 0 ? -1 : 1;
    fam.region = R_;
    return std::nullopt;
  }

  void mark_slabs(int f, SheetFamily& fam) {
    // Cells of R \ B get their 4 edges parallel to f split.
    if (R_ == B_) return;
    const std::uint32_t tok = Marker::token(zone_, f);
    for (int k = R_.lo[2]; k <= R_.hi[2]; ++k)
      for (int j = R_.lo[1]; j <= R_.hi[1]; ++j)
        for (int i = R_.lo[0]; i <= R_.hi[0]; ++i) {
          const Cell c{i, j, k};
          if (B_.contains(c)) continue;
          const HexId h = kTrial ? HexId() : lm_.hex_at(c);
          if (!kTrial && !h.is_valid())  // (a trial's neighbourhood is all lattice cells)
            throw Error("plan: zone " + B_.str() + ": cell " + cell_str(c) + " of family " + kAxisName[f] +
                        "'s region is not a cell of the finest lattice (a zone's transition must lie in the finest "
                        "cells; close_region shrinks the zones of later levels so that it does)");
          ++fam.slab_cells;
          for (int q = 0; q < 4; ++q) marks_.mark(c, h, 4 * f + q, tok);
        }
  }

  std::optional<Refusal> pair_pieces(int f, SheetFamily& fam) {
    for (int p = B_.lo[f]; p <= B_.hi[f]; ++p) fam.pieces.push_back(p);
    if (!colour_planes(B_, f, D_, fam.on)) pairing_ok_ = false;
    return std::nullopt;  // (plan_refinement reports the pairing problem)
  }

  void mark_rows(int f, SheetFamily& fam) {
    vs_ = mk_.new_stamp();
    hs_ = mk_.new_stamp();
    std::uint32_t ps = 0;  // a trial's stamp of row nodes by lattice point
    if constexpr (kTrial) ps = marks_.new_stamp();
    auto& vstamp = mk_.vstamp();
    row_nodes_.clear();  // (not kept by a trial: it needs no incidences)
    std::size_t n_row_nodes = 0;
    const std::array<int, 2> border = border_axes(f);
    for (std::size_t pi = 0; pi < fam.on.size(); ++pi) {
      if (!fam.on[pi]) continue;
      Row row;
      row.plane = B_.lo[f] + static_cast<int>(pi);
      row.on_domain_boundary = row.plane == 0 || row.plane == D_[f];
      const std::size_t before = n_row_nodes;
      for (int bi = 0; bi < 2; ++bi) {
        const int x = border[bi], c = border[1 - bi];
        for (int s = 0; s < 2; ++s) {
          if (!side_inside(R_, x, s, D_)) continue;
          row.faces |= 1 << (2 * bi + s);
          for (int t = R_.lo[c]; t <= R_.hi[c] + 1; ++t) {
            Cell P{};
            P[f] = row.plane;
            P[x] = s == 0 ? R_.lo[x] : R_.hi[x] + 1;
            P[c] = t;
            if constexpr (kTrial) {
              if (marks_.first_visit(P, ps)) ++n_row_nodes;
            } else {
              Cell C{}, off{};
              for (int a = 0; a < 3; ++a) {
                C[a] = std::max(R_.lo[a], std::min(P[a], R_.hi[a]));
                off[a] = P[a] - C[a];
              }
              const HexId h = lm_.hex_at(C);
              const std::uint32_t v = mesh_.cell(h)[hex::corner_at(off[0], off[1], off[2])];
              if (vstamp[v] != vs_) {
                vstamp[v] = vs_;
                row_nodes_.push_back(v);
                ++n_row_nodes;
              }
            }
          }
        }
      }
      row.closed = row.faces == 15;
      row.nodes = n_row_nodes - before;
      fam.rows.push_back(row);
    }
  }

  void mark_uturns(int f, SheetFamily& fam) {
    if (nz_.all_lattice) {
      mark_uturns_by_position(f, fam);
    } else if constexpr (!kTrial) {
      for (std::uint32_t v : row_nodes_)
        for (std::uint32_t hh : mesh_.vertex_hexes(VertexId(v))) uturn(hh, f, fam);
    }
  }

  [[nodiscard]] bool pairing_ok() const { return pairing_ok_; }

 private:
  [[nodiscard]] bool in_box(HexId h, const CellBox& box) const {
    const Cell& c = lm_.cell[h.idx()];
    return c[0] != kNoCell && box.contains(c);
  }

  /// The U-turn of a hex holding a row node, found through the kernel's incidences (around
  /// hexes that are no lattice cells): each of its edges with one end on a row split.
  void uturn(std::uint32_t hh, int f, SheetFamily& fam) {
    auto& hstamp = mk_.hstamp();
    const auto& vstamp = mk_.vstamp();
    if (hstamp[hh] == hs_) return;  // a hex with several row nodes is done once
    hstamp[hh] = hs_;
    const HexId h(hh);
    if (in_box(h, R_)) return;
    const HexCell& cell = mesh_.cell(h);
    bool on[8];
    for (int c = 0; c < 8; ++c) on[c] = vstamp[cell[static_cast<std::size_t>(c)]] == vs_;
    bool any = false;
    const std::uint32_t tok = Marker::token(zone_, f);
    for (int e = 0; e < hex::kEdges; ++e) {
      if (on[hex::kEdgeCorners[e][0]] != on[hex::kEdgeCorners[e][1]]) {
        mk_.mark(h, e, tok);
        any = true;
      }
    }
    fam.uturn_hexes += any ? 1 : 0;
  }

  /// The U-turn hexes are the cells outside R with a corner on a row: a row node is a
  /// lattice point on an on plane and on R's ring (a side of R inside the domain, within
  /// R's extent along the other border axis). Both are known from the lattice, so the cells
  /// are scanned layer by layer around the ring and their corners tested by position, with
  /// no stamps: stamping every row node and its 8 cells costs two cache misses per cell on
  /// a large grid, and the six trial orders pay it seven times.
  void mark_uturns_by_position(int f, SheetFamily& fam) {
    const std::uint32_t tok = Marker::token(zone_, f);
    const std::array<int, 2> border = border_axes(f);
    const CellBox& R = R_;
    auto on_plane = [&](int q) {
      const int i = q - B_.lo[f];
      return i >= 0 && i < static_cast<int>(fam.on.size()) && fam.on[static_cast<std::size_t>(i)] != 0;
    };
    // The layers (along f) of cells with a corner on an on plane, each once.
    std::vector<int> layers;
    for (std::size_t pi = 0; pi < fam.on.size(); ++pi) {
      if (!fam.on[pi]) continue;
      const int plane = B_.lo[f] + static_cast<int>(pi);
      for (int l : {plane - 1, plane})
        if (l >= 0 && l < D_[f] && (layers.empty() || layers.back() < l)) layers.push_back(l);
    }
    // Cells (u, v) along the border axes; `around` holds every cell touching R's ring.
    const int x0 = border[0], x1 = border[1];
    const CellBox around = R.grown(1).clipped(D_);
    // ring[(u - u0) + nu * (v - v0)]: lattice point (u, v) lies on R's ring, i.e. on a
    // side of R inside the domain (bi: the side's axis), within R's extent along the
    // other border axis. The same for every layer, so found once per family.
    const int u0 = around.lo[x0], v0 = around.lo[x1];
    const int nu = around.hi[x0] - u0 + 2, nv = around.hi[x1] - v0 + 2;
    std::vector<char> ring(static_cast<std::size_t>(nu) * static_cast<std::size_t>(nv), 0);
    for (int bi = 0; bi < 2; ++bi) {
      const int x = border[bi], c = border[1 - bi];
      for (int s = 0; s < 2; ++s) {
        if (!side_inside(R, x, s, D_)) continue;
        const int side = s == 0 ? R.lo[x] : R.hi[x] + 1;
        for (int t = R.lo[c]; t <= R.hi[c] + 1; ++t) {
          const int u = bi == 0 ? side : t, v = bi == 0 ? t : side;
          ring[static_cast<std::size_t>(u - u0) + static_cast<std::size_t>(nu) * static_cast<std::size_t>(v - v0)] = 1;
        }
      }
    }
    std::vector<int> band;  // the v of the cells near a side of v, for a u strictly inside
    for (int v : {R.lo[x1] - 1, R.lo[x1], R.hi[x1], R.hi[x1] + 1})
      if (v >= around.lo[x1] && v <= around.hi[x1] && (band.empty() || band.back() < v)) band.push_back(v);
    for (int l : layers) {
      const bool layer_in_r = l >= R.lo[f] && l <= R.hi[f];
      const bool plane_on[2] = {on_plane(l), on_plane(l + 1)};
      auto visit_cell = [&](int u, int v) {
        Cell cc{};
        cc[f] = l;
        cc[x0] = u;
        cc[x1] = v;
        if (layer_in_r && R.contains(cc)) return;
        const char* r = ring.data() + static_cast<std::size_t>(u - u0) + static_cast<std::size_t>(nu) * static_cast<std::size_t>(v - v0);
        const bool rim[2][2] = {{r[0] != 0, r[nu] != 0}, {r[1] != 0, r[nu + 1] != 0}};  // [du][dv]
        if (!(rim[0][0] || rim[0][1] || rim[1][0] || rim[1][1])) return;
        bool on[8];
        bool any_on = false;
        for (std::size_t c = 0; c < 8; ++c) {
          const auto& k = hex::kCornerCoords[c];
          on[c] = plane_on[k[static_cast<std::size_t>(f)]] && rim[k[static_cast<std::size_t>(x0)]][k[static_cast<std::size_t>(x1)]];
          any_on = any_on || on[c];
        }
        if (!any_on) return;
        const HexId h = kTrial ? HexId() : lm_.hex_at(cc);
        bool any = false;
        for (int e = 0; e < hex::kEdges; ++e)
          if (on[hex::kEdgeCorners[e][0]] != on[hex::kEdgeCorners[e][1]]) {
            marks_.mark(cc, h, e, tok);
            any = true;
          }
        fam.uturn_hexes += any ? 1 : 0;
      };
      for (int u = around.lo[x0]; u <= around.hi[x0]; ++u) {
        if (u > R.lo[x0] && u < R.hi[x0]) {
          for (int v : band) visit_cell(u, v);
        } else {
          for (int v = around.lo[x1]; v <= around.hi[x1]; ++v) visit_cell(u, v);
        }
      }
    }
  }

  const LatticeMesh& lm_;
  const HexMesh& mesh_;
  const GridDims D_;
  const CellBox B_;
  const ZoneNear& nz_;
  const std::size_t zone_;
  Marker& mk_;
  Marks& marks_;
  bool pairing_ok_ = true;
  // The family being marked: its region, stamps of its row nodes and U-turn hexes, and
  // (with the kernel's incidences) its row nodes.
  CellBox R_;
  std::uint32_t vs_ = 0, hs_ = 0;
  std::vector<std::uint32_t> row_nodes_;
};
static_assert(ZoneRegion<BoxRegion<NearMarks>> && ZoneRegion<BoxRegion<GlobalMarks>>);

/// The masks of the hexes around the URZ B (every hex outside B holding an edge zone
/// `zone_index` split: out.shell), scanned in cell order when the box near B is all
/// lattice cells, else from the hexes at the edges marked since `first_touched`; the
/// output hexes and lowest template quality (on the unit cube) of the zone.
template <class Marks>
void shell_masks(const LatticeMesh& lm, const CellBox& B, const ZoneNear& nz, std::size_t zone_index, Marker& mk,
                 const Marks& marks, std::size_t first_touched, ZoneResult& out) {
  constexpr bool kTrial = std::is_same_v<Marks, NearMarks>;
  const auto& table = refinement_table();
  const auto& tq = template_quality();
  std::size_t hexes = 0;
  double qmin = 1;
  bool fillable = true;
  auto visit = [&](const Cell& c, HexId h) {  // (a trial knows the cell, the rest the hex)
    EdgeMask m = 0;
    if constexpr (kTrial) {
      m = marks.mask_of(c);  // a trial holds this zone's marks only
      if (m == 0) return;
      h = lm.hex_at(c);
    } else {
      bool mine = false;
      for (int e = 0; e < hex::kEdges; ++e)
        if (const std::uint32_t o = marks.owner(c, h, e)) {
          m = static_cast<EdgeMask>(m | (1u << e));
          mine = mine || Marker::zone_of(o) == zone_index;
        }
      if (!mine) return;  // no split edge, or only another zone's
    }
    out.shell.emplace_back(h.idx(), m);
    const templates::Placement* p = table.find(m);
    if (!p) {
      fillable = false;
      return;
    }
    hexes += p->hexes.size();
    qmin = std::min(qmin, tq[p->index]);
  };
  if (nz.all_lattice) {
    for_each_cell_around(nz.box, B, [&](const Cell& c) { visit(c, kTrial ? HexId() : lm.hex_at(c)); });
  } else if constexpr (!kTrial) {
    const std::uint32_t hs = mk.new_stamp();
    auto& hstamp = mk.hstamp();
    for (std::size_t i = first_touched; i < mk.n_touched(); ++i)
      for (std::uint32_t hh : lm.mesh.vertex_hexes(mk.touched_vertex(i))) {
        if (hstamp[hh] == hs) continue;
        hstamp[hh] = hs;
        const Cell& c = lm.cell[hh];
        if (!(c[0] != kNoCell && B.contains(c))) visit(Cell{}, HexId(hh));
      }
  }
  const templates::Placement* full = table.find(kAllEdges);
  hexes += static_cast<std::size_t>(B.volume()) * full->hexes.size();
  qmin = std::min(qmin, tq[full->index]);
  out.hexes = fillable ? hexes : std::numeric_limits<std::size_t>::max();
  out.min_quality = qmin;
  out.zone.output_hexes = hexes;
  out.zone.min_template_quality = qmin;
}

}  // namespace

double placed_quality(const HexPoints& hp, const templates::Placement& p) {
  std::vector<Vec3> pts(p.uvw.size());
  for (std::size_t i = 0; i < pts.size(); ++i) pts[i] = trilinear(hp, p.uvw[i]);
  double v = 1;
  for (const HexCell& c : p.hexes) {
    HexPoints hx{};
    for (std::size_t k = 0; k < 8; ++k) hx[k] = pts[c[k]];
    v = std::min(v, scaled_jacobian(hx));
  }
  return v;
}

ZoneNear near_of(const LatticeMesh& lm, const CellBox& B) {
  ZoneNear n;
  n.box = B.grown(2).clipped(lm.dims());
  std::int64_t lattice_cells = 0;  // (B's cells are lattice cells: plan_refinement checks)
  for_each_cell_around(n.box, B, [&](const Cell& c) { lattice_cells += lm.hex_at(c).is_valid() ? 1 : 0; });
  n.all_lattice = lattice_cells == n.box.volume() - B.volume();
  return n;
}


template <class Marks>
ZoneResult plan_zone(const LatticeMesh& lm, const CellBox& B, const ZoneNear& nz, std::size_t zone_index,
                     const std::array<int, 3>& order, Marker& mk, Marks& marks) {
  ZoneResult out;
  out.zone.urz = B;
  out.zone.order = order;
  const std::size_t first_touched = mk.n_touched();
  BoxRegion<Marks> region(lm, B, nz, zone_index, mk, marks);
  (void)mark_sheets(region, order, out.zone.families);  // (a box is never refused)
  out.pairing_ok = region.pairing_ok();
  shell_masks(lm, B, nz, zone_index, mk, marks, first_touched, out);
  return out;
}

template ZoneResult plan_zone<NearMarks>(const LatticeMesh&, const CellBox&, const ZoneNear&, std::size_t,
                                         const std::array<int, 3>&, Marker&, NearMarks&);
template ZoneResult plan_zone<GlobalMarks>(const LatticeMesh&, const CellBox&, const ZoneNear&, std::size_t,
                                           const std::array<int, 3>&, Marker&, GlobalMarks&);

}  // namespace hexdual::refine::impl
