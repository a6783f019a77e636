// Planning a window without the grid (window_plan.hpp): the box planner's trial marks by
// lattice position (box_zone.hpp, NearMarks) over each zone's near box, on a lattice view
// that holds no hexes, only the near box's cells (for the planner's cell -> hex lookups,
// which here name the box's cells).
#include "hexdual/refine/window_plan.hpp"

#include <cstring>
#include <limits>
#include <string>
#include <unordered_map>

#include "hexdual/core/error.hpp"

#include "box_zone.hpp"
#include "marker.hpp"

namespace hexdual::refine {

namespace {

using impl::kOrders;

/// A lattice view of a grid of `dims` cells with no hexes: its "hexes" are the cells of
/// `box` in box.offset order, which is all plan_zone's trial by position looks up.
LatticeMesh hollow_lattice(const GridDims& dims, const CellBox& box) {
  LatticeMesh lm;
  lm.base_dims = dims;
  lm.resolution = 0;
  lm.cell.resize(static_cast<std::size_t>(box.volume()));
  std::size_t i = 0;
  for (int k = box.lo[2]; k <= box.hi[2]; ++k)
    for (int j = box.lo[1]; j <= box.hi[1]; ++j)
      for (int x = box.lo[0]; x <= box.hi[0]; ++x) lm.cell[i++] = Cell{x, j, k};
  lm.index_cells();
  return lm;
}

/// One zone's planning by position: its near box's hollow lattice, marker and marks.
struct ZoneTrial {
  LatticeMesh lm;
  impl::Marker mk;
  impl::NearMarks marks;
  impl::ZoneNear nz;
  ZoneTrial(const GridDims& dims, const CellBox& near)
      : lm(hollow_lattice(dims, near)), mk(lm, nullptr), marks(near), nz{near, true} {}
  impl::ZoneResult plan(const CellBox& urz, std::size_t zi, const std::array<int, 3>& order) {
    marks.clear();
    return impl::plan_zone(lm, urz, nz, zi, order, mk, marks);
  }
};

/// The placed quality of a shell (plan.cpp's PlacedQuality over `corners`): values kept
/// per (shape, mask), a shape being the corners 1..7 relative to corner 0, bit for bit.
class ShellQuality {
 public:
  explicit ShellQuality(const CellCorners& corners) : corners_(corners) {}
  double operator()(const LatticeMesh& hollow, const std::vector<std::pair<std::uint32_t, EdgeMask>>& shell) {
    const auto& table = refinement_table();
    double q = 1;
    std::string key(7 * sizeof(Vec3) + sizeof(EdgeMask), '\0');
    for (const auto& [h, m] : shell) {
      const templates::Placement* p = table.find(m);
      if (!p) continue;
      const HexPoints hp = corners_(hollow.cell[h]);
      for (std::size_t k = 1; k < 8; ++k) {
        const Vec3 d = hp[k] - hp[0];
        std::memcpy(key.data() + (k - 1) * sizeof(Vec3), &d, sizeof d);
      }
      std::memcpy(key.data() + 7 * sizeof(Vec3), &m, sizeof m);
      auto it = memo_.find(key);
      if (it == memo_.end()) it = memo_.emplace(key, impl::placed_quality(hp, *p)).first;
      q = std::min(q, it->second);
    }
    return q;
  }

