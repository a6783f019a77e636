// Concave refusals in words (concave_refusal.hpp): the one place their sentences are made.
#include "concave_refusal.hpp"

#include <cstdio>

#include "marker.hpp"

namespace hexdual::refine::impl {

std::vector<Cell> Refusal::cells() const {
  std::vector<Cell> out;
  for (const std::optional<Cell>& c : {node, other, cell})
    if (c) out.push_back(*c);
  return out;
}

namespace {

/// A lattice coordinate in units of 2^-20 (block template points on the half lattice and
/// between) as "%g".
std::string plane_text(std::int64_t at) {
  char plane[32];
  std::snprintf(plane, sizeof plane, "%g", static_cast<double>(at) / 1048576.0);
  return plane;
}

}  // namespace

std::string describe(const Refusal& r) {
  using R = ConcaveReason;
  const std::string axis = r.axis >= 0 ? kAxisName[r.axis] : "?";
  const std::string node = r.node ? cell_str(*r.node) : "?", other = r.other ? cell_str(*r.other) : "?";
  const std::string cell = r.cell ? cell_str(*r.cell) : "?", count = std::to_string(r.count);
  const std::string arm = "the concave edge along " + axis + " from node " + node;  // an edge without a corner
  const std::string flat = "hexes no smoothing can make valid, in every orientation of the three-concave template(s) or arm(s): ";
  switch (r.reason) {
    case R::FineCells:
      return "family " + axis + "'s transition would reach cell " + cell + ", which is not a cell of the finest lattice (fine cells)";
    case R::TwoParities:
      return "the region ends along " + axis + " at planes " + count + " and " + std::to_string(r.second) +
             ", one even and one odd: the pieces between cannot all pair (pairing rule)";
    case R::FamilyOrder: return "the family order must start with the concave edges' axis " + axis;
    case R::PrismTouch: return "two parts touch only along the edge through node " + node + " (along " + axis + ")";
    case R::PrismNoRoom:
      return "the concave edge through node " + node + " (along " + axis +
             ") needs a 2 x 2 block of cells outside the region, of the finest lattice; cell " + cell + " is not";
    case R::PrismBlocksOverlap: return "the two-concave blocks of two concave edges overlap in cell " + cell;
    case R::PrismOnPlane:
      return "the concave edge through node " + node + ": family " + axis + " has " +
             (r.both ? "rows on both planes" : "no row on either plane") + " of layer " + count;
    case R::PrismFaces:
      return "the concave edge through node " + node + " (along " + axis +
             "): the split edges around its 2 x 2 block do not match the two-concave template's faces";
    case R::CornerEdgeOdd:
      return "the concave edge along " + axis + " from the three-concave corner at node " + node + " is " + count +
             " cells long; the three-concave template covers 2, 4, 6, ... (its centre and legs, 2 cells each)";
    case R::CornersTooClose:
      return "the concave edge along " + axis + " between the three-concave corners at nodes " + node + " and " + other + " is " +
             count + " cells long; two three-concave templates meeting on it need 4";
    case R::TripodNoRoom:
      return "the three-concave corner at node " + node +
             " needs its template's tripod of cells outside the region, of the finest lattice; cell " + cell + " is not";
    case R::TripodsOverlap: return "the three-concave templates of two corners overlap in cell " + cell;
    case R::ArmThroughDomain: return arm + " runs through the domain, but the region is no prism along it";
    case R::ArmEdgeOdd: return arm + " is " + count + " cells long; its template covers 2, 4, 6, ... (legs of 2 cells)";
    case R::ArmNotEnding: return arm + " does not end at a face of the region across it (cell " + cell + " is the region's)";
    case R::ArmNoRoom:
      return arm + " needs 2 x 2 cells outside the region, of the finest lattice, from two before it to two after it; cell " +
             cell + " is not";
    case R::ArmsOverlap: return "the templates of two concave edges overlap in cell " + cell;
    case R::NoCorner: return "the region has concave edges but no three-concave corner, and is no prism through the domain";
    case R::TouchAlongEdge: return "two parts touch only along the edge at node " + node;
    case R::EdgeNotCovered:
      return "the concave edge at node " + node + " along " + axis +
             " is not one of a three-concave template's (nor does the region run through the domain along it)";
    case R::FlatOnDomainBoundary:
      return flat + "a face on the domain boundary " + axis + " = " + std::to_string(r.count / 1048576) +
             " with hexes the template's planes force flat (smoothing keeps boundary nodes in that plane)";
    case R::FlatMirrored:
      return flat + "two templates welded face to face as mirror images at " + axis + " = " + plane_text(r.count) +
             ", with the same forced-flat corners on both sides (a corner lifted on one side is inverted on the other)";
    case R::SearchFailed:
      return "no split edges around the three-concave template(s) let one-hex templates fill every cell there "
             "(searched the cells within three of the templates, for each orientation)";
    case R::Unfillable: return count + " hexes around the region have split masks no one-hex template fills";
  }
  return "?";
}

}  // namespace hexdual::refine::impl
