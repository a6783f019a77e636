// Internal to refine/: a union of lattice cells as a set (the URZ of a concave zone, the
// definition of the sheet rule's zone: sheet_rule.hpp), and the one place its concave
// corners are found: a concave edge of U is a lattice edge with three of its four cells in
// U (edge_cells), a three-concave corner a node with seven of its eight (corner_cell).
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "hexdual/refine/plan.hpp"

namespace hexdual::refine::impl {

/// A set of lattice cells inside a window box.
class CellSet {
 public:
  explicit CellSet(const CellBox& w) : w_(w), bits_(static_cast<std::size_t>(w.volume()), 0) {}
  [[nodiscard]] bool has(const Cell& c) const { return w_.contains(c) && bits_[index(c)] != 0; }
  void set(const Cell& c) { bits_[index(c)] = 1; }
  [[nodiscard]] const CellBox& window() const { return w_; }
  template <class F>
  void each(F&& f) const {
    std::size_t i = 0;
    for (int k = w_.lo[2]; k <= w_.hi[2]; ++k)
      for (int j = w_.lo[1]; j <= w_.hi[1]; ++j)
        for (int x = w_.lo[0]; x <= w_.hi[0]; ++x, ++i)
          if (bits_[i]) f(Cell{x, j, k});
  }

 private:
  [[nodiscard]] std::size_t index(const Cell& c) const { return w_.offset(c); }
  CellBox w_;
  std::vector<char> bits_;
};

inline bool in_domain(const Cell& c, const GridDims& D) {
  for (int a = 0; a < 3; ++a)
    if (c[a] < 0 || c[a] >= D[a]) return false;
  return true;
}

/// s grown by one cell layer along axis x (both sides), inside the domain and the window.
inline CellSet grown_along(const CellSet& s, int x, const GridDims& D) {
  CellSet out = s;
  s.each([&](const Cell& c) {
    for (int d = -1; d <= 1; d += 2) {
      Cell n = c;
      n[x] += d;
      if (in_domain(n, D) && out.window().contains(n)) out.set(n);
    }
  });
  return out;
}

/// The URZ of a concave zone as a cell set over its bounding box grown by `margin` (and
/// clipped to the domain), with its bounding box and its number of cells.
struct ZoneCells {
  CellBox bounds;
  CellSet U;
  std::size_t cells = 0;
};
inline ZoneCells zone_cells(const ConcaveRegion& region, const GridDims& D, int margin) {
  CellBox bounds = region.parts.front();
  for (const CellBox& b : region.parts) bounds = bounds.joined(b);
  ZoneCells z{bounds, CellSet(bounds.grown(margin).clipped(D)), 0};
  for (const CellBox& b : region.parts)
    for (int k = b.lo[2]; k <= b.hi[2]; ++k)
      for (int j = b.lo[1]; j <= b.hi[1]; ++j)
        for (int i = b.lo[0]; i <= b.hi[0]; ++i) {
          if (!z.U.has({i, j, k})) ++z.cells;
          z.U.set({i, j, k});
        }
  return z;
}

/// The four cells around the unit lattice edge along axis `a` from node `p` (to p + e_a):
/// the cells p - (0 or 1) along each of the other two axes. `in`: how many U holds; `free`:
/// with exactly three, the fourth (the edge is a concave edge of U there, its free cell
/// outside U); `diagonal`: exactly two, diagonally opposite (the parts touch only along
/// the edge).
struct EdgeCells {
  int in = 0;
  std::optional<Cell> free;
  bool diagonal = false;
};
inline EdgeCells edge_cells(const CellSet& U, const Cell& p, int a) {
  const int b = (a + 1) % 3, c = (a + 2) % 3;
  EdgeCells out;
  bool has[2][2];
  for (int db = 0; db < 2; ++db)
    for (int dc = 0; dc < 2; ++dc) {
      Cell q = p;
      q[b] += db - 1;
      q[c] += dc - 1;
      has[db][dc] = U.has(q);
      if (has[db][dc]) ++out.in;
      else out.free = q;
    }
  if (out.in != 3) out.free.reset();
  out.diagonal = out.in == 2 && has[0][0] == has[1][1];
  return out;
}

/// The cell missing from the eight around node `p` when U holds exactly seven of them
/// (p is a three-concave corner of U; the missing cell is its free octant's), else none.
inline std::optional<Cell> corner_cell(const CellSet& U, const Cell& p) {
  int n = 0;
  Cell missing{};
  for (const auto& k : hex::kCornerCoords) {
    const Cell c{p[0] - 1 + k[0], p[1] - 1 + k[1], p[2] - 1 + k[2]};
    if (U.has(c)) ++n;
    else missing = c;
  }
  if (n != 7) return std::nullopt;
  return missing;
}

}  // namespace hexdual::refine::impl