 private:
  const CellCorners& corners_;
  std::unordered_map<std::string, double> memo_;
};

}  // namespace

std::vector<CellBox> grid_closure(const GridDims& dims, std::span<const RegionSpec> regions, const CellCorners& corners,
                                  bool allow_growth, bool concave, ClosureReport& report) {
  for (int a = 0; a < 3; ++a)
    if (dims[static_cast<std::size_t>(a)] <= 0) throw Error("window plan: the grid has no cell along " + std::string(impl::kAxisName[a]));
  const LatticeMesh cells = hollow_lattice(dims, CellBox{{0, 0, 0}, {dims[0] - 1, dims[1] - 1, dims[2] - 1}});
  return close_to_boxes(cells, mark_region(cells, regions, corners), allow_growth, concave, report);
}

std::vector<CellBox> close_to_boxes(const LatticeMesh& lm, std::span<const char> marked, bool allow_growth, bool concave,
                                    ClosureReport& report) {
  if (!concave) return close_region(lm, marked, allow_growth, report);
  ConcaveClosure cc = close_region_concave(lm, marked, allow_growth, report);
  if (!cc.concave.empty())
    throw RefineError("refine: the region keeps a concave zone (" + cc.concave.front().component.str() +
                      "), which -o .pvtu (distributed) does not refine yet; --no-concave grows it to its bounding box");
  return std::move(cc.boxes);
}

BoxZones order_box_zones(const GridDims& dims, std::span<const CellBox> zones, const CellCorners& corners,
                         const PlanOptions& options) {
  for (int a = 0; a < 3; ++a)
    if (dims[static_cast<std::size_t>(a)] <= 0) throw Error("window plan: the grid has no cell along " + std::string(impl::kAxisName[a]));
  BoxZones out;
  out.dims = dims;
  for (const CellBox& b : zones) {
    if (b.empty() || !(b.clipped(dims) == b)) throw Error("window plan: zone " + b.str() + " is outside the grid");
    out.urz.push_back(b);
    out.near.push_back(b.grown(2).clipped(dims));
  }
  for (std::size_t a = 0; a < zones.size(); ++a)
    for (std::size_t b = a + 1; b < zones.size(); ++b)
      if (out.near[a].intersects(out.near[b]))
        throw Error("window plan: zones " + zones[a].str() + " and " + zones[b].str() +
                    " are within four cells of each other (closure merges them)");
  ShellQuality placed(corners);
  for (std::size_t zi = 0; zi < zones.size(); ++zi) {
    ZoneTrial trial(dims, out.near[zi]);
    if (options.order) {
      out.order.push_back(*options.order);
      out.output_hexes.push_back(trial.plan(zones[zi], zi, *options.order).hexes);
      continue;
    }
    // plan.cpp's choose_box_orders: the fewest hexes, then the best placed quality
    // (computed for the orders tied on the fewest), then the first.
    std::vector<impl::ZoneResult> results;
    std::size_t best_hexes = std::numeric_limits<std::size_t>::max();
    for (const auto& o : kOrders) {
      results.push_back(trial.plan(zones[zi], zi, o));
      best_hexes = std::min(best_hexes, results.back().hexes);
    }
    double best_q = -std::numeric_limits<double>::infinity();
    std::size_t chosen = 0;
    for (std::size_t k = 0; k < kOrders.size(); ++k) {
      impl::ZoneResult& r = results[k];
      if (r.hexes != best_hexes || best_hexes == std::numeric_limits<std::size_t>::max()) continue;
      r.min_quality = std::min(r.min_quality, placed(trial.lm, r.shell));
      if (r.min_quality > best_q + 1e-12) {
        best_q = r.min_quality;
        chosen = k;
      }
    }
    out.order.push_back(kOrders[chosen]);
    out.output_hexes.push_back(results[chosen].hexes);
  }
  return out;
}

std::vector<EdgeMask> window_masks(const BoxZones& zones, const CellBox& window) {
  if (window.empty() || !(window.clipped(zones.dims) == window))
    throw Error("window plan: window " + window.str() + " is not a box of the grid's cells");
  std::vector<EdgeMask> mask(static_cast<std::size_t>(window.volume()), 0);
  for (std::size_t zi = 0; zi < zones.urz.size(); ++zi) {
    const CellBox& near = zones.near[zi];
    if (!near.intersects(window)) continue;
    const CellBox& urz = zones.urz[zi];
    ZoneTrial trial(zones.dims, near);
    (void)trial.plan(urz, zi, zones.order[zi]);
    CellBox w = window;  // window ∩ near
    for (int a = 0; a < 3; ++a) {
      w.lo[a] = std::max(w.lo[a], near.lo[a]);
      w.hi[a] = std::min(w.hi[a], near.hi[a]);
    }
    for (int k = w.lo[2]; k <= w.hi[2]; ++k)
      for (int j = w.lo[1]; j <= w.hi[1]; ++j)
        for (int i = w.lo[0]; i <= w.hi[0]; ++i) {
          const Cell c{i, j, k};
          mask[window.offset(c)] = urz.contains(c) ? kAllEdges : trial.marks.mask_of(c);
        }
  }
  return mask;
}

}  // namespace hexdual::refine
