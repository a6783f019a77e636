// Concave zones: a URZ U that is a prism along one axis e through the whole domain, whose
// cross-section (normal to e) is a union of rectangles with concave corners (an L, a T, a
// cross, a staircase), refined as the thesis refines its two-concave regions (Section
// 3.2, Appendices B and C).
//
// The sheets are planned by the box rule of plan.hpp, read on cell sets instead of boxes:
//   - the family order starts with e (f1 = e): its new sheets, parallel to the
//     cross-section, turn in the first transition layer all around U, and the other two
//     families pass through that layer as slabs and turn in the second;
//   - family f's region R_f is U grown by one cell layer along each of its border axes
//     that an earlier family uses for first-layer U-turns (a dilation of the cell set);
//     cells of R_f \ U get a slab of f;
//   - the pairing is one 2-colouring of the planes f = r for the whole zone: an end of U
//     along f inside the domain (a face of U normal to f) must be an off plane, so all
//     ends must have one parity (else the zone is refused: rule "pairing"); with no end
//     inside the domain the rows are at the odd planes, as for a box;
//   - a row is the set of nodes of R_f's boundary (inside the domain) on an on plane, and
//     every hex outside R_f with a row node gets each edge with one end on the row split.
// On a box this is exactly plan.hpp's rule. At a concave corner of the cross-section the
// two arms' transition zones overlap in a 2 x 2 block of cells per layer along e, whose
// masks no one-hex template fills (the cell at the corner has two refined faces that
// share an edge). Those 2 x 2 x 1 blocks get the two-concave template: its refined faces
// on the two arms, its concave edge on U's concave edge, its "on" face (the one with the
// first-layer U-turn of family e) on the on plane of family e, so that consecutive blocks
// along the edge are mirror images and share their faces across the edge node for node
// (thesis Appendix C: the central edge lines up from one block to the next). The masks
// around each block must split exactly the edges the template splits on its faces across
// the edge: that is checked edge by edge before anything is built, and the result goes
// through the dual checks like every refinement.
//
// What is refused (rule "concave", the zone then grows to its bounding box in closure):
// a corner whose 2 x 2 block is not outside U and inside the domain, two blocks that
// overlap, two cells of U touching only along an edge, and masks that do not match.
#include "concave.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "hexdual/core/error.hpp"

namespace hexdual::refine::impl {

const templates::BlockTemplate& placed_two_concave() {
  static const templates::BlockTemplate t = [] {
    const templates::BlockTemplate* lib = templates::find_block_template(templates::block_library(), "two-concave");
    if (!lib) throw Error("refine: the block library has no 'two-concave' template");
    // The template's concave edge runs along its y axis (block 2 x 1 x 2); its faces
    // across the edge (normal to x and z) meet the one-hex templates.
    return templates::fit_to_half_lattice(*lib, {true, false, true});
  }();
  return t;
}

std::size_t two_concave_index() {
  const auto lib = templates::block_library();
  const templates::BlockTemplate* t = templates::find_block_template(lib, "two-concave");
  return static_cast<std::size_t>(t - lib.data());
}

namespace {

/// A set of lattice cells inside a window box.
class CellSet {
 public:
  explicit CellSet(const CellBox& w) : w_(w), bits_(static_cast<std::size_t>(w.volume()), 0) {}
  [[nodiscard]] bool has(const Cell& c) const { return w_.contains(c) && bits_[index(c)] != 0; }
  void set(const Cell& c) { bits_[index(c)] = 1; }
  [[nodiscard]] const CellBox& window() const { return w_; }
  template <class F>
  void each(F&& f) const {
    std::size_t i = 0;
    for (int k = w_.lo[2]; k <= w_.hi[2]; ++k)
      for (int j = w_.lo[1]; j <= w_.hi[1]; ++j)
        for (int x = w_.lo[0]; x <= w_.hi[0]; ++x, ++i)
          if (bits_[i]) f(Cell{x, j, k});
  }

