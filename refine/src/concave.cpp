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
// A union that is no prism but has three-concave corners (a node with seven of its eight
// cells in U: a notch, as in the thesis's Table E-1) gets the three-concave template
// (Appendix D) at each: its tripod (a 2 x 2 x 2 centre and, along each axis, legs and a
// capstone) in the free octant, fitted to the half lattice on all its faces; every
// concave edge of U must be one of a tripod's. A concave edge 2 + 2n cells long gets n
// legs (the library template has one; templates::repeat_slab repeats or removes it, as
// the thesis repeats its legs along longer edges). The sheet rule above does not split
// exactly the edges the tripod's faces split (the thesis re-marks rows near the corner),
// so the edges of the cells near the tripods (within 3 cells, or the longest concave
// edge's length - 1) are set by a depth-first search (EdgeSearch) that makes every hex
// there fillable by a one-hex template, with the tripods' and U's edges fixed. An edge
// between two three-concave corners (a groove, a pocket) has no capstone: the two
// tripods' arms meet leg to leg. A concave edge with no three-concave corner that ends
// inside the grid (at faces of U across it; one end may be on the domain boundary) gets
// the tripod's arm without its centre (placed_concave_arm: a mirrored capstone, legs, a
// capstone) in the 2 x 2 cells of its free quadrant, searched around in the same way.
//
// What is refused (rule "concave", the zone then grows to its bounding box in closure):
// a corner whose block is not outside U and inside the domain, an odd concave edge, an
// edge that ends on the domain boundary (unless the zone is a prism through the domain)
// or where U does not end across it, blocks that overlap, two cells of U touching only
// along an edge, two parities, masks that do not match, a search that finds nothing, and
// a placement with forced-flat corners no smoothing in the mesh can lift (on the domain
// boundary, or another block's mirror image: forced_flat_corners) in every orientation.
#include "concave.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <unordered_map>

#include "hexdual/core/error.hpp"

