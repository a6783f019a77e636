// Internal to refine/: plan.hpp's sheet rule, steps 1-4 (the region of each family, its
// slabs, the pieces and their pairing, rows and U-turns), written once over a zone, for any
// zone region: the definition is the rule read on a union of lattice cells (mark_set_sheets,
// the concave zones' planner), and the box planner (plan.cpp, box_zone.hpp) is its fast path
// for a box, behind the same steps (ZoneRegion). On a box both split the same edges
// (tests/refine/test_sheet_rule.cpp).
//
// The rule, for a zone U (the URZ) and the family order f1, f2, f3:
//   - U's surface edges are split (every edge of a cell of U on a face toward a cell outside
//     U, inside the domain);
//   - family f's region R_f is U grown by one cell layer on each side, along each of f's
//     border axes, that an earlier family's first-layer U-turns use; cells of R_f \ U get
//     a slab of f (their 4 edges parallel to f split);
//   - the pieces of f are the cell layers of U along f; their pairing is a 2-colouring of
//     the planes between them in which every end of U along f inside the domain is off;
//   - a row is the set of R_f's boundary nodes (inside the domain) on an on plane, and every
//     hex outside R_f with a row node gets each edge with one end on the row split.
#pragma once

#include <array>
#include <concepts>
#include <cstddef>
#include <optional>

#include "cell_set.hpp"
#include "concave_refusal.hpp"
#include "marker.hpp"

namespace hexdual::refine::impl {

/// Per border axis and side: whether a family's region grows there (the rule above).
using GrowSides = std::array<std::array<bool, 2>, 3>;

/// What the rule needs of a zone, one member per step. Each marks split edges in the
/// zone's marker with the token of (zone, family f), and fills the family's record:
///   mark_surface()           U's surface edges split
///   face_inside(x, s)        U's side s along axis x can carry U-turns (a box's side inside
///                            the domain; a cell set's sides are clipped to the domain as it
///                            grows, so every side can)
///   family_region(f, grow, fam)  R_f: U grown on the sides `grow`; fam.region its box;
///                            a refusal when R_f leaves the finest lattice (cell sets; a
///                            box zone's closure keeps it inside)
///   mark_slabs(f, fam)       R_f \ U's slabs; fam.slab_cells
///   pair_pieces(f, fam)      fam.pieces and fam.on (the colouring), or a refusal when no
///                            colouring pairs them (a box records a pairing problem instead)
///   mark_rows(f, fam)        fam.rows: R_f's boundary nodes on the on planes
///   mark_uturns(f, fam)      the U-turns around them; fam.uturn_hexes
template <class Z>
concept ZoneRegion = requires(Z& z, int f, const GrowSides& grow, SheetFamily& fam) {
  z.mark_surface();
  { z.face_inside(f, 0) } -> std::same_as<bool>;
  { z.family_region(f, grow, fam) } -> std::same_as<std::optional<Refusal>>;
  z.mark_slabs(f, fam);
  { z.pair_pieces(f, fam) } -> std::same_as<std::optional<Refusal>>;
  z.mark_rows(f, fam);
  z.mark_uturns(f, fam);
};

/// The rule on `zone` with the family order `order`: families[r] is family f_{r+1}'s
/// record. Returns what prevents it (none: every family marked).
template <ZoneRegion Z>
std::optional<Refusal> mark_sheets(Z& zone, const std::array<int, 3>& order, std::array<SheetFamily, 3>& families) {
  zone.mark_surface();
  // used[x][s]: U's side s along x carries an earlier family's first-layer U-turns.
  bool used[3][2] = {{false, false}, {false, false}, {false, false}};
  for (int rank = 0; rank < 3; ++rank) {
    const int f = order[static_cast<std::size_t>(rank)];
    SheetFamily& fam = families[static_cast<std::size_t>(rank)];
    fam.axis = f;
    fam.rank = rank + 1;
    const std::array<int, 2> border = border_axes(f);
    // Step 2: the region, and its slabs.
    GrowSides grow{};
    for (int x : border)
      for (int s = 0; s < 2; ++s)
        if (used[x][s] && zone.face_inside(x, s)) {
          grow[static_cast<std::size_t>(x)][static_cast<std::size_t>(s)] = true;
          fam.grown[static_cast<std::size_t>(x)] = true;
        }
    if (std::optional<Refusal> why = zone.family_region(f, grow, fam)) return why;
    zone.mark_slabs(f, fam);
    // Steps 1 and 3: the pieces and their pairing.
    if (std::optional<Refusal> why = zone.pair_pieces(f, fam)) return why;
    // Step 4: rows and U-turns.
    zone.mark_rows(f, fam);
    zone.mark_uturns(f, fam);
    // The sides this family's first-layer U-turns use.
    for (int x : border)
      for (int s = 0; s < 2; ++s)
        if (zone.face_inside(x, s) && !grow[static_cast<std::size_t>(x)][static_cast<std::size_t>(s)]) used[x][s] = true;
  }
  return std::nullopt;
}

/// The rule on the cell set U (its bounding box `bounds`) of zone `zone_index`, marked in
/// `mk` with the family order `order`, into z.families. Returns what prevents it (none:
/// done); end_parity gets, per axis, the parity of the planes that are off.
std::optional<Refusal> mark_set_sheets(const LatticeMesh& lm, const CellSet& U, const CellBox& bounds, std::size_t zone_index,
                                       const std::array<int, 3>& order, Marker& mk, Zone& z, std::array<int, 3>& end_parity);

}  // namespace hexdual::refine::impl
