// Concave unions with three-concave corners (notches) and concave edges that end inside
// the grid (concave.hpp): the three-concave template's tripod at each corner, legs repeated
// along longer edges, the tripod's arm along an edge without a corner, and the edge search
// around them (thesis Section 3.3, Appendix D).
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <unordered_map>

#include "hexdual/core/error.hpp"

#include "concave_blocks.hpp"
#include "edge_search.hpp"
#include "sheet_rule.hpp"

namespace hexdual::refine::impl {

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

namespace {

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

}  // namespace

/// What the plans of a notched zone share across the family orders (plan_refinement tries
/// six): the corners and their tripods' cells, the search region and the search's
/// structure, U's edges in it, per tripod orientation the blocks and their fixed edges, and
/// every search run so far with its planned values and outcome (the same inputs give the
/// same outcome, so it is not run again). A refusal that does not depend on the order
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
    /// Set: a block of this orientation has forced-flat corners no smoothing lifts (on
    /// the domain boundary, or another block's too); the orientation is not used.
    std::optional<Refusal> unfixable;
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
  std::optional<Refusal> before;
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
/// (none: every edge has its arm): both ends on the domain boundary, an end inside where
/// U does not end across the edge, an odd length, no room for the 2 x 2 cells, an overlap.
std::optional<Refusal> find_arms(const LatticeMesh& lm, const CellSet& U, const CellBox& bounds, NotchShared& ns) {
  const GridDims D = lm.dims();
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    // The edge lines along a: nodes (P_b, P_c) inside the domain's cross-section.
    for (int pb = std::max(1, bounds.lo[b]); pb <= std::min(D[b] - 1, bounds.hi[b] + 1); ++pb)
      for (int pc = std::max(1, bounds.lo[c]); pc <= std::min(D[c] - 1, bounds.hi[c] + 1); ++pc) {
        // The free quadrant of segment t (-1: not a concave segment), as (db, dc) in {0, 1}:
        // the cell at P_b - 1 + db, P_c - 1 + dc.
        auto free_quadrant = [&](int t) {
          Cell p{};
          p[a] = t;
          p[b] = pb;
          p[c] = pc;
          const std::optional<Cell> f = edge_cells(U, p, a).free;
          return f ? ((*f)[b] - (pb - 1)) * 2 + ((*f)[c] - (pc - 1)) : -1;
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
          const bool start_cap = t0 > 0, end_cap = t1 < D[a];
          if (!start_cap && !end_cap) return Refusal(ConcaveReason::ArmThroughDomain).with_axis(a).with_node(node);
          if ((t1 - t0) % 2 != 0) return Refusal(ConcaveReason::ArmEdgeOdd).with_axis(a).with_node(node).with_count(t1 - t0);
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
                if (U.has(x)) return Refusal(ConcaveReason::ArmNotEnding).with_axis(a).with_node(node).with_cell(x);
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
                if (!h.is_valid() || U.has(x)) return Refusal(ConcaveReason::ArmNoRoom).with_axis(a).with_node(node).with_cell(x);
                if (!ns.block_cell.emplace(h.idx(), index).second) return Refusal(ConcaveReason::ArmsOverlap).with_cell(x);
                cells.push_back(h.idx());
              }
          ns.arms.push_back(arm);
          ns.corner_cells.push_back(std::move(cells));
        }
      }
  }
  return std::nullopt;
}

/// The three-concave corners of U (nodes with seven of their eight cells in U:
/// corner_cell), in node order, each with its free octant's side per axis, one leg and a
/// capstone per axis (measure_legs sets them).
std::vector<NotchShared::Corner> find_corners(const CellSet& U, const CellBox& bounds, const GridDims& D) {
  std::vector<NotchShared::Corner> corners;
  for (int k = std::max(1, bounds.lo[2]); k <= std::min(D[2] - 1, bounds.hi[2] + 1); ++k)
    for (int j = std::max(1, bounds.lo[1]); j <= std::min(D[1] - 1, bounds.hi[1] + 1); ++j)
      for (int i = std::max(1, bounds.lo[0]); i <= std::min(D[0] - 1, bounds.hi[0] + 1); ++i) {
        const Cell node{i, j, k};
        const std::optional<Cell> missing = corner_cell(U, node);
        if (!missing) continue;
        const Cell& m = *missing;
        corners.push_back({node, {m[0] == i ? 1 : -1, m[1] == j ? 1 : -1, m[2] == k ? 1 : -1}, {1, 1, 1}});
      }
  return corners;
}

