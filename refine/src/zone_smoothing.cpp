// The concave zones' smoothing inside a refined mesh (zone_smoothing.hpp).
//
// Why it is needed: the three-concave template (thesis Appendix D) has hexes that its
// own block planes force flat (templates/block.hpp forced_flat_hexes: a corner and its
// three neighbours in one face plane of the block, as where two faces of one hex lie in
// that plane). Placed in a mesh those planes are interior, so the nodes on them can leave
// them; the thesis smooths the template in the mesh. Done here per zone, so that the
// result is valid as refinement returns it.
#include "zone_smoothing.hpp"

#include <algorithm>
#include <limits>
#include <unordered_map>

#include "hexdual/core/quality.hpp"
#include "hexdual/core/smooth.hpp"

namespace hexdual::refine::impl {

std::vector<ZoneSmoothing> smooth_concave_zones(HexMesh& mesh, std::span<double> values, const RefinementPlan& plan,
                                                std::span<const std::uint32_t> parent, bool freeze_unrefined) {
  std::vector<ZoneSmoothing> out;
  if (plan.blocks.empty() || plan.block_of.empty()) return out;
  const std::size_t nh = mesh.n_hexes(), nv = mesh.n_vertices();
  // The block hexes of each zone, and their lowest value.
  std::vector<std::vector<std::uint32_t>> zone_hexes(plan.zones.size());
  std::vector<double> zone_min(plan.zones.size(), std::numeric_limits<double>::infinity());
  for (std::uint32_t h = 0; h < nh; ++h) {
    const std::int32_t b = plan.block_of[parent[h]];
    if (b < 0) continue;
    const std::size_t z = plan.blocks[static_cast<std::size_t>(b)].zone;
    zone_hexes[z].push_back(h);
    // Not valid (flat, inverted, zero-length, NaN) counts as the lowest of all.
    const double v = is_valid_hex(values[h]) ? values[h] : -std::numeric_limits<double>::infinity();
    zone_min[z] = std::min(zone_min[z], v);
  }
  std::vector<char> frozen_level;
  if (freeze_unrefined) frozen_level = unrefined_vertices(mesh);
  std::vector<std::uint32_t> stamp(nv, 0), hstamp(nh, 0);
  std::uint32_t epoch = 0;
  for (std::size_t z = 0; z < plan.zones.size(); ++z) {
    if (zone_hexes[z].empty() || !(zone_min[z] < kZoneSmoothBelow)) continue;
    ++epoch;
    // The moving nodes: the block hexes' and, ring by ring, those of the hexes at them.
    std::vector<std::uint32_t> moving;
    for (std::uint32_t h : zone_hexes[z])
      for (std::uint32_t v : mesh.cell(HexId(h)))
        if (stamp[v] != epoch) stamp[v] = epoch, moving.push_back(v);
    for (int ring = 0; ring < kZoneSmoothRings; ++ring) {
      const std::size_t n = moving.size();
      for (std::size_t i = 0; i < n; ++i)
        for (std::uint32_t h : mesh.vertex_hexes(VertexId(moving[i])))
          for (std::uint32_t v : mesh.cell(HexId(h)))
            if (stamp[v] != epoch) stamp[v] = epoch, moving.push_back(v);
    }
    if (freeze_unrefined) std::erase_if(moving, [&](std::uint32_t v) { return frozen_level[v] != 0; });
    // The zone's mesh: every hex at a moving node, with all its nodes.
    std::vector<std::uint32_t> hexes;
    for (std::uint32_t v : moving)
      for (std::uint32_t h : mesh.vertex_hexes(VertexId(v)))
        if (hstamp[h] != epoch) hstamp[h] = epoch, hexes.push_back(h);
    std::sort(hexes.begin(), hexes.end());
    std::unordered_map<std::uint32_t, std::uint32_t> local;
    std::vector<std::uint32_t> global;
    std::vector<Vec3> pts;
    std::vector<HexCell> cells;
    cells.reserve(hexes.size());
    for (std::uint32_t h : hexes) {
      HexCell c{};
      const HexCell& g = mesh.cell(HexId(h));
      for (std::size_t k = 0; k < 8; ++k) {
        const auto [it, fresh] = local.try_emplace(g[k], static_cast<std::uint32_t>(global.size()));
        if (fresh) {
          global.push_back(g[k]);
          pts.push_back(mesh.point(VertexId(g[k])));
        }
        c[k] = it->second;
      }
      cells.push_back(c);
    }
    HexMesh sub(std::move(pts), std::move(cells));
    SmoothOptions so;
    so.optimise_below = kZoneOptimiseBelow;
    so.frozen.assign(sub.n_vertices(), 1);
    for (std::uint32_t v : moving) so.frozen[local.at(v)] = 0;
    ZoneSmoothing zs;
    zs.zone = z;
    zs.block_hexes = zone_hexes[z].size();
    zs.hexes = hexes.size();
    const SmoothReport rep = smooth(sub, so);
    zs.moved = rep.moved;
    zs.min_before = rep.before.min;
    zs.min_after = rep.after.min;
    // Back into the mesh: the moving nodes' positions, the zone's hexes' values.
    const auto sp = sub.points();
    const auto mp = mesh.points_mutable();
    for (std::uint32_t v : moving) mp[v] = sp[local.at(v)];
    for (std::uint32_t h : hexes) {
      values[h] = scaled_jacobian(mesh.hex_points(HexId(h)));
      if (!is_valid_hex(values[h])) {
        ++zs.invalid;
        if (zs.first_invalid.size() < 5) zs.first_invalid.push_back(h);
      }
    }
    out.push_back(std::move(zs));
  }
  return out;
}

}  // namespace hexdual::refine::impl