namespace hexdual::refine::impl {

namespace {

const templates::BlockTemplate& library_block(const char* name) {
  const templates::BlockTemplate* t = templates::find_block_template(templates::block_library(), name);
  if (!t) throw Error(std::string("refine: the block library has no '") + name + "' template");
  return *t;
}

}  // namespace

const templates::BlockTemplate& placed_two_concave() {
  // The template's concave edge runs along its y axis (block 2 x 1 x 2); its faces across
  // the edge (normal to x and z) meet the one-hex templates, those along it the next block.
  static const templates::BlockTemplate t = templates::fit_to_half_lattice(library_block("two-concave"), {true, false, true});
  return t;
}

const templates::BlockTemplate& placed_three_concave(std::array<int, 3> legs, std::array<bool, 3> caps) {
  // Every face of the tripod meets one-hex templates (or the URZ).
  static const templates::BlockTemplate base = templates::fit_to_half_lattice(library_block("three-concave"), {true, true, true});
  if (legs == std::array<int, 3>{1, 1, 1} && caps == std::array<bool, 3>{true, true, true}) return base;
  static std::mutex mutex;
  static std::map<std::pair<std::array<int, 3>, std::array<bool, 3>>, std::unique_ptr<templates::BlockTemplate>> made;
  std::lock_guard lock(mutex);
  auto& slot = made[{legs, caps}];
  if (!slot) {
    // The legs are the slabs 2-4 along each axis (the centre is 0-2, the capstone 4-6);
    // lengthening one arm leaves the others' slabs where they were. An arm without its
    // capstone ends in its last leg's face toward it (flattened onto the plane there).
    templates::BlockTemplate t = base;
    for (int a = 0; a < 3; ++a)
      if (legs[static_cast<std::size_t>(a)] != 1) t = templates::repeat_slab(t, a, 2, 4, legs[static_cast<std::size_t>(a)]);
    for (int a = 0; a < 3; ++a)
      if (!caps[static_cast<std::size_t>(a)]) {
        std::array<int, 3> hi = t.block;
        hi[static_cast<std::size_t>(a)] -= 2;
        t = templates::extract_block(t, {0, 0, 0}, hi);
      }
    slot = std::make_unique<templates::BlockTemplate>(std::move(t));
  }
  return *slot;
}

const templates::BlockTemplate& placed_concave_arm(int axis, int legs, bool start_cap, bool end_cap) {
  if (legs < 1 || (!start_cap && !end_cap)) throw Error("placed_concave_arm: an arm has a leg and at least one capstone");
  static std::mutex mutex;
  static std::map<std::array<int, 4>, std::unique_ptr<templates::BlockTemplate>> made;
  std::lock_guard lock(mutex);
  auto& slot = made[{axis, legs, start_cap ? 1 : 0, end_cap ? 1 : 0}];
  if (!slot) {
    // The tripod's arm along `axis` (2-6 there, 0-2 across): a leg at 2-4 and a capstone
    // at 4-6; its mirror image caps the other end. Each face between the pieces is the
    // leg's 8-quad face (glue_blocks checks it), so the arm is a capstone, `legs` legs
    // and a capstone, welded node for node.
    const templates::BlockTemplate& tripod = placed_three_concave();
    auto piece = [&](int lo, int hi) {
      std::array<int, 3> a{0, 0, 0}, b{2, 2, 2};
      a[static_cast<std::size_t>(axis)] = lo;
      b[static_cast<std::size_t>(axis)] = hi;
      return templates::extract_block(tripod, a, b);
    };
    const templates::BlockTemplate cap = piece(4, 6), leg = piece(2, 4);
    templates::BlockTemplate t;
    if (start_cap && end_cap) {
      t = templates::glue_blocks(templates::glue_blocks(templates::mirror_block(cap, axis), leg, axis), cap, axis);
      if (legs != 1) t = templates::repeat_slab(t, axis, 2, 4, legs);
    } else {
      // One end on the domain boundary: there the leg's face toward the tripod's centre
      // (its own positions kept: glue_blocks keeps the first block's), snapped onto the
      // half lattice as every outer face (the face toward the capstone would not snap: an
      // inner node of it is nearest a node of its rim). Legs then the capstone make an
      // open start; mirrored, an open end.
      t = cap;
      for (int i = 0; i < legs; ++i) t = templates::glue_blocks(leg, t, axis);
      t = templates::fit_to_half_lattice(t, {true, true, true});
      if (start_cap) t = templates::mirror_block(t, axis);
    }
    slot = std::make_unique<templates::BlockTemplate>(std::move(t));
  }
  return *slot;
}

std::size_t block_index(const templates::BlockTemplate& placed) {
  const auto lib = templates::block_library();
  return static_cast<std::size_t>(&library_block(placed.name.c_str()) - lib.data());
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
  [[nodiscard]] std::size_t index(const Cell& c) const { return w_.offset(c); }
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

/// A unit edge on the template's outer faces (those normal to the axes it is fitted on),
/// and whether the template splits it (has a node at its midpoint).
struct OuterEdge {
  std::array<int, 3> p;  ///< lower end, block units
  int axis;
  bool split;
};

std::vector<OuterEdge> make_outer_edges(const templates::BlockTemplate& t, std::array<bool, 3> outer_axes) {
  const std::array<int, 3> B = t.block;
  // The coarse cells the template fills (its hexes' centroids).
  std::vector<char> filled(static_cast<std::size_t>(B[0] * B[1] * B[2]), 0);
  auto at = [&](int x, int y, int z) -> char {
    if (x < 0 || y < 0 || z < 0 || x >= B[0] || y >= B[1] || z >= B[2]) return 0;
    return filled[static_cast<std::size_t>((z * B[1] + y) * B[0] + x)];
  };
  for (const HexCell& h : t.hexes) {
    Vec3 c{};
    for (auto v : h) c = c + t.points[v] * 0.125;
    filled[static_cast<std::size_t>((static_cast<int>(c.z) * B[1] + static_cast<int>(c.y)) * B[0] + static_cast<int>(c.x))] = 1;
  }
  auto has_point = [&](const Vec3& q) {
    for (const Vec3& p : t.points)
      if (std::abs(p.x - q.x) < 1e-9 && std::abs(p.y - q.y) < 1e-9 && std::abs(p.z - q.z) < 1e-9) return true;
    return false;
  };
  std::vector<OuterEdge> out;
  for (int z = 0; z <= B[2]; ++z)
    for (int y = 0; y <= B[1]; ++y)
      for (int x = 0; x <= B[0]; ++x)
        for (int a = 0; a < 3; ++a) {
          const std::array<int, 3> p{x, y, z};
          if (p[static_cast<std::size_t>(a)] + 1 > B[static_cast<std::size_t>(a)]) continue;
          // The four cells around the edge; a face between a filled and an empty one is a
          // boundary face, normal to the axis they differ along.
          const int b = (a + 1) % 3, c = (a + 2) % 3;
          char around[2][2];
          for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j) {
              std::array<int, 3> q = p;
              q[static_cast<std::size_t>(b)] += i - 1;
              q[static_cast<std::size_t>(c)] += j - 1;
              around[i][j] = at(q[0], q[1], q[2]);
            }
          const bool on_b = (around[0][0] != around[1][0]) || (around[0][1] != around[1][1]);  // faces normal to b
          const bool on_c = (around[0][0] != around[0][1]) || (around[1][0] != around[1][1]);
          if (!((on_b && outer_axes[static_cast<std::size_t>(b)]) || (on_c && outer_axes[static_cast<std::size_t>(c)]))) continue;
          Vec3 mid{static_cast<double>(x), static_cast<double>(y), static_cast<double>(z)};
          mid[a] += 0.5;
          out.push_back({p, a, has_point(mid)});
        }
  return out;
}

const std::vector<OuterEdge>& outer_edges() {
  static const std::vector<OuterEdge> edges = make_outer_edges(placed_two_concave(), {true, false, true});
  return edges;
}

const std::vector<OuterEdge>& tripod_edges(const templates::BlockTemplate& tripod) {
  static std::mutex mutex;
  static std::map<const templates::BlockTemplate*, std::vector<OuterEdge>> made;
  std::lock_guard lock(mutex);
  auto [it, fresh] = made.try_emplace(&tripod);
  if (fresh) it->second = make_outer_edges(tripod, {true, true, true});
  return it->second;
}

/// The corners of t's hexes that its block planes force flat (templates::
/// forced_flat_corners: a corner and its three neighbours in the hex, all on t's boundary
/// and in one axis plane), as the four points (block units) and the plane's axis. Such a corner stays flat as long as those nodes stay in the plane. In a
/// mesh the plane is interior and the smoothing in the mesh lifts it (refine_grid), with
/// two exceptions a placement can see: the plane is the domain boundary (its nodes stay in
/// it), or another block has the same four nodes as a forced-flat corner (two templates
/// welded face to face as mirror images: the two corners' terms are opposite whatever the
/// positions, so one is flat or inverted). Made once per template.
struct FlatCorner {
  std::array<Vec3, 4> points;
  int axis;
};
const std::vector<FlatCorner>& forced_flat_corners(const templates::BlockTemplate& t) {
  static std::mutex mutex;
  static std::map<const templates::BlockTemplate*, std::vector<FlatCorner>> made;
  std::lock_guard lock(mutex);
  auto [it, fresh] = made.try_emplace(&t);
  if (!fresh) return it->second;
  const HexMesh m = t.mesh();
  for (const templates::ForcedFlatCorner& c : templates::forced_flat_corners(m)) {
    FlatCorner fc{};
    const HexCell& cell = m.cell(c.hex);
    fc.points[0] = m.point(VertexId(cell[static_cast<std::size_t>(c.corner)]));
    for (int i = 0; i < 3; ++i) fc.points[static_cast<std::size_t>(i + 1)] = m.point(VertexId(cell[static_cast<std::size_t>(hex::corner_along(c.corner, i))]));
    fc.axis = c.axis;
    it->second.push_back(fc);
  }
  return it->second;
}

/// The lattice edge of a block's outer edge under placement bp: a hex of `cells` holding
/// it and its local edge (hex invalid when none of them holds it).
std::pair<HexId, int> placed_edge(const LatticeMesh& lm, const BlockPlacement& bp, const OuterEdge& oe,
                                  std::span<const std::uint32_t> cells) {
  Cell p0{}, p1{};
  for (int t = 0; t < 3; ++t) {
    const int la = bp.axis[static_cast<std::size_t>(t)];
    const int q0 = oe.p[static_cast<std::size_t>(t)], q1 = q0 + (t == oe.axis ? 1 : 0);
    p0[la] = bp.origin[la] + bp.sign[static_cast<std::size_t>(t)] * q0;
    p1[la] = bp.origin[la] + bp.sign[static_cast<std::size_t>(t)] * q1;
  }
  for (std::uint32_t hh : cells) {
    const Cell& c = lm.cell[hh];
    bool holds = true;
    for (int a = 0; a < 3; ++a)
      if (std::min(p0[a], p1[a]) < c[a] || std::max(p0[a], p1[a]) > c[a] + 1) holds = false;
    if (!holds) continue;
    const int c0 = hex::corner_at(p0[0] - c[0], p0[1] - c[1], p0[2] - c[2]);
    const int c1 = hex::corner_at(p1[0] - c[0], p1[1] - c[1], p1[2] - c[2]);
    return {HexId(hh), hex::edge_between(c0, c1)};
  }
  return {HexId(), -1};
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
    const std::array<int, 2> border = border_axes(f);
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

/// The URZ of a concave zone as a cell set over its bounding box grown by `margin` (and
/// clipped to the domain), with its bounding box and its number of cells.
struct ZoneCells {
  CellBox bounds;
  CellSet U;
  std::size_t cells = 0;
};
ZoneCells zone_cells(const ConcaveRegion& region, const GridDims& D, int margin) {
  CellBox bounds = region.parts.front();
  for (const CellBox& b : region.parts) bounds = bounds.joined(b);
  ZoneCells z{bounds, CellSet(bounds.grown(margin).clipped(D)), 0};
  for (const CellBox& b : region.parts)
    for (int k = b.lo[2]; k <= b.hi[2]; ++k)
      for (int j = b.lo[1]; j <= b.hi[1]; ++j)
        for (int i = b.lo[0]; i <= b.hi[0]; ++i) {
          if (!z.U.has({i, j, k})) ++z.cells;
          z.U.set({i, j, k});
        }
  return z;
}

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
      out.min_quality = std::min(out.min_quality, tq[library_index(pl->tmpl)]);
    }
  return out;
}

