// The random cases of the refine/ property tests, one generator per test, each drawing
// from its random engine exactly as the test does (the seeds stay in the tests): shared by
// the tests (tests/refine) and by tools/dev/refine_dump.cpp, which records refine_grid's
// results on the same cases so that two builds can be compared byte for byte. No Catch2
// here: the dump is no test.
#pragma once

#include <algorithm>
#include <array>
#include <random>
#include <string>
#include <vector>

#include "hexdual/core/grid.hpp"
#include "hexdual/refine/refine.hpp"

namespace rfx {

using namespace hexdual;
using namespace hexdual::refine;

/// The region SPEC of the box of cells lo..hi.
inline std::string box_text(const Cell& lo, const Cell& hi) {
  return "box:" + std::to_string(lo[0]) + "-" + std::to_string(hi[0]) + "," + std::to_string(lo[1]) + "-" +
         std::to_string(hi[1]) + "," + std::to_string(lo[2]) + "-" + std::to_string(hi[2]);
}

/// The unit grid of `d` cells with every node moved by up to 0.15 / 3, / 7, / 11 along x,
/// y, z (seeded): cells of many shapes (the placed templates' quality differs) at
/// positions whose sums round (only the same arithmetic on the same corners gives the
/// same bits). Used by tests/refine and tests/dist.
inline HexMesh perturbed_grid(const GridDims& d, unsigned seed) {
  HexMesh g = box_grid(d, {double(d[0]), double(d[1]), double(d[2])});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.15, 0.15);
  std::vector<Vec3> pts(g.points().begin(), g.points().end());
  for (Vec3& p : pts) p = {p.x + jitter(rng) / 3, p.y + jitter(rng) / 7, p.z + jitter(rng) / 11};
  HexMesh m(pts, std::vector<HexCell>(g.cells().begin(), g.cells().end()));
  m.hex_attributes() = g.hex_attributes();
  return m;
}

/// A random grid of 1..max_side cells per axis and a random box of its cells (the grid's
/// dims and the box as a region SPEC), for the baselines' property tests.
struct RandomBox {
  GridDims dims;
  std::string spec;
};
inline RandomBox random_box(std::mt19937& rng, int max_side) {
  auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  RandomBox b;
  b.dims = {pick(1, max_side), pick(1, max_side), pick(1, max_side)};
  b.spec = "box:";
  for (int a = 0; a < 3; ++a) {
    const int lo = pick(0, b.dims[static_cast<std::size_t>(a)] - 1);
    const int hi = pick(lo, b.dims[static_cast<std::size_t>(a)] - 1);
    if (a > 0) b.spec += ',';
    b.spec += std::to_string(lo);
    b.spec += '-';
    b.spec += std::to_string(hi);
  }
  return b;
}

/// A random region on a grid of `d` cells: 1-3 boxes (some touching the boundary), or
/// top layers, or a union of both.
inline std::vector<std::string> random_region(std::mt19937& rng, const GridDims& d) {
  auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  std::vector<std::string> out;
  const int kind = pick(0, 9);
  if (kind == 0 || kind == 1) out.push_back("top:" + std::to_string(pick(1, std::max(1, d[2] / 2))));
  if (kind != 0) {
    const int boxes = pick(1, 3);
    for (int b = 0; b < boxes; ++b) {
      Cell lo{}, hi{};
      for (int a = 0; a < 3; ++a) {
        const int len = pick(1, std::max(1, d[a] / 2));
        lo[a] = pick(0, d[a] - len);
        hi[a] = lo[a] + len - 1;
        if (pick(0, 3) == 0) lo[a] = 0;  // touch the low boundary more often
        if (pick(0, 3) == 0) hi[a] = d[a] - 1;
      }
      out.push_back(box_text(lo, hi));
    }
  }
  return out;
}

