// Internal to refine/: plan.hpp's sheet rule (steps 1-4: regions, slabs, pieces and their
// pairing, rows and U-turns) read on a union of lattice cells, the concave zones' planner
// (concave.hpp); on a box it is the box planner's rule (plan.cpp).
#pragma once

#include <array>
#include <cstddef>
#include <optional>

#include "cell_set.hpp"
#include "concave_refusal.hpp"
#include "marker.hpp"

namespace hexdual::refine::impl {

/// Marks U's sheets (concave.hpp: the box rule read on cell sets) in `mk` with the family order
/// `order`, and fills z.families. Returns what prevents it (none: done); end_parity gets,
/// per axis, the parity of the planes that are off.
std::optional<Refusal> mark_set_sheets(const LatticeMesh& lm, const CellSet& U, const CellBox& bounds, std::size_t zone_index,
                        const std::array<int, 3>& order, Marker& mk, Zone& z, std::array<int, 3>& end_parity);

}  // namespace hexdual::refine::impl
