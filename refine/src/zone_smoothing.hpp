// Internal to refine/: the smoothing of the concave zones' templates inside a refined mesh
// (refine_grid runs it on every level whose plan has concave zones; README "valid by
// default").
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/refine/plan.hpp"
#include "hexdual/refine/refine.hpp"

namespace hexdual::refine::impl {

/// A concave zone's blocks are smoothed when their lowest scaled Jacobian is below this:
/// the three-concave template's forced-flat hexes (0 as placed) always, a two-concave
/// block only where sheared cells fold it. 0.2 is the quality refinement promises for
/// concave zones (the property tests' target), so a zone already above it is left as built.
inline constexpr double kZoneSmoothBelow = 0.2;
/// Rings of hexes around a zone's block hexes whose nodes move with the blocks' nodes:
/// one, so that the forced-flat hexes' neighbours across the block's faces (one-hex
/// templates sharing the face nodes that must leave the plane) can bend with them.
inline constexpr int kZoneSmoothRings = 1;
/// The smoother's quality passes work on the hexes below this (SmoothOptions::
/// optimise_below). Measured with the smoother before its rewrite on 200 of the
/// three-concave property test's unions (116 kept, Release): with its default 0.8, min 0.5771 at 48 s of CPU for the
/// 100 first cases; with 0.5, min 0.5001 at 6 s; with 0.3, min 0.3015 at 4 s. 0.5 keeps
/// the promised 0.2 with room and a zone costs about 50 ms (Table E-1's tripod: 0.16 s
/// for the whole refinement against 0.74 s; with the rewritten smoother 0.07 s of CPU, and
/// the property tests' kept results keep min 0.5000); `--smooth` afterwards smooths everything.
inline constexpr double kZoneOptimiseBelow = 0.5;

/// Smooths, in `mesh` (the level's result), the concave zones of `plan` whose block hexes
/// have a scaled Jacobian below kZoneSmoothBelow: the nodes of those zones' block hexes
/// and of kZoneSmoothRings rings of hexes around them move (core smooth(): boundary nodes
/// in their planes or on the terrain), every other node stays; with `freeze_unrefined`
/// the nodes of hexes whose "level" is 0 stay too. The zone is smoothed as a mesh of its
/// own (the hexes at its moving nodes; a moving node has all its hexes there, so its
/// neighbours, its boundary faces and its quality are those of the whole mesh), which
/// costs what the zone costs, not the mesh.
/// `parent[h]`: the hex of the plan's mesh that output hex h was made from
/// (RefinedCells::parent). `values`: the scaled Jacobian of every hex of `mesh`, updated
/// for the hexes whose nodes moved. Postconditions: nodes outside the zones' moving set
/// unchanged; no smoothed zone's minimum below its minimum before (smooth()'s guarantee).
[[nodiscard]] std::vector<ZoneSmoothing> smooth_concave_zones(HexMesh& mesh, std::span<double> values,
                                                              const RefinementPlan& plan,
                                                              std::span<const std::uint32_t> parent, bool freeze_unrefined);

}  // namespace hexdual::refine::impl