/// One case of test_refine_property.cpp's first property test: a random grid up to 16^3
/// (7^3 with 2-3 levels, one case in ten), random_region on it, closure off one case in five.
struct RegionCase {
  GridDims d{};
  std::vector<std::string> texts;
  int levels = 1;
  bool closure = true;
};
inline RegionCase random_region_case(std::mt19937& rng) {
  auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  RegionCase c;
  const int levels = pick(0, 9) == 0 ? pick(2, 3) : 1;
  const int cap = levels == 1 ? 16 : 7;
  GridDims d{pick(1, cap), pick(1, cap), pick(1, cap)};
  // Keep the level-1 grids under 2,000 cells so the thousand cases stay quick.
  while (levels == 1 && d[0] * d[1] * d[2] > 2000) d[pick(0, 2)] = std::max(1, d[pick(0, 2)] / 2);
  c.texts = random_region(rng, d);
  c.closure = pick(0, 4) != 0;
  c.d = d;
  c.levels = levels;
  return c;
}

/// One case of test_concave_refine.cpp's concave prisms through the grid: a grid of 4-12
/// cells per axis (1-6 along the prism's axis e) and a connected cross-section of 2-4
/// rectangles, each overlapping or touching the previous, extruded through the grid.
struct PrismCase {
  GridDims d{};
  std::vector<std::string> texts;
};
inline PrismCase random_concave_prism(std::mt19937& rng) {
  auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  PrismCase c;
  GridDims d{pick(4, 12), pick(4, 12), pick(4, 12)};
  const int e = pick(0, 2);
  d[static_cast<std::size_t>(e)] = pick(1, 6);
  // A connected cross-section: 2-4 rectangles, each overlapping or touching the previous.
  const int u = (e + 1) % 3, v = (e + 2) % 3;
  int au = pick(0, d[u] - 1), av = pick(0, d[v] - 1);  // an anchor cell of the union
  const int n = pick(2, 4);
  for (int k = 0; k < n; ++k) {
    Cell lo{}, hi{};
    lo[e] = 0;
    hi[e] = d[e] - 1;
    for (int a : {u, v}) {
      const int anchor = a == u ? au : av;
      const int len = pick(1, std::max(1, d[a] / 2));
      lo[a] = std::max(0, anchor - pick(0, len - 1));
      hi[a] = std::min(d[a] - 1, lo[a] + len - 1);
    }
    c.texts.push_back(box_text(lo, hi));
    au = pick(lo[u], hi[u]);
    av = pick(lo[v], hi[v]);
  }
  c.d = d;
  return c;
}

