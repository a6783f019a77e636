// What the concave planners share (concave_blocks.hpp), and plan_concave_zone, which
// sends a zone to the prisms' planner or the notches' (concave.hpp gives the rule).
#include "concave_blocks.hpp"

#include <cmath>
#include <limits>

#include "hexdual/core/error.hpp"

namespace hexdual::refine::impl {

const templates::BlockTemplate& library_block(const char* name) {
  const templates::BlockTemplate* t = templates::find_block_template(templates::block_library(), name);
  if (!t) throw Error(std::string("refine: the block library has no '") + name + "' template");
  return *t;
}

std::size_t block_index(const templates::BlockTemplate& placed) {
  const auto lib = templates::block_library();
  for (std::size_t i = 0; i < lib.size(); ++i)
    if (lib[i].name == placed.name) return i;
  throw Error("refine: the block library has no '" + placed.name + "' template");
}

std::vector<OuterEdge> make_outer_edges(const templates::BlockTemplate& t, std::array<bool, 3> outer_axes) {
  const std::array<int, 3> B = t.block;
  // The coarse cells the template fills (its hexes' centroids).
  std::vector<char> filled(static_cast<std::size_t>(B[0] * B[1] * B[2]), 0);
  auto at = [&](int x, int y, int z) -> char {
    if (x < 0 || y < 0 || z < 0 || x >= B[0] || y >= B[1] || z >= B[2]) return 0;
    return filled[static_cast<std::size_t>((z * B[1] + y) * B[0] + x)];
  };
  for (const HexCell& h : t.hexes) {
    Vec3 c{};
    for (auto v : h) c = c + t.points[v] * 0.125;
    filled[static_cast<std::size_t>((static_cast<int>(c.z) * B[1] + static_cast<int>(c.y)) * B[0] + static_cast<int>(c.x))] = 1;
  }
  auto has_point = [&](const Vec3& q) {
    for (const Vec3& p : t.points)
      if (std::abs(p.x - q.x) < 1e-9 && std::abs(p.y - q.y) < 1e-9 && std::abs(p.z - q.z) < 1e-9) return true;
    return false;
  };
  std::vector<OuterEdge> out;
  for (int z = 0; z <= B[2]; ++z)
    for (int y = 0; y <= B[1]; ++y)
      for (int x = 0; x <= B[0]; ++x)
        for (int a = 0; a < 3; ++a) {
          const std::array<int, 3> p{x, y, z};
          if (p[static_cast<std::size_t>(a)] + 1 > B[static_cast<std::size_t>(a)]) continue;
          // The four cells around the edge; a face between a filled and an empty one is a
          // boundary face, normal to the axis they differ along.
          const int b = (a + 1) % 3, c = (a + 2) % 3;
          char around[2][2];
          for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j) {
              std::array<int, 3> q = p;
              q[static_cast<std::size_t>(b)] += i - 1;
              q[static_cast<std::size_t>(c)] += j - 1;
              around[i][j] = at(q[0], q[1], q[2]);
            }
          const bool on_b = (around[0][0] != around[1][0]) || (around[0][1] != around[1][1]);  // faces normal to b
          const bool on_c = (around[0][0] != around[0][1]) || (around[1][0] != around[1][1]);
          if (!((on_b && outer_axes[static_cast<std::size_t>(b)]) || (on_c && outer_axes[static_cast<std::size_t>(c)]))) continue;
          Vec3 mid{static_cast<double>(x), static_cast<double>(y), static_cast<double>(z)};
          mid[a] += 0.5;
          out.push_back({p, a, has_point(mid)});
        }
  return out;
}

std::pair<HexId, int> placed_edge(const LatticeMesh& lm, const BlockPlacement& bp, const OuterEdge& oe,
                                  std::span<const std::uint32_t> cells) {
  Cell p0{}, p1{};
  for (int t = 0; t < 3; ++t) {
    const int la = bp.axis[static_cast<std::size_t>(t)];
    const int q0 = oe.p[static_cast<std::size_t>(t)], q1 = q0 + (t == oe.axis ? 1 : 0);
    p0[la] = bp.origin[la] + bp.sign[static_cast<std::size_t>(t)] * q0;
    p1[la] = bp.origin[la] + bp.sign[static_cast<std::size_t>(t)] * q1;
  }
  for (std::uint32_t hh : cells) {
    const Cell& c = lm.cell[hh];
    bool holds = true;
    for (int a = 0; a < 3; ++a)
      if (std::min(p0[a], p1[a]) < c[a] || std::max(p0[a], p1[a]) > c[a] + 1) holds = false;
    if (!holds) continue;
    const int c0 = hex::corner_at(p0[0] - c[0], p0[1] - c[1], p0[2] - c[2]);
    const int c1 = hex::corner_at(p1[0] - c[0], p1[1] - c[1], p1[2] - c[2]);
    return {HexId(hh), hex::edge_between(c0, c1)};
  }
  return {HexId(), -1};
}

void begin_zone(ConcavePlan& out, const ConcaveRegion& region, const std::array<int, 3>& order, const CellBox& bounds) {
  out.zone.parts = region.parts;
  out.zone.concave_axis = region.axis;
  out.zone.order = order;
  out.zone.urz = bounds;
}
void refuse(ConcavePlan& out, const Refusal& why) {
  out.refusal = why;
  out.hexes = std::numeric_limits<std::size_t>::max();
}

ConcavePlan plan_concave_zone(const LatticeMesh& lm, const ConcaveRegion& region, std::size_t zone_index,
                              const std::array<int, 3>& order, Marker& mk, std::uint32_t first_edge, NotchCache* cache) {
  if (region.axis < 0) return plan_notched_zone(lm, region, zone_index, order, mk, cache);
  return plan_prism_zone(lm, region, zone_index, order, mk, first_edge);
}

}  // namespace hexdual::refine::impl
