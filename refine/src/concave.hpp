// Internal to refine/: planning a concave zone (plan.hpp: ConcaveRegion), used by
// plan_refinement: the sheet rule read on the union (sheet_rule.hpp), the two-concave
// templates of prisms (concave_prism.cpp), the three-concave templates and arms of
// notches (concave_notch.cpp, with the edge search: edge_search.hpp), what they share
// (concave_blocks.hpp, concave.cpp), and why a zone is refused (concave_refusal.hpp).
//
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
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "hexdual/refine/plan.hpp"

#include "concave_refusal.hpp"
#include "marker.hpp"

namespace hexdual::refine::impl {

struct ConcavePlan {
  Zone zone;
  std::vector<BlockPlacement> blocks;
  std::vector<std::uint32_t> forced_edges;  ///< edges set around three-concave templates
  std::optional<Refusal> refusal;          ///< none: the zone can be built
  std::size_t hexes = 0;                   ///< output hexes (SIZE_MAX when a problem)
  double min_quality = 1;                  ///< lowest template quality on the unit cube
};

struct NotchShared;
/// What the plans of one notched zone (a union with three-concave corners) for several
/// family orders share: the first plan_concave_zone call with it fills it, the next ones
/// (the same region on the same mesh) reuse it: the tripods, the search region, and the
/// searches already run with their inputs and outcomes. The results are those of plans
/// made without it.
struct NotchCache {
  NotchCache();
  ~NotchCache();
  NotchCache(const NotchCache&) = delete;
  NotchCache& operator=(const NotchCache&) = delete;
  std::unique_ptr<NotchShared> shared;
};

/// Marks the sheets of concave zone `zone_index` (plan.hpp's box rule on cell sets) with
/// the family order `order` (order[0] must be region.axis) in `mk`, and places the
/// two-concave template along its concave edges. `first_edge` numbers its concave edges
/// (BlockPlacement::edge). `cache` (optional) carries a notched zone's order-independent
/// work from one call to the next for the same region and mesh.
[[nodiscard]] ConcavePlan plan_concave_zone(const LatticeMesh& lm, const ConcaveRegion& region, std::size_t zone_index,
                                            const std::array<int, 3>& order, Marker& mk, std::uint32_t first_edge,
                                            NotchCache* cache = nullptr);

/// The two-concave template as placed: the library's, fitted to the half lattice on its
/// faces across the edge (block.hpp: fit_to_half_lattice), made once.
[[nodiscard]] const templates::BlockTemplate& placed_two_concave();
/// The three-concave template as placed: fitted to the half lattice on all its faces,
/// with legs[t] legs along its axis t (the library's has one: a 2 x 2 x 2 centre, a leg
/// and a capstone per axis, in a 6 x 6 x 6 box; with n legs the arm is 2 + 2n + 2 long,
/// the leg repeated by templates::repeat_slab, 0 gluing the capstone to the centre), so
/// that it fills a three-concave corner whose concave edges are 2 + 2 legs[t] cells long.
/// Without caps[t] the arm along t has no capstone and ends in its last leg's face, where
/// the tripod of the edge's other three-concave corner meets it. Made once per arguments;
/// the reference stays valid.
[[nodiscard]] const templates::BlockTemplate& placed_three_concave(std::array<int, 3> legs = {1, 1, 1},
                                                                   std::array<bool, 3> caps = {true, true, true});
/// The three-concave template's arm along its axis `axis` for a concave edge without a
/// three-concave corner, 2 legs long: the capstone mirrored at its start (start_cap),
/// `legs` legs, the capstone at its end (end_cap); an end without a capstone lies on the
/// domain boundary (the leg's face there fitted to the half lattice). A (2 legs + 2 per
/// capstone) x 2 x 2 block, its faces toward U at 0 across the axis. At least one
/// capstone. Made once per arguments; the reference stays valid.
[[nodiscard]] const templates::BlockTemplate& placed_concave_arm(int axis, int legs, bool start_cap, bool end_cap);
/// The index in templates::block_library() of a placed template's source (its id:
/// BlockPlacement::library_index).
[[nodiscard]] std::size_t block_index(const templates::BlockTemplate& placed);
/// The two-concave template's index in templates::block_library().
[[nodiscard]] std::size_t two_concave_index();

}  // namespace hexdual::refine::impl
