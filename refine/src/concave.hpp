// Internal to refine/: planning a concave zone (plan.hpp: ConcaveRegion), used by
// plan_refinement. concave.cpp gives the rule.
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
  std::vector<std::uint32_t> block_cells;  ///< the hexes the blocks replace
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
