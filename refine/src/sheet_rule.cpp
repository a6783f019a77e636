// The sheet rule read on a union of lattice cells (sheet_rule.hpp).
#include "sheet_rule.hpp"

#include <map>
#include <vector>

namespace hexdual::refine::impl {

std::optional<Refusal> mark_set_sheets(const LatticeMesh& lm, const CellSet& U, const CellBox& bounds, std::size_t zone_index,
                        const std::array<int, 3>& order, Marker& mk, Zone& z, std::array<int, 3>& end_parity) {
  const HexMesh& mesh = lm.mesh;
  const GridDims D = lm.dims();
  auto in_set = [&](const CellSet& s, std::uint32_t h) {
    const Cell& c = lm.cell[h];
    return c[0] != kNoCell && s.has(c);
  };
  // The URZ's surface edges: every face of U with a neighbour outside U in the domain.
  U.each([&](const Cell& c) {
    for (int a = 0; a < 3; ++a)
      for (int s = 0; s < 2; ++s) {
        Cell n = c;
        n[a] += s == 0 ? -1 : 1;
        if (!in_domain(n, D) || U.has(n)) continue;
        const HexId h = lm.hex_at(c);
        const int f = hex::face_of(a, s);
        for (int q = 0; q < 4; ++q) {
          const int edge = hex::kFaceEdges[f][q];
          mk.mark(h, edge, Marker::token(zone_index, hex::edge_axis(edge)));
        }
      }
  });

  // The families.
  bool used[3] = {false, false, false};
  for (int rank = 0; rank < 3; ++rank) {
    const int f = order[static_cast<std::size_t>(rank)];
    SheetFamily& fam = z.families[static_cast<std::size_t>(rank)];
    fam.axis = f;
    fam.rank = rank + 1;
    const std::uint32_t tok = Marker::token(zone_index, f);
    const std::array<int, 2> border = border_axes(f);
    CellSet R = U;
    for (int x : border)
      if (used[x]) {
        R = grown_along(R, x, D);
        fam.grown[static_cast<std::size_t>(x)] = true;
      }
    CellBox rb = bounds;
    std::optional<Cell> coarse;
    R.each([&](const Cell& c) {
      rb = rb.joined(CellBox{c, c});
      if (!coarse && !lm.hex_at(c).is_valid()) coarse = c;
    });
    if (coarse) return Refusal(ConcaveReason::FineCells).with_axis(f).with_cell(*coarse);
    fam.region = rb;
    R.each([&](const Cell& c) {
      if (U.has(c)) return;
      ++fam.slab_cells;
      const HexId h = lm.hex_at(c);
      for (int q = 0; q < 4; ++q) mk.mark(h, 4 * f + q, tok);
    });
    // The ends of U along f inside the domain: all off, so one parity.
    int parity = -1;
    bool clash = false;
    int clash_a = 0, clash_b = 0;
    U.each([&](const Cell& c) {
      for (int s = 0; s < 2; ++s) {
        Cell n = c;
        n[f] += s == 0 ? -1 : 1;
        if (!in_domain(n, D) || U.has(n)) continue;
        const int plane = s == 0 ? c[f] : c[f] + 1;
        if (parity < 0) {
          parity = plane & 1;
          clash_a = plane;
        } else if ((plane & 1) != parity && !clash) {
          clash = true;
          clash_b = plane;
        }
      }
    });
    if (clash) return Refusal(ConcaveReason::TwoParities).with_axis(f).with_planes(clash_a, clash_b);
    end_parity[static_cast<std::size_t>(f)] = parity < 0 ? 0 : parity;
    const int par = end_parity[static_cast<std::size_t>(f)];
    auto on = [&](int r) { return ((r - par) & 1) != 0; };
    for (int p = bounds.lo[f]; p <= bounds.hi[f]; ++p) fam.pieces.push_back(p);
    for (int r = bounds.lo[f]; r <= bounds.hi[f] + 1; ++r) fam.on.push_back(on(r) ? 1 : 0);
    // Rows: the nodes of R's boundary on an on plane.
    const std::uint32_t vs = mk.new_stamp();
    const std::uint32_t seen = mk.new_stamp();
    auto& vstamp = mk.vstamp();
    std::vector<std::uint32_t> row_nodes;
    std::map<int, std::size_t> per_plane;
    std::vector<std::uint32_t> visited;
    R.each([&](const Cell& c) {
      const HexId h = lm.hex_at(c);
      for (int k = 0; k < 8; ++k) {
        const int plane = c[f] + hex::kCornerCoords[static_cast<std::size_t>(k)][static_cast<std::size_t>(f)];
        if (!on(plane)) continue;
        const std::uint32_t vtx = mesh.cell(h)[static_cast<std::size_t>(k)];
        if (vstamp[vtx] == vs || vstamp[vtx] == seen) continue;
        bool boundary = false;
        for (std::uint32_t hh : mesh.vertex_hexes(VertexId(vtx)))
          if (!in_set(R, hh)) boundary = true;
        vstamp[vtx] = boundary ? vs : seen;
        if (boundary) {
          row_nodes.push_back(vtx);
          ++per_plane[plane];
        }
      }
    });
    for (const auto& [plane, nodes] : per_plane) {
      Row row;
      row.plane = plane;
      row.on_domain_boundary = plane == 0 || plane == D[f];
      row.nodes = nodes;
      fam.rows.push_back(row);
    }
    const std::uint32_t hs = mk.new_stamp();
    auto& hstamp = mk.hstamp();
    for (std::uint32_t vtx : row_nodes)
      for (std::uint32_t hh : mesh.vertex_hexes(VertexId(vtx))) {
        if (hstamp[hh] == hs) continue;
        hstamp[hh] = hs;
        if (in_set(R, hh)) continue;
        const HexCell& cell = mesh.cell(HexId(hh));
        bool row_corner[8];
        for (int c = 0; c < 8; ++c) row_corner[c] = vstamp[cell[static_cast<std::size_t>(c)]] == vs;
        bool any = false;
        for (int edge = 0; edge < hex::kEdges; ++edge)
          if (row_corner[hex::kEdgeCorners[edge][0]] != row_corner[hex::kEdgeCorners[edge][1]]) {
            mk.mark(HexId(hh), edge, tok);
            any = true;
          }
        fam.uturn_hexes += any ? 1 : 0;
      }
    for (int x : border)
      if (!fam.grown[static_cast<std::size_t>(x)]) used[x] = true;
  }

  return std::nullopt;
}

}  // namespace hexdual::refine::impl
