// Internal to refine/: the hex attributes of a refined mesh, carried from parent to children.
#pragma once

#include <cstdint>
#include <span>

#include "hexdual/core/attributes.hpp"

namespace hexdual::refine::impl {

/// The input's hex attributes for `parent.size()` output hexes: each child takes its
/// parent's values; "ijk" becomes "source_ijk" (the result is no longer a grid) and a
/// stale "scaled_jacobian" is dropped; a hex made by a template (tmpl[i] >= 0) gets
/// level = `level` and template = tmpl[i] + 1 (the others keep theirs).
AttributeSet carry_hex_attributes(const AttributeSet& in, std::span<const std::uint32_t> parent,
                                  std::span<const std::int32_t> tmpl, int level);

}  // namespace hexdual::refine::impl
