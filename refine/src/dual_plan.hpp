// Internal to refine/: the 2-refinement rule (plan.hpp, steps 1-5) read on the mesh's own
// sheets, with no lattice: the plan of any hex mesh (docs/design.md#unstructured).
//
// Vocabulary, for a set U of hexes (the region to refine 1 to 8):
//   element   (h, g): hex h of U and one of its three edge groups g (the 4 edges of local
//             axis g). Refining h inserts, parallel to the sheet of g, a new sheet piece
//             crossing those 4 edges at their midpoints.
//   sides     the two faces of h normal to g (local faces 2g, 2g + 1): the node planes on
//             either side of the new piece.
//   piece     elements joined across faces of U that hold their groups' edges: (h, g) and
//             (n, g') across face F of h, F holding 2 edges of g that are edges of g' in n.
//   side layer  sides identified: a face shared by two hexes of U is one side; across a
//             piece adjacency, the sides that hold the same non-group edge of F are one.
//             On a grid box a side layer is a node plane of the box.
//   stack     a component of the graph whose vertices are side layers and whose edges are
//             elements (joining their two sides): the parallel pieces and the planes
//             between them (on a grid box, one family).
// The rule:
//   pairing   each element of a piece that crosses a border face of U inside the domain
//             must have exactly one side "on" (a row): a 2-colouring of the side layers,
//             in which every layer holding a face of U's border inside the domain is off
//             (joined to one fixed on vertex): boost::is_bipartite's colouring (by a
//             union-find with parities; boost::find_odd_cycle when none); a layer on the domain
//             boundary is free (the lone piece's sheet leaves the domain), and a piece that
//             crosses no such face (it ends on the domain boundary only, or closes) needs no
//             row: U the whole mesh is uniform refinement.
//   classes   pieces joined across on layers (a row and its two pieces; on a grid box two
//             neighbouring layers of one family). A stack whose side layers bend around a
//             corner (the 7-block ball's cube surface) holds pieces of several directions,
//             which must pass the transition in different orders: classes are ranked, not
//             stacks.
//   ranks     classes are ordered (the family order f1, f2, f3 of a grid box: by their
//             stacks' order, then within a stack by discovery); at a border face of U the
//             two classes whose pieces cross it meet, and the later one passes through the
//             first transition layer as a slab: the hex across the face gets the 4 edges of
//             the group holding the later piece's edges split (template a), and so does
//             every hex around a border edge both of whose faces that class passes (the
//             grid box's edge cells). R_C = U and the slabs of class C.
//   rows      the nodes of on sides of R_C's elements that lie on R_C's boundary (a hex
//             around them is outside R_C); every hex outside R_C with a row node gets each
//             of its edges with exactly one end on the row split: the U-turn.
//   masks     U's hexes split all 12 edges, U's edges that an outside hex has are split,
//             and every other hex's mask is the set of its split edges, which must be a
//             template of "2-refinement" (a-f; placement table); no edge may be split by
//             two classes.
// On a structured grid with ranks given by a family order, this is plan.hpp's rule on a
// box: the same masks for every hex (tests/refine/test_refine_unstructured_two.cpp).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "hexdual/core/detail/huge_alloc.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/refine/plan.hpp"