/// A random union of boxes with three-concave corners, for test_concave_refine.cpp's property test: a box
/// B (even sides 4-12, 0-4 cells of room on each side, so that it touches the domain
/// boundary or not) minus a box S that reaches B's end along 3 axes (an octant notch at
/// one of the 8 corners, 2, 4 or 6 cells deep per axis), along 2 (a groove along an edge,
/// a three-concave corner at each of its ends) or along 1 (a pocket in a face, four); or
/// minus two octants (two notches); or minus an octant with a box attached to B's face
/// opposite the notch along one axis (two-concave edges that end inside the grid, which no
/// planner keeps: the fallback to the bounding box). One case in twelve gets one odd side
/// (two parities: also a fallback). The grid has at most 16 cells per axis.
struct NotchCase {
  GridDims d{};
  std::vector<char> in;  ///< per cell of the grid, x fastest
  int kind = 0;          ///< 0 octant, 1 groove, 2 pocket, 3 two octants, 4 octant and an attached box
  [[nodiscard]] std::size_t at(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * static_cast<std::size_t>(d[1]) + static_cast<std::size_t>(j)) * static_cast<std::size_t>(d[0]) +
           static_cast<std::size_t>(i);
  }
  [[nodiscard]] bool has(int i, int j, int k) const {
    return i >= 0 && j >= 0 && k >= 0 && i < d[0] && j < d[1] && k < d[2] && in[at(i, j, k)] != 0;
  }
  void fill(const Cell& lo, const Cell& hi, char v) {
    for (int k = std::max(0, lo[2]); k <= std::min(d[2] - 1, hi[2]); ++k)
      for (int j = std::max(0, lo[1]); j <= std::min(d[1] - 1, hi[1]); ++j)
        for (int i = std::max(0, lo[0]); i <= std::min(d[0] - 1, hi[0]); ++i) in[at(i, j, k)] = v;
  }
  /// Nodes with 7 of their 8 cells in the union.
  [[nodiscard]] int three_concave_corners() const {
    int n = 0;
    for (int k = 1; k < d[2]; ++k)
      for (int j = 1; j < d[1]; ++j)
        for (int i = 1; i < d[0]; ++i) {
          int c = 0;
          for (int q = 0; q < 8; ++q) c += has(i - 1 + (q & 1), j - 1 + (q >> 1 & 1), k - 1 + (q >> 2 & 1)) ? 1 : 0;
          n += c == 7 ? 1 : 0;
        }
    return n;
  }
  /// Per three-concave corner (corner_nodes order), its concave edges' lengths and which
  /// end at another corner.
  struct CornerEdges {
    std::array<int, 3> length{};
    std::array<bool, 3> shared{};  ///< the edge's far node is a three-concave corner too (its octant mirrored)
  };
  /// The three-concave corners (nodes with 7 of their 8 cells in the union) and the offset
  /// of the free cell from each (per axis 0: the cell's index is the node's, or -1).
  [[nodiscard]] std::vector<std::pair<std::array<int, 3>, std::array<int, 3>>> corner_nodes() const {
    std::vector<std::pair<std::array<int, 3>, std::array<int, 3>>> out;
    for (int k = 1; k < d[2]; ++k)
      for (int j = 1; j < d[1]; ++j)
        for (int i = 1; i < d[0]; ++i) {
          int c = 0, free_q = 0;
          for (int q = 0; q < 8; ++q) {
            const bool h = has(i - 1 + (q & 1), j - 1 + (q >> 1 & 1), k - 1 + (q >> 2 & 1));
            c += h ? 1 : 0;
            if (!h) free_q = q;
          }
          if (c == 7) out.push_back({{i, j, k}, {(free_q & 1) - 1, (free_q >> 1 & 1) - 1, (free_q >> 2 & 1) - 1}});
        }
    return out;
  }
  [[nodiscard]] std::vector<CornerEdges> corner_edges() const {
    const auto lengths = concave_edge_lengths();
    std::vector<CornerEdges> out;
    const auto nodes = corner_nodes();
    for (std::size_t n = 0; n < nodes.size(); ++n) {
      CornerEdges ce;
      ce.length = lengths[n];
      for (std::size_t a = 0; a < 3; ++a) {
        auto far = nodes[n].first;
        far[a] += (nodes[n].second[a] == 0 ? 1 : -1) * ce.length[a];
        auto mirrored = nodes[n].second;
        mirrored[a] = -1 - mirrored[a];
        for (const auto& o : nodes) ce.shared[a] = ce.shared[a] || (o.first == far && o.second == mirrored);
      }
      out.push_back(ce);
    }
    return out;
  }
  /// Per three-concave corner, the length of its concave edge along each axis: the run of
  /// edge segments from the node that have the free octant's cell beside them and the
  /// other three cells in the union.
  [[nodiscard]] std::vector<std::array<int, 3>> concave_edge_lengths() const {
    std::vector<std::array<int, 3>> out;
    for (const auto& [node, off] : corner_nodes()) {
      std::array<int, 3> len{};
      for (int a = 0; a < 3; ++a) {
        const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>((a + 1) % 3), ue = static_cast<std::size_t>((a + 2) % 3);
        const int step = off[ua] == 0 ? 1 : -1;
        for (int t = 0;; ++t) {
          auto cell = [&](bool free_b, bool free_e) {
            std::array<int, 3> q{};
            q[ua] = node[ua] + off[ua] + step * t;
            q[ub] = node[ub] + (free_b ? off[ub] : -1 - off[ub]);
            q[ue] = node[ue] + (free_e ? off[ue] : -1 - off[ue]);
            return has(q[0], q[1], q[2]);
          };
          if (cell(true, true) || !cell(true, false) || !cell(false, true) || !cell(false, false)) break;
          len[ua] = t + 1;
        }
      }
      out.push_back(len);
    }
    return out;
  }
  /// The concave edges that do not start at a three-concave corner: maximal runs of edge
  /// segments along an axis with three of their four cells in the union and the same
  /// free quadrant, neither end node a three-concave corner. Per run: its axis, length.
  [[nodiscard]] std::vector<std::pair<int, int>> edges_without_corner() const {
    auto corner = [&](int i, int j, int k) {
      int c = 0;
      for (int q = 0; q < 8; ++q) c += has(i - 1 + (q & 1), j - 1 + (q >> 1 & 1), k - 1 + (q >> 2 & 1)) ? 1 : 0;
      return c == 7;
    };
    std::vector<std::pair<int, int>> out;
    for (int a = 0; a < 3; ++a) {
      const int b = (a + 1) % 3, e = (a + 2) % 3;
      for (int pb = 1; pb < d[static_cast<std::size_t>(b)]; ++pb)
        for (int pe = 1; pe < d[static_cast<std::size_t>(e)]; ++pe) {
          auto free_quadrant = [&](int t) {
            int n = 0, fq = -1;
            for (int q = 0; q < 4; ++q) {
              std::array<int, 3> x{};
              x[static_cast<std::size_t>(a)] = t;
              x[static_cast<std::size_t>(b)] = pb - 1 + q / 2;
              x[static_cast<std::size_t>(e)] = pe - 1 + q % 2;
              if (has(x[0], x[1], x[2])) ++n;
              else fq = q;
            }
            return n == 3 ? fq : -1;
          };
          auto node_is_corner = [&](int t) {
            std::array<int, 3> x{};
            x[static_cast<std::size_t>(a)] = t;
            x[static_cast<std::size_t>(b)] = pb;
            x[static_cast<std::size_t>(e)] = pe;
            return corner(x[0], x[1], x[2]);
          };
          for (int t = 0; t < d[static_cast<std::size_t>(a)];) {
            const int q = free_quadrant(t);
            if (q < 0) {
              ++t;
              continue;
            }
            int t1 = t;
            while (t1 < d[static_cast<std::size_t>(a)] && free_quadrant(t1) == q) ++t1;
            if (!node_is_corner(t) && !node_is_corner(t1)) out.emplace_back(a, t1 - t);
            t = t1;
          }
        }
    }
    return out;
  }
  /// The union as boxes (greedy: runs along x, grown along y, then z).
  [[nodiscard]] std::vector<std::string> boxes() const {
    std::vector<char> used(in.size(), 0);
    auto free_cell = [&](int i, int j, int k) { return has(i, j, k) && !used[at(i, j, k)]; };
    std::vector<std::string> out;
    for (int k = 0; k < d[2]; ++k)
      for (int j = 0; j < d[1]; ++j)
        for (int i = 0; i < d[0]; ++i) {
          if (!free_cell(i, j, k)) continue;
          int i1 = i, j1 = j, k1 = k;
          while (free_cell(i1 + 1, j, k)) ++i1;
          auto row = [&](int jj, int kk) {
            for (int ii = i; ii <= i1; ++ii)
              if (!free_cell(ii, jj, kk)) return false;
            return true;
          };
          while (row(j1 + 1, k)) ++j1;
          auto slab = [&](int kk) {
            for (int jj = j; jj <= j1; ++jj)
              if (!row(jj, kk)) return false;
            return true;
          };
          while (slab(k1 + 1)) ++k1;
          for (int kk = k; kk <= k1; ++kk)
            for (int jj = j; jj <= j1; ++jj)
              for (int ii = i; ii <= i1; ++ii) used[at(ii, jj, kk)] = 1;
          out.push_back(box_text({i, j, k}, {i1, j1, k1}));
        }
    return out;
  }
};

