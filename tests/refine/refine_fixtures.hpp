// Helpers of the refine/ tests: one refinement level run step by step (so the tests can
// look at the plan and the result together), and independent checks of a result.
#pragma once

#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <random>
#include <string>
#include <unordered_set>
#include <vector>

#include "hexdual/core/dem.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/refine/refine.hpp"

#include "random_cases.hpp"

namespace rfx {

using namespace hexdual;
using namespace hexdual::refine;

#ifdef HEXDUAL_TEST_SANITIZED
inline constexpr int kScale = 5;  // sanitizer builds run a fifth of the random cases (speed)
#else
inline constexpr int kScale = 1;
#endif

inline std::vector<RegionSpec> specs(std::initializer_list<const char*> texts) {
  std::vector<RegionSpec> out;
  for (const char* t : texts) out.push_back(parse_region(t));
  return out;
}

/// Output hexes of one refinement of a box grid of unit cells.
inline std::size_t refined_hexes(GridDims dims, std::initializer_list<const char*> regions,
                                 std::optional<std::array<int, 3>> order = std::nullopt, int levels = 1) {
  RefineOptions o;
  o.regions = specs(regions);
  o.plan.order = order;
  o.levels = levels;
  return refine_grid(box_grid(dims, {double(dims[0]), double(dims[1]), double(dims[2])}), o).mesh.n_hexes();
}

/// One level by hand: the input, its plan and the result.
struct Level {
  LatticeMesh input;
  std::vector<CellBox> zones;
  ClosureReport closure;
  RefinementPlan plan;
  std::vector<PlanProblem> problems;
  LatticeMesh output;
};

inline Level one_level(HexMesh grid, const std::vector<RegionSpec>& regions, bool closure = true,
                       PlanOptions po = {}) {
  Level l;
  l.input = start_refinement(std::move(grid));
  const auto marked = mark_region(l.input, regions);
  l.zones = close_region(l.input, marked, closure, l.closure);
  l.plan = plan_refinement(l.input, l.zones, po);
  l.problems = validate_plan(l.input, l.plan);
  if (l.problems.empty()) l.output = instantiate_plan(l.input, l.plan, 1);
  return l;
}

inline double total_volume(const HexMesh& m) {
  double v = 0;
  for (std::uint32_t h = 0; h < m.n_hexes(); ++h) v += hex_volume(m.hex_points(HexId(h)));
  return v;
}

/// Position key for exact lookups of points whose coordinates are multiples of 1/4.
inline std::uint64_t quarter_key(const Vec3& p) {
  auto q = [](double x) { return static_cast<std::uint64_t>(std::llround(x * 4.0) + (1 << 20)) & 0x1FFFFF; };
  return (q(p.x) << 42) | (q(p.y) << 21) | q(p.z);
}

/// The split mask of every input hex as the result shows it: local edge e of input hex
/// h is split when the result has a vertex at its midpoint. On a box grid of integer
/// points the midpoints are exact, and no other node of a 2-refinement lies there.
inline detail::BigVector<EdgeMask> measured_masks(const HexMesh& input, const HexMesh& result) {
  std::unordered_set<std::uint64_t> at;
  // Only points exactly on the quarter lattice (a block template's free nodes are not,
  // and must not be rounded onto a midpoint).
  auto on_quarters = [](const Vec3& p) { return 4 * p.x == std::round(4 * p.x) && 4 * p.y == std::round(4 * p.y) && 4 * p.z == std::round(4 * p.z); };
  for (const Vec3& p : result.points())
    if (on_quarters(p)) at.insert(quarter_key(p));
  detail::BigVector<EdgeMask> out(input.n_hexes(), 0);
  for (std::uint32_t h = 0; h < input.n_hexes(); ++h) {
    const HexPoints p = input.hex_points(HexId(h));
    for (int e = 0; e < 12; ++e) {
      const Vec3 mid = 0.5 * (p[hex::kEdgeCorners[e][0]] + p[hex::kEdgeCorners[e][1]]);
      if (at.count(quarter_key(mid))) out[h] = static_cast<EdgeMask>(out[h] | (1u << e));
    }
  }
  return out;
}

/// A terrain grid of the bundled Jacksboro DEM (tools/examples), as `hexdual grid --dem`.
inline TerrainGrid jacksboro(int columns_x, int columns_y, int layers, double depth, TerrainOptions* options = nullptr) {
  const EsriGrid dem = read_esri_ascii(std::string(HEXDUAL_EXAMPLES) + "/jacksboro_fault_dem.asc");
  TerrainOptions to;
  to.columns_x = columns_x;
  to.columns_y = columns_y;
  to.layers = layers;
  to.depth = depth;
  if (options) *options = to;
  return terrain_grid(dem, to);
}

/// The nodes of `result`'s top boundary (boundary faces whose normal points up) and how
/// many of them are off the terrain surface of `tg` (the bilinear patches of the input's
/// top faces, a regular lattice in x and y) by more than 1e-9 of the relief.
struct TopNodes {
  std::size_t on_top = 0, off = 0;
};
inline TopNodes top_nodes_off_terrain(const HexMesh& result, const TerrainGrid& tg, const TerrainOptions& to) {
  const HexMesh& g = tg.mesh;
  const BoundingBox bb = bounding_box(g.points());
  const double dx = (bb.max.x - bb.min.x) / to.columns_x, dy = (bb.max.y - bb.min.y) / to.columns_y;
  auto top = [&](int i, int j) { return g.point(VertexId(grid_vertex({to.columns_x, to.columns_y, to.layers}, i, j, to.layers))).z; };
  auto surface = [&](double x, double y) {
    const double u = (x - bb.min.x) / dx, v = (y - bb.min.y) / dy;
    const int i = std::min(to.columns_x - 1, static_cast<int>(std::floor(u)));
    const int j = std::min(to.columns_y - 1, static_cast<int>(std::floor(v)));
    const double s = u - i, t = v - j;
    return (1 - s) * (1 - t) * top(i, j) + s * (1 - t) * top(i + 1, j) + s * t * top(i + 1, j + 1) + (1 - s) * t * top(i, j + 1);
  };
  const double relief = tg.zmax - tg.zmin + tg.depth;
  TopNodes out;
  for (std::uint32_t hf = 0; hf < result.n_half_faces(); ++hf) {
    const HalfFaceId id(hf);
    if (!result.is_boundary(id)) continue;
    const auto fv = result.face_vertices(id);
    const Vec3 n = cross(result.point(fv[2]) - result.point(fv[0]), result.point(fv[3]) - result.point(fv[1]));
    if (!(n.z > 0.5 * norm(n))) continue;
    for (VertexId v : fv) {
      const Vec3 p = result.point(v);
      ++out.on_top;
      if (std::fabs(p.z - surface(p.x, p.y)) > 1e-9 * relief) ++out.off;
    }
  }
  return out;
}

}  // namespace rfx
