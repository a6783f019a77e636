// Internal to refine/: the hex attributes of a refined mesh, carried from parent to children.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "hexdual/core/attributes.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/side_sets.hpp"
#include "hexdual/templates/library.hpp"

namespace hexdual::refine::impl {

/// The input's hex attributes for `parent.size()` output hexes: each child takes its
/// parent's values; "ijk" becomes "source_ijk" (the result is no longer a grid) and a
/// stale "scaled_jacobian" is dropped; a hex made by a template (tmpl[i] >= 0) gets
/// level = `level` and template = tmpl[i] + 1 (the others keep theirs).
AttributeSet carry_hex_attributes(const AttributeSet& in, std::span<const std::uint32_t> parent,
                                  std::span<const std::int32_t> tmpl, int level);

/// The input's side sets on a mesh refined hex by hex (instantiate_cells without block
/// templates, 3-refinement). placed[h]: the placement that replaced input hex h (nullptr:
/// copied, its one child keeps its faces); its children are output hexes first_child[h]
/// .. in placed[h]->hexes order. A side-set face of a replaced hex becomes the faces of its
/// children lying on it: every corner at that face's plane of the template's lattice
/// (exact, in lattice coordinates), so a set covers the same surface. Normalised.
[[nodiscard]] std::vector<SideSet> carried_side_sets(const HexMesh& in, std::span<const templates::Placement* const> placed,
                                                     std::span<const std::uint32_t> first_child);

}  // namespace hexdual::refine::impl