/// Search for the split edges around three-concave templates: every hex outside U and the
/// blocks within three cells of a block must get a mask a one-hex template fills (or 0),
/// with the blocks' outer edges as the template splits them and U's edges split; the
/// edges within three cells start as planned and are flipped only where needed
/// (depth-first, the planned value tried first). solve returns false when no assignment
/// is found within the node budget; on success each() gives the values.
///
/// The structure (the hexes' edge slots, which slots are variables, in what order, and
/// the planned values) is built once per zone and order; solve is then called once per
/// tripod orientation with that orientation's fixed edges. Each hex keeps its state (per
/// edge: unknown, known not split, known split, as one base-3 number), updated as the
/// search sets and clears a slot, so a consistency test is one lookup in a table made once.
class EdgeSearch {
 public:
  EdgeSearch(const LatticeMesh& lm, std::span<const std::uint32_t> free_hexes, const std::vector<char>& variable_hex)
      : hexes_(free_hexes.begin(), free_hexes.end()) {
    slots_.reserve(hexes_.size());
    std::vector<std::vector<std::uint32_t>> refs;  // per slot: hex position * 16 + local edge
    for (std::size_t k = 0; k < hexes_.size(); ++k) {
      const std::uint32_t h = hexes_[k];
      std::array<std::uint32_t, 12> slots{};
      for (int e = 0; e < hex::kEdges; ++e) {
        const std::uint32_t id = lm.mesh.edge(HexId(h), e).idx();
        auto [it, fresh] = index_.try_emplace(id, static_cast<std::uint32_t>(edge_.size()));
        const std::uint32_t i = it->second;
        if (fresh) {
          edge_.push_back(id);
          first_.emplace_back(h, e);
          in_variable_hex_.push_back(0);
          refs.emplace_back();
        }
        if (variable_hex[h] && !in_variable_hex_[i]) {
          // The slots in the order the search decides them: as a hex near the blocks first
          // lists them (a farther hex may have listed the slot before).
          in_variable_hex_[i] = 1;
          var_order_.push_back(i);
        }
        refs[i].push_back(static_cast<std::uint32_t>(k * 16 + static_cast<std::size_t>(e)));
        slots[static_cast<std::size_t>(e)] = i;
      }
      slots_.push_back(slots);
    }
    ref_start_.assign(1, 0);
    for (const auto& r : refs) {
      refs_.insert(refs_.end(), r.begin(), r.end());
      ref_start_.push_back(static_cast<std::uint32_t>(refs_.size()));
    }
    value_.resize(edge_.size());
    known_.resize(edge_.size());
    fixed_.resize(edge_.size());
    state_.resize(hexes_.size());
  }

  /// The planned values (as marked in mk) of the slots.
  [[nodiscard]] std::vector<char> planned(const Marker& mk) const {
    std::vector<char> out(edge_.size());
    for (std::size_t i = 0; i < edge_.size(); ++i) out[i] = mk.split(HexId(first_[i].first), first_[i].second) ? 1 : 0;
    return out;
  }
  /// The slot of mesh edge `id`, if one of the hexes holds it.
  [[nodiscard]] std::optional<std::uint32_t> slot(std::uint32_t id) const {
    const auto it = index_.find(id);
    if (it == index_.end()) return std::nullopt;
    return it->second;
  }
  [[nodiscard]] std::uint32_t n_slots() const { return static_cast<std::uint32_t>(edge_.size()); }
  [[nodiscard]] std::uint32_t edge(std::uint32_t slot) const { return edge_[slot]; }

  /// One search from the planned values `planned` (planned(mk)), with `fixed` per slot
  /// (-1 free, 0 or 1 fixed to that value).
  bool solve(const std::vector<char>& planned, const std::vector<signed char>& fixed, std::size_t budget) {
    vars_.clear();
    for (std::uint32_t i = 0; i < edge_.size(); ++i) {
      fixed_[i] = fixed[i] >= 0 ? 1 : 0;
      value_[i] = fixed[i] >= 0 ? static_cast<char>(fixed[i]) : planned[i];
      known_[i] = fixed[i] >= 0 || !in_variable_hex_[i] ? 1 : 0;
    }
    for (std::uint32_t i : var_order_)
      if (!fixed_[i]) vars_.push_back(i);
    for (std::size_t k = 0; k < hexes_.size(); ++k) {
      std::uint32_t state = 0;
      for (int e = 0; e < hex::kEdges; ++e) {
        const std::uint32_t i = slots_[k][static_cast<std::size_t>(e)];
        if (known_[i]) state += (value_[i] ? 2u : 1u) * kPow3[static_cast<std::size_t>(e)];
      }
      state_[k] = state;
      if (!consistent(static_cast<std::uint32_t>(k))) return false;
    }
    std::size_t nodes = 0;
    return dfs(0, nodes, budget);
  }
  /// The values of the last successful search, and setting them (a search repeated with
  /// the same inputs has the same outcome).
  [[nodiscard]] const std::vector<char>& values() const { return value_; }
  void set_values(const std::vector<char>& v) { value_ = v; }
  /// (hex, local edge, split) for every edge the search decided.
  template <class F>
  void each(F&& f) const {
    for (std::size_t k = 0; k < hexes_.size(); ++k)
      for (int e = 0; e < hex::kEdges; ++e) f(HexId(hexes_[k]), e, value_[slots_[k][static_cast<std::size_t>(e)]] != 0);
  }