 private:
  [[nodiscard]] std::size_t index(const Cell& c) const {
    return (static_cast<std::size_t>(c[2] - w_.lo[2]) * static_cast<std::size_t>(w_.size(1)) +
            static_cast<std::size_t>(c[1] - w_.lo[1])) *
               static_cast<std::size_t>(w_.size(0)) +
           static_cast<std::size_t>(c[0] - w_.lo[0]);
  }
  CellBox w_;
  std::vector<char> bits_;
};

bool in_domain(const Cell& c, const GridDims& D) {
  for (int a = 0; a < 3; ++a)
    if (c[a] < 0 || c[a] >= D[a]) return false;
  return true;
}

/// s grown by one cell layer along axis x (both sides), inside the domain and the window.
CellSet grown_along(const CellSet& s, int x, const GridDims& D) {
  CellSet out = s;
  s.each([&](const Cell& c) {
    for (int d = -1; d <= 1; d += 2) {
      Cell n = c;
      n[x] += d;
      if (in_domain(n, D) && out.window().contains(n)) out.set(n);
    }
  });
  return out;
}

/// A unit edge of the template block on its faces across the edge, and whether the
/// template splits it (has a node at its midpoint).
struct OuterEdge {
  std::array<int, 3> p;  ///< lower end, block units
  int axis;
  bool split;
};

const std::vector<OuterEdge>& outer_edges() {
  static const std::vector<OuterEdge> edges = [] {
    const templates::BlockTemplate& t = placed_two_concave();
    std::vector<OuterEdge> out;
    auto has_point = [&](const Vec3& q) {
      for (const Vec3& p : t.points)
        if (std::abs(p.x - q.x) < 1e-9 && std::abs(p.y - q.y) < 1e-9 && std::abs(p.z - q.z) < 1e-9) return true;
      return false;
    };
    for (int z = 0; z <= t.block[2]; ++z)
      for (int y = 0; y <= t.block[1]; ++y)
        for (int x = 0; x <= t.block[0]; ++x)
          for (int a = 0; a < 3; ++a) {
            const std::array<int, 3> p{x, y, z};
            if (p[static_cast<std::size_t>(a)] + 1 > t.block[static_cast<std::size_t>(a)]) continue;
            const bool on_x = a != 0 && (x == 0 || x == t.block[0]);
            const bool on_z = a != 2 && (z == 0 || z == t.block[2]);
            if (!on_x && !on_z) continue;
            Vec3 mid{static_cast<double>(x), static_cast<double>(y), static_cast<double>(z)};
            mid[a] += 0.5;
            out.push_back({p, a, has_point(mid)});
          }
    return out;
  }();
  return edges;
}

/// Marks U's sheets (the rule at the top of this file) in `mk` with the family order
/// `order`, and fills z.families. Returns what prevents it (empty: done); end_parity gets,
/// per axis, the parity of the planes that are off.
std::string mark_sheets(const LatticeMesh& lm, const CellSet& U, const CellBox& bounds, std::size_t zone_index,
                        const std::array<int, 3>& order, Marker& mk, Zone& z, std::array<int, 3>& end_parity) {
  const HexMesh& mesh = lm.mesh;
  const GridDims D = lm.dims();
  auto in_set = [&](const CellSet& s, std::uint32_t h) {
    const Cell& c = lm.cell[h];
    return c[0] != kNoCell && s.has(c);
  };
  // The URZ's surface edges: every face of U with a neighbour outside U in the domain.
  U.each([&](const Cell& c) {
    for (int a = 0; a < 3; ++a)
      for (int s = 0; s < 2; ++s) {
        Cell n = c;
        n[a] += s == 0 ? -1 : 1;
        if (!in_domain(n, D) || U.has(n)) continue;
        const HexId h = lm.hex_at(c);
        const int f = hex::face_of(a, s);
        for (int q = 0; q < 4; ++q) {
          const int edge = hex::kFaceEdges[f][q];
          mk.mark(h, edge, Marker::token(zone_index, hex::edge_axis(edge)));
        }
      }
  });

  // The families.
  bool used[3] = {false, false, false};
  for (int rank = 0; rank < 3; ++rank) {
    const int f = order[static_cast<std::size_t>(rank)];
    SheetFamily& fam = z.families[static_cast<std::size_t>(rank)];
    fam.axis = f;
    fam.rank = rank + 1;
    const std::uint32_t tok = Marker::token(zone_index, f);
    const int border[2] = {(f + 1) % 3 < (f + 2) % 3 ? (f + 1) % 3 : (f + 2) % 3,
                           (f + 1) % 3 < (f + 2) % 3 ? (f + 2) % 3 : (f + 1) % 3};
    CellSet R = U;
    for (int x : border)
      if (used[x]) {
        R = grown_along(R, x, D);
        fam.grown[static_cast<std::size_t>(x)] = true;
      }
    CellBox rb = bounds;
    std::optional<Cell> coarse;
    R.each([&](const Cell& c) {
      rb = rb.joined(CellBox{c, c});
      if (!coarse && !lm.hex_at(c).is_valid()) coarse = c;
    });
    if (coarse) {
      return "family " + std::string(kAxisName[f]) + "'s transition would reach cell " + cell_str(*coarse) +
           ", which is not a cell of the finest lattice (fine cells)";
    }
    fam.region = rb;
    R.each([&](const Cell& c) {
      if (U.has(c)) return;
      ++fam.slab_cells;
      const HexId h = lm.hex_at(c);
      for (int q = 0; q < 4; ++q) mk.mark(h, 4 * f + q, tok);
    });
    // The ends of U along f inside the domain: all off, so one parity.
    int parity = -1;
    bool clash = false;
    int clash_a = 0, clash_b = 0;
    U.each([&](const Cell& c) {
      for (int s = 0; s < 2; ++s) {
        Cell n = c;
        n[f] += s == 0 ? -1 : 1;
        if (!in_domain(n, D) || U.has(n)) continue;
        const int plane = s == 0 ? c[f] : c[f] + 1;
        if (parity < 0) {
          parity = plane & 1;
          clash_a = plane;
        } else if ((plane & 1) != parity && !clash) {
          clash = true;
          clash_b = plane;
        }
      }
    });
    if (clash) {
      return std::string("the region ends along ") + kAxisName[f] + " at planes " + std::to_string(clash_a) + " and " +
           std::to_string(clash_b) + ", one even and one odd: the pieces between cannot all pair (pairing rule)";
    }
    end_parity[static_cast<std::size_t>(f)] = parity < 0 ? 0 : parity;
    const int par = end_parity[static_cast<std::size_t>(f)];
    auto on = [&](int r) { return ((r - par) & 1) != 0; };
    for (int p = bounds.lo[f]; p <= bounds.hi[f]; ++p) fam.pieces.push_back(p);
    for (int r = bounds.lo[f]; r <= bounds.hi[f] + 1; ++r) fam.on.push_back(on(r) ? 1 : 0);
    // Rows: the nodes of R's boundary on an on plane.
    const std::uint32_t vs = mk.new_stamp();
    const std::uint32_t seen = mk.new_stamp();
    auto& vstamp = mk.vstamp();
    std::vector<std::uint32_t> row_nodes;
    std::map<int, std::size_t> per_plane;
    std::vector<std::uint32_t> visited;
    R.each([&](const Cell& c) {
      const HexId h = lm.hex_at(c);
      for (int k = 0; k < 8; ++k) {
        const int plane = c[f] + hex::kCornerCoords[static_cast<std::size_t>(k)][static_cast<std::size_t>(f)];
        if (!on(plane)) continue;
        const std::uint32_t vtx = mesh.cell(h)[static_cast<std::size_t>(k)];
        if (vstamp[vtx] == vs || vstamp[vtx] == seen) continue;
        bool boundary = false;
        for (std::uint32_t hh : mesh.vertex_hexes(VertexId(vtx)))
          if (!in_set(R, hh)) boundary = true;
        vstamp[vtx] = boundary ? vs : seen;
        if (boundary) {
          row_nodes.push_back(vtx);
          ++per_plane[plane];
        }
      }
    });
    for (const auto& [plane, nodes] : per_plane) {
      Row row;
      row.plane = plane;
      row.on_domain_boundary = plane == 0 || plane == D[f];
      row.nodes = nodes;
      fam.rows.push_back(row);
    }
    const std::uint32_t hs = mk.new_stamp();
    auto& hstamp = mk.hstamp();
    for (std::uint32_t vtx : row_nodes)
      for (std::uint32_t hh : mesh.vertex_hexes(VertexId(vtx))) {
        if (hstamp[hh] == hs) continue;
        hstamp[hh] = hs;
        if (in_set(R, hh)) continue;
        const HexCell& cell = mesh.cell(HexId(hh));
        bool row_corner[8];
        for (int c = 0; c < 8; ++c) row_corner[c] = vstamp[cell[static_cast<std::size_t>(c)]] == vs;
        bool any = false;
        for (int edge = 0; edge < hex::kEdges; ++edge)
          if (row_corner[hex::kEdgeCorners[edge][0]] != row_corner[hex::kEdgeCorners[edge][1]]) {
            mk.mark(HexId(hh), edge, tok);
            any = true;
          }
        fam.uturn_hexes += any ? 1 : 0;
      }
    for (int x : border)
      if (!fam.grown[static_cast<std::size_t>(x)]) used[x] = true;
  }

  return {};
}

}  // namespace

ConcavePlan plan_concave_zone(const LatticeMesh& lm, const ConcaveRegion& region, std::size_t zone_index,
                              const std::array<int, 3>& order, Marker& mk, std::uint32_t first_edge) {
  const HexMesh& mesh = lm.mesh;
  const GridDims D = lm.dims();
  ConcavePlan out;
  Zone& z = out.zone;
  const int e = region.axis;
  const int u = (e + 1) % 3 < (e + 2) % 3 ? (e + 1) % 3 : (e + 2) % 3;
  const int v = 3 - e - u;
  z.parts = region.parts;
  z.concave_axis = e;
  z.order = order;
  CellBox bounds = region.parts.front();
  for (const CellBox& b : region.parts) bounds = bounds.joined(b);
  z.urz = bounds;
  auto fail = [&](const std::string& detail) {
    out.problems.push_back({"concave", "concave zone " + std::to_string(zone_index), detail});
    out.hexes = std::numeric_limits<std::size_t>::max();
  };
  if (order[0] != e) {
    fail(std::string("the family order must start with the concave edges' axis ") + kAxisName[e]);
    return out;
  }
  const CellBox W = bounds.grown(3).clipped(D);
  CellSet U(W);
  std::size_t n_urz = 0;
  for (const CellBox& b : region.parts)
    for (int k = b.lo[2]; k <= b.hi[2]; ++k)
      for (int j = b.lo[1]; j <= b.hi[1]; ++j)
        for (int i = b.lo[0]; i <= b.hi[0]; ++i) {
          if (!U.has({i, j, k})) ++n_urz;
          U.set({i, j, k});
        }
  auto in_set = [&](const CellSet& s, std::uint32_t h) {
    const Cell& c = lm.cell[h];
    return c[0] != kNoCell && s.has(c);
  };

  // The concave corners of the cross-section (U is the same in every layer along e) and
  // their 2 x 2 blocks of cells, outside U.
  struct Corner {
    int a, b, su, sv;
  };
  std::vector<Corner> corners;
  for (int a = std::max(1, bounds.lo[u]); a <= std::min(D[u] - 1, bounds.hi[u] + 1); ++a)
    for (int b = std::max(1, bounds.lo[v]); b <= std::min(D[v] - 1, bounds.hi[v] + 1); ++b) {
      bool in[2][2];
      int n = 0;
      for (int du = 0; du < 2; ++du)
        for (int dv = 0; dv < 2; ++dv) {
          Cell c{};
          c[e] = 0;
          c[u] = a - 1 + du;
          c[v] = b - 1 + dv;
          in[du][dv] = U.has(c);
          n += in[du][dv] ? 1 : 0;
        }
      if (n == 2 && in[0][0] == in[1][1]) {
        Cell c{};
        c[u] = a;
        c[v] = b;
        fail(std::string("two parts touch only along the edge through node ") + cell_str(c) + " (along " + kAxisName[e] + ")");
        return out;
      }
      if (n != 3) continue;
      for (int du = 0; du < 2; ++du)
        for (int dv = 0; dv < 2; ++dv)
          if (!in[du][dv]) corners.push_back({a, b, du == 1 ? 1 : -1, dv == 1 ? 1 : -1});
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
            fail("the concave edge through node " + cell_str(node) + " (along " + kAxisName[e] +
                 ") needs a 2 x 2 block of cells outside the region, of the finest lattice; cell " + cell_str(c) + " is not");
            return out;
          }
          if (!block_cell.emplace(h.idx(), pending.size()).second) {
            fail("the two-concave blocks of two concave edges overlap in cell " + cell_str(c));
            return out;
          }
          p.hexes.push_back(h.idx());
        }
      pending.push_back(std::move(p));
    }
  }

  const std::size_t first_touched = mk.n_touched();
  std::array<int, 3> end_parity{0, 0, 0};  // per axis: the parity of the off planes
  if (const std::string why = mark_sheets(lm, U, bounds, zone_index, order, mk, z, end_parity); !why.empty()) {
    fail(why);
    return out;
  }

  // The blocks: orientation, mirror, and the check of the edges on their faces across
  // the edge against the marks.
  const templates::BlockTemplate& tmpl = placed_two_concave();
  const std::size_t tmpl_index = two_concave_index();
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
      fail("the concave edge through node " + cell_str(node) + ": family " + kAxisName[e] +
           " has " + (upper ? "rows on both planes" : "no row on either plane") + " of layer " + std::to_string(p.layer));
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
        // The edge's two ends in the lattice, and a block cell holding it.
        Cell p0{}, p1{};
        for (int t = 0; t < 3; ++t) {
          const int la = bp.axis[static_cast<std::size_t>(t)];
          int q0 = oe.p[static_cast<std::size_t>(t)], q1 = q0 + (t == oe.axis ? 1 : 0);
          p0[la] = bp.origin[la] + bp.sign[static_cast<std::size_t>(t)] * q0;
          p1[la] = bp.origin[la] + bp.sign[static_cast<std::size_t>(t)] * q1;
        }
        bool found = false;
        for (std::uint32_t hh : p.hexes) {
          const Cell& c = lm.cell[hh];
          bool holds = true;
          for (int a = 0; a < 3; ++a) {
            const int lo = std::min(p0[a], p1[a]), hi = std::max(p0[a], p1[a]);
            if (lo < c[a] || hi > c[a] + 1) holds = false;
          }
          if (!holds) continue;
          const int c0 = hex::corner_at(p0[0] - c[0], p0[1] - c[1], p0[2] - c[2]);
          const int c1 = hex::corner_at(p1[0] - c[0], p1[1] - c[1], p1[2] - c[2]);
          const int local = hex::edge_between(c0, c1);
          found = true;
          if (mk.split(HexId(hh), local) != oe.split) match = false;
          break;
        }
        if (!found) throw Error("plan_concave_zone: a block edge outside its cells");
        if (!match) break;
      }
      placed = match;
    }
    if (!placed) {
      fail("the concave edge through node " + cell_str(node) + " (along " + kAxisName[e] +
           "): the split edges around its 2 x 2 block do not match the two-concave template's faces");
      return out;
    }
    out.blocks.push_back(std::move(bp));
  }
  for (const auto& [h, b] : block_cell) out.block_cells.push_back(h);

  // Masks of the hexes around U, except the blocks' cells.
  const std::uint32_t hs = mk.new_stamp();
  auto& hstamp = mk.hstamp();
  const auto& table = refinement_table();
  const auto& tq = template_quality();
  std::size_t hexes = 0;
  double qmin = 1;
  std::size_t unfillable = 0;
  for (std::size_t i = first_touched; i < mk.n_touched(); ++i)
    for (std::uint32_t hh : mesh.vertex_hexes(mk.touched_vertex(i))) {
      if (hstamp[hh] == hs) continue;
      hstamp[hh] = hs;
      if (in_set(U, hh) || block_cell.count(hh)) continue;
      EdgeMask m = 0;
      for (int edge = 0; edge < hex::kEdges; ++edge)
        if (mk.split(HexId(hh), edge)) m = static_cast<EdgeMask>(m | (1u << edge));
      if (m == 0) continue;
      const templates::Placement* pl = table.find(m);
      if (!pl) {
        ++unfillable;
        continue;
      }
      hexes += pl->hexes.size();
      qmin = std::min(qmin, tq[library_index(pl->tmpl)]);
    }
  if (unfillable) {
    fail(std::to_string(unfillable) + " hexes around the region have split masks no one-hex template fills");
    return out;
  }
  const templates::Placement* full = table.find(kAllEdges);
  hexes += n_urz * full->hexes.size() + out.blocks.size() * tmpl.hexes.size();
  qmin = std::min(qmin, tq[library_index(full->tmpl)]);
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
