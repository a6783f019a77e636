// Internal to refine/: the hex attributes of a refined mesh, carried from parent to children.
#pragma once

#include <cstdint>
#include <span>

#include "hexdual/core/attributes.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/templates/library.hpp"

namespace hexdual::refine::impl {

/// The input's hex attributes for `parent.size()` output hexes: each child takes its
/// parent's values; "ijk" becomes "source_ijk" (the result is no longer a grid) and a
/// stale "scaled_jacobian" is dropped; a hex made by a template (tmpl[i] >= 0) gets
/// level = `level` and template = tmpl[i] + 1 (the others keep theirs).
AttributeSet carry_hex_attributes(const AttributeSet& in, std::span<const std::uint32_t> parent,
                                  std::span<const std::int32_t> tmpl, int level);

/// The input's side sets and node sets on a mesh refined hex by hex (3-refinement of any
/// mesh, 2-refinement of a mesh that is not a grid). placed[h]: the placement that
/// replaced input hex h (nullptr: copied, its one child keeps its faces); its children
/// are output hexes first_child[h] .. in placed[h]->hexes order. A side-set face of a
/// replaced hex becomes the faces of its children lying on it: every corner at that
/// face's plane of the template's lattice (exact, in lattice coordinates). So a set covers
/// the same surface. Node sets are kept (the input's vertices keep their ids).
void carry_side_sets(const HexMesh& in, std::span<const templates::Placement* const> placed,
                     std::span<const std::uint32_t> first_child, HexMesh& out);

}  // namespace hexdual::refine::impl
