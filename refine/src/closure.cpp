// Closure: grows the marked cells into URZ boxes that the planning rule can refine
// (plan.hpp: the rules "box", "merge", "pairing", "fine cells").
#include <algorithm>
#include <deque>
#include <optional>

#include "hexdual/refine/plan.hpp"

namespace hexdual::refine {

namespace {

constexpr const char* kAxisName[3] = {"x", "y", "z"};

std::string cell_str(const Cell& c) {
  return std::to_string(c[0]) + "," + std::to_string(c[1]) + "," + std::to_string(c[2]);
}

// 6-connected components of the marked cells, as bounding boxes with their cell counts.
// (Boxes closer than their transition zones merge afterwards, so diagonal contact needs
// no 26-connectivity here.)
// With `cells`, also each component's hexes.
std::vector<std::pair<CellBox, std::size_t>> components(const LatticeMesh& lm, std::span<const char> marked,
                                                         std::vector<std::vector<std::uint32_t>>* cells = nullptr) {
  std::vector<std::pair<CellBox, std::size_t>> out;
  // Fast path: the marked cells fill their bounding box.
  CellBox all;
  std::size_t count = 0;
  for (std::size_t h = 0; h < marked.size(); ++h)
    if (marked[h]) {
      const Cell& c = lm.cell[h];
      if (count++ == 0) all = CellBox{c, c};
      for (int a = 0; a < 3; ++a) {
        all.lo[a] = std::min(all.lo[a], c[a]);
        all.hi[a] = std::max(all.hi[a], c[a]);
      }
    }
  if (count == 0) return out;
  if (static_cast<std::size_t>(all.volume()) == count && !cells) {
    out.emplace_back(all, count);
    return out;
  }
  std::vector<char> seen(marked.size(), 0);
  std::deque<std::uint32_t> queue;
  for (std::uint32_t h0 = 0; h0 < marked.size(); ++h0) {
    if (!marked[h0] || seen[h0]) continue;
    CellBox box{lm.cell[h0], lm.cell[h0]};
    std::size_t n = 0;
    if (cells) cells->emplace_back();
    seen[h0] = 1;
    queue.push_back(h0);
    while (!queue.empty()) {
      const std::uint32_t h = queue.front();
      queue.pop_front();
      ++n;
      if (cells) cells->back().push_back(h);
      const Cell c = lm.cell[h];
      box = box.joined(CellBox{c, c});
      for (int a = 0; a < 3; ++a)
        for (int d = -1; d <= 1; d += 2) {
          Cell nb = c;
          nb[a] += d;
          const HexId o = lm.hex_at(nb);
          if (o.is_valid() && marked[o.idx()] && !seen[o.idx()]) {
            seen[o.idx()] = 1;
            queue.push_back(o.idx());
          }
        }
    }
    out.emplace_back(box, n);
  }
  return out;
}

// A cell of the box that is not a cell of the finest lattice, if any.
std::optional<Cell> non_finest_cell(const LatticeMesh& lm, const CellBox& b) {
  for (int k = b.lo[2]; k <= b.hi[2]; ++k)
    for (int j = b.lo[1]; j <= b.hi[1]; ++j)
      for (int i = b.lo[0]; i <= b.hi[0]; ++i)
        if (!lm.hex_at({i, j, k}).is_valid()) return Cell{i, j, k};
  return std::nullopt;
}

}  // namespace

std::string_view rule_name(ClosureRule rule) {
  switch (rule) {
    case ClosureRule::Box: return "box";
    case ClosureRule::Merge: return "merge";
    case ClosureRule::Pairing: return "pairing";
    case ClosureRule::FineCells: return "fine cells";
    case ClosureRule::Nesting: return "nesting";
    case ClosureRule::Concave: return "concave";
    case ClosureRule::Valid: return "valid";
    case ClosureRule::Template: return "template";
    case ClosureRule::Nodes: return "nodes";
  }
  return "?";
}

namespace {

/// The rules after "box", to a fixpoint: merge, pairing and (with a mesh at resolution
/// >= 1) fine cells. `lm` may be null: then the boxes are abstract (cells of a lattice of
/// `D` cells that need not exist yet) and the fine-cells rule does not apply.
void close_boxes_impl(const LatticeMesh* lm, const GridDims& D, std::vector<CellBox>& boxes, bool allow_growth,
                      ClosureReport& report, bool pairing = true) {
  auto refuse = [&](ClosureRule rule, const std::string& what) {
    throw RefineError("closure rule '" + std::string(rule_name(rule)) + "': " + what +
                      "; refused (--no-closure: the region must already satisfy it)");
  };
  const int r = lm ? lm->resolution : 0;
  for (int round = 0; round < 100000; ++round) {
    bool changed = false;
    // merge: transition zones (two layers) must not share a cell.
    for (std::size_t i = 0; i < boxes.size() && !changed; ++i)
      for (std::size_t j = i + 1; j < boxes.size() && !changed; ++j) {
        if (!boxes[i].grown(2).intersects(boxes[j].grown(2))) continue;
        const CellBox m = boxes[i].joined(boxes[j]);
        if (!allow_growth)
          refuse(ClosureRule::Merge, "boxes " + boxes[i].str() + " and " + boxes[j].str() +
                              " are closer than their two-layer transition zones allow (they would merge into " + m.str() + ")");
        // Cells the two boxes already share are not added twice.
        CellBox both = boxes[i];
        for (int a = 0; a < 3; ++a) {
          both.lo[a] = std::max(boxes[i].lo[a], boxes[j].lo[a]);
          both.hi[a] = std::min(boxes[i].hi[a], boxes[j].hi[a]);
        }
        report.steps.push_back({ClosureRule::Merge, m.volume() - boxes[i].volume() - boxes[j].volume() + both.volume(),
                                "boxes " + boxes[i].str() + " and " + boxes[j].str() + " merged into " + m.str() +
                                    " (their transition zones overlap)"});
        boxes[i] = m;
        boxes.erase(boxes.begin() + static_cast<std::ptrdiff_t>(j));
        changed = true;
      }
    if (changed) continue;
    // pairing: an odd count only against the domain boundary.
    for (CellBox& b : boxes) {
      if (!pairing) break;
      for (int a = 0; a < 3; ++a) {
        if (b.size(a) % 2 == 0 || b.lo[a] == 0 || b.hi[a] == D[a] - 1) continue;
        CellBox g = b;
        // Grow on the high side unless that layer is not all finest cells (levels >= 2).
        CellBox layer = b;
        layer.lo[a] = layer.hi[a] = b.hi[a] + 1;
        if (lm && r > 0 && non_finest_cell(*lm, layer)) --g.lo[a];
        else ++g.hi[a];
        if (!allow_growth)
          refuse(ClosureRule::Pairing, "box " + b.str() + " has " + std::to_string(b.size(a)) + " cell layers along " + kAxisName[a] +
                                " and neither end on the domain boundary, so one new sheet has no partner (cells " +
                                cell_str(b.lo) + " .. " + cell_str(b.hi) + "; closure would grow it to " + g.str() + ")");
        report.steps.push_back({ClosureRule::Pairing, g.volume() - b.volume(),
                                "box " + b.str() + " grew along " + kAxisName[a] + " to " + g.str() + " (" +
                                    std::to_string(b.size(a)) + " layers, no end on the domain boundary)"});
        b = g;
        changed = true;
      }
    }
    if (changed) continue;
    // fine cells: at resolution >= 1 the transition must lie in cells of the finest lattice.
    if (lm && r > 0) {
      for (std::size_t i = 0; i < boxes.size() && !changed; ++i) {
        CellBox& b = boxes[i];
        if (const auto bad = non_finest_cell(*lm, b))
          throw RefineError("level " + std::to_string(r + 1) + ": the region's box " + b.str() + " holds cell " +
                            cell_str(*bad) + ", which is not a cell of the finest lattice (refine it at an earlier level)");
        // The families' regions are the box grown by one layer along some axes: first every
        // face-adjacent layer must be finest cells, then (for the regions grown along two
        // axes) the cells along the box's edges. A failing cell is charged to a side it
        // lies beyond, and that side loses a layer.
        const CellBox near = b.grown(1).clipped(D);
        std::optional<Cell> bad;
        int side_axis = -1, side = 0;
        for (int a = 0; a < 3 && !bad; ++a)
          for (int sd = 0; sd < 2 && !bad; ++sd) {
            if (sd == 0 ? b.lo[a] == 0 : b.hi[a] == D[a] - 1) continue;
            CellBox layer = b;
            layer.lo[a] = layer.hi[a] = sd == 0 ? b.lo[a] - 1 : b.hi[a] + 1;
            if ((bad = non_finest_cell(*lm, layer))) side_axis = a, side = sd;
          }
        if (!bad && (bad = non_finest_cell(*lm, near))) {
          for (int a = 0; a < 3 && side_axis < 0; ++a) {
            if ((*bad)[a] < b.lo[a]) side_axis = a, side = 0;
            else if ((*bad)[a] > b.hi[a]) side_axis = a, side = 1;
          }
        }
        if (!bad) continue;
        {
          const int a = side_axis, sd = side;
          // Shrink that side; keep an even count when the box stays inside the domain
          // along this axis (the pairing rule would grow it back otherwise).
          CellBox g = b;
          if (sd == 0) ++g.lo[a];
          else --g.hi[a];
          if (!g.empty() && g.size(a) % 2 == 1 && g.lo[a] > 0 && g.hi[a] < D[a] - 1) {
            if (sd == 0) ++g.lo[a];
            else --g.hi[a];
          }
          if (!allow_growth)
            refuse(ClosureRule::FineCells, "box " + b.str() + ": its transition would reach cell " + cell_str(*bad) +
                                     ", which is not a cell of the finest lattice (closure would shrink it to " +
                                     (g.empty() ? std::string("nothing") : g.str()) + ")");
          report.steps.push_back({ClosureRule::FineCells, g.volume() - b.volume(),
                                  "box " + b.str() + " shrank to " + (g.empty() ? std::string("nothing") : g.str()) +
                                      ": its transition on the " + (sd ? "+" : "-") + kAxisName[a] +
                                      " side would reach cell " + cell_str(*bad) + ", not a cell of the finest lattice"});
          b = g;
          changed = true;
        }
      }
      std::erase_if(boxes, [](const CellBox& b) { return b.empty(); });
      if (changed) continue;
    }
    break;
  }
}

}  // namespace

std::vector<char> close_for_pillowing(const LatticeMesh& lm, std::span<const char> marked, bool allow_growth,
                                      ClosureReport& report) {
  if (marked.size() != lm.mesh.n_hexes()) throw Error("closure: one flag per hex expected");
  if (lm.resolution != 0) throw RefineError("closure for pillowing: the pillowing baseline refines an input grid");
  report = ClosureReport{};
  std::vector<char> set(marked.begin(), marked.end());
  for (char m : set) report.marked += m != 0;
  if (report.marked == 0) throw RefineError("nothing to refine: the region marks no cell");
  const GridDims D = lm.dims();
  for (int a = 0; a < 3; ++a) {
    const auto A = static_cast<std::size_t>(a);
    // The cells each parity would add (partners inside the domain that are not in the set).
    std::vector<std::uint32_t> add[2];
    for (int o = 0; o < 2; ++o) {
      std::vector<char> queued(set.size(), 0);
      for (std::uint32_t h = 0; h < set.size(); ++h) {
        if (!set[h]) continue;
        Cell c = lm.cell[h];
        c[A] += ((c[A] - o) & 1) == 0 ? 1 : -1;
        if (c[A] < 0 || c[A] >= D[A]) continue;
        const std::uint32_t p = lm.hex_at(c).idx();
        if (!set[p] && !queued[p]) queued[p] = 1, add[o].push_back(p);
      }
    }
    const int o = add[1].size() < add[0].size() ? 1 : 0;
    if (add[o].empty()) continue;
    if (!allow_growth) {
      // Name a marked cell whose partner is missing (the partner of the first added cell).
      Cell c = lm.cell[add[o].front()];
      const Cell missing = c;
      c[A] += ((c[A] - o) & 1) == 0 ? 1 : -1;
      throw RefineError("closure rule 'pairing': cell " + cell_str(c) + " has no partner layer along " + kAxisName[a] +
                        " (cell " + cell_str(missing) + " is not in the region, for either pairing of the layers: " +
                        std::to_string(add[0].size()) + " or " + std::to_string(add[1].size()) +
                        " cells missing); refused (--no-closure: the region must already satisfy it)");
    }
    for (std::uint32_t p : add[o]) set[p] = 1;
    report.steps.push_back({ClosureRule::Pairing, static_cast<std::int64_t>(add[o].size()),
                            std::to_string(add[o].size()) + " cells added along " + kAxisName[a] + " (layers paired from " +
                                std::to_string(o) + "): each marked cell's partner layer"});
  }
  for (char m : set) report.refined += m != 0;
  report.added = static_cast<std::int64_t>(report.refined) - static_cast<std::int64_t>(report.marked);
  return set;
}

std::vector<CellBox> component_boxes(const LatticeMesh& lm, std::span<const char> marked) {
  std::vector<CellBox> out;
  for (const auto& [box, n] : components(lm, marked)) out.push_back(box);
  return out;
}

std::vector<CellBox> close_boxes(const GridDims& dims, std::vector<CellBox> boxes, ClosureReport& report) {
  close_boxes_impl(nullptr, dims, boxes, true, report);
  std::sort(boxes.begin(), boxes.end(), [](const CellBox& x, const CellBox& y) { return x.lo < y.lo; });
  return boxes;
}

std::vector<CellBox> close_region(const LatticeMesh& lm, std::span<const char> marked, bool allow_growth,
                                  ClosureReport& report, bool pairing) {
  const GridDims D = lm.dims();
  report = ClosureReport{};
  for (char m : marked) report.marked += m != 0;
  std::vector<CellBox> boxes;
  for (const auto& [box, n] : components(lm, marked)) {
    const std::int64_t extra = box.volume() - static_cast<std::int64_t>(n);
    if (extra > 0) {
      if (!allow_growth) {
        // Name a cell of the bounding box that is not marked.
        std::optional<Cell> hole;
        for (int k = box.lo[2]; k <= box.hi[2] && !hole; ++k)
          for (int j = box.lo[1]; j <= box.hi[1] && !hole; ++j)
            for (int i = box.lo[0]; i <= box.hi[0] && !hole; ++i) {
              const HexId h = lm.hex_at({i, j, k});
              if (!h.is_valid() || !marked[h.idx()]) hole = Cell{i, j, k};
            }
        throw RefineError("closure rule 'box': the marked cells around cell " + cell_str(box.lo) +
                          " are not a box: their bounding box " + box.str() + " has " + std::to_string(extra) +
                          " unmarked cells (e.g. cell " + cell_str(hole.value_or(box.lo)) +
                          "); refused (--no-closure: the region must already satisfy it)");
      }
      report.steps.push_back({ClosureRule::Box, extra, "cells " + box.str() + ": a component of " + std::to_string(n) +
                                                " marked cells grew to its bounding box"});
    }
    boxes.push_back(box);
  }
  close_boxes_impl(&lm, D, boxes, allow_growth, report, pairing);
  if (boxes.empty()) throw RefineError("nothing left to refine after closure (every box shrank away)");
  std::sort(boxes.begin(), boxes.end(), [](const CellBox& x, const CellBox& y) { return x.lo < y.lo; });
  for (const CellBox& b : boxes) report.refined += static_cast<std::size_t>(b.volume());
  report.added = static_cast<std::int64_t>(report.refined) - static_cast<std::int64_t>(report.marked);
  return boxes;
}

namespace {

/// The axis e along which a component (its bounding box, its cells) is a prism through
/// the whole domain: every column of its cells along e is full or empty. -1: none.
int prism_axis(const LatticeMesh& lm, const CellBox& box, const std::vector<std::uint32_t>& cells) {
  const GridDims D = lm.dims();
  for (int e = 0; e < 3; ++e) {
    if (box.lo[e] != 0 || box.hi[e] != D[e] - 1) continue;
    const int u = (e + 1) % 3, v = (e + 2) % 3;
    std::vector<std::int32_t> column(static_cast<std::size_t>(box.size(u) * box.size(v)), 0);
    for (std::uint32_t h : cells) {
      const Cell& c = lm.cell[h];
      ++column[static_cast<std::size_t>((c[u] - box.lo[u]) * box.size(v) + (c[v] - box.lo[v]))];
    }
    if (std::all_of(column.begin(), column.end(), [&](std::int32_t k) { return k == 0 || k == D[e]; })) return e;
  }
  return -1;
}

/// A component that is no prism as a concave region to plan as a notch (axis -1; its plan
/// decides whether it has three-concave corners): its cells cut into boxes, greedily (runs
/// along x, grown along y, then z).
ConcaveRegion notch_region(const LatticeMesh& lm, const CellBox& box, const std::vector<std::uint32_t>& cells) {
  const auto nx = static_cast<std::size_t>(box.size(0)), ny = static_cast<std::size_t>(box.size(1)),
             nz = static_cast<std::size_t>(box.size(2));
  std::vector<char> in(nx * ny * nz, 0), used(nx * ny * nz, 0);
  auto idx = [&](std::size_t i, std::size_t j, std::size_t k) { return (k * ny + j) * nx + i; };
  for (std::uint32_t h : cells) {
    const Cell& c = lm.cell[h];
    in[idx(static_cast<std::size_t>(c[0] - box.lo[0]), static_cast<std::size_t>(c[1] - box.lo[1]),
           static_cast<std::size_t>(c[2] - box.lo[2]))] = 1;
  }
  auto free_cell = [&](std::size_t i, std::size_t j, std::size_t k) { return in[idx(i, j, k)] && !used[idx(i, j, k)]; };
  ConcaveRegion reg;
  reg.axis = -1;
  reg.component = box;
  for (std::size_t k = 0; k < nz; ++k)
    for (std::size_t j = 0; j < ny; ++j)
      for (std::size_t i = 0; i < nx; ++i) {
        if (!free_cell(i, j, k)) continue;
        std::size_t i1 = i, j1 = j, k1 = k;
        while (i1 + 1 < nx && free_cell(i1 + 1, j, k)) ++i1;
        auto row = [&](std::size_t jj, std::size_t kk) {
          for (std::size_t ii = i; ii <= i1; ++ii)
            if (!free_cell(ii, jj, kk)) return false;
          return true;
        };
        while (j1 + 1 < ny && row(j1 + 1, k)) ++j1;
        auto slab = [&](std::size_t kk) {
          for (std::size_t jj = j; jj <= j1; ++jj)
            if (!row(jj, kk)) return false;
          return true;
        };
        while (k1 + 1 < nz && slab(k1 + 1)) ++k1;
        for (std::size_t kk = k; kk <= k1; ++kk)
          for (std::size_t jj = j; jj <= j1; ++jj)
            for (std::size_t ii = i; ii <= i1; ++ii) used[idx(ii, jj, kk)] = 1;
        CellBox part;
        part.lo = {box.lo[0] + static_cast<int>(i), box.lo[1] + static_cast<int>(j), box.lo[2] + static_cast<int>(k)};
        part.hi = {box.lo[0] + static_cast<int>(i1), box.lo[1] + static_cast<int>(j1), box.lo[2] + static_cast<int>(k1)};
        reg.parts.push_back(part);
      }
  return reg;
}

/// A prism along e closed by the pairing rule in its cross-section, and its parts.
struct PairedPrism {
  ConcaveRegion region;
  std::size_t added_columns = 0;  ///< columns (of D[e] cells) the pairing added
  std::string pairing;            ///< "N along x, M along y", what it added
};

/// The pairing rule in a prism's cross-section: along u and along v the columns pair up
/// ({o + 2q, o + 2q + 1}, the parity o adding fewer columns), a partner beyond the domain
/// boundary not needed; then every end of the region inside the domain is at a plane of
/// parity o, and every concave corner has whole pairs around it. Closing v keeps u closed
/// (an added column's u partner is added with it). The closed cross-section is cut into
/// rectangles (runs along u, grown along v), each a part through the domain along e.
PairedPrism paired_prism(const LatticeMesh& lm, const CellBox& box, const std::vector<std::uint32_t>& cells, int e) {
  const GridDims D = lm.dims();
  const int u = (e + 1) % 3, v = (e + 2) % 3;
  CellBox grown = box;
  for (int a : {u, v}) {
    if (grown.lo[a] > 0) --grown.lo[a];
    if (grown.hi[a] < D[a] - 1) ++grown.hi[a];
  }
  const auto nu = static_cast<std::size_t>(grown.size(u)), nv = static_cast<std::size_t>(grown.size(v));
  std::vector<char> in(nu * nv, 0), used(nu * nv, 0);
  for (std::uint32_t h : cells) {
    const Cell& c = lm.cell[h];
    in[static_cast<std::size_t>(c[u] - grown.lo[u]) * nv + static_cast<std::size_t>(c[v] - grown.lo[v])] = 1;
  }
  PairedPrism out;
  for (int a : {u, v}) {
    std::vector<std::size_t> add[2];
    for (int o = 0; o < 2; ++o) {
      std::vector<char> queued(in.size(), 0);
      for (std::size_t i = 0; i < nu; ++i)
        for (std::size_t j = 0; j < nv; ++j) {
          if (!in[i * nv + j]) continue;
          std::array<int, 2> q{grown.lo[u] + static_cast<int>(i), grown.lo[v] + static_cast<int>(j)};
          int& x = q[a == u ? 0 : 1];
          x += ((x - o) & 1) == 0 ? 1 : -1;
          if (x < 0 || x >= D[a]) continue;
          const std::size_t k = static_cast<std::size_t>(q[0] - grown.lo[u]) * nv + static_cast<std::size_t>(q[1] - grown.lo[v]);
          if (!in[k] && !queued[k]) queued[k] = 1, add[o].push_back(k);
        }
    }
    const int o = add[1].size() < add[0].size() ? 1 : 0;
    for (std::size_t k : add[o]) in[k] = 1;
    out.added_columns += add[o].size();
    if (!add[o].empty())
      out.pairing += std::string(out.pairing.empty() ? "" : ", ") + std::to_string(add[o].size()) + " along " + kAxisName[a];
  }
  ConcaveRegion& reg = out.region;
  reg.axis = e;
  reg.component = box;
  for (std::size_t i = 0; i < nu; ++i)
    for (std::size_t j = 0; j < nv; ++j) {
      if (!in[i * nv + j] || used[i * nv + j]) continue;
      std::size_t i1 = i;
      while (i1 + 1 < nu && in[(i1 + 1) * nv + j] && !used[(i1 + 1) * nv + j]) ++i1;
      std::size_t j1 = j;
      auto row_ok = [&](std::size_t jj) {
        for (std::size_t ii = i; ii <= i1; ++ii)
          if (!in[ii * nv + jj] || used[ii * nv + jj]) return false;
        return true;
      };
      while (j1 + 1 < nv && row_ok(j1 + 1)) ++j1;
      for (std::size_t ii = i; ii <= i1; ++ii)
        for (std::size_t jj = j; jj <= j1; ++jj) used[ii * nv + jj] = 1;
      CellBox part;
      part.lo[e] = 0;
      part.hi[e] = D[e] - 1;
      part.lo[u] = grown.lo[u] + static_cast<int>(i);
      part.hi[u] = grown.lo[u] + static_cast<int>(i1);
      part.lo[v] = grown.lo[v] + static_cast<int>(j);
      part.hi[v] = grown.lo[v] + static_cast<int>(j1);
      reg.parts.push_back(part);
    }
  return out;
}

/// The first concave region whose transition zone (its parts grown by two) meets another
/// zone's (a box's, or an earlier concave region's), if any.
std::optional<std::size_t> clashing_region(const ConcaveClosure& out) {
  for (std::size_t k = 0; k < out.concave.size(); ++k) {
    auto near = [&](const CellBox& b) {
      for (const CellBox& p : out.concave[k].parts)
        if (p.grown(2).intersects(b.grown(2))) return true;
      return false;
    };
    for (const CellBox& b : out.boxes)
      if (near(b)) return k;
    for (std::size_t j = 0; j < k; ++j)
      for (const CellBox& p : out.concave[j].parts)
        if (near(p)) return k;
  }
  return std::nullopt;
}

/// The concave regions kept, each with its component, the cells its pairing added and
/// what it added (for the report).
struct KeptRegions {
  std::vector<std::size_t> component;
  std::vector<std::int64_t> added;
  std::vector<std::string> pairing;
};

/// close_region_concave's report: close_region's for the boxes (`boxes_report`), then per
/// kept region its pairing step and its "concave" step, per excluded component why.
ClosureReport concave_report(ClosureReport boxes_report, std::span<const char> marked,
                             const std::vector<std::pair<CellBox, std::size_t>>& comps, const std::vector<char>& excluded,
                             const ConcaveClosure& out, const KeptRegions& kept, const GridDims& D) {
  ClosureReport report = std::move(boxes_report);
  report.marked = 0;
  for (char m : marked) report.marked += m != 0;
  for (std::size_t k = 0; k < out.concave.size(); ++k) {
    const std::size_t n = comps[kept.component[k]].second;
    const CellBox& box = comps[kept.component[k]].first;
    report.refined += n + static_cast<std::size_t>(kept.added[k]);
    if (kept.added[k] > 0)
      report.steps.push_back({ClosureRule::Pairing, kept.added[k],
                              "cells " + box.str() + ": the concave region's columns paired (" + kept.pairing[k] +
                                  " columns of " + std::to_string(D[out.concave[k].axis]) + " cells)"});
    std::string parts;
    for (const CellBox& p : out.concave[k].parts) {
      if (!parts.empty()) parts += ' ';
      parts += p.str();
    }
    const int ax = out.concave[k].axis;
    report.steps.push_back({ClosureRule::Concave, 0,
                            "cells " + box.str() + ": a component of " + std::to_string(n) + " marked cells, " +
                                (ax >= 0 ? std::string("a prism along ") + kAxisName[ax] + " through the domain"
                                         : std::string("a union with concave corners")) +
                                ", kept as it is (parts " + parts + ")"});
  }
  for (std::size_t ci = 0; ci < comps.size(); ++ci)
    if (excluded[ci])
      report.steps.push_back({ClosureRule::Concave, 0,
                              "cells " + comps[ci].first.str() + ": not kept concave, its transition zone would meet another zone's"});
  report.added = static_cast<std::int64_t>(report.refined) - static_cast<std::int64_t>(report.marked);
  return report;
}

}  // namespace

ConcaveClosure close_region_concave(const LatticeMesh& lm, std::span<const char> marked, bool allow_growth,
                                    ClosureReport& report, std::span<const CellBox> not_concave) {
  std::vector<std::vector<std::uint32_t>> comp_cells;
  const auto comps = components(lm, marked, &comp_cells);
  std::vector<char> excluded(comps.size(), 0);  // components whose transition met another zone's
  for (;;) {
    ConcaveClosure out;
    KeptRegions kept;
    std::vector<char> rest(marked.size(), 0);  // the cells closed as boxes
    for (std::size_t ci = 0; ci < comps.size(); ++ci) {
      const auto& [box, n] = comps[ci];
      const bool refused = excluded[ci] || std::find(not_concave.begin(), not_concave.end(), box) != not_concave.end();
      const bool is_box = static_cast<std::size_t>(box.volume()) == n;
      const int axis = is_box || refused ? -1 : prism_axis(lm, box, comp_cells[ci]);
      if (axis < 0 && !is_box && !refused) {
        // Not a prism: a concave zone with three-concave corners (a notch) if its plan
        // finds one.
        out.concave.push_back(notch_region(lm, box, comp_cells[ci]));
        kept.component.push_back(ci);
        kept.added.push_back(0);
        kept.pairing.emplace_back();
        continue;
      }
      if (axis < 0) {
        for (std::uint32_t h : comp_cells[ci]) rest[h] = 1;
        continue;
      }
      PairedPrism prism = paired_prism(lm, box, comp_cells[ci], axis);
      if (prism.added_columns > 0 && !allow_growth) {
        for (std::uint32_t h : comp_cells[ci]) rest[h] = 1;  // close_region names what it refuses
        continue;
      }
      out.concave.push_back(std::move(prism.region));
      kept.component.push_back(ci);
      kept.added.push_back(static_cast<std::int64_t>(prism.added_columns) * lm.dims()[axis]);
      kept.pairing.push_back(prism.pairing);
    }
    ClosureReport rep;
    if (std::any_of(rest.begin(), rest.end(), [](char c) { return c != 0; })) out.boxes = close_region(lm, rest, allow_growth, rep);
    // A concave zone's transition must stay clear of every other zone's.
    if (const std::optional<std::size_t> clash = clashing_region(out)) {
      excluded[kept.component[*clash]] = 1;
      continue;
    }
    report = concave_report(std::move(rep), marked, comps, excluded, out, kept, lm.dims());
    if (out.boxes.empty() && out.concave.empty()) throw RefineError("nothing to refine: the region marks no cell");
    return out;
  }
}

}  // namespace hexdual::refine