/// The legs of every corner's tripod: its concave edge along axis a runs L cells (segments
/// with the free octant's cell beside them and the other three in U); the template's centre
/// and legs, 2 cells each, cover it, so L = 2 + 2 legs, and the capstone lies beyond. An
/// edge between two three-concave corners (a groove or a pocket: the other end's node is a
/// corner whose free octant is this one mirrored along a) has no capstone: the two tripods'
/// arms meet leg to leg, the first corner (in the order found) taking the odd leg, their
/// centres 2 cells at each end. Refused: an odd edge, two corners less than 4 apart.
std::optional<Refusal> measure_legs(const CellSet& U, std::vector<NotchShared::Corner>& corners) {
  for (std::size_t ki = 0; ki < corners.size(); ++ki)
    for (int a = 0; a < 3; ++a) {
      NotchShared::Corner& k = corners[ki];
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      auto cell_at = [&](int t, int db, int dc) {  // db, dc: 0 = the octant's side, 1 = the other
        Cell q{};
        q[a] = k.s[static_cast<std::size_t>(a)] > 0 ? k.node[a] + t : k.node[a] - 1 - t;
        q[b] = (k.s[static_cast<std::size_t>(b)] > 0) == (db == 0) ? k.node[b] : k.node[b] - 1;
        q[c] = (k.s[static_cast<std::size_t>(c)] > 0) == (dc == 0) ? k.node[c] : k.node[c] - 1;
        return q;
      };
      // Segment t of the edge is concave with the free octant's cell beside it.
      auto concave_at = [&](int t) {
        Cell p = k.node;
        p[a] = cell_at(t, 0, 0)[a];
        return edge_cells(U, p, a).free == cell_at(t, 0, 0);
      };
      int length = 0;
      while (concave_at(length)) ++length;
      if (length % 2 != 0) return Refusal(ConcaveReason::CornerEdgeOdd).with_axis(a).with_node(k.node).with_count(length);
      k.legs[static_cast<std::size_t>(a)] = length / 2 - 1;
      Cell far = k.node;
      far[a] += k.s[static_cast<std::size_t>(a)] * length;
      for (std::size_t oi = 0; oi < corners.size(); ++oi) {
        const NotchShared::Corner& o = corners[oi];
        if (o.node != far) continue;
        std::array<int, 3> mirrored = k.s;
        mirrored[static_cast<std::size_t>(a)] = -mirrored[static_cast<std::size_t>(a)];
        if (o.s != mirrored) continue;
        // Legs of the two arms together. Where they meet, both end in a leg's face toward
        // its capstone (with no leg, the centre's face at those positions: repeat_slab
        // with no copy), so that the two faces weld node for node.
        const int shared = length / 2 - 2;
        if (shared < 0)
          return Refusal(ConcaveReason::CornersTooClose).with_axis(a).with_node(k.node).with_other(far).with_count(length);
        k.legs[static_cast<std::size_t>(a)] = ki < oi ? (shared + 1) / 2 : shared / 2;
        k.caps[static_cast<std::size_t>(a)] = false;
      }
    }
  return std::nullopt;
}

/// The cells of every corner's tripod (its centre, 0-2 along every axis, and an arm of
/// 2 + 2 legs cells, plus the capstone's 2, along each), into ns.block_cell and
/// ns.corner_cells. Refused: a cell outside the domain, in U or no cell of the finest
/// lattice; two tripods sharing a cell.
std::optional<Refusal> place_tripods(const LatticeMesh& lm, const CellSet& U, NotchShared& ns) {
  const GridDims D = lm.dims();
  ns.corner_cells.resize(ns.corners.size());
  for (std::size_t ci = 0; ci < ns.corners.size(); ++ci) {
    const NotchShared::Corner& k = ns.corners[ci];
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
          if (!h.is_valid() || U.has(c)) return Refusal(ConcaveReason::TripodNoRoom).with_node(k.node).with_cell(c);
          if (!ns.block_cell.emplace(h.idx(), ci).second) return Refusal(ConcaveReason::TripodsOverlap).with_cell(c);
          ns.corner_cells[ci].push_back(h.idx());
        }
  }
  return std::nullopt;
}

