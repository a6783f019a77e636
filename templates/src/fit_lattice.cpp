// Fitting a block template to the half lattice (block.hpp: fit_to_half_lattice).
//
// The thesis's two-concave template was smoothed as a whole, so the nodes on its outer
// faces sit off the positions where the one-hex templates a-f put theirs (the face centre
// of its refined face at (2, 0.497, 0.929) instead of (2, 0.5, 1)). Placed in a mesh, its
// outer faces are shared with a-f templates, which weld by half-lattice position, so
// those nodes must be on the half lattice exactly. Snapping is done by the topology where
// rounding is not enough: along a box edge of the block the nodes keep their order and
// take the half-lattice positions that fit them best (on the refined face the nodes of
// the edge z in [0, 2] are at 0, 0.633, 1.364, 1.5, 2: rounding would put two at 1.5,
// the order puts them at 0, 0.5, 1, 1.5, 2); a node inside a face goes to the nearest
// half-lattice point. Every other node is then smoothed with the snapped ones frozen
// (smooth.hpp), so the result is as good as the fixed outer faces allow.
#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "hexdual/core/error.hpp"
#include "hexdual/templates/block.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/smooth.hpp"

namespace hexdual::templates {

namespace {

constexpr double kOnPlane = 1e-9;

/// Which block plane of axis a the point lies on: 0 (low), 1 (high) or -1 (neither).
int plane_side(const BlockTemplate& t, const Vec3& p, int a) {
  if (std::abs(p[a]) <= kOnPlane) return 0;
  if (std::abs(p[a] - t.block[static_cast<std::size_t>(a)]) <= kOnPlane) return 1;
  return -1;
}

/// The half-lattice positions 0, 1/2, ..., n for the sorted values `v` on a box edge of
/// length n whose ends are in `v`: every integer is taken (a coarse vertex is a node of
/// every template around it) and the halves that fit best (least total distance, in
/// order). Empty when no choice has v.size() positions.
std::vector<double> fit_edge(const std::vector<double>& v, int n) {
  const int halves = static_cast<int>(v.size()) - (n + 1);
  std::vector<double> best;
  if (halves < 0 || halves > n || n > 16) return best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (unsigned s = 0; s < (1u << n); ++s) {
    if (std::popcount(s) != halves) continue;
    std::vector<double> cand;
    for (int i = 0; i <= n; ++i) {
      cand.push_back(i);
      if (i < n && (s >> i & 1u)) cand.push_back(i + 0.5);
    }
    double cost = 0;
    for (std::size_t k = 0; k < v.size(); ++k) cost += std::abs(v[k] - cand[k]);
    if (cost < best_cost) {
      best_cost = cost;
      best = cand;
    }
  }
  return best;
}

}  // namespace

BlockTemplate fit_to_half_lattice(const BlockTemplate& t, std::array<bool, 3> snap) {
  const std::size_t n = t.points.size();
  std::vector<std::array<int, 3>> side(n);
  std::vector<char> outer(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      side[i][static_cast<std::size_t>(a)] = plane_side(t, t.points[i], a);
      if (side[i][static_cast<std::size_t>(a)] >= 0 && snap[static_cast<std::size_t>(a)]) outer[i] = 1;
    }
  std::vector<Vec3> snapped = t.points;
  // Box edges of the block: nodes on exactly two block planes, grouped by those planes.
  std::map<std::array<int, 3>, std::vector<std::size_t>> edges;
  for (std::size_t i = 0; i < n; ++i) {
    if (!outer[i]) continue;
    int planes = 0;
    for (int s : side[i]) planes += s >= 0 ? 1 : 0;
    if (planes == 2) edges[side[i]].push_back(i);
  }
  for (const auto& [sides, ids] : edges) {
    int free_axis = 0;
    for (int a = 0; a < 3; ++a)
      if (sides[static_cast<std::size_t>(a)] < 0) free_axis = a;
    const int len = t.block[static_cast<std::size_t>(free_axis)];
    std::vector<std::pair<double, std::size_t>> order;
    for (std::size_t i : ids) order.emplace_back(t.points[i][free_axis], i);
    std::sort(order.begin(), order.end());
    std::vector<double> values{0.0};
    for (const auto& o : order) values.push_back(o.first);
    values.push_back(len);
    const std::vector<double> fit = fit_edge(values, len);
    if (fit.empty())
      throw Error("fit_to_half_lattice: template '" + t.name + "': the " + std::to_string(ids.size()) +
                  " nodes inside a box edge of the block along axis " + std::to_string(free_axis) +
                  " do not fit the half lattice of an edge " + std::to_string(len) + " cells long");
    for (std::size_t k = 0; k < order.size(); ++k) snapped[order[k].second][free_axis] = fit[k + 1];
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!outer[i]) continue;
    int planes = 0;
    for (int s : side[i]) planes += s >= 0 ? 1 : 0;
    for (int a = 0; a < 3; ++a) {
      const int s = side[i][static_cast<std::size_t>(a)];
      if (s >= 0) snapped[i][a] = s == 0 ? 0.0 : t.block[static_cast<std::size_t>(a)];
      else if (planes == 1) snapped[i][a] = std::round(2 * t.points[i][a]) / 2;  // inside a face
    }
  }
  std::set<std::array<double, 3>> taken;
  for (std::size_t i = 0; i < n; ++i)
    if (outer[i] && !taken.insert({snapped[i].x, snapped[i].y, snapped[i].z}).second)
      throw Error("fit_to_half_lattice: template '" + t.name + "': two nodes of its outer faces snap to (" +
                  std::to_string(snapped[i].x) + ", " + std::to_string(snapped[i].y) + ", " +
                  std::to_string(snapped[i].z) + ")");

  // The other nodes start where they were and are smoothed with the snapped ones frozen
  // (those on the free block faces slide in their planes): smooth() untangles what the
  // snapping folded and never lowers the minimum after that.
  std::vector<char> frozen(n, 0);
  for (std::size_t i = 0; i < n; ++i) frozen[i] = outer[i];
  HexMesh mesh(snapped, std::vector<HexCell>(t.hexes.begin(), t.hexes.end()));
  SmoothOptions so;
  so.frozen = frozen;
  so.iterations = 40;
  so.optimise_below = 0.9;
  (void)smooth(mesh, so);

  BlockTemplate out = t;
  out.points.assign(mesh.points().begin(), mesh.points().end());
  // Only nodes the source table gave and the snapping did not move stay "known".
  out.known.clear();
  for (std::uint32_t k : t.known)
    if (snapped[k] == t.points[k]) out.known.push_back(k);
  out.sources.push_back("outer faces fitted to the half lattice, the other nodes completed again (fit_to_half_lattice)");
  return out;
}

}  // namespace hexdual::templates