 private:
  /// A hex's state in one search: per edge e, 3^e times 0 (unknown), 1 (known, not
  /// split) or 2 (known, split).
  static constexpr std::array<std::uint32_t, 12> kPow3{1, 3, 9, 27, 81, 243, 729, 2187, 6561, 19683, 59049, 177147};
  /// Bit `state`: some mask a one-hex template fills (or 0) has the known edges' values.
  /// 3^12 bits (65 KiB, so the search's lookups stay in cache), made once.
  static const std::vector<std::uint64_t>& consistent_table() {
    static const std::vector<std::uint64_t> bits = [] {
      constexpr std::uint32_t n = 531441;  // 3^12
      std::vector<std::uint64_t> t((n + 63) / 64, 0);
      std::array<std::uint32_t, 4096> sum{};  // per edge set: the sum of 3^e over it
      for (unsigned x = 1; x < 4096; ++x) {
        const int e = std::countr_zero(x);
        sum[x] = sum[x & (x - 1)] + kPow3[static_cast<std::size_t>(e)];
      }
      for (unsigned m = 0; m < 4096; ++m) {
        if (m != 0 && !refinement_table().find(static_cast<EdgeMask>(m))) continue;
        for (unsigned known = 0; known < 4096; ++known) {
          const std::uint32_t i = sum[known] + sum[known & m];
          t[i / 64] |= std::uint64_t{1} << (i % 64);
        }
      }
      return t;
    }();
    return bits;
  }
  [[nodiscard]] bool consistent(std::uint32_t k) const {
    const std::uint32_t i = state_[k];
    return (table_[i / 64] >> (i % 64) & 1u) != 0;
  }
  bool dfs(std::size_t k, std::size_t& nodes, std::size_t budget) {
    if (k == vars_.size()) return true;
    if (++nodes > budget) return false;
    const std::uint32_t i = vars_[k];
    const char planned = value_[i];
    const std::uint32_t* r0 = refs_.data() + ref_start_[i];
    const std::uint32_t* r1 = refs_.data() + ref_start_[i + 1];
    for (int t = 0; t < 2; ++t) {
      const char v = t == 0 ? planned : static_cast<char>(1 - planned);
      value_[i] = v;
      known_[i] = 1;
      bool ok = true;
      const std::uint32_t weight = v ? 2u : 1u;
      for (const std::uint32_t* r = r0; r != r1; ++r) state_[*r >> 4] += weight * kPow3[*r & 15u];
      for (const std::uint32_t* r = r0; r != r1 && ok; ++r) ok = consistent(*r >> 4);
      if (ok && dfs(k + 1, nodes, budget)) return true;
      known_[i] = 0;
      for (const std::uint32_t* r = r0; r != r1; ++r) state_[*r >> 4] -= weight * kPow3[*r & 15u];
    }
    value_[i] = planned;
    return false;
  }

  const std::vector<std::uint64_t>& table_ = consistent_table();
  std::vector<std::uint32_t> hexes_;
  std::vector<std::array<std::uint32_t, 12>> slots_;  // per hex: its edges' slots
  std::unordered_map<std::uint32_t, std::uint32_t> index_;  // mesh edge -> slot
  std::vector<std::uint32_t> edge_;                   // per slot: the mesh edge
  std::vector<std::pair<std::uint32_t, int>> first_;  // per slot: the first (hex, local edge) holding it
  std::vector<char> in_variable_hex_;                 // per slot: held by a hex near the blocks
  std::vector<std::uint32_t> var_order_;              // slots held by hexes near the blocks, in search order
  std::vector<std::uint32_t> ref_start_, refs_;       // per slot: (hex position * 16 + local edge) of its hexes
  std::vector<char> value_, known_, fixed_;           // per slot, in one search
  std::vector<std::uint32_t> state_;                  // per hex, in one search (kPow3)
  std::vector<std::uint32_t> vars_;
};

/// The start of a concave zone's plan: its zone named after the region, and how a
/// problem is recorded (the zone then cannot be built: hexes SIZE_MAX).
void begin_zone(ConcavePlan& out, const ConcaveRegion& region, const std::array<int, 3>& order, const CellBox& bounds) {
  out.zone.parts = region.parts;
  out.zone.concave_axis = region.axis;
  out.zone.order = order;
  out.zone.urz = bounds;
}
void record_problem(ConcavePlan& out, std::size_t zone_index, const std::string& detail) {
  out.problems.push_back({"concave", "concave zone " + std::to_string(zone_index), detail});
  out.hexes = std::numeric_limits<std::size_t>::max();
}

/// What the plans of a notched zone share across the family orders (plan_refinement tries
/// six): the corners and their tripods' cells, the search region and the search's
/// structure, U's edges in it, per tripod orientation the blocks and their fixed edges, and
/// every search run so far with its planned values and outcome (the same inputs give the
/// same outcome, so it is not run again). A problem that does not depend on the order
/// (`before`) is reported before the sheets are marked, as each plan found it itself.
struct NotchShared {
  struct Corner {
    Cell node;
    std::array<int, 3> s;     ///< the free octant's side along each axis
    std::array<int, 3> legs;  ///< per lattice axis: the tripod's legs along it
    std::array<bool, 3> caps{true, true, true};  ///< per lattice axis: a capstone (else the edge's other corner's tripod)
  };
  struct Orientation {
    std::vector<BlockPlacement> placed;
    std::unordered_map<std::uint32_t, bool> fixed;  // mesh edge -> split, the tripods' edges
    std::vector<signed char> fixed_slot;            // per search slot: -1 free, else the value
    /// Every block's forced-flat corners (forced_flat_corners) by their four lattice
    /// positions (in 2^-20 units, sorted): the block holding each.
    std::map<std::array<std::array<std::int64_t, 3>, 4>, std::size_t> flat_corners;
    /// Non-empty: a block of this orientation has forced-flat corners no smoothing lifts
    /// (on the domain boundary, or another block's too), said here; the orientation is
    /// not used.
    std::string unfixable;
  };
  struct Searched {
    std::size_t perm;
    std::vector<char> planned;
    bool ok;
    std::vector<char> values;
  };
  std::optional<ZoneCells> zc;
  /// A concave edge without a three-concave corner that ends inside the grid (at one end
  /// at least): an arm of the tripod (capstones at the ends inside, legs) along it, in the
  /// free quadrant.
  struct Arm {
    int axis;               ///< the edge's lattice axis
    Cell origin;            ///< the node the arm's block starts from (two cells before the edge, or its start)
    std::array<int, 3> s;   ///< +1 along the axis; across, the free quadrant's side
    int legs;               ///< the edge is 2 legs cells long
    bool start_cap, end_cap;  ///< a capstone before / after the edge (else: the domain boundary)
  };
  std::vector<Corner> corners;
  std::vector<Arm> arms;
  std::unordered_map<std::uint32_t, std::size_t> block_cell;  // hex -> block: corners first, then arms
  std::vector<std::vector<std::uint32_t>> corner_cells;       // per block, its cells
  std::string before;
  std::vector<std::uint32_t> free_hexes;
  std::optional<EdgeSearch> search;
  std::vector<char> u_edge;  // per slot: an edge of a cell of U
  std::array<std::optional<Orientation>, 6> orientation;
  std::vector<Searched> searched;
};

