// Internal to refine/: 2-refinement (templates a-f, two transition layers) of any hex
// mesh, planned on its own sheets (dual_plan.hpp), closed by dual neighbourhoods
// (docs/design.md#unstructured). The interface agreed with the library and CLI entry
// points (issue 24).
#pragma once

#include <cstddef>
#include <span>

#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/refine/refine.hpp"

#include "dual_plan.hpp"

namespace hexdual::refine {

/// Refines the hexes of `mesh` flagged in `marked` (one byte per hex, non-zero: in R) 1 to
/// 8, with the 2-refinement templates a-f around them, one level.
///
/// Closure, round by round to a fixpoint, each change a ClosureStep: rule "box", every hex
/// with two or more faces on R joins it (impl::fill_notches, to its own fixpoint); then R
/// is planned (impl::plan_dual) and, while the plan has problems, the hexes they name join
/// R (rule "template": hexes whose mask no template fills, or that hold an edge two classes
/// of new sheet pieces split, or across a border face one class crosses twice; rule
/// "pairing": the hexes across one end of a stack with an odd number of pieces, of up to 8
/// ends the one after which impl::pairing_conflicts is least). Bound: R may grow to at most kMaxGrowth times the marked hexes plus
/// kGrowthSlack, in at most kMaxClosureRounds rounds; past it, or when a problem names no
/// hex to add, or with options.closure false and a problem, RefineError naming the hex
/// (and the valence of a singular edge at it) and saying "--method 3-refinement refines any
/// hex mesh".
///
/// Result (as refine_grid's): hex attributes level (1 for every hex a template made, else
/// the input's or 0), source_cell (the input hex it lies in), template (1 + library index;
/// a-f = 1-6, 0 unchanged), scaled_jacobian, and the input's hex attributes carried from
/// parent to children; new nodes by the parent's trilinear map (a node on a boundary face
/// or edge is on the input's bilinear boundary surface). iterations[0] is the input
/// (quality), iterations[1] the level: closure report (marked, refined, steps), plan (mask
/// per input hex kept, refined and output hexes, template uses), dual/ checks and quality.
/// The dual/ checks run on the result (0 dangling chords, manifold boundary with the
/// input's boundary Euler characteristic, every hex valid); a failure is RefineError
/// unless its only fault is invalid hexes and options.allow_invalid. Side sets are carried
/// (a child face lying on a named face of its parent is named: the set covers the same
/// surface); node sets keep the input's vertices (new nodes on them are not added). Throws
/// Error when
/// marked.size() != mesh.n_hexes() or no hex is marked.
/// The closure and plan of refine_unstructured_two, nothing built (refine's --plan on such a
/// mesh): the closure report, the plan as refine_grid reports it (mask per input hex,
/// refined and output hexes, template uses) and the plan on the mesh's sheets. The same
/// errors as refine_unstructured_two's closure.
struct UnstructuredTwoPlan {
  ClosureReport closure;
  RefinementPlan plan;
  impl::DualPlan dual;
};
[[nodiscard]] UnstructuredTwoPlan plan_unstructured_two(const HexMesh& mesh, std::span<const char> marked,
                                                        const RefineOptions& options);

/// The templates of `plan` (plan_unstructured_two's, for this mesh) placed and welded into
/// points and cells (instantiate_cells, level 1) on the input itself, moved in: the hex
/// attributes level, source_cell and template written, side sets carried; no kernel, no
/// checks (refine_unstructured_two builds and checks it; the ToCells benchmark stops here).
/// The cells carry no lattice positions. Throws Error when the output would exceed the
/// memory budget (core/budget.hpp), before anything is built.
[[nodiscard]] RefinedCells place_unstructured_two(HexMesh&& mesh, const RefinementPlan& plan);

[[nodiscard]] RefineResult refine_unstructured_two(const HexMesh& mesh, std::span<const char> marked,
                                                   const RefineOptions& options);
/// The same, on a mesh the caller gives up (moved into the result's build, not copied).
[[nodiscard]] RefineResult refine_unstructured_two(HexMesh&& mesh, std::span<const char> marked, const RefineOptions& options);

namespace impl {
inline constexpr std::size_t kMaxGrowth = 4;
inline constexpr std::size_t kGrowthSlack = 256;
inline constexpr int kMaxClosureRounds = 64;
}  // namespace impl

}  // namespace hexdual::refine