inline NotchCase random_notch_case(std::mt19937& rng) {
  auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  for (;;) {
    NotchCase c;
    const int roll = pick(0, 99);
    c.kind = roll < 70 ? 0 : roll < 76 ? 1 : roll < 80 ? 2 : roll < 90 ? 3 : 4;
    // Per axis: the notch's end (far or near), its depth (4: the library template's
    // legs, in half the cases; else each axis 2, 4, 6 or 8, with 1 in 12 an odd 3 or 5),
    // B's side (even, 6-12: the notch and at least 2 cells beside it), and the room beyond
    // B on each side: usually at least the 2 cells the tripod's capstones need beyond the
    // notch (0-1 in one case in ten).
    std::array<int, 3> far{pick(0, 1), pick(0, 1), pick(0, 1)}, depth{4, 4, 4};
    if (pick(0, 1) == 0)
      for (int& dd : depth) dd = pick(0, 11) == 0 ? 2 * pick(1, 2) + 1 : 2 * pick(1, 4);
    const bool tight = pick(0, 9) == 0;
    Cell lo{}, hi{};
    for (int a = 0; a < 3; ++a) {
      const auto ua = static_cast<std::size_t>(a);
      int side = std::max(depth[ua] + 2, 2 * pick(3, 6));
      int notch_room = tight && a == 0 ? pick(0, 1) : pick(2, 4), other_room = pick(0, 4);
      while (side + notch_room + other_room > 16) {  // at most 16 cells per axis
        if (other_room > 0) --other_room;
        else if (notch_room > 2) --notch_room;
        else side -= 2;
      }
      const int before = far[ua] ? other_room : notch_room, after = far[ua] ? notch_room : other_room;
      lo[a] = before;
      hi[a] = before + side - 1;
      c.d[ua] = before + side + after;
    }
    if (pick(0, 11) == 0) {  // one odd side: two parities along that axis
      const int a = pick(0, 2);
      if (hi[a] + 1 < c.d[static_cast<std::size_t>(a)]) ++hi[a];
      else --hi[a];
    }
    c.in.assign(static_cast<std::size_t>(c.d[0] * c.d[1] * c.d[2]), 0);
    c.fill(lo, hi, 1);
    // S reaches B's end along `ends` axes (the others: inside, even offset and length, at
    // least 2 cells of B on either side).
    auto cut = [&](int ends, const std::array<int, 3>& at_far) {
      std::array<int, 3> axes{0, 1, 2};
      std::shuffle(axes.begin(), axes.end(), rng);
      Cell slo{}, shi{};
      for (int r = 0; r < 3; ++r) {
        const int a = axes[static_cast<std::size_t>(r)];
        const auto ua = static_cast<std::size_t>(a);
        const int side = hi[a] - lo[a] + 1;
        if (r >= ends && side >= 6) {
          const int off = 2 * pick(1, (side - 4) / 2), len = 2 * pick(1, (side - off - 2) / 2);
          slo[a] = lo[a] + off;
          shi[a] = slo[a] + len - 1;
        } else {
          const int dd = std::min(depth[ua], side - 2);
          slo[a] = at_far[ua] ? hi[a] - dd + 1 : lo[a];
          shi[a] = at_far[ua] ? hi[a] : lo[a] + dd - 1;
        }
      }
      c.fill(slo, shi, 0);
    };
    cut(c.kind == 1 ? 2 : c.kind == 2 ? 1 : 3, far);
    if (c.kind == 3) {  // a second octant at another corner
      std::array<int, 3> other = far;
      other[static_cast<std::size_t>(pick(0, 2))] ^= 1;
      if (pick(0, 2) == 0) other[static_cast<std::size_t>(pick(0, 2))] ^= 1;
      if (other == far) other[0] ^= 1;
      cut(3, other);
    }
    if (c.kind == 4) {
      // A box on B's face opposite the notch along axis a, 1-3 cells thick, over part of
      // that face (or all of it); another case when the domain leaves no room there.
      const int a = pick(0, 2);
      const bool at_hi = far[static_cast<std::size_t>(a)] == 0;
      Cell alo = lo, ahi = hi;
      const int t = pick(1, 3);
      if (at_hi) alo[a] = hi[a] + 1, ahi[a] = hi[a] + t;
      else alo[a] = lo[a] - t, ahi[a] = lo[a] - 1;
      for (int b : {(a + 1) % 3, (a + 2) % 3}) {
        const int x0 = pick(lo[b], hi[b]), x1 = pick(lo[b], hi[b]);
        alo[b] = std::min(x0, x1);
        ahi[b] = std::max(x0, x1);
      }
      if (alo[a] < 0 || ahi[a] >= c.d[static_cast<std::size_t>(a)]) continue;
      c.fill(alo, ahi, 1);
    }
    if (c.three_concave_corners() > 0) return c;
  }
}

