// Planning: the new sheets of each zone, family by family, marked as split edges, and
// from them every hex's split mask (plan.hpp gives the rule).
//
// Edges are marked in one array over the mesh's edge ids, each with its owner (zone and
// family), so that an edge split by two families is found where it happens. Only the
// transition shell is marked: the URZ's own edges are all split by definition, and only
// its surface edges are needed by the hexes around it. So planning costs time in the
// surface of the URZ, not its volume, and trying the six family orders is cheap.
#include <algorithm>
#include <cstring>
#include <limits>
#include <optional>
#include <type_traits>
#include <unordered_map>
#include <unordered_set>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/bipartite.hpp>

#include "hexdual/core/detail/huge_alloc.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/refine/plan.hpp"

#include "concave.hpp"
#include "marker.hpp"

namespace hexdual::refine {

const templates::PlacementTable& refinement_table() {
  static const templates::PlacementTable table(templates::default_library(), "2-refinement");
  return table;
}

const templates::Placement* RefinementPlan::placement(HexId h) const {
  const EdgeMask m = mask[h.idx()];
  return m == 0 ? nullptr : refinement_table().find(m);
}

std::string order_name(const std::array<int, 3>& order) {
  std::string s;
  for (int a : order) s += "xyz"[a];
  return s;
}

std::array<int, 3> parse_order(const std::string& text) {
  std::array<int, 3> o{};
  bool seen[3] = {false, false, false};
  if (text.size() != 3) throw Error("order '" + text + "': expected a permutation of x, y, z such as xyz or zxy");
  for (int i = 0; i < 3; ++i) {
    const char c = text[static_cast<std::size_t>(i)];
    if (c < 'x' || c > 'z' || seen[c - 'x'])
      throw Error("order '" + text + "': expected a permutation of x, y, z such as xyz or zxy");
    seen[c - 'x'] = true;
    o[static_cast<std::size_t>(i)] = c - 'x';
  }
  return o;
}

namespace {

using impl::border_axes;
using impl::cell_str;
using impl::kAxisName;
using impl::library_index;
using impl::Marker;
using impl::template_quality;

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

ZoneNear near_of(const LatticeMesh& lm, const CellBox& B) {
  ZoneNear n;
  n.box = B.grown(2).clipped(lm.dims());
  std::int64_t lattice_cells = 0;  // (B's cells are lattice cells: plan_refinement checks)
  for_each_cell_around(n.box, B, [&](const Cell& c) { lattice_cells += lm.hex_at(c).is_valid() ? 1 : 0; });
  n.all_lattice = lattice_cells == n.box.volume() - B.volume();
  return n;
}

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

/// Marks one zone's sheets with the given order (into `marks`: the plan's Marker, or a
/// trial's NearMarks when near.all_lattice) and computes the masks of the hexes around its
/// URZ. `mk` is the plan's Marker (its stamps and, for non-lattice neighbourhoods, its
/// touched list and the kernel's incidences are used).
template <class Marks>
ZoneResult plan_zone(const LatticeMesh& lm, const CellBox& B, const ZoneNear& nz, std::size_t zone_index,
                     const std::array<int, 3>& order, Marker& mk, Marks& marks) {
  constexpr bool kTrial = std::is_same_v<Marks, NearMarks>;
  const HexMesh& mesh = lm.mesh;
  const GridDims D = lm.dims();
  ZoneResult out;
  Zone& z = out.zone;
  z.urz = B;
  z.order = order;
  const std::size_t first_touched = mk.n_touched();

  auto in_box = [&](HexId h, const CellBox& box) {
    const Cell& c = lm.cell[h.idx()];
    return c[0] != kNoCell && box.contains(c);
  };
  auto face_inside = [&](const CellBox& box, int a, int s) { return s == 0 ? box.lo[a] > 0 : box.hi[a] + 1 < D[a]; };

  const bool near_is_lattice = nz.all_lattice;
  if constexpr (kTrial) {
    if (!near_is_lattice) throw Error("plan_zone: trial marks by position need a lattice neighbourhood");
  }

  // The URZ's surface edges: every edge of B is split (by the family of its axis); only
  // those on B's faces inside the domain are shared with hexes outside B.
  for (int a = 0; a < 3; ++a)
    for (int s = 0; s < 2; ++s) {
      if (!face_inside(B, a, s)) continue;
      CellBox layer = B;
      layer.lo[a] = layer.hi[a] = s == 0 ? B.lo[a] : B.hi[a];
      const int f = hex::face_of(a, s);
      for (int k = layer.lo[2]; k <= layer.hi[2]; ++k)
        for (int j = layer.lo[1]; j <= layer.hi[1]; ++j)
          for (int i = layer.lo[0]; i <= layer.hi[0]; ++i) {
            const Cell c{i, j, k};
            const HexId h = kTrial ? HexId() : lm.hex_at(c);
            for (int q = 0; q < 4; ++q) {
              const int e = hex::kFaceEdges[f][q];
              marks.mark(c, h, e, Marker::token(zone_index, hex::edge_axis(e)));
            }
          }
    }

  // used[a][s]: B's face (axis a, side s) carries an earlier family's first-layer U-turns.
  bool used[3][2] = {{false, false}, {false, false}, {false, false}};
  for (int rank = 0; rank < 3; ++rank) {
    const int f = order[static_cast<std::size_t>(rank)];
    SheetFamily& fam = z.families[static_cast<std::size_t>(rank)];
    fam.axis = f;
    fam.rank = rank + 1;
    const std::uint32_t tok = Marker::token(zone_index, f);
    const std::array<int, 2> border = border_axes(f);
    // Step 2: the region.
    CellBox R = B;
    bool grown_side[3][2] = {{false, false}, {false, false}, {false, false}};
    for (int x : border)
      for (int s = 0; s < 2; ++s)
        if (used[x][s] && face_inside(B, x, s)) {
          (s == 0 ? R.lo[x] : R.hi[x]) += s == 0 ? -1 : 1;
          grown_side[x][s] = true;
          fam.grown[static_cast<std::size_t>(x)] = true;
        }
    fam.region = R;
    // Slabs: cells of R \ B get their 4 edges parallel to f split.
    if (!(R == B)) {
      for (int k = R.lo[2]; k <= R.hi[2]; ++k)
        for (int j = R.lo[1]; j <= R.hi[1]; ++j)
          for (int i = R.lo[0]; i <= R.hi[0]; ++i) {
            const Cell c{i, j, k};
            if (B.contains(c)) continue;
            const HexId h = kTrial ? HexId() : lm.hex_at(c);
            if (!kTrial && !h.is_valid())  // (a trial's neighbourhood is all lattice cells)
              throw Error("plan: zone " + B.str() + ": cell " + cell_str(c) + " of family " + kAxisName[f] +
                          "'s region is not a cell of the finest lattice (a zone's transition must lie in the finest "
                          "cells; close_region shrinks the zones of later levels so that it does)");
            ++fam.slab_cells;
            for (int q = 0; q < 4; ++q) marks.mark(c, h, 4 * f + q, tok);
          }
    }
    // Step 1 and 3: pieces and their pairing.
    for (int p = B.lo[f]; p <= B.hi[f]; ++p) fam.pieces.push_back(p);
    if (!colour_planes(B, f, D, fam.on)) out.pairing_ok = false;
    // Step 4: rows and U-turns.
    const std::uint32_t vs = mk.new_stamp();
    const std::uint32_t hs = mk.new_stamp();
    std::uint32_t ps = 0;  // a trial's stamp of row nodes by lattice point
    if constexpr (kTrial) ps = marks.new_stamp();
    auto& vstamp = mk.vstamp();
    std::vector<std::uint32_t> row_nodes;  // (not kept by a trial: it needs no incidences)
    std::size_t n_row_nodes = 0;
    for (std::size_t pi = 0; pi < fam.on.size(); ++pi) {
      if (!fam.on[pi]) continue;
      Row row;
      row.plane = B.lo[f] + static_cast<int>(pi);
      row.on_domain_boundary = row.plane == 0 || row.plane == D[f];
      const std::size_t before = n_row_nodes;
      for (int bi = 0; bi < 2; ++bi) {
        const int x = border[bi], c = border[1 - bi];
        for (int s = 0; s < 2; ++s) {
          if (!face_inside(R, x, s)) continue;
          row.faces |= 1 << (2 * bi + s);
          for (int t = R.lo[c]; t <= R.hi[c] + 1; ++t) {
            Cell P{};
            P[f] = row.plane;
            P[x] = s == 0 ? R.lo[x] : R.hi[x] + 1;
            P[c] = t;
            if constexpr (kTrial) {
              if (marks.first_visit(P, ps)) ++n_row_nodes;
            } else {
              Cell C{}, off{};
              for (int a = 0; a < 3; ++a) {
                C[a] = std::max(R.lo[a], std::min(P[a], R.hi[a]));
                off[a] = P[a] - C[a];
              }
              const HexId h = lm.hex_at(C);
              const std::uint32_t v = mesh.cell(h)[hex::corner_at(off[0], off[1], off[2])];
              if (vstamp[v] != vs) {
                vstamp[v] = vs;
                row_nodes.push_back(v);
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
    auto& hstamp = mk.hstamp();
    auto uturn = [&](std::uint32_t hh) {  // (around hexes that are no lattice cells)
      if (hstamp[hh] == hs) return;  // a hex with several row nodes is done once
      hstamp[hh] = hs;
      const HexId h(hh);
      if (in_box(h, R)) return;
      const HexCell& cell = mesh.cell(h);
      bool on[8];
      for (int c = 0; c < 8; ++c) on[c] = vstamp[cell[static_cast<std::size_t>(c)]] == vs;
      bool any = false;
      for (int e = 0; e < hex::kEdges; ++e) {
        if (on[hex::kEdgeCorners[e][0]] != on[hex::kEdgeCorners[e][1]]) {
          mk.mark(h, e, tok);
          any = true;
        }
      }
      fam.uturn_hexes += any ? 1 : 0;
    };
    if (near_is_lattice) {
      // The U-turn hexes are the cells outside R with a corner on a row: a row node is a
      // lattice point on an on plane and on R's ring (a side of R inside the domain, within
      // R's extent along the other border axis). Both are known from the lattice, so the
      // cells are scanned layer by layer around the ring and their corners tested by
      // position, with no stamps: stamping every row node and its 8 cells costs two cache
      // misses per cell on a large grid, and the six trial orders pay it seven times.
      auto on_plane = [&](int q) {
        const int i = q - B.lo[f];
        return i >= 0 && i < static_cast<int>(fam.on.size()) && fam.on[static_cast<std::size_t>(i)] != 0;
      };
      // The layers (along f) of cells with a corner on an on plane, each once.
      std::vector<int> layers;
      for (std::size_t pi = 0; pi < fam.on.size(); ++pi) {
        if (!fam.on[pi]) continue;
        const int plane = B.lo[f] + static_cast<int>(pi);
        for (int l : {plane - 1, plane})
          if (l >= 0 && l < D[f] && (layers.empty() || layers.back() < l)) layers.push_back(l);
      }
      // Cells (u, v) along the border axes; `around` holds every cell touching R's ring.
      const int x0 = border[0], x1 = border[1];
      const CellBox around = R.grown(1).clipped(D);
      // ring[(u - u0) + nu * (v - v0)]: lattice point (u, v) lies on R's ring, i.e. on a
      // side of R inside the domain (bi: the side's axis), within R's extent along the
      // other border axis. The same for every layer, so found once per family.
      const int u0 = around.lo[x0], v0 = around.lo[x1];
      const int nu = around.hi[x0] - u0 + 2, nv = around.hi[x1] - v0 + 2;
      std::vector<char> ring(static_cast<std::size_t>(nu) * static_cast<std::size_t>(nv), 0);
      for (int bi = 0; bi < 2; ++bi) {
        const int x = border[bi], c = border[1 - bi];
        for (int s = 0; s < 2; ++s) {
          if (!face_inside(R, x, s)) continue;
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
          const HexId h = kTrial ? HexId() : lm.hex_at(cc);
          bool any = false;
          for (int e = 0; e < hex::kEdges; ++e)
            if (on[hex::kEdgeCorners[e][0]] != on[hex::kEdgeCorners[e][1]]) {
              marks.mark(cc, h, e, tok);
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
    } else if constexpr (!kTrial) {
      for (std::uint32_t v : row_nodes)
        for (std::uint32_t hh : mesh.vertex_hexes(VertexId(v))) uturn(hh);
    }
    // The faces this family's first-layer U-turns use.
    for (int x : border)
      for (int s = 0; s < 2; ++s)
        if (face_inside(B, x, s) && !grown_side[x][s]) used[x][s] = true;
  }

  // Masks of the hexes around the URZ: every hex outside B holding an edge this zone
  // split, scanned in cell order when the box near B is all lattice cells.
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
    qmin = std::min(qmin, tq[library_index(p->tmpl)]);
  };
  if (near_is_lattice) {
    for_each_cell_around(nz.box, B, [&](const Cell& c) { visit(c, kTrial ? HexId() : lm.hex_at(c)); });
  } else if constexpr (!kTrial) {
    const std::uint32_t hs = mk.new_stamp();
    auto& hstamp = mk.hstamp();
    for (std::size_t i = first_touched; i < mk.n_touched(); ++i)
      for (std::uint32_t hh : mesh.vertex_hexes(mk.touched_vertex(i))) {
        if (hstamp[hh] == hs) continue;
        hstamp[hh] = hs;
        if (!in_box(HexId(hh), B)) visit(Cell{}, HexId(hh));
      }
  }
  const templates::Placement* full = table.find(kAllEdges);
  hexes += static_cast<std::size_t>(B.volume()) * full->hexes.size();
  qmin = std::min(qmin, tq[library_index(full->tmpl)]);
  out.hexes = fillable ? hexes : std::numeric_limits<std::size_t>::max();
  out.min_quality = qmin;
  z.output_hexes = hexes;
  z.min_template_quality = qmin;
  return out;
}

/// The lowest scaled Jacobian of the templates placed in the shell's hexes (their
/// geometry: on a sheared or flat cell it is lower than on the unit cube). A placement's
/// quality depends only on the mask and the hex's shape (its corners relative to corner
/// 0), so the values are kept per (mask, shape): on a grid of equal cells each mask is
/// placed once.
class PlacedQuality {
 public:
  explicit PlacedQuality(const LatticeMesh& lm) : lm_(lm) {}
  /// From now on the shapes of the cells of `box` (a zone's near box, all lattice cells)
  /// are found once and kept per cell: the zone's six trial shells and its final one lie
  /// there, and finding a shape (8 corner points, compared or hashed) costs more than the
  /// rest of the lookup.
  void start_zone(const CellBox& box) {
    if (box == box_ && !cell_shape_.empty()) return;  // (the final marking of the zone last tried)
    box_ = box;
    cell_shape_.assign(static_cast<std::size_t>(box.volume()), kUnknown);
  }
  double operator()(const std::vector<std::pair<std::uint32_t, EdgeMask>>& shell) {
    const auto& table = refinement_table();
    double q = 1;
    for (const auto& [h, m] : shell) {
      const templates::Placement* p = table.find(m);
      if (!p) continue;
      const std::uint32_t shape = shape_of(HexId(h));
      // Neighbouring hexes of a grid mostly have the same shape: the values of the last
      // shape are kept per mask, so those hexes need no hash lookup.
      if (shape != last_shape_) {
        last_shape_ = shape;
        ++generation_;
      }
      if (last_gen_[m] == generation_) {
        q = std::min(q, last_value_[m]);
        continue;
      }
      const std::uint64_t key = (std::uint64_t{shape} << 16) | m;
      auto it = memo_.find(key);
      if (it == memo_.end()) {
        const HexPoints hp = lm_.mesh.hex_points(HexId(h));
        std::vector<Vec3> pts(p->uvw.size());
        for (std::size_t i = 0; i < pts.size(); ++i) pts[i] = trilinear(hp, p->uvw[i]);
        double v = 1;
        for (const HexCell& c : p->hexes) {
          HexPoints hx{};
          for (std::size_t k = 0; k < 8; ++k) hx[k] = pts[c[k]];
          v = std::min(v, scaled_jacobian(hx));
        }
        it = memo_.emplace(key, v).first;
      }
      last_gen_[m] = generation_;
      last_value_[m] = it->second;
      q = std::min(q, it->second);
    }
    return q;
  }

 private:
  using Shape = std::array<Vec3, 7>;  // corners 1..7 relative to corner 0
  struct ShapeHash {
    std::size_t operator()(const Shape& s) const {
      std::uint64_t h = 0;
      for (const Vec3& v : s)
        for (int a = 0; a < 3; ++a) {
          std::uint64_t bits = 0;
          const double x = v[a];
          std::memcpy(&bits, &x, sizeof bits);
          h = (h ^ bits) * 0x9e3779b97f4a7c15ull;
        }
      return static_cast<std::size_t>(h ^ (h >> 29));
    }
  };
  static constexpr std::uint32_t kUnknown = std::numeric_limits<std::uint32_t>::max();

  /// The id of hex h's shape (equal ids: equal shapes, exactly).
  std::uint32_t shape_of(HexId h) {
    std::uint32_t* slot = nullptr;
    const Cell& c = lm_.cell[h.idx()];
    if (c[0] != kNoCell && box_.contains(c)) {
      slot = &cell_shape_[box_.offset(c)];
      if (*slot != kUnknown) return *slot;
    }
    const HexPoints hp = lm_.mesh.hex_points(h);
    Shape s{};
    for (std::size_t k = 1; k < 8; ++k) s[k - 1] = hp[k] - hp[0];
    std::uint32_t id = last_found_;
    if (id == kUnknown || s != last_found_shape_) {
      id = shape_ids_.try_emplace(s, static_cast<std::uint32_t>(shape_ids_.size())).first->second;
      last_found_ = id;
      last_found_shape_ = s;
    }
    if (slot) *slot = id;
    return id;
  }

  const LatticeMesh& lm_;
  std::unordered_map<Shape, std::uint32_t, ShapeHash> shape_ids_;
  std::uint32_t last_found_ = kUnknown;  // the shape last looked up in shape_ids_
  Shape last_found_shape_{};
  CellBox box_;                         // the cells whose shape ids are kept
  std::vector<std::uint32_t> cell_shape_;
  std::unordered_map<std::uint64_t, double> memo_;  // (shape id, mask) -> minimum scaled Jacobian
  std::uint32_t last_shape_ = kUnknown;
  std::uint32_t generation_ = 1;  // last_value_[m] holds (mask m, last_shape_) when last_gen_[m] is this
  std::vector<std::uint32_t> last_gen_ = std::vector<std::uint32_t>(std::size_t{1} << hex::kEdges, 0);
  std::vector<double> last_value_ = std::vector<double>(std::size_t{1} << hex::kEdges, 0.0);
};

constexpr std::array<std::array<int, 3>, 6> kOrders{{{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};

}  // namespace

RefinementPlan plan_refinement(const LatticeMesh& lm, std::span<const CellBox> zones, const PlanOptions& options) {
  return plan_refinement(lm, zones, {}, options);
}

RefinementPlan plan_refinement(const LatticeMesh& lm, std::span<const CellBox> zones,
                               std::span<const ConcaveRegion> concave, const PlanOptions& options) {
  RefinementPlan plan;
  plan.resolution = lm.resolution;
  plan.dims = lm.dims();
  const GridDims D = plan.dims;
  for (const CellBox& b : zones) {
    if (b.empty() || !(b.clipped(D) == b)) throw Error("plan: zone " + b.str() + " is outside the domain");
    for (int k = b.lo[2]; k <= b.hi[2]; ++k)
      for (int j = b.lo[1]; j <= b.hi[1]; ++j)
        for (int i = b.lo[0]; i <= b.hi[0]; ++i)
          if (!lm.hex_at({i, j, k}).is_valid())
            throw Error("plan: zone " + b.str() + " holds cell " + cell_str({i, j, k}) + ", not a cell of the finest lattice");
  }
  Marker mk(lm, &plan.conflicts);
  PlacedQuality placed_quality(lm);
  // Choose each zone's order on its own (zones do not interact: closure keeps their
  // transition zones apart), then mark all zones with their orders. A trial marks by
  // lattice position (NearMarks) when the zone's neighbourhood is all lattice cells, else
  // on the plan's own marker, unreported and undone, while it holds no marks yet (a second
  // marker would cost three more arrays over the mesh's edges, vertices and hexes).
  std::vector<std::array<int, 3>> chosen(zones.size());
  std::vector<std::vector<Zone::Tried>> tried(zones.size());
  std::vector<ZoneNear> near(zones.size());
  for (std::size_t zi = 0; zi < zones.size(); ++zi) near[zi] = near_of(lm, zones[zi]);
  {
    mk.report_conflicts_to(nullptr);
    GlobalMarks global{mk};
    for (std::size_t zi = 0; zi < zones.size(); ++zi) {
      if (options.order) {
        chosen[zi] = *options.order;
        continue;
      }
      // Fewest hexes first; among those, the best minimum quality of the templates as
      // placed in the zone's transition hexes (computed only for the orders that tie).
      // The trial marks are undone after each order.
      std::vector<ZoneResult> results;
      std::size_t best_hexes = std::numeric_limits<std::size_t>::max();
      std::optional<NearMarks> local;
      if (near[zi].all_lattice) local.emplace(near[zi].box);
      placed_quality.start_zone(near[zi].all_lattice ? near[zi].box : CellBox{});
      for (const auto& o : kOrders) {
        if (local) {
          results.push_back(plan_zone(lm, zones[zi], near[zi], zi, o, mk, *local));
          local->clear();
        } else {
          const std::size_t mark0 = mk.n_touched();
          results.push_back(plan_zone(lm, zones[zi], near[zi], zi, o, mk, global));
          mk.unmark(mark0);
        }
        best_hexes = std::min(best_hexes, results.back().hexes);
      }
      double best_q = -std::numeric_limits<double>::infinity();
      chosen[zi] = kOrders[0];
      for (std::size_t k = 0; k < kOrders.size(); ++k) {
        ZoneResult& r = results[k];
        if (r.hexes == best_hexes && best_hexes != std::numeric_limits<std::size_t>::max()) {
          r.min_quality = std::min(r.min_quality, placed_quality(r.shell));
          if (r.min_quality > best_q + 1e-12) {
            best_q = r.min_quality;
            chosen[zi] = kOrders[k];
          }
        }
        tried[zi].push_back({kOrders[k], r.hexes, r.min_quality});
      }
    }
    mk.report_conflicts_to(&plan.conflicts);
  }
  plan.mask.assign(lm.mesh.n_hexes(), 0);
  const auto& table = refinement_table();
  plan.template_uses.assign(templates::default_library().size(), 0);
  std::vector<std::uint32_t> box_shells;  // the box zones' transition hexes (shells)
  GlobalMarks global{mk};
  for (std::size_t zi = 0; zi < zones.size(); ++zi) {
    ZoneResult r = plan_zone(lm, zones[zi], near[zi], zi, chosen[zi], mk, global);
    placed_quality.start_zone(near[zi].all_lattice ? near[zi].box : CellBox{});
    r.zone.min_template_quality = std::min(r.zone.min_template_quality, placed_quality(r.shell));
    for (const auto& [h, m] : r.shell) box_shells.push_back(h);
    r.zone.tried = std::move(tried[zi]);
    if (!r.pairing_ok) {
      for (const SheetFamily& f : r.zone.families) {
        const int n = static_cast<int>(f.pieces.size());
        if (n % 2 == 1 && zones[zi].lo[f.axis] > 0 && zones[zi].hi[f.axis] + 1 < D[f.axis])
          plan.conflicts.push_back({"pairing", "zone " + zones[zi].str() + ", family " + kAxisName[f.axis],
                                    std::to_string(n) + " pieces and no end on the domain boundary: an odd cycle in the pairing graph"});
      }
    }
    plan.zones.push_back(std::move(r.zone));
  }
  // Concave zones (concave.cpp): family e = the concave edges' axis first; of the two
  // orders that allow, the one with fewer hexes, then the better template quality.
  const std::size_t concave_touched = mk.n_touched();  // the concave zones' marks start here
  std::vector<std::uint32_t> block_cells;
  std::unordered_set<std::uint32_t> forced;  // edges set by the search around three-concave templates
  std::uint32_t next_edge = 0;
  for (std::size_t ci = 0; ci < concave.size(); ++ci) {
    const ConcaveRegion& reg = concave[ci];
    const std::size_t zi = zones.size() + ci;
    const int e = reg.axis, a = (e + 1) % 3, b = (e + 2) % 3;
    std::vector<std::array<int, 3>> orders{{e, std::min(a, b), std::max(a, b)}, {e, std::max(a, b), std::min(a, b)}};
    if (e < 0) orders.assign(kOrders.begin(), kOrders.end());  // a notch: any order
    if (options.order) orders = {*options.order};
    std::array<int, 3> best = orders.front();
    std::vector<Zone::Tried> tried_here;
    impl::NotchCache notch;  // a notch's order-independent work, done once for all orders
    if (orders.size() > 1) {
      Marker trial(lm, nullptr);
      std::size_t best_hexes = std::numeric_limits<std::size_t>::max();
      double best_q = -1;
      for (const auto& o : orders) {
        const std::size_t mark0 = trial.n_touched();
        const impl::ConcavePlan r = impl::plan_concave_zone(lm, reg, zi, o, trial, next_edge, &notch);
        trial.unmark(mark0);
        tried_here.push_back({o, r.hexes, r.min_quality});
        if (r.hexes < best_hexes || (r.hexes == best_hexes && r.min_quality > best_q + 1e-12)) {
          best_hexes = r.hexes;
          best_q = r.min_quality;
          best = o;
        }
      }
    }
    impl::ConcavePlan r = impl::plan_concave_zone(lm, reg, zi, best, mk, next_edge, &notch);
    next_edge += static_cast<std::uint32_t>(r.zone.concave_edges);
    r.zone.tried = std::move(tried_here);
    for (PlanProblem& pr : r.problems) plan.conflicts.push_back(std::move(pr));
    for (BlockPlacement& bp : r.blocks) {
      bp.zone = zi;
      plan.blocks.push_back(std::move(bp));
    }
    block_cells.insert(block_cells.end(), r.block_cells.begin(), r.block_cells.end());
    forced.insert(r.forced_edges.begin(), r.forced_edges.end());
    plan.zones.push_back(std::move(r.zone));
  }
  if (!plan.blocks.empty()) {
    plan.block_of.assign(lm.mesh.n_hexes(), -1);
    plan.block_uses.assign(templates::block_library().size(), 0);
    for (std::size_t bi = 0; bi < plan.blocks.size(); ++bi) {
      for (std::uint32_t h : plan.blocks[bi].hexes) plan.block_of[h] = static_cast<std::int32_t>(bi);
      ++plan.block_uses[plan.blocks[bi].library_index];
    }
    // Two families meet inside the blocks (that is why they are there): those edges are
    // the template's business, not conflicts. An edge on a hex outside the blocks stays one.
    std::vector<char> drop(plan.conflicts.size(), 0);
    for (const auto& [index, edge] : mk.conflict_edges()) {
      if (forced.count(edge)) {
        drop[index] = 1;  // the search around a three-concave template decided it
        continue;
      }
      const auto ev = lm.mesh.edge_vertices(EdgeId(edge));
      bool outside = false;
      for (std::uint32_t hh : lm.mesh.vertex_hexes(ev[0])) {
        if (plan.block_of[hh] >= 0) continue;
        for (int le = 0; le < hex::kEdges && !outside; ++le)
          if (lm.mesh.edge(HexId(hh), le).idx() == edge) outside = true;
      }
      if (!outside) drop[index] = 1;
    }
    std::vector<PlanProblem> kept;
    for (std::size_t i = 0; i < plan.conflicts.size(); ++i)
      if (!drop[i]) kept.push_back(std::move(plan.conflicts[i]));
    plan.conflicts = std::move(kept);
  }
  // Masks: URZ cells all 12 edges; then every hex holding a split edge, from the marks of
  // all zones together (a block's cells keep mask 0: the block replaces them). Those are
  // the box zones' shells (every hex outside a URZ that holds an edge its zone split) and
  // the hexes around the concave zones' touched edges.
  for (const CellBox& b : zones)
    for (int k = b.lo[2]; k <= b.hi[2]; ++k)
      for (int j = b.lo[1]; j <= b.hi[1]; ++j)
        for (int i = b.lo[0]; i <= b.hi[0]; ++i) plan.mask[lm.hex_at({i, j, k}).idx()] = kAllEdges;
  for (const ConcaveRegion& reg : concave)
    for (const CellBox& b : reg.parts)
      for (int k = b.lo[2]; k <= b.hi[2]; ++k)
        for (int j = b.lo[1]; j <= b.hi[1]; ++j)
          for (int i = b.lo[0]; i <= b.hi[0]; ++i) plan.mask[lm.hex_at({i, j, k}).idx()] = kAllEdges;
  const std::uint32_t done = mk.new_stamp();
  auto& seen = mk.hstamp();
  auto set_mask = [&](std::uint32_t hh) {
    if (seen[hh] == done || plan.mask[hh] == kAllEdges) return;
    if (!plan.block_of.empty() && plan.block_of[hh] >= 0) return;
    seen[hh] = done;
    EdgeMask m = 0;
    for (int e = 0; e < hex::kEdges; ++e)
      if (mk.split(HexId(hh), e)) m = static_cast<EdgeMask>(m | (1u << e));
    plan.mask[hh] = m;
  };
  for (std::uint32_t hh : box_shells) set_mask(hh);
  for (std::size_t t = concave_touched; t < mk.n_touched(); ++t)
    for (std::uint32_t hh : lm.mesh.vertex_hexes(mk.touched_vertex(t))) set_mask(hh);
  for (std::size_t h = 0; h < plan.mask.size(); ++h) {
    const EdgeMask m = plan.mask[h];
    if (m == 0) {
      if (plan.block_of.empty() || plan.block_of[h] < 0) ++plan.output_hexes;
      else ++plan.refined_hexes;
      continue;
    }
    ++plan.refined_hexes;
    if (const templates::Placement* p = table.find(m)) {
      plan.output_hexes += p->hexes.size();
      ++plan.template_uses[library_index(p->tmpl)];
    }
  }
  for (const BlockPlacement& bp : plan.blocks) plan.output_hexes += bp.tmpl->hexes.size();
  return plan;
}

std::vector<PlanProblem> validate_plan(const LatticeMesh& lm, const RefinementPlan& plan) {
  std::vector<PlanProblem> out = plan.conflicts;
  const auto& table = refinement_table();
  std::size_t unfillable = 0;
  for (std::size_t h = 0; h < plan.mask.size(); ++h) {
    const EdgeMask m = plan.mask[h];
    if (m == 0 || table.find(m)) continue;
    if (++unfillable > 20) continue;  // the first 20 are named, the rest counted
    const Cell& c = lm.cell[h];
    out.push_back({"template", "hex " + std::to_string(h) + (c[0] == kNoCell ? std::string() : " (cell " + cell_str(c) + ")"),
                   "split mask " + templates::to_bits(templates::SplitPattern(m)) + " is filled by no library template"});
  }
  if (unfillable > 20)
    out.push_back({"template", std::to_string(unfillable - 20) + " more hexes", "masks filled by no library template"});
  // Every piece paired: each piece p of family f must have exactly one of its planes
  // (p, p + 1) on, and an on plane inside the domain must have pieces on both sides.
  const GridDims D = plan.dims;
  for (const Zone& z : plan.zones)
    for (const SheetFamily& f : z.families) {
      if (!z.parts.empty()) break;  // a concave zone: its pairing is checked as it is planned
      const int lo = z.urz.lo[f.axis];
      auto on = [&](int plane) {
        const int i = plane - lo;
        return i >= 0 && i < static_cast<int>(f.on.size()) && f.on[static_cast<std::size_t>(i)] != 0;
      };
      for (int p : f.pieces) {
        const int joins = int(on(p)) + int(on(p + 1));
        if (joins == 1) continue;
        Cell c = z.urz.lo;
        c[f.axis] = p;
        out.push_back({"dangling", std::string("family ") + kAxisName[f.axis] + ", piece at plane " + std::to_string(p) +
                                       "+1/2, cell " + cell_str(c),
                       joins == 0 ? "no row joins this piece to a partner or to the domain boundary"
                                  : "two rows claim this piece"});
      }
      for (const Row& r : f.rows) {
        const bool boundary = r.plane == 0 || r.plane == D[f.axis];
        const bool both = r.plane - 1 >= z.urz.lo[f.axis] && r.plane <= z.urz.hi[f.axis];
        if (!both && !boundary) {
          Cell c = z.urz.lo;
          c[f.axis] = std::min(std::max(r.plane, z.urz.lo[f.axis]), z.urz.hi[f.axis]);
          out.push_back({"dangling", std::string("family ") + kAxisName[f.axis] + ", row " + std::to_string(r.plane) +
                                         ", cell " + cell_str(c),
                         "the row lies at an end of the URZ inside the domain: its U-turn has one piece"});
        }
      }
    }
  return out;
}

}  // namespace hexdual::refine