namespace hexdual::refine::impl {

/// Something that prevents the plan of U, with the hexes closure adds to U for it (empty:
/// nothing helps here; the region is refused).
struct DualProblem {
  PlanRule rule = PlanRule::Template;
  std::vector<std::uint32_t> grow;  ///< hexes outside U whose joining U may make it plannable
  std::string where;                ///< e.g. "hex 17", "edge 40 (vertices 3-9)"
  std::string detail;
  std::uint32_t hex = 0;            ///< a hex where it is (for naming the singular edges near it)
  /// A pairing problem: other ends of the odd stack that could grow instead (each its hexes
  /// across), best first after `grow`; closure takes the one after which (and the hull) U
  /// is nearest to pairing (pairing_conflicts), the first of equals.
  std::vector<std::vector<std::uint32_t>> alternatives;
};

/// The plan of U for one order of its stacks.
struct DualPlan {
  std::vector<EdgeMask> mask;      ///< per hex of the mesh (kAllEdges on U, 0 unchanged)
  std::size_t pieces = 0;          ///< pieces of the new sheets
  std::size_t side_layers = 0;
  std::size_t stacks = 0;
  std::size_t classes = 0;         ///< pieces joined across on layers (the rows' pairs)
  std::size_t slab_hexes = 0;      ///< hexes of the first transition layer a later stack passes
  std::size_t row_nodes = 0;
  std::size_t output_hexes = 0;    ///< sum over hexes of its template's hex count (1: unchanged)
  std::vector<DualProblem> problems;  ///< empty: the plan is sound
};

/// The rank of the class of element (hex, group): classes are ordered by it (lower first;
/// the first turns in the first transition layer). Used to pin the rule to a grid's family
/// order; without it the planner tries the orders itself.
using StackRank = std::function<int(std::uint32_t hex, int group)>;

/// What plan_dual reads of U's sheets that only grows as U grows: the side layers' and the
/// pieces' joins across the faces two hexes of U share (union-finds over the mesh's slots
/// 6h + f and elements 3h + g, each root the least id of its set). Closure keeps one from
/// round to round, so a round joins only across the faces of the hexes that joined U since
/// the last; the joins, and so everything read from them, are those of a fresh reading (a
/// union-find's sets, and their least members, do not depend on the order of the joins).
/// For one mesh; a U that lost a hex since the last reading is read afresh.
struct SheetJoins {
  explicit SheetJoins(const HexMesh& mesh);
  void clear();  ///< forgets every join (the next reading starts afresh)
  detail::BigVector<std::uint32_t> side_up;    ///< union-find parent per slot 6h + f
  detail::BigVector<std::uint32_t> piece_up;   ///< union-find parent per element 3h + g
  detail::BigVector<char> joined;              ///< per hex: its faces' joins are made
  std::vector<std::uint32_t> joined_hexes;     ///< those hexes, in the order they joined
  /// U's border, kept the same way (made on first use, then counted down by the hexes that
  /// joined since): per vertex and per edge the hexes around it outside U, and U's hexes
  /// with a vertex that a hex outside U has, increasing (what a fresh count gives).
  detail::BigVector<std::uint32_t> outside_at_vertex, outside_at_edge;
  detail::BigVector<std::uint32_t> border_hexes;
  std::size_t counted = 0;  ///< joined_hexes[0, counted) are counted out of the above
  bool counts_made = false;
  /// The marking's mesh-wide scratch (per hex: slab index, stamp; per edge: the class
  /// splitting it; per vertex: stamp), made on first use and left as found by every order,
  /// so a round does not refill the mesh's worth of it.
  detail::BigVector<std::int32_t> slab_of, owner;
  detail::BigVector<std::uint32_t> vstamp, hstamp;
  std::uint32_t stamp = 0;
};

/// Plans U (one flag per hex of `mesh`, non-zero: refined). Without `rank`, every order of
/// the stacks when there are at most 3 (all 6 for 3), else the stacks' order of discovery
/// and its reverse (classes ranked by their stack, then by discovery): the first sound plan with the fewest output hexes, else the plan of the
/// first order with its problems. Never throws for an unplannable U: the problems say why.
/// Precondition: U.size() == mesh.n_hexes().
/// `joins`: the joins of an earlier reading of a smaller U on this mesh, updated in place
/// (closure's rounds); the plan is the same with or without it.
[[nodiscard]] DualPlan plan_dual(const HexMesh& mesh, std::span<const char> U, const StackRank& rank = {},
                                 SheetJoins* joins = nullptr);

/// Whether the new sheet pieces of U pair (the pairing graph is bipartite).
[[nodiscard]] bool pairs(const HexMesh& mesh, std::span<const char> U);

/// How far U is from pairing: the elements a breadth-first 2-colouring of the pairing graph
/// leaves with both sides alike (0 exactly when pairs(); a greedy measure, not the fewest).
[[nodiscard]] std::size_t pairing_conflicts(const HexMesh& mesh, std::span<const char> U);

/// Closure's hull: every hex outside U that has two or more faces on U's hexes joins U,
/// repeated until none does. Returns the hexes added. On a grid the result is a set of
/// boxes whose one-layer neighbourhoods are apart (a cell meeting two boxes in a face each
/// joins them).
std::size_t fill_notches(const HexMesh& mesh, std::span<char> U);
/// The same, when U without the hexes `entered` was its own hull (closed under the rule:
/// fill_notches' result, or a region no outside hex meets in two faces): only the hexes
/// next to `entered` are read first, so the cost is the growth's, not U's (closure's rounds).
/// The result is fill_notches(mesh, U)'s. Throws Error when an entered hex is not in U.
std::size_t fill_notches(const HexMesh& mesh, std::span<char> U, std::span<const std::uint32_t> entered);

/// Validation of a finished mask set, independent of how it was found: every mask is 0 or
/// a "2-refinement" template (neighbours agree by construction: masks are read off shared
/// edges). Every hex whose mask no template fills, as a problem naming it (closure joins
/// them all to R; a refusal quotes the first).
[[nodiscard]] std::vector<DualProblem> validate_masks(std::span<const EdgeMask> mask);

}  // namespace hexdual::refine::impl