/// One case of test_concave_refine.cpp's concave prisms ending inside the grid: a grid of
/// 6-12 cells across the prism's axis e (8-14 along it), the prism from e0 to e1 along e
/// (mostly on even planes; one case in four from the domain boundary, one in four to it),
/// its cross-section 2-3 rectangles of even sides, each touching the previous; `c` holds
/// the union's cells.
struct ArmPrismCase {
  GridDims d{};
  int e = 0, e0 = 0, e1 = 0;
  std::vector<std::string> texts;
  NotchCase c;
};
inline ArmPrismCase random_arm_prism(std::mt19937& rng) {
  auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  ArmPrismCase out;
  GridDims d{pick(6, 12), pick(6, 12), pick(6, 12)};
  const int e = pick(0, 2);
  const int u = (e + 1) % 3, v = (e + 2) % 3;
  // Mostly on even planes (so that the pieces pair), one case in eight anywhere.
  const bool aligned = pick(0, 7) != 0;
  d[static_cast<std::size_t>(e)] = pick(8, 14);
  int e0 = aligned ? 2 * pick(1, (d[static_cast<std::size_t>(e)] - 6) / 2) : pick(2, d[static_cast<std::size_t>(e)] - 5);
  int e1 = aligned ? e0 + 2 * pick(1, (d[static_cast<std::size_t>(e)] - 2 - e0) / 2) - 1 : pick(e0 + 1, d[static_cast<std::size_t>(e)] - 3);
  // One case in four starts on the domain boundary, one in four ends there.
  const int open = pick(0, 3);
  if (open == 0) e0 = 0;
  if (open == 1) e1 = d[static_cast<std::size_t>(e)] - 1;
  NotchCase& c = out.c;
  c.d = d;
  c.in.assign(static_cast<std::size_t>(d[0] * d[1] * d[2]), 0);
  int au = pick(0, d[static_cast<std::size_t>(u)] - 1), av = pick(0, d[static_cast<std::size_t>(v)] - 1);
  const int n = pick(2, 3);
  for (int k = 0; k < n; ++k) {
    Cell lo{}, hi{};
    lo[e] = e0;
    hi[e] = e1;
    for (int a : {u, v}) {
      const int anchor = a == u ? au : av;
      const int len = 2 * pick(1, std::max(1, d[static_cast<std::size_t>(a)] / 4));
      lo[a] = std::max(0, anchor - pick(0, len - 1));
      if (aligned) lo[a] -= lo[a] % 2;
      hi[a] = std::min(d[static_cast<std::size_t>(a)] - 1, lo[a] + len - 1);
    }
    out.texts.push_back(box_text(lo, hi));
    c.fill(lo, hi, 1);
    au = pick(lo[u], hi[u]);
    av = pick(lo[v], hi[v]);
  }
  out.d = d;
  out.e = e;
  out.e0 = e0;
  out.e1 = e1;
  return out;
}

