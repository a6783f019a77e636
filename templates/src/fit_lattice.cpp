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

// "Not on a plane of this axis" (plane values are multiples of 1/2).
constexpr double kNoPlane = -1e300;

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
  // Each node's block planes: those of the boundary quads it is in (a tripod has planes
  // inside its bounding box, and a node can lie on a plane's value without being on it).
  const HexMesh topo(t.points, std::vector<HexCell>(t.hexes.begin(), t.hexes.end()));
  std::vector<std::array<double, 3>> plane(n, {kNoPlane, kNoPlane, kNoPlane});
  for (std::uint32_t hf = 0; hf < topo.n_half_faces(); ++hf) {
    const HalfFaceId id(hf);
    if (!topo.is_boundary(id)) continue;
    const auto fv = topo.face_vertices(id);
    for (int a = 0; a < 3; ++a) {
      const double w = t.points[fv[0].idx()][a];
      bool flat = true;
      for (VertexId v : fv) flat = flat && std::abs(t.points[v.idx()][a] - w) <= kOnPlane;
      if (!flat) continue;
      for (VertexId v : fv) plane[v.idx()][static_cast<std::size_t>(a)] = std::round(2 * w) / 2;
    }
  }
  auto planes_of = [&](std::size_t i) {
    int k = 0;
    for (double w : plane[i]) k += w != kNoPlane ? 1 : 0;
    return k;
  };
  std::vector<char> outer(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a)
      if (plane[i][static_cast<std::size_t>(a)] != kNoPlane && snap[static_cast<std::size_t>(a)]) outer[i] = 1;
  std::vector<Vec3> snapped = t.points;
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a)
      if (plane[i][static_cast<std::size_t>(a)] != kNoPlane) snapped[i][a] = plane[i][static_cast<std::size_t>(a)];
  // Box edges: the nodes on two planes, by line; its corners (nodes on three planes) cut
  // a line into segments whose inner nodes keep their order.
  std::map<std::array<double, 3>, std::vector<std::size_t>> lines;  // plane values, the free axis as kNoPlane
  for (std::size_t i = 0; i < n; ++i) {
    if (!outer[i] || planes_of(i) < 2) continue;
    for (int f = 0; f < 3; ++f) {
      if (planes_of(i) == 2 && plane[i][static_cast<std::size_t>(f)] != kNoPlane) continue;
      std::array<double, 3> key = plane[i];
      key[static_cast<std::size_t>(f)] = kNoPlane;
      lines[key].push_back(i);
    }
  }
  for (auto& [key, ids] : lines) {
    int f = 0;
    for (int a = 0; a < 3; ++a)
      if (key[static_cast<std::size_t>(a)] == kNoPlane) f = a;
    std::sort(ids.begin(), ids.end(), [&](std::size_t x, std::size_t y) { return t.points[x][f] < t.points[y][f]; });
    std::size_t start = ids.size();
    for (std::size_t k = 0; k < ids.size(); ++k) {
      if (planes_of(ids[k]) < 3) continue;  // not a corner
      if (start < k) {
        const double lo = snapped[ids[start]][f], hi = snapped[ids[k]][f];
        const long len = std::lround(hi - lo);
        std::vector<double> values;
        for (std::size_t q = start; q <= k; ++q) values.push_back(q == start ? 0.0 : q == k ? double(len) : t.points[ids[q]][f] - lo);
        const std::vector<double> fit = std::abs(hi - lo - double(len)) < kOnPlane ? fit_edge(values, static_cast<int>(len)) : std::vector<double>{};
        if (fit.empty())
          throw Error("fit_to_half_lattice: template '" + t.name + "': the " + std::to_string(k - start - 1) +
                      " nodes inside a box edge along axis " + std::to_string(f) + " from " + std::to_string(lo) + " to " +
                      std::to_string(hi) + " do not fit its half lattice");
        for (std::size_t q = start + 1; q < k; ++q) snapped[ids[q]][f] = lo + fit[q - start];
      }
      start = k;
    }
  }
  // A node inside a face: the nearest half-lattice point in that face.
  for (std::size_t i = 0; i < n; ++i) {
    if (!outer[i] || planes_of(i) != 1) continue;
    for (int a = 0; a < 3; ++a)
      if (plane[i][static_cast<std::size_t>(a)] == kNoPlane) snapped[i][a] = std::round(2 * t.points[i][a]) / 2;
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
