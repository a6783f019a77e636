// Internal to refine/: why a concave zone cannot be planned as it is (its plan is then
// refused: validate_plan reports a PlanProblem of rule PlanRule::Concave, and closure grows
// the union to its bounding box, docs/design.md#concave). A refusal is returned by the
// stage that finds it, as data (the reason and the lattice entities it is about); its
// sentence is made from those by describe(), where it is reported.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hexdual/refine/lattice.hpp"

namespace hexdual::refine::impl {

enum class ConcaveReason : std::uint8_t {
  // The sheet rule read on the union (sheet_rule.hpp).
  FineCells,    ///< a family's region reaches `cell`, no cell of the finest lattice (along `axis`)
  TwoParities,  ///< the union ends along `axis` at planes `count` and `second`, one even, one odd
  // Prisms through the domain (two-concave templates).
  FamilyOrder,         ///< the order does not start with the concave edges' `axis`
  PrismTouch,          ///< two parts touch only along the edge through `node` (along `axis`)
  PrismNoRoom,         ///< the edge through `node` (along `axis`) has no 2 x 2 block outside the union: `cell`
  PrismBlocksOverlap,  ///< two edges' blocks share `cell`
  PrismOnPlane,        ///< at the edge through `node`, family `axis` has rows on both planes of layer `count` (`both`) or none
  PrismFaces,          ///< the split edges around the edge through `node`'s block do not match the template's faces
  // Notches: three-concave corners, their tripods, and the arms of edges without a corner.
  CornerEdgeOdd,      ///< the edge along `axis` from the corner at `node` is `count` cells long, odd
  CornersTooClose,    ///< the edge along `axis` between the corners at `node` and `other` is `count` < 4 long
  TripodNoRoom,       ///< the tripod of the corner at `node` needs `cell`, outside the domain, the union or the finest lattice
  TripodsOverlap,     ///< two corners' tripods share `cell`
  ArmThroughDomain,   ///< the edge along `axis` from `node` runs through the domain (the union no prism)
  ArmEdgeOdd,         ///< the edge along `axis` from `node` is `count` cells long, odd
  ArmNotEnding,       ///< the union goes on across the end of the edge along `axis` from `node`: `cell`
  ArmNoRoom,          ///< the arm of the edge along `axis` from `node` needs `cell`
  ArmsOverlap,        ///< two edges' templates share `cell`
  NoCorner,           ///< concave edges, no three-concave corner, and no prism through the domain
  TouchAlongEdge,     ///< two parts touch only along the edge at `node`
  EdgeNotCovered,     ///< the concave edge at `node` along `axis` is no template's
  // Building the zone's blocks and masks.
  // (the two flat ones: every orientation of the templates has forced-flat hexes no
  // smoothing can lift, the first found named; `count` is the plane's lattice coordinate
  // along `axis` in units of 2^-20)
  FlatOnDomainBoundary,  ///< forced-flat hexes on the domain boundary (it keeps its nodes in its plane)
  FlatMirrored,          ///< two templates face to face as mirror images with the same forced-flat corners
  SearchFailed,          ///< no split edges around the three-concave templates let one-hex templates fill every cell
  Unfillable,            ///< `count` hexes around the union have masks no one-hex template fills
};

/// Made as Refusal(reason).with_axis(a).with_node(p)...: only the fields the reason names.
struct Refusal {
  explicit Refusal(ConcaveReason r) : reason(r) {}
  Refusal& with_axis(int a) { return axis = a, *this; }
  Refusal& with_node(const Cell& c) { return node = c, *this; }
  Refusal& with_other(const Cell& c) { return other = c, *this; }
  Refusal& with_cell(const Cell& c) { return cell = c, *this; }
  Refusal& with_count(std::int64_t n) { return count = n, *this; }
  Refusal& with_planes(std::int64_t a, std::int64_t b) { return count = a, second = b, *this; }
  Refusal& with_both(bool b) { return both = b, *this; }

  ConcaveReason reason;
  int axis = -1;               ///< the lattice axis it is along (-1: none)
  std::optional<Cell> node;    ///< a lattice node (an edge's start, a corner)
  std::optional<Cell> other;   ///< a second node (the far corner of an edge between two)
  std::optional<Cell> cell;    ///< the cell that breaks it
  std::int64_t count = 0;      ///< a length in cells, a number of hexes, a layer or a plane
  std::int64_t second = 0;     ///< a second plane
  bool both = false;           ///< PrismOnPlane: rows on both planes (false: on neither)

  /// The lattice entities it names, in that order: node, other, cell (those it has).
  [[nodiscard]] std::vector<Cell> cells() const;
};

/// The refusal as the reports say it ("the concave edge along x from the three-concave
/// corner at node 3,3,3 is 3 cells long; ..."), quoted by closure's "concave" step.
[[nodiscard]] std::string describe(const Refusal& r);

}  // namespace hexdual::refine::impl
