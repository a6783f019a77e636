// The pillowing baseline (thesis Section 2.2 and Appendix E): 2-refinement of a region of
// cells by sheet insertion alone. The dual of refining a cell 1 to 8 is a new sheet beside
// every sheet through it, whose pieces must be closed outside the region; pillowing a
// shrink set inserts exactly one closed sheet around it. So, axis by axis, the layers of
// cells along that axis are taken in pairs (a lone layer only against the domain
// boundary), and for every pair the region's cells in it, their footprint grown by
// `layers` cells along the other two axes, are pillowed with the copies at the cells'
// midpoints: the sheet runs through the two layers (splitting them along the axis) and
// turns in the transition layers. Three axes give every region cell 8 children; the
// transition is made of the pillows' turns, one or two layers thick. A footprint may have
// any shape (an L, a ring: the region's concave edges and corners need no template of
// their own), which is why this baseline takes a cell set where 2-refinement needs boxes.
// Each pillow is a dual/ sheet operation (checked and conforming by construction); sets
// are found by the input cell each hex lies in (the "source_cell" attribute, carried by
// every pillow), so no geometry is used to choose them. Placement is the one place
// geometry matters: at a concave corner of a grown footprint, and in the cells at the
// region's concave edges and corners where the three axes' pillows turn, it needs the
// repair after each pillow (repair() below).
#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "hexdual/core/error.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/core/smooth.hpp"
#include "hexdual/dual/sheet_ops.hpp"
#include "hexdual/refine/refine.hpp"

#include "checks.hpp"
#include "levels.hpp"