namespace {

constexpr std::array<std::array<int, 3>, 6> kPermutations{{{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
/// Steps of one edge search (EdgeSearch::solve) before it gives up.
constexpr std::size_t kSearchSteps = 20000;

/// The concave edges of U that no tripod covers (NotchShared::block_cell), as arms
/// (NotchShared::Arm) with their cells added to the blocks. Returns why one cannot be
/// (empty: every edge has its arm): both ends on the domain boundary, an end inside where
/// U does not end across the edge, an odd length, no room for the 2 x 2 cells, an overlap.
std::string find_arms(const LatticeMesh& lm, const CellSet& U, const CellBox& bounds, NotchShared& ns) {
  const GridDims D = lm.dims();
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    // The edge lines along a: nodes (P_b, P_c) inside the domain's cross-section.
    for (int pb = std::max(1, bounds.lo[b]); pb <= std::min(D[b] - 1, bounds.hi[b] + 1); ++pb)
      for (int pc = std::max(1, bounds.lo[c]); pc <= std::min(D[c] - 1, bounds.hi[c] + 1); ++pc) {
        // The free quadrant of segment t (-1: not a concave segment), as (db, dc) in {0, 1}:
        // the cell at P_b - 1 + db, P_c - 1 + dc.
        auto free_quadrant = [&](int t) {
          int n = 0, q = -1;
          for (int db = 0; db < 2; ++db)
            for (int dc = 0; dc < 2; ++dc) {
              Cell x{};
              x[a] = t;
              x[b] = pb - 1 + db;
              x[c] = pc - 1 + dc;
              if (U.has(x)) ++n;
              else q = db * 2 + dc;
            }
          return n == 3 ? q : -1;
        };
        auto quadrant_cell = [&](int t, int q, int i, int j) {  // i, j: 0 at the edge, 1 a cell further
          Cell x{};
          x[a] = t;
          x[b] = (q / 2 == 1) ? pb + i : pb - 1 - i;
          x[c] = (q % 2 == 1) ? pc + j : pc - 1 - j;
          return x;
        };
        for (int t = std::max(0, bounds.lo[a]); t <= std::min(D[a] - 1, bounds.hi[a]); ++t) {
          const int q = free_quadrant(t);
          if (q < 0) continue;
          const auto covered = [&](int tt) {
            const HexId h = lm.hex_at(quadrant_cell(tt, q, 0, 0));
            return h.is_valid() && ns.block_cell.count(h.idx());
          };
          if (covered(t)) continue;
          // A run t0..t1-1 of uncovered segments with this free quadrant.
          const int t0 = t;
          int t1 = t;
          while (t1 < D[a] && free_quadrant(t1) == q && !covered(t1)) ++t1;
          t = t1 - 1;
          Cell node{};
          node[a] = t0;
          node[b] = pb;
          node[c] = pc;
          const std::string where = std::string("the concave edge along ") + kAxisName[a] + " from node " + cell_str(node);
          const bool start_cap = t0 > 0, end_cap = t1 < D[a];
          if (!start_cap && !end_cap)
            return where + " runs through the domain, but the region is no prism along it";
          if ((t1 - t0) % 2 != 0)
            return where + " is " + std::to_string(t1 - t0) + " cells long; its template covers 2, 4, 6, ... (legs of 2 cells)";
          // U must end across the edge at both ends (two layers of no cell of U around it):
          // the capstones' sides meet the transition there, as at a tripod's arm.
          for (const int tt : {t0 - 2, t0 - 1, t1, t1 + 1}) {
            if ((tt < t0 && !start_cap) || (tt >= t1 && !end_cap)) continue;
            for (int db = -2; db < 2; ++db)
              for (int dc = -2; dc < 2; ++dc) {
                Cell x{};
                x[a] = tt;
                x[b] = pb + db;
                x[c] = pc + dc;
                if (U.has(x)) return where + " does not end at a face of the region across it (cell " + cell_str(x) + " is the region's)";
              }
          }
          NotchShared::Arm arm{a, {}, {0, 0, 0}, (t1 - t0) / 2, start_cap, end_cap};
          arm.origin[a] = start_cap ? t0 - 2 : t0;
          arm.origin[b] = pb;
          arm.origin[c] = pc;
          arm.s[static_cast<std::size_t>(a)] = 1;
          arm.s[static_cast<std::size_t>(b)] = q / 2 == 1 ? 1 : -1;
          arm.s[static_cast<std::size_t>(c)] = q % 2 == 1 ? 1 : -1;
          const std::size_t index = ns.corners.size() + ns.arms.size();
          std::vector<std::uint32_t> cells;
          for (int tt = start_cap ? t0 - 2 : t0; tt < (end_cap ? t1 + 2 : t1); ++tt)
            for (int i = 0; i < 2; ++i)
              for (int j = 0; j < 2; ++j) {
                const Cell x = quadrant_cell(tt, q, i, j);
                const HexId h = in_domain(x, D) ? lm.hex_at(x) : HexId();
                if (!h.is_valid() || U.has(x))
                  return where + " needs 2 x 2 cells outside the region, of the finest lattice, from two before it to two after it; cell " +
                         cell_str(x) + " is not";
                if (!ns.block_cell.emplace(h.idx(), index).second) return "the templates of two concave edges overlap in cell " + cell_str(x);
                cells.push_back(h.idx());
              }
          ns.arms.push_back(arm);
          ns.corner_cells.push_back(std::move(cells));
        }
      }
  }
  return {};
}

/// The order-independent part of a notched zone's plan (NotchShared).
void prepare_notch(const LatticeMesh& lm, const ConcaveRegion& region, NotchShared& ns) {
  const HexMesh& mesh = lm.mesh;
  const GridDims D = lm.dims();
  ns.zc = zone_cells(region, D, 8);
  const CellBox& bounds = ns.zc->bounds;
  const CellSet& U = ns.zc->U;
  auto& corners = ns.corners;
  auto& block_cell = ns.block_cell;
  // Three-concave corners: a node with 7 of its 8 cells in U; the tripod of the template
  // (a 2 x 2 x 2 centre and an arm of two 2 x 2 x 2 pieces along each axis) goes into the
  // free octant.
  for (int k = std::max(1, bounds.lo[2]); k <= std::min(D[2] - 1, bounds.hi[2] + 1); ++k)
    for (int j = std::max(1, bounds.lo[1]); j <= std::min(D[1] - 1, bounds.hi[1] + 1); ++j)
      for (int i = std::max(1, bounds.lo[0]); i <= std::min(D[0] - 1, bounds.hi[0] + 1); ++i) {
        int n = 0;
        Cell missing{};
        for (int d = 0; d < 8; ++d) {
          const Cell c{i - 1 + hex::kCornerCoords[static_cast<std::size_t>(d)][0], j - 1 + hex::kCornerCoords[static_cast<std::size_t>(d)][1],
                       k - 1 + hex::kCornerCoords[static_cast<std::size_t>(d)][2]};
          if (U.has(c)) ++n;
          else missing = c;
        }
        if (n != 7) continue;
        const Cell node{i, j, k};
        corners.push_back({node, {missing[0] == i ? 1 : -1, missing[1] == j ? 1 : -1, missing[2] == k ? 1 : -1}, {1, 1, 1}});
      }
  // The legs: a concave edge from the corner along axis a runs L cells (its segments have
  // the free octant's cell beside them and the other three in U); the template's centre
  // and legs, 2 cells each, cover it, so L = 2 + 2 legs, and the capstone lies beyond.
  for (NotchShared::Corner& k : corners)
    for (int a = 0; a < 3; ++a) {
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      auto cell_at = [&](int t, int db, int dc) {  // db, dc: 0 = the octant's side, 1 = the other
        Cell q{};
        q[a] = k.s[static_cast<std::size_t>(a)] > 0 ? k.node[a] + t : k.node[a] - 1 - t;
        q[b] = (k.s[static_cast<std::size_t>(b)] > 0) == (db == 0) ? k.node[b] : k.node[b] - 1;
        q[c] = (k.s[static_cast<std::size_t>(c)] > 0) == (dc == 0) ? k.node[c] : k.node[c] - 1;
        return q;
      };
      int length = 0;
      while (!U.has(cell_at(length, 0, 0)) && U.has(cell_at(length, 0, 1)) && U.has(cell_at(length, 1, 0)) && U.has(cell_at(length, 1, 1)))
        ++length;
      if (length % 2 != 0) {
        ns.before = std::string("the concave edge along ") + kAxisName[a] + " from the three-concave corner at node " + cell_str(k.node) +
                    " is " + std::to_string(length) + " cells long; the three-concave template covers 2, 4, 6, ... (its centre and legs, 2 cells each)";
        return;
      }
      k.legs[static_cast<std::size_t>(a)] = length / 2 - 1;
      // An edge between two three-concave corners (a groove or a pocket: the other end's
      // node is a corner whose free octant is this one mirrored along a): no capstone; the
      // two tripods' arms meet leg to leg, the first corner (in the order found) taking
      // the odd leg. Their centres take 2 cells at each end.
      Cell far = k.node;
      far[a] += k.s[static_cast<std::size_t>(a)] * length;
      for (const NotchShared::Corner& o : corners) {
        if (o.node != far) continue;
        std::array<int, 3> mirrored = k.s;
        mirrored[static_cast<std::size_t>(a)] = -mirrored[static_cast<std::size_t>(a)];
        if (o.s != mirrored) continue;
        // Legs of the two arms together. Where they meet, both end in a leg's face toward
        // its capstone (with no leg, the centre's face at those positions: repeat_slab
        // with no copy), so that the two faces weld node for node.
        const int shared = length / 2 - 2;
        if (shared < 0) {
          ns.before = std::string("the concave edge along ") + kAxisName[a] + " between the three-concave corners at nodes " + cell_str(k.node) +
                      " and " + cell_str(far) + " is " + std::to_string(length) + " cells long; two three-concave templates meeting on it need 4";
          return;
        }
        const bool first = &k < &o;
        k.legs[static_cast<std::size_t>(a)] = first ? (shared + 1) / 2 : shared / 2;
        k.caps[static_cast<std::size_t>(a)] = false;
      }
    }
  ns.corner_cells.resize(corners.size());
  for (std::size_t ci = 0; ci < corners.size(); ++ci) {
    const NotchShared::Corner& k = corners[ci];
    // The tripod: its centre (0-2 along every axis) and an arm of 2 + 2 legs cells along each.
    std::array<int, 3> extent{};
    for (std::size_t a = 0; a < 3; ++a) extent[a] = 2 + 2 * k.legs[a] + (k.caps[a] ? 2 : 0);
    for (int tz = 0; tz < extent[2]; ++tz)
      for (int ty = 0; ty < extent[1]; ++ty)
        for (int tx = 0; tx < extent[0]; ++tx) {
          if ((tx >= 2) + (ty >= 2) + (tz >= 2) > 1) continue;  // not in the tripod
          const std::array<int, 3> t{tx, ty, tz};
          Cell c{};
          for (int a = 0; a < 3; ++a)
            c[a] = k.s[static_cast<std::size_t>(a)] > 0 ? k.node[a] + t[static_cast<std::size_t>(a)] : k.node[a] - 1 - t[static_cast<std::size_t>(a)];
          const HexId h = in_domain(c, D) ? lm.hex_at(c) : HexId();
          if (!h.is_valid() || U.has(c)) {
            ns.before = "the three-concave corner at node " + cell_str(k.node) +
                        " needs its template's tripod of cells outside the region, of the finest lattice; cell " + cell_str(c) + " is not";
            return;
          }
          if (!block_cell.emplace(h.idx(), ci).second) {
            ns.before = "the three-concave templates of two corners overlap in cell " + cell_str(c);
            return;
          }
          ns.corner_cells[ci].push_back(h.idx());
        }
  }
  // Concave edges no tripod covers: runs of segments (three of the four cells around them
  // in U, the fourth not a block's), each the arm of a tripod without its centre: a
  // capstone at each end inside the domain (at a face of U across the edge), none at an
  // end on the domain boundary.
  if (const std::string why = find_arms(lm, U, bounds, ns); !why.empty()) {
    ns.before = why;
    return;
  }
  if (corners.empty() && ns.arms.empty()) {
    ns.before = "the region has concave edges but no three-concave corner, and is no prism through the domain";
    return;
  }
  // Every concave edge (three of its four cells in U) must be one of the blocks'.
  for (int k = std::max(0, bounds.lo[2] - 1); k <= std::min(D[2], bounds.hi[2] + 2); ++k)
    for (int j = std::max(0, bounds.lo[1] - 1); j <= std::min(D[1], bounds.hi[1] + 2); ++j)
      for (int i = std::max(0, bounds.lo[0] - 1); i <= std::min(D[0], bounds.hi[0] + 2); ++i)
        for (int a = 0; a < 3; ++a) {
          const Cell P{i, j, k};
          if (P[a] >= D[a]) continue;
          const int b = (a + 1) % 3, c = (a + 2) % 3;
          if (P[b] < 1 || P[b] >= D[b] || P[c] < 1 || P[c] >= D[c]) continue;
          int n = 0;
          Cell missing{};
          for (int db = 0; db < 2; ++db)
            for (int dc = 0; dc < 2; ++dc) {
              Cell q = P;
              q[b] += db - 1;
              q[c] += dc - 1;
              if (U.has(q)) ++n;
              else missing = q;
            }
          if (n == 2) {
            Cell q00 = P, q01 = P, q10 = P;
            q00[b] -= 1;
            q00[c] -= 1;
            q01[b] -= 1;
            q10[c] -= 1;
            if (U.has(q00) == U.has(P) && U.has(q01) == U.has(q10) && U.has(q00) != U.has(q01)) {
              ns.before = "two parts touch only along the edge at node " + cell_str(P);
              return;
            }
          }
          if (n == 3 && !block_cell.count(lm.hex_at(missing).idx())) {
            ns.before = "the concave edge at node " + cell_str(P) + " along " + kAxisName[a] +
                        " is not one of a three-concave template's (nor does the region run through the domain along it)";  // not reached: find_arms covers or refuses every edge
            return;
          }
        }

  // The search region: lattice cells outside U and the blocks within `radius` cells of
  // one (their edges are free), and one layer more (fixed, as planned). Three cells
  // suffice around a tripod whose concave edges are 2 or 4 long; longer legs need more:
  // the rows the sheet rule marks in the free octant then disagree with the legs' faces
  // all along them (found: a 6-long edge on two axes fails within 3 and is solved within
  // 5, 8 on three axes within 7), so the region reaches the far end of the longest edge.
  int longest = 0;
  for (const NotchShared::Corner& k : corners)
    for (std::size_t a = 0; a < 3; ++a) longest = std::max(longest, k.caps[a] ? 2 + 2 * k.legs[a] : 4 + 4 * k.legs[a]);
  for (const NotchShared::Arm& arm : ns.arms) longest = std::max(longest, 2 * arm.legs);
  const int radius = std::max(3, longest - 1);
  CellBox near{};
  bool any = false;
  for (const auto& [h, ci] : block_cell) {
    const Cell& c = lm.cell[h];
    near = any ? near.joined(CellBox{c, c}) : CellBox{c, c};
    any = true;
  }
  const CellBox reach = near.grown(radius + 1).clipped(D);
  std::vector<char> variable_hex(mesh.n_hexes(), 0);
  for (int k = reach.lo[2]; k <= reach.hi[2]; ++k)
    for (int j = reach.lo[1]; j <= reach.hi[1]; ++j)
      for (int i = reach.lo[0]; i <= reach.hi[0]; ++i) {
        const Cell c{i, j, k};
        const HexId h = lm.hex_at(c);
        // Not a cell of the finest lattice (at a later level: an earlier level's transition
        // or unrefined cells): outside the search, its edges as planned.
        if (!h.is_valid()) continue;
        if (U.has(c) || block_cell.count(h.idx())) continue;
        int dist = std::numeric_limits<int>::max();
        for (const auto& [bh, ci] : block_cell) {
          const Cell& bc = lm.cell[bh];
          int d = 0;
          for (int a = 0; a < 3; ++a) d = std::max(d, std::abs(bc[a] - c[a]));
          dist = std::min(dist, d);
        }
        if (dist > radius + 1) continue;
        // A cell beside one that is no lattice cell keeps its edges as planned too: the
        // search cannot check the masks of the hexes there.
        bool beside_other = false;
        for (int dz = -1; dz <= 1 && !beside_other; ++dz)
          for (int dy = -1; dy <= 1 && !beside_other; ++dy)
            for (int dx = -1; dx <= 1 && !beside_other; ++dx) {
              const Cell n{i + dx, j + dy, k + dz};
              beside_other = in_domain(n, D) && !lm.hex_at(n).is_valid();
            }
        ns.free_hexes.push_back(h.idx());
        variable_hex[h.idx()] = dist <= radius && !beside_other ? 1 : 0;
      }
  ns.search.emplace(lm, ns.free_hexes, variable_hex);
  const EdgeSearch& search = *ns.search;
  ns.u_edge.assign(search.n_slots(), 0);
  for (std::uint32_t h : ns.free_hexes) {
    const Cell& c = lm.cell[h];
    for (int e = 0; e < hex::kEdges; ++e) {
      // The four cells around the edge (the free hexes are cells of the finest lattice, so
      // a cell of U beside the edge holds it).
      const int a = hex::edge_axis(e);
      const int b = (a + 1) % 3, d = (a + 2) % 3;
      Cell p = c;
      p[b] += hex::kCornerCoords[static_cast<std::size_t>(hex::kEdgeCorners[e][0])][static_cast<std::size_t>(b)];
      p[d] += hex::kCornerCoords[static_cast<std::size_t>(hex::kEdgeCorners[e][0])][static_cast<std::size_t>(d)];
      bool in_u = false;
      for (int db = -1; db <= 0 && !in_u; ++db)
        for (int dd = -1; dd <= 0 && !in_u; ++dd) {
          Cell q = p;
          q[b] += db;
          q[d] += dd;
          in_u = U.has(q) && lm.hex_at(q).is_valid();
        }
      if (in_u) ns.u_edge[*search.slot(mesh.edge(HexId(h), e).idx())] = 1;
    }
  }
}

/// The blocks of orientation `pi` (kPermutations) and their fixed edges, with U's edges
/// split (unless a tripod's).
const NotchShared::Orientation& orientation(const LatticeMesh& lm, NotchShared& ns, std::size_t pi) {
  if (ns.orientation[pi]) return *ns.orientation[pi];
  const HexMesh& mesh = lm.mesh;
  const auto& perm = kPermutations[pi];
  const EdgeSearch& search = *ns.search;
  NotchShared::Orientation o;
  // A block of `cells` placed from `origin` toward the sides `s`, template axis t along
  // lattice axis perm[t], with its outer edges fixed as the template splits them.
  auto place = [&](const templates::BlockTemplate& tmpl, const std::vector<std::uint32_t>& cells, const std::array<int, 3>& s,
                   const Cell& origin) {
    BlockPlacement bp;
    bp.tmpl = &tmpl;
    bp.library_index = block_index(tmpl);
    bp.hexes = cells;
    for (std::size_t t = 0; t < 3; ++t) {
      const int la = perm[t];
      bp.axis[t] = la;
      bp.sign[t] = s[static_cast<std::size_t>(la)];
      bp.origin[la] = origin[la];
    }
    for (const OuterEdge& oe : tripod_edges(tmpl)) {
      const auto [hh, local] = placed_edge(lm, bp, oe, bp.hexes);
      if (!hh.is_valid()) throw Error("plan_notched_zone: a block's edge outside its cells");
      o.fixed[mesh.edge(hh, local).idx()] = oe.split;
    }
    // Its forced-flat corners (forced_flat_corners) must not lie on the domain boundary,
    // nor be another block's: no smoothing could make those hexes valid.
    const GridDims D = lm.dims();
    for (const FlatCorner& fc : forced_flat_corners(tmpl)) {
      std::array<std::array<std::int64_t, 3>, 4> key{};
      for (std::size_t i = 0; i < 4; ++i)
        for (std::size_t t = 0; t < 3; ++t) {
          const int la = bp.axis[t];
          key[i][static_cast<std::size_t>(la)] = std::llround((bp.origin[la] + bp.sign[t] * fc.points[i][static_cast<int>(t)]) * 1048576.0);
        }
      const int la = bp.axis[static_cast<std::size_t>(fc.axis)];
      const std::int64_t at = key[0][static_cast<std::size_t>(la)];
      if (o.unfixable.empty() && (at == 0 || at == static_cast<std::int64_t>(D[la]) * 1048576)) {
        o.unfixable = "a face on the domain boundary " + std::string(kAxisName[la]) + " = " + std::to_string(at / 1048576) +
                      " with hexes the template's planes force flat (smoothing keeps boundary nodes in that plane)";
      }
      std::sort(key.begin(), key.end());
      const auto [other, fresh] = o.flat_corners.try_emplace(key, o.placed.size());
      if (!fresh && other->second != o.placed.size() && o.unfixable.empty()) {
        char plane[32];
        std::snprintf(plane, sizeof plane, "%g", static_cast<double>(at) / 1048576.0);
        o.unfixable = "two templates welded face to face as mirror images at " + std::string(kAxisName[la]) + " = " + plane +
                      ", with the same forced-flat corners on both sides (a corner lifted on one side is inverted on the other)";
      }
    }
    o.placed.push_back(std::move(bp));
  };
  for (std::size_t ci = 0; ci < ns.corners.size(); ++ci) {
    // Template axis t goes along lattice axis perm[t]: its legs are that axis's.
    const NotchShared::Corner& k = ns.corners[ci];
    const auto p0 = static_cast<std::size_t>(perm[0]), p1 = static_cast<std::size_t>(perm[1]), p2 = static_cast<std::size_t>(perm[2]);
    place(placed_three_concave({k.legs[p0], k.legs[p1], k.legs[p2]}, {k.caps[p0], k.caps[p1], k.caps[p2]}), ns.corner_cells[ci], k.s, k.node);
  }
  for (std::size_t ai = 0; ai < ns.arms.size(); ++ai) {
    // The tripod's arm along the template axis the permutation turns to the edge's axis.
    const NotchShared::Arm& arm = ns.arms[ai];
    const int t_arm = static_cast<int>(std::find(perm.begin(), perm.end(), arm.axis) - perm.begin());
    place(placed_concave_arm(t_arm, arm.legs, arm.start_cap, arm.end_cap), ns.corner_cells[ns.corners.size() + ai], arm.s, arm.origin);
  }
  o.fixed_slot.assign(search.n_slots(), -1);
  for (const auto& [id, split] : o.fixed)
    if (const auto i = search.slot(id)) o.fixed_slot[*i] = split ? 1 : 0;
  for (std::uint32_t i = 0; i < search.n_slots(); ++i)
    if (ns.u_edge[i] && o.fixed_slot[i] < 0) o.fixed_slot[i] = 1;
  ns.orientation[pi] = std::move(o);
  return *ns.orientation[pi];
}

}  // namespace

NotchCache::NotchCache() = default;
NotchCache::~NotchCache() = default;

/// A concave zone with three-concave corners (a notch): plan_concave_zone for axis -1.
ConcavePlan plan_notched_zone(const LatticeMesh& lm, const ConcaveRegion& region, std::size_t zone_index,
                              const std::array<int, 3>& order, Marker& mk, NotchCache* cache) {
  const HexMesh& mesh = lm.mesh;
  NotchCache local;
  if (!cache) cache = &local;
  if (!cache->shared) {
    cache->shared = std::make_unique<NotchShared>();
    prepare_notch(lm, region, *cache->shared);
  }
  NotchShared& ns = *cache->shared;
  ConcavePlan out;
  Zone& z = out.zone;
  const CellBox& bounds = ns.zc->bounds;
  const CellSet& U = ns.zc->U;
  const std::size_t n_urz = ns.zc->cells;
  const auto& block_cell = ns.block_cell;
  begin_zone(out, region, order, bounds);
  auto fail = [&](const std::string& detail) {
    record_problem(out, zone_index, detail);
    return out;
  };
  if (!ns.before.empty()) return fail(ns.before);
  z.concave_edges = 3 * ns.corners.size() + ns.arms.size();
  z.three_concave_corners = ns.corners.size();

  const std::size_t first_touched = mk.n_touched();
  std::array<int, 3> end_parity{0, 0, 0};
  if (const std::string why = mark_sheets(lm, U, bounds, zone_index, order, mk, z, end_parity); !why.empty()) return fail(why);

  // The tripod's axis permutation: the first (in kPermutations order) for which the search
  // finds the edges around every tripod.
  EdgeSearch& search = *ns.search;
  const std::vector<char> planned = search.planned(mk);
  bool solved = false;
  std::string unfixable;
  for (std::size_t pi = 0; pi < kPermutations.size(); ++pi) {
    const NotchShared::Orientation& o = orientation(lm, ns, pi);
    if (!o.unfixable.empty()) {
      if (unfixable.empty()) unfixable = o.unfixable;
      continue;
    }
    const auto seen = std::find_if(ns.searched.begin(), ns.searched.end(),
                                   [&](const NotchShared::Searched& q) { return q.perm == pi && q.planned == planned; });
    bool ok = false;
    if (seen != ns.searched.end()) {
      ok = seen->ok;
      if (ok) search.set_values(seen->values);
    } else {
      ok = search.solve(planned, o.fixed_slot, kSearchSteps);
      ns.searched.push_back({pi, planned, ok, ok ? search.values() : std::vector<char>{}});
    }
    if (!ok) continue;
    const std::uint32_t tok = Marker::token(zone_index, order[0]);
    search.each([&](HexId h, int e, bool split) {
      if (mk.split(h, e) != split) out.forced_edges.push_back(mesh.edge(h, e).idx());
      mk.force(h, e, split, tok);
    });
    for (const auto& [id, split] : o.fixed) out.forced_edges.push_back(id);
    for (std::uint32_t i = 0; i < search.n_slots(); ++i)
      if (ns.u_edge[i] && !o.fixed.count(search.edge(i))) out.forced_edges.push_back(search.edge(i));
    out.blocks = o.placed;
    solved = true;
    break;
  }
  if (!solved && !unfixable.empty())
    return fail("hexes no smoothing can make valid, in every orientation of the three-concave template(s) or arm(s): " + unfixable);
  if (!solved)
    return fail("no split edges around the three-concave template(s) let one-hex templates fill every cell there "
                "(searched the cells within three of the templates, for each orientation)");
  for (const auto& [h, ci] : block_cell) out.block_cells.push_back(h);
  std::sort(out.block_cells.begin(), out.block_cells.end());

  // Masks of the hexes around U, except the blocks' cells.
  const Shell sh = shell_hexes(lm, mk, first_touched, U, block_cell);
  const auto& table = refinement_table();
  if (sh.unfillable) return fail(std::to_string(sh.unfillable) + " hexes around the region have split masks no one-hex template fills");
  std::size_t hexes = sh.hexes + n_urz * table.find(kAllEdges)->hexes.size();
  for (const BlockPlacement& bp : out.blocks) hexes += bp.tmpl->hexes.size();
  out.hexes = hexes;
  out.min_quality = std::min(sh.min_quality, 0.0);  // the tripod has hexes its planes force flat (smoothed in the mesh)
  z.output_hexes = hexes;
  z.min_template_quality = out.min_quality;
  return out;
}

ConcavePlan plan_concave_zone(const LatticeMesh& lm, const ConcaveRegion& region, std::size_t zone_index,
                              const std::array<int, 3>& order, Marker& mk, std::uint32_t first_edge, NotchCache* cache) {
  if (region.axis < 0) return plan_notched_zone(lm, region, zone_index, order, mk, cache);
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
  auto fail = [&](const std::string& detail) { record_problem(out, zone_index, detail); };
  if (order[0] != e) {
    fail(std::string("the family order must start with the concave edges' axis ") + kAxisName[e]);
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
      fail("the concave edge through node " + cell_str(node) + " (along " + kAxisName[e] +
           "): the split edges around its 2 x 2 block do not match the two-concave template's faces");
      return out;
    }
    out.blocks.push_back(std::move(bp));
  }
  for (const auto& [h, b] : block_cell) out.block_cells.push_back(h);

  // Masks of the hexes around U, except the blocks' cells.
  const Shell sh = shell_hexes(lm, mk, first_touched, U, block_cell);
  const auto& table = refinement_table();
  const auto& tq = template_quality();
  if (sh.unfillable) {
    fail(std::to_string(sh.unfillable) + " hexes around the region have split masks no one-hex template fills");
    return out;
  }
  const templates::Placement* full = table.find(kAllEdges);
  const std::size_t hexes = sh.hexes + n_urz * full->hexes.size() + out.blocks.size() * tmpl.hexes.size();
  double qmin = std::min(sh.min_quality, tq[library_index(full->tmpl)]);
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
