// The sheet rule read on a union of lattice cells: its definition (sheet_rule.hpp).
#include "sheet_rule.hpp"

#include <map>
#include <vector>

namespace hexdual::refine::impl {

namespace {

/// A cell set as the rule's zone (ZoneRegion): every step a pass over its cells or over
/// the kernel's incidences, so that any union of cells is planned.
class SetRegion {
 public:
  SetRegion(const LatticeMesh& lm, const CellSet& U, const CellBox& bounds, std::size_t zone_index, Marker& mk,
            std::array<int, 3>& end_parity)
      : lm_(lm), mesh_(lm.mesh), D_(lm.dims()), U_(U), bounds_(bounds), zone_(zone_index), mk_(mk), end_parity_(end_parity), R_(U) {}

  void mark_surface() {
    // Every face of U with a neighbour outside U in the domain.
    U_.each([&](const Cell& c) {
      for (int a = 0; a < 3; ++a)
        for (int s = 0; s < 2; ++s) {
          Cell n = c;
          n[a] += s == 0 ? -1 : 1;
          if (!in_domain(n, D_) || U_.has(n)) continue;
          const HexId h = lm_.hex_at(c);
          const int f = hex::face_of(a, s);
          for (int q = 0; q < 4; ++q) {
            const int edge = hex::kFaceEdges[f][q];
            mk_.mark(h, edge, Marker::token(zone_, hex::edge_axis(edge)));
          }
        }
    });
  }

  [[nodiscard]] bool face_inside(int, int) const { return true; }

  std::optional<Refusal> family_region(int f, const GrowSides& grow, SheetFamily& fam) {
    R_ = U_;
    for (int x : border_axes(f))
      if (grow[static_cast<std::size_t>(x)][0] || grow[static_cast<std::size_t>(x)][1]) R_ = grown_along(R_, x, D_);
    CellBox rb = bounds_;
    std::optional<Cell> coarse;
    R_.each([&](const Cell& c) {
      rb = rb.joined(CellBox{c, c});
      if (!coarse && !lm_.hex_at(c).is_valid()) coarse = c;
    });
    if (coarse) return Refusal(ConcaveReason::FineCells).with_axis(f).with_cell(*coarse);
    fam.region = rb;
    return std::nullopt;
  }

  void mark_slabs(int f, SheetFamily& fam) {
    const std::uint32_t tok = Marker::token(zone_, f);
    R_.each([&](const Cell& c) {
      if (U_.has(c)) return;
      ++fam.slab_cells;
      const HexId h = lm_.hex_at(c);
      for (int q = 0; q < 4; ++q) mk_.mark(h, 4 * f + q, tok);
    });
  }

  std::optional<Refusal> pair_pieces(int f, SheetFamily& fam) {
    // The ends of U along f inside the domain: all off, so one parity.
    int parity = -1;
    bool clash = false;
    int clash_a = 0, clash_b = 0;
    U_.each([&](const Cell& c) {
      for (int s = 0; s < 2; ++s) {
        Cell n = c;
        n[f] += s == 0 ? -1 : 1;
        if (!in_domain(n, D_) || U_.has(n)) continue;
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
    end_parity_[static_cast<std::size_t>(f)] = parity < 0 ? 0 : parity;
    par_ = end_parity_[static_cast<std::size_t>(f)];
    for (int p = bounds_.lo[f]; p <= bounds_.hi[f]; ++p) fam.pieces.push_back(p);
    for (int r = bounds_.lo[f]; r <= bounds_.hi[f] + 1; ++r) fam.on.push_back(on(r) ? 1 : 0);
    return std::nullopt;
  }

  void mark_rows(int f, SheetFamily& fam) {
    // The nodes of R's boundary on an on plane.
    vs_ = mk_.new_stamp();
    const std::uint32_t seen = mk_.new_stamp();
    auto& vstamp = mk_.vstamp();
    row_nodes_.clear();
    std::map<int, std::size_t> per_plane;
    R_.each([&](const Cell& c) {
      const HexId h = lm_.hex_at(c);
      for (int k = 0; k < 8; ++k) {
        const int plane = c[f] + hex::kCornerCoords[static_cast<std::size_t>(k)][static_cast<std::size_t>(f)];
        if (!on(plane)) continue;
        const std::uint32_t vtx = mesh_.cell(h)[static_cast<std::size_t>(k)];
        if (vstamp[vtx] == vs_ || vstamp[vtx] == seen) continue;
        bool boundary = false;
        for (std::uint32_t hh : mesh_.vertex_hexes(VertexId(vtx)))
          if (!in_region(hh)) boundary = true;
        vstamp[vtx] = boundary ? vs_ : seen;
        if (boundary) {
          row_nodes_.push_back(vtx);
          ++per_plane[plane];
        }
      }
    });
    for (const auto& [plane, nodes] : per_plane) {
      Row row;
      row.plane = plane;
      row.on_domain_boundary = plane == 0 || plane == D_[f];
      row.nodes = nodes;
      fam.rows.push_back(row);
    }
  }

  void mark_uturns(int f, SheetFamily& fam) {
    const std::uint32_t tok = Marker::token(zone_, f);
    const std::uint32_t hs = mk_.new_stamp();
    auto& hstamp = mk_.hstamp();
    const auto& vstamp = mk_.vstamp();
    for (std::uint32_t vtx : row_nodes_)
      for (std::uint32_t hh : mesh_.vertex_hexes(VertexId(vtx))) {
        if (hstamp[hh] == hs) continue;
        hstamp[hh] = hs;
        if (in_region(hh)) continue;
        const HexCell& cell = mesh_.cell(HexId(hh));
        bool row_corner[8];
        for (int c = 0; c < 8; ++c) row_corner[c] = vstamp[cell[static_cast<std::size_t>(c)]] == vs_;
        bool any = false;
        for (int edge = 0; edge < hex::kEdges; ++edge)
          if (row_corner[hex::kEdgeCorners[edge][0]] != row_corner[hex::kEdgeCorners[edge][1]]) {
            mk_.mark(HexId(hh), edge, tok);
            any = true;
          }
        fam.uturn_hexes += any ? 1 : 0;
      }
  }

 private:
  [[nodiscard]] bool on(int plane) const { return ((plane - par_) & 1) != 0; }
  [[nodiscard]] bool in_region(std::uint32_t h) const {
    const Cell& c = lm_.cell[h];
    return c[0] != kNoCell && R_.has(c);
  }

  const LatticeMesh& lm_;
  const HexMesh& mesh_;
  const GridDims D_;
  const CellSet& U_;
  const CellBox bounds_;
  const std::size_t zone_;
  Marker& mk_;
  std::array<int, 3>& end_parity_;
  // The family being marked: its region, the parity of its off planes, its row nodes.
  CellSet R_;
  int par_ = 0;
  std::uint32_t vs_ = 0;
  std::vector<std::uint32_t> row_nodes_;
};
static_assert(ZoneRegion<SetRegion>);

}  // namespace

std::optional<Refusal> mark_set_sheets(const LatticeMesh& lm, const CellSet& U, const CellBox& bounds, std::size_t zone_index,
                                       const std::array<int, 3>& order, Marker& mk, Zone& z, std::array<int, 3>& end_parity) {
  SetRegion region(lm, U, bounds, zone_index, mk, end_parity);
  return mark_sheets(region, order, z.families);
}

}  // namespace hexdual::refine::impl