namespace hexdual::refine {

namespace {

constexpr const char* kAxisName[3] = {"x", "y", "z"};

/// The other layer of x's pair along an axis whose pairs are {o + 2q, o + 2q + 1}.
int partner(int x, int o) { return ((x - o) & 1) == 0 ? x + 1 : x - 1; }

/// Cells of `set` (one flag per hex of lm) whose pair partner along a (parity o) lies in
/// the domain but not in the set.
std::size_t unpaired(const LatticeMesh& lm, std::span<const char> set, int a, int o) {
  const int n = lm.dims()[static_cast<std::size_t>(a)];
  std::size_t count = 0;
  for (std::uint32_t h = 0; h < set.size(); ++h) {
    if (!set[h]) continue;
    Cell c = lm.cell[h];
    c[static_cast<std::size_t>(a)] = partner(c[static_cast<std::size_t>(a)], o);
    const int p = c[static_cast<std::size_t>(a)];
    if (p >= 0 && p < n && !set[lm.hex_at(c).idx()]) ++count;
  }
  return count;
}

/// The pairs of layers along an axis of n layers with parity o: [p0, p1], lone layers
/// (p0 == p1) only at 0 and n - 1.
std::vector<std::pair<int, int>> layer_pairs(int n, int o) {
  std::vector<std::pair<int, int>> out;
  int p = 0;
  if (o == 1) out.emplace_back(0, 0), p = 1;
  for (; p < n; p += 2) out.emplace_back(p, std::min(p + 1, n - 1));
  return out;
}


/// Below this scaled Jacobian a hex left by a pillow is repaired (untangle).
constexpr double kRepairBelow = 0.3;

/// The repair after a pillow: where the pillow left hexes below kRepairBelow (on the box
/// 4-7^3 of 12^3 none: its worst is 0.3464 with one layer, 0.4 with two), core's smoother
/// moves the nodes of those hexes and of the hexes sharing a node with them (Laplacian
/// moves and compass search on the hexes below kRepairBelow; every other node frozen).
/// Why: at a concave edge of a pillow's set (a concave corner of its grown footprint, or
/// the region's own concave edges and corners, where three pillows turn in one cell) the
/// copy moves by (1, 1) * 1/2 onto the diagonal of the hex inside the bend, which comes
/// out flat; the back-off of flat copies (dual/ pillow_faces) halves them round after
/// round, leaving pillow hexes 1/500 of a cell thick, and the next pillow's placement,
/// which reads the thickness of the set's hexes, reaches its saddle fallback there and
/// inverts hexes (8^3, region 0-3^3 minus its octant 2-3^3: 3 inverted with one layer, 3
/// with two, all in the last pillow). Repairing after each pillow gives the next one
/// sound hexes to measure. The smoother never lowers the minimum of the hexes it moves.
/// Only hexes in input cells a pillow went through (`touched`, by source cell) are
/// repaired: an input cell no pillow reached is the input's, poor or invalid as it came
/// (refine_grid judges it, it is not the baseline's to smooth).
void repair(HexMesh& mesh, std::span<const char> touched) {
  const auto src = mesh.hex_attributes().get(keys::source_cell);
  std::vector<char> hot(mesh.n_hexes(), 0);
  bool any = false;
  for (std::uint32_t h = 0; h < mesh.n_hexes(); ++h)
    if (touched[static_cast<std::size_t>(src[h])] && scaled_jacobian(mesh.hex_points(HexId(h))) < kRepairBelow)
      hot[h] = 1, any = true;
  if (!any) return;
  SmoothOptions so;
  so.optimise_below = kRepairBelow;
  so.iterations = 4;
  so.frozen.assign(mesh.n_vertices(), 1);
  std::vector<char> near(mesh.n_vertices(), 0);
  for (std::uint32_t h = 0; h < mesh.n_hexes(); ++h)
    if (hot[h])
      for (std::uint32_t v : mesh.cells()[h]) near[v] = 1;
  for (std::uint32_t v = 0; v < mesh.n_vertices(); ++v)
    if (near[v])
      for (std::uint32_t h : mesh.vertex_hexes(VertexId(v)))
        for (std::uint32_t w : mesh.cells()[h]) so.frozen[w] = 0;
  (void)smooth(mesh, so);
}

/// The parity of the layer pairs along axis a: of those that pair every region cell, the
/// one with fewer pairs (fewer lone layers), 0 on a tie. Error when neither pairs them.
int pillow_parity(const LatticeMesh& lm, std::span<const char> region, int a) {
  const int n = lm.dims()[static_cast<std::size_t>(a)];
  int parity = -1;
  std::size_t best_pairs = 0;
  for (int cand = 0; cand < 2; ++cand) {
    if (unpaired(lm, region, a, cand) != 0) continue;
    const std::size_t pairs = layer_pairs(n, cand).size();
    if (parity < 0 || pairs < best_pairs) parity = cand, best_pairs = pairs;
  }
  if (parity < 0)
    throw Error(std::string("refine_by_pillowing: the region is not pair-closed along ") + kAxisName[a] +
                " (close_for_pillowing makes it so)");
  return parity;
}

/// The footprint in the plane of the other two axes (b1 = a + 1, b2 = a + 2, x fastest:
/// index b1 + D[b1] * b2) of the region's cells in the layers p0..p1 along a, grown by
/// `layers` cells (Chebyshev); empty when those layers hold no region cell. Two cells of
/// the grown footprint meeting only at a corner (a 2x2 block with the other two outside)
/// would make the sheet non-manifold along that edge of the slab: one of the two others is
/// added (it becomes a transition cell), until no such block is left (footprints of boxes
/// apart, or of a union's parts, can meet so).
std::vector<char> pillow_footprint(const LatticeMesh& lm, std::span<const char> region, int a, int p0, int p1, int layers) {
  const GridDims D = lm.dims();
  const auto A = static_cast<std::size_t>(a), B1 = static_cast<std::size_t>((a + 1) % 3), B2 = static_cast<std::size_t>((a + 2) % 3);
  const std::size_t plane = static_cast<std::size_t>(D[B1]) * static_cast<std::size_t>(D[B2]);
  std::vector<char> foot(plane, 0), grown(plane, 0);
  bool any = false;
  for (std::uint32_t h = 0; h < region.size(); ++h) {
    const Cell& c = lm.cell[h];
    if (region[h] && c[A] >= p0 && c[A] <= p1) {
      foot[static_cast<std::size_t>(c[B1]) + static_cast<std::size_t>(D[B1]) * static_cast<std::size_t>(c[B2])] = 1;
      any = true;
    }
  }
  if (!any) return {};
  for (int v = 0; v < D[B2]; ++v)
    for (int u = 0; u < D[B1]; ++u) {
      if (!foot[static_cast<std::size_t>(u) + static_cast<std::size_t>(D[B1]) * static_cast<std::size_t>(v)]) continue;
      for (int dv = -layers; dv <= layers; ++dv)
        for (int du = -layers; du <= layers; ++du) {
          const int x = u + du, y = v + dv;
          if (x >= 0 && x < D[B1] && y >= 0 && y < D[B2])
            grown[static_cast<std::size_t>(x) + static_cast<std::size_t>(D[B1]) * static_cast<std::size_t>(y)] = 1;
        }
    }
  for (bool changed = true; changed;) {
    changed = false;
    for (int v = 0; v + 1 < D[B2]; ++v)
      for (int u = 0; u + 1 < D[B1]; ++u) {
        const auto at = [&](int x, int y) -> char& {
          return grown[static_cast<std::size_t>(x) + static_cast<std::size_t>(D[B1]) * static_cast<std::size_t>(y)];
        };
        const char a00 = at(u, v), a10 = at(u + 1, v), a01 = at(u, v + 1), a11 = at(u + 1, v + 1);
        if (a00 == a11 && a10 == a01 && a00 != a10) {
          if (a00) at(u + 1, v) = 1;
          else at(u, v) = 1;
          changed = true;
        }
      }
  }
  return grown;
}

/// The side of input cell `cell` (of lm) whose plane the boundary face `hf` of `mesh` lies
/// in. (The nearest face centre, used before, picks a neighbouring face for a small face
/// near a cell edge once pillows have split the boundary, and pillowing a face of the wrong
/// side left a hex of zero thickness on the domain boundary.)
int boundary_side(const LatticeMesh& lm, const HexMesh& mesh, HalfFaceId hf, std::uint32_t cell) {
  const auto fv = mesh.face_vertices(hf);
  Vec3 c{};
  for (VertexId v : fv) c += 0.25 * mesh.point(v);
  const HexPoints cp = lm.mesh.hex_points(HexId(cell));
  int side = 0;
  double best = HUGE_VAL;
  for (int g = 0; g < hex::kFaces; ++g) {
    Vec3 gc{};
    std::array<Vec3, 4> q{};
    for (std::size_t k = 0; k < 4; ++k) {
      q[k] = cp[static_cast<std::size_t>(hex::kFaceCorners[g][k])];
      gc += 0.25 * q[k];
    }
    const Vec3 n = cross(q[2] - q[0], q[3] - q[1]);
    const double d = std::fabs(dot(c - gc, n)) / norm(n);
    if (d < best) best = d, side = g;
  }
  return side;
}

/// The faces to pillow for the set (`in_set` flags it) of the layer pair p0..p1 along a:
/// the set's faces towards hexes outside it, and of its faces on the domain boundary those
/// normal to a (a pair's sheet runs along them, so the layer there is split too; faces
/// along the other axes are not: the sheet leaves the domain there). A lone layer needs
/// one sheet through its middle: one of its two faces along a is pillowed (at half its
/// thickness), the one inside the domain if there is one (pillowed with the set's faces
/// toward the outside), else the low one.
std::vector<HalfFaceId> pillowed_faces(const LatticeMesh& lm, const HexMesh& mesh, const std::vector<HexId>& set,
                                       const std::vector<char>& in_set, int a, int p0, int p1) {
  const auto src = mesh.hex_attributes().get(keys::source_cell);
  const bool lone = p0 == p1;
  const bool lone_inside = p0 > 0 || p1 + 1 < lm.dims()[static_cast<std::size_t>(a)];
  std::vector<HalfFaceId> faces;
  for (HexId h : set)
    for (int f = 0; f < hex::kFaces; ++f) {
      const HalfFaceId hf = half_face(h, f);
      const HalfFaceId o = mesh.opposite(hf);
      if (o.is_valid()) {
        if (!in_set[hex_of(o).idx()]) faces.push_back(hf);
        continue;
      }
      const int side = boundary_side(lm, mesh, hf, static_cast<std::uint32_t>(src[h.idx()]));
      if (hex::face_axis(side) != a) continue;
      if (lone && (lone_inside || hex::face_side(side) != 0)) continue;
      faces.push_back(hf);
    }
  return faces;
}

/// Pillows `region` (one flag per input hex of lm) into the running mesh and dual, axis by
/// axis, pair by pair (the file comment), each pillow followed by its repair; `pillows`
/// counts the operations. `touched` (one flag per input cell) gains the cells of every
/// pillow's set.
void pillow_region(const LatticeMesh& lm, std::span<const char> region, int layers, HexMesh& mesh, DualStructure& dual,
                   std::vector<char>& touched, std::size_t& pillows) {
  if (region.size() != lm.mesh.n_hexes()) throw Error("refine_by_pillowing: one flag per hex expected");
  const GridDims D = lm.dims();
  // The input cell of each input hex (source_cell = input hex id) as lattice coordinates.
  const detail::BigVector<Cell>& cell_of_input = lm.cell;
  for (int a = 0; a < 3; ++a) {
    const auto A = static_cast<std::size_t>(a), B1 = static_cast<std::size_t>((a + 1) % 3), B2 = static_cast<std::size_t>((a + 2) % 3);
    for (const auto& [p0, p1] : layer_pairs(D[A], pillow_parity(lm, region, a))) {
      const std::vector<char> grown = pillow_footprint(lm, region, a, p0, p1, layers);
      if (grown.empty()) continue;
      // (Copies of the pair: clang 14 cannot capture structured bindings.)
      const int lo = p0, hi = p1;
      auto in_pillow = [&](const Cell& c) {
        return c[A] >= lo && c[A] <= hi &&
               grown[static_cast<std::size_t>(c[B1]) + static_cast<std::size_t>(D[B1]) * static_cast<std::size_t>(c[B2])];
      };
      const auto src = mesh.hex_attributes().get(keys::source_cell);
      std::vector<HexId> set;
      std::vector<char> in_set(mesh.n_hexes(), 0);
      for (std::uint32_t h = 0; h < mesh.n_hexes(); ++h)
        if (in_pillow(cell_of_input[static_cast<std::size_t>(src[h])])) {
          set.push_back(HexId(h));
          in_set[h] = 1;
          touched[static_cast<std::size_t>(src[h])] = 1;
        }
      const std::vector<HalfFaceId> faces = pillowed_faces(lm, mesh, set, in_set, a, p0, p1);
      PillowOptions po;
      po.shrink = 0.5;
      SheetOpResult r = pillow_faces(mesh, dual, set, faces, po);
      mesh = std::move(r.mesh);
      dual = std::move(r.dual);
      ++pillows;
      repair(mesh, touched);
    }
  }
}

/// Levels, the renamed ijk attribute and the lattice bookkeeping of a pillowed mesh.
LatticeMesh finish(const LatticeMesh& lm, HexMesh mesh, int level) {
  // Every input cell a pillow went through (split into more than one hex) is level
  // `level`; there is no template.
  {
    const auto src = mesh.hex_attributes().get(keys::source_cell);
    std::vector<std::uint32_t> children(lm.mesh.n_hexes(), 0);
    for (std::uint32_t h = 0; h < mesh.n_hexes(); ++h) ++children[static_cast<std::size_t>(src[h])];
    auto lv = mesh.hex_attributes().get(keys::level);
    for (std::uint32_t h = 0; h < mesh.n_hexes(); ++h)
      if (children[static_cast<std::size_t>(src[h])] > 1) lv[h] = level;
  }
  if (Attribute* ijk = mesh.hex_attributes().find(keys::ijk)) ijk->name = keys::source_ijk.str();
  LatticeMesh out;
  out.base_dims = lm.base_dims;
  out.resolution = lm.resolution;
  out.mesh = std::move(mesh);
  out.cell.assign(out.mesh.n_hexes(), Cell{kNoCell, kNoCell, kNoCell});
  out.index_cells();
  return out;
}

void check_input(const LatticeMesh& lm, int layers) {
  if (lm.resolution != 0) throw Error("refine: the pillowing baseline refines an input grid (one level)");
  if (layers < 1 || layers > 2) throw Error("refine: the pillowing baseline has 1 or 2 transition layers");
}

/// lm's mesh pillowed: `each` is called with a function that pillows one region (one flag
/// per input hex, pillow_region) into the running mesh, once per region it has.
template <class EachRegion>
LatticeMesh pillowed(const LatticeMesh& lm, int layers, int level, std::size_t& pillows, EachRegion&& each) {
  check_input(lm, layers);
  HexMesh mesh = lm.mesh;
  DualStructure dual = compute_dual(mesh);
  pillows = 0;
  std::vector<char> touched(lm.mesh.n_hexes(), 0);
  each([&](std::span<const char> region) { pillow_region(lm, region, layers, mesh, dual, touched, pillows); });
  return finish(lm, std::move(mesh), level);
}

}  // namespace

LatticeMesh refine_by_pillowing(const LatticeMesh& lm, std::span<const char> region, int layers, int level,
                                std::size_t& pillows) {
  return pillowed(lm, layers, level, pillows, [&](auto&& pillow) { pillow(region); });
}

LatticeMesh refine_by_pillowing(const LatticeMesh& lm, std::span<const CellBox> zones, int layers, int level,
                                std::size_t& pillows) {
  return pillowed(lm, layers, level, pillows, [&](auto&& pillow) {
    // Zone by zone (closure keeps their transitions apart), each with its own layer parity.
    for (const CellBox& b : zones) {
      std::vector<char> region(lm.mesh.n_hexes(), 0);
      for (std::uint32_t h = 0; h < region.size(); ++h) region[h] = b.contains(lm.cell[h]) ? 1 : 0;
      pillow(region);
    }
  });
}

namespace impl {

namespace {

/// What fails in a pillowed cell set `result` of `input` (empty: nothing): the dual/
/// checks, and the invalid hexes but those the input had in cells no pillow reached
/// (level 0: their nodes are the input's, unless a repair moved them).
std::string pillowing_failures(const LatticeMesh& input, const HexMesh& result, std::int64_t input_boundary_euler) {
  ConformityReport r = check_conformity(result, scaled_jacobians(result));
  std::string bad = dual_failures(r, input_boundary_euler);
  const auto level = result.hex_attributes().get(keys::level);
  const auto source = result.hex_attributes().get(keys::source_cell);
  const auto inputs_own = [&](HexId h) {
    return level[h.idx()] == 0 &&
           !is_valid_hex(scaled_jacobian(input.mesh.hex_points(HexId(static_cast<std::uint32_t>(source[h.idx()])))));
  };
  std::erase_if(r.inverted_list, inputs_own);
  std::erase_if(r.degenerate_list, inputs_own);
  std::erase_if(r.undefined_list, inputs_own);
  r.inverted = r.inverted_list.size();
  r.degenerate = r.degenerate_list.size();
  r.undefined = r.undefined_list.size();
  if (r.invalid() > 0) bad += (bad.empty() ? "" : "; ") + invalid_hexes_text(r);
  return bad;
}

}  // namespace

LatticeMesh pillowing_level(const LevelRun& run, const LatticeMesh& lm, int level, IterationReport& it, Stopwatch& clock) {
  const RefineOptions& options = run.options;
  const std::vector<char> marked = mark_region(lm, options.regions);
  it.plan.resolution = lm.resolution;
  it.plan.dims = lm.dims();
  // Pillowing refines any pair-closed cell set: a concave union stays concave (no zones:
  // the plan's zone list is empty for these methods).
  const int layers = options.method == Method::Pillow1 ? 1 : 2;
  const std::vector<char> region = close_for_pillowing(lm, marked, options.closure, it.closure);
  it.seconds_plan = clock.lap();
  std::size_t pillows = 0;
  LatticeMesh pillowed = refine_by_pillowing(lm, region, layers, level, pillows);
  // The cell-set result can still fail the checks (random unions of 2-4 boxes on grids up
  // to 10^3: about 1 in 100, inverted or flat hexes the repair does not undo); then
  // closure's boxes, whose pillows have no concave edge, are pillowed instead, and the
  // closure report says so. The input's own invalid hexes, in cells no pillow reached, are
  // no fault of the cell set (they are judged with the result).
  if (const std::string why = pillowing_failures(lm, pillowed.mesh, kBallEuler); !why.empty()) {
    const std::size_t cells = it.closure.refined;
    // With --no-closure this refuses unless the marked cells already are closure's boxes
    // (then the same cells are pillowed, zone by zone): the refusal says why boxes were
    // needed.
    std::vector<CellBox> boxes;
    try {
      boxes = close_region(lm, marked, options.closure, it.closure, true);
    } catch (const RefineError& refusal) {
      throw RefineError(std::string(refusal.what()) + "; closure's boxes were needed because the pillowed cell set (" +
                        std::to_string(cells) + " cells) fails the checks: " + why);
    }
    it.closure.steps.push_back({ClosureRule::Box, static_cast<std::int64_t>(it.closure.refined) - static_cast<std::int64_t>(cells),
                                "the pillowed cell set (" + std::to_string(cells) + " cells) failed the checks (" + why +
                                    "): closure's boxes instead"});
    pillowed = refine_by_pillowing(lm, boxes, layers, level, pillows);
  }
  it.plan.template_uses.assign(templates::default_library().size(), 0);
  it.plan.refined_hexes = pillows;  // the number of pillow operations
  return pillowed;
}

}  // namespace impl

}  // namespace hexdual::refine