/// A random union of 2-4 boxes on a grid of d cells: kind 0 boxes anywhere; 1 an L (a box
/// minus a block at one of its edges: a concave edge); 2 a T (a box with a narrower one on
/// a side: two concave edges); 3 a box minus a block at a corner (three concave edges
/// meeting in a concave corner). Kinds 1-3 need 2 cells along each axis (d >= 2); m is
/// then in (lo, hi].
inline std::vector<std::string> random_union(std::mt19937& rng, const GridDims& d, int kind) {
  auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  std::vector<std::string> out;
  if (kind == 0) {
    const int n = pick(2, 4);
    for (int i = 0; i < n; ++i) {
      Cell lo{}, hi{};
      for (int a = 0; a < 3; ++a) {
        lo[a] = pick(0, d[a] - 1);
        hi[a] = pick(lo[a], std::min(d[a] - 1, lo[a] + 4));
      }
      out.push_back(box_text(lo, hi));
    }
    return out;
  }
  // The big box [lo, hi] and the split m (lo < m <= hi): the block removed is c >= m
  // along the chosen axes.
  // Along an axis of 4 or more cells, in 3 of 4 regions the parts are whole layer pairs
  // (even lo, even part sizes), so closure keeps the notch; else anywhere (closure may fill it).
  Cell lo{}, hi{}, m{};
  const bool aligned = pick(0, 3) != 0;
  for (int a = 0; a < 3; ++a) {
    const auto A = static_cast<std::size_t>(a);
    if (aligned && d[A] >= 4) {
      const int pairs = d[A] / 2;
      const int l = pick(0, pairs - 2), h = pick(l + 1, pairs - 1);
      lo[A] = 2 * l;
      m[A] = 2 * pick(l + 1, h);
      hi[A] = 2 * h + 1;
    } else {
      lo[A] = pick(0, d[A] - 2);
      hi[A] = pick(lo[A] + 1, d[A] - 1);
      m[A] = pick(lo[A] + 1, hi[A]);
    }
  }
  const int a = pick(0, 2), b = (a + 1 + pick(0, 1)) % 3, c = 3 - a - b;
  const auto A = static_cast<std::size_t>(a), B = static_cast<std::size_t>(b);
  if (kind == 1) {  // L: {c_a < m_a} and {c_a >= m_a, c_b < m_b}
    Cell h1 = hi, l2 = lo, h2 = hi;
    h1[A] = m[A] - 1;
    l2[A] = m[A];
    h2[B] = m[B] - 1;
    out = {box_text(lo, h1), box_text(l2, h2)};
  } else if (kind == 2) {  // T: the box {c_b < m_b}, and on its side a part of it along a
    Cell h1 = hi, l2 = lo, h2 = hi;
    h1[B] = m[B] - 1;
    l2[B] = m[B];
    l2[A] = pick(lo[A], hi[A]);
    h2[A] = pick(l2[A], hi[A]);
    out = {box_text(lo, h1), box_text(l2, h2)};
  } else {  // the box minus its corner block {c >= m}: three boxes
    const auto C = static_cast<std::size_t>(c);
    Cell h1 = hi, l2 = lo, h2 = hi, l3 = lo, h3 = hi;
    h1[A] = m[A] - 1;
    l2[A] = m[A], h2[B] = m[B] - 1;
    l3[A] = m[A], l3[B] = m[B], h3[C] = m[C] - 1;
    out = {box_text(lo, h1), box_text(l2, h2), box_text(l3, h3)};
  }
  return out;
}

/// One case of test_pillow_refinement.cpp's unions of boxes: case t has kind t % 4
/// (random_union), a grid of 2-10 cells per axis, pillow1 or pillow2 by turns of four.
struct UnionCase {
  GridDims d{};
  std::vector<std::string> boxes;
  Method method = Method::Pillow1;
};
inline UnionCase random_union_case(std::mt19937& rng, int t) {
  auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  UnionCase c;
  const int kind = t % 4;
  c.d = GridDims{pick(2, 10), pick(2, 10), pick(2, 10)};
  c.boxes = random_union(rng, c.d, kind);
  c.method = (t / 4) % 2 ? Method::Pillow2 : Method::Pillow1;
  return c;
}

}  // namespace rfx