/// Every concave edge of U (three of its four cells in U: edge_cells) is one of the
/// blocks', and no two parts of U touch only along an edge.
std::optional<Refusal> check_edges_covered(const LatticeMesh& lm, const CellSet& U, const CellBox& bounds,
                                           const NotchShared& ns) {
  const GridDims D = lm.dims();
  for (int k = std::max(0, bounds.lo[2] - 1); k <= std::min(D[2], bounds.hi[2] + 2); ++k)
    for (int j = std::max(0, bounds.lo[1] - 1); j <= std::min(D[1], bounds.hi[1] + 2); ++j)
      for (int i = std::max(0, bounds.lo[0] - 1); i <= std::min(D[0], bounds.hi[0] + 2); ++i)
        for (int a = 0; a < 3; ++a) {
          const Cell P{i, j, k};
          if (P[a] >= D[a]) continue;
          const int b = (a + 1) % 3, c = (a + 2) % 3;
          if (P[b] < 1 || P[b] >= D[b] || P[c] < 1 || P[c] >= D[c]) continue;
          const EdgeCells around = edge_cells(U, P, a);
          if (around.diagonal) return Refusal(ConcaveReason::TouchAlongEdge).with_node(P);
          // (Not reached: find_arms covers or refuses every edge.)
          if (around.free && !ns.block_cell.count(lm.hex_at(*around.free).idx()))
            return Refusal(ConcaveReason::EdgeNotCovered).with_axis(a).with_node(P);
        }
  return std::nullopt;
}

/// The search region (ns.free_hexes): lattice cells outside U and the blocks within
/// `radius` cells of one (their edges are free: `variable_hex`), and one layer more
/// (fixed, as planned). Three cells suffice around a tripod whose concave edges are 2 or 4
/// long; longer legs need more: the rows the sheet rule marks in the free octant then
/// disagree with the legs' faces all along them (found: a 6-long edge on two axes fails
/// within 3 and is solved within 5, 8 on three axes within 7), so the region reaches the
/// far end of the longest edge.
std::vector<char> search_region(const LatticeMesh& lm, const CellSet& U, NotchShared& ns) {
  const GridDims D = lm.dims();
  int longest = 0;
  for (const NotchShared::Corner& k : ns.corners)
    for (std::size_t a = 0; a < 3; ++a) longest = std::max(longest, k.caps[a] ? 2 + 2 * k.legs[a] : 4 + 4 * k.legs[a]);
  for (const NotchShared::Arm& arm : ns.arms) longest = std::max(longest, 2 * arm.legs);
  const int radius = std::max(3, longest - 1);
  CellBox near{};
  bool any = false;
  for (const auto& [h, ci] : ns.block_cell) {
    const Cell& c = lm.cell[h];
    near = any ? near.joined(CellBox{c, c}) : CellBox{c, c};
    any = true;
  }
  const CellBox reach = near.grown(radius + 1).clipped(D);
  std::vector<char> variable_hex(lm.mesh.n_hexes(), 0);
  for (int k = reach.lo[2]; k <= reach.hi[2]; ++k)
    for (int j = reach.lo[1]; j <= reach.hi[1]; ++j)
      for (int i = reach.lo[0]; i <= reach.hi[0]; ++i) {
        const Cell c{i, j, k};
        const HexId h = lm.hex_at(c);
        // Not a cell of the finest lattice (at a later level: an earlier level's transition
        // or unrefined cells): outside the search, its edges as planned.
        if (!h.is_valid()) continue;
        if (U.has(c) || ns.block_cell.count(h.idx())) continue;
        int dist = std::numeric_limits<int>::max();
        for (const auto& [bh, ci] : ns.block_cell) {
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
  return variable_hex;
}

/// Per slot of the search, whether its edge is an edge of a cell of U (ns.u_edge: split,
/// unless a tripod's face decides it).
void mark_u_edges(const LatticeMesh& lm, const CellSet& U, NotchShared& ns) {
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
      if (in_u) ns.u_edge[*search.slot(lm.mesh.edge(HexId(h), e).idx())] = 1;
    }
  }
}

/// The order-independent part of a notched zone's plan (NotchShared): its cells, the
/// three-concave corners and their tripods, the arms of the other concave edges, and the
/// edge search's region; or, in ns.before, why the zone cannot be planned as it is.
void prepare_notch(const LatticeMesh& lm, const ConcaveRegion& region, NotchShared& ns) {
  ns.zc = zone_cells(region, lm.dims(), 8);
  const CellBox& bounds = ns.zc->bounds;
  const CellSet& U = ns.zc->U;
  ns.corners = find_corners(U, bounds, lm.dims());
  if ((ns.before = measure_legs(U, ns.corners))) return;
  if ((ns.before = place_tripods(lm, U, ns))) return;
  // Concave edges no tripod covers: runs of segments (three of the four cells around them
  // in U, the fourth not a block's), each the arm of a tripod without its centre: a
  // capstone at each end inside the domain (at a face of U across the edge), none at an
  // end on the domain boundary.
  if ((ns.before = find_arms(lm, U, bounds, ns))) return;
  if (ns.corners.empty() && ns.arms.empty()) {
    ns.before = Refusal(ConcaveReason::NoCorner);
    return;
  }
  if ((ns.before = check_edges_covered(lm, U, bounds, ns))) return;
  const std::vector<char> variable_hex = search_region(lm, U, ns);
  ns.search.emplace(lm, ns.free_hexes, variable_hex);
  mark_u_edges(lm, U, ns);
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
      if (!o.unfixable && (at == 0 || at == static_cast<std::int64_t>(D[la]) * 1048576))
        o.unfixable = Refusal(ConcaveReason::FlatOnDomainBoundary).with_axis(la).with_count(at);
      std::sort(key.begin(), key.end());
      const auto [other, fresh] = o.flat_corners.try_emplace(key, o.placed.size());
      if (!fresh && other->second != o.placed.size() && !o.unfixable)
        o.unfixable = Refusal(ConcaveReason::FlatMirrored).with_axis(la).with_count(at);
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
  auto fail = [&](const Refusal& why) {
    refuse(out, why);
    return out;
  };
  if (ns.before) return fail(*ns.before);
  z.concave_edges = 3 * ns.corners.size() + ns.arms.size();
  z.three_concave_corners = ns.corners.size();

  const std::size_t first_touched = mk.n_touched();
  std::array<int, 3> end_parity{0, 0, 0};
  if (const std::optional<Refusal> why = mark_set_sheets(lm, U, bounds, zone_index, order, mk, z, end_parity)) return fail(*why);

  // The tripod's axis permutation: the first (in kPermutations order) for which the search
  // finds the edges around every tripod.
  EdgeSearch& search = *ns.search;
  const std::vector<char> planned = search.planned(mk);
  bool solved = false;
  std::optional<Refusal> unfixable;
  for (std::size_t pi = 0; pi < kPermutations.size(); ++pi) {
    const NotchShared::Orientation& o = orientation(lm, ns, pi);
    if (o.unfixable) {
      if (!unfixable) unfixable = o.unfixable;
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
  if (!solved && unfixable) return fail(*unfixable);
  if (!solved) return fail(Refusal(ConcaveReason::SearchFailed));

  // Masks of the hexes around U, except the blocks' cells.
  const Shell sh = shell_hexes(lm, mk, first_touched, U, block_cell);
  const auto& table = refinement_table();
  if (sh.unfillable) return fail(Refusal(ConcaveReason::Unfillable).with_count(static_cast<std::int64_t>(sh.unfillable)));
  std::size_t hexes = sh.hexes + n_urz * table.find(kAllEdges)->hexes.size();
  for (const BlockPlacement& bp : out.blocks) hexes += bp.tmpl->hexes.size();
  out.hexes = hexes;
  out.min_quality = std::min(sh.min_quality, 0.0);  // the tripod has hexes its planes force flat (smoothed in the mesh)
  z.output_hexes = hexes;
  z.min_template_quality = out.min_quality;
  return out;
}

}  // namespace hexdual::refine::impl
