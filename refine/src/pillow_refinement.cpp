// The pillowing baseline (thesis Section 2.2 and Appendix E): 2-refinement of the URZ
// boxes by sheet insertion alone. The dual of refining a box 1 to 8 is a new sheet beside
// every sheet through it, whose pieces must be closed outside the box; pillowing a shrink
// set inserts exactly one closed sheet around it. So, axis by axis, for every pair of
// neighbouring cell layers of the box along that axis (a lone layer where the box ends on
// the domain boundary), the set of cells in those layers, grown by `layers` cells beyond
// the box along the other two axes, is pillowed with the copies at the cells' midpoints:
// its sheet runs through the two layers (splitting them along the axis) and turns in the
// transition layers. Three axes give every URZ cell 8 children; the transition is made of
// the pillows' turns, one or two layers thick. Each pillow is a dual/ sheet operation
// (checked and conforming by construction); sets are found by the input cell each hex
// lies in (the "source_cell" attribute, carried by every pillow), so no geometry is used.
#include <algorithm>
#include <cmath>

#include "hexdual/core/error.hpp"
#include "hexdual/dual/sheet_ops.hpp"
#include "hexdual/refine/refine.hpp"

namespace hexdual::refine {

LatticeMesh refine_by_pillowing(const LatticeMesh& lm, std::span<const CellBox> zones, int layers, int level,
                                std::size_t& pillows) {
  if (lm.resolution != 0) throw Error("refine: the pillowing baseline refines an input grid (one level)");
  if (layers < 1 || layers > 2) throw Error("refine: the pillowing baseline has 1 or 2 transition layers");
  const GridDims D = lm.dims();
  HexMesh mesh = lm.mesh;
  DualStructure dual = compute_dual(mesh);
  const auto source = [&](const HexMesh& m) { return m.hex_attributes().get<std::int32_t>("source_cell"); };
  // The input cell of each input hex (source_cell = input hex id) as lattice coordinates.
  const std::vector<Cell> cell_of_input = lm.cell;
  pillows = 0;
  for (const CellBox& B : zones)
    for (int a = 0; a < 3; ++a) {
      const int b1 = (a + 1) % 3, b2 = (a + 2) % 3;
      // Layers of B along a in pairs from the low end; a lone last layer only against the
      // domain boundary (closure has made the count even otherwise), else from the high end.
      std::vector<std::pair<int, int>> pairs;
      const int n = B.hi[a] - B.lo[a] + 1;
      const bool lone_low = n % 2 == 1 && B.hi[a] != D[a] - 1;
      int p = B.lo[a];
      if (lone_low) pairs.emplace_back(p, p), ++p;
      for (; p + 1 <= B.hi[a]; p += 2) pairs.emplace_back(p, p + 1);
      if (p == B.hi[a]) pairs.emplace_back(p, p);
      for (const auto& [p0, p1] : pairs) {
        CellBox S = B;
        S.lo[a] = p0;
        S.hi[a] = p1;
        for (int x : {b1, b2}) {
          S.lo[x] -= layers;
          S.hi[x] += layers;
        }
        S = S.clipped(D);
        const auto src = source(mesh);
        std::vector<HexId> set;
        std::vector<char> in_set(mesh.n_hexes(), 0);
        for (std::uint32_t h = 0; h < mesh.n_hexes(); ++h)
          if (S.contains(cell_of_input[static_cast<std::size_t>(src[h])])) {
            set.push_back(HexId(h));
            in_set[h] = 1;
          }
        // The pillowed faces: the set's faces towards hexes outside it, and of its faces on
        // the domain boundary those normal to `a` (a pair's sheet runs along them, so the
        // layer there is split too; faces along the other axes are not: the sheet leaves
        // the domain there). A boundary face's side is the side of its input cell whose
        // face centre is nearest to the face's centre.
        std::vector<HalfFaceId> faces;
        const bool lone = p0 == p1;
        const bool lone_inside = p0 > 0 || p1 + 1 < D[a];
        for (HexId h : set)
          for (int f = 0; f < hex::kFaces; ++f) {
            const HalfFaceId hf = half_face(h, f);
            const HalfFaceId o = mesh.opposite(hf);
            if (o.is_valid()) {
              if (!in_set[hex_of(o).idx()]) faces.push_back(hf);
              continue;
            }
            const auto fv = mesh.face_vertices(hf);
            Vec3 c{};
            for (VertexId v : fv) c += 0.25 * mesh.point(v);
            const std::uint32_t sc = static_cast<std::uint32_t>(src[h.idx()]);
            const HexPoints cp = lm.mesh.hex_points(HexId(sc));
            int side = 0;
            double best = HUGE_VAL;
            for (int g = 0; g < hex::kFaces; ++g) {
              Vec3 gc{};
              for (int k = 0; k < 4; ++k) gc += 0.25 * cp[static_cast<std::size_t>(hex::kFaceCorners[g][static_cast<std::size_t>(k)])];
              const double d = norm(gc - c);
              if (d < best) best = d, side = g;
            }
            if (hex::face_axis(side) != a) continue;
            // A lone layer needs one sheet through its middle: one of its two faces along a
            // is pillowed (at half its thickness), the one inside the domain if there is one
            // (pillowed above), else the low one.
            if (lone && (lone_inside || hex::face_side(side) != 0)) continue;
            faces.push_back(hf);
          }
        PillowOptions o;
        o.shrink = 0.5;
        SheetOpResult r = pillow_faces(mesh, dual, set, faces, o);
        mesh = std::move(r.mesh);
        dual = std::move(r.dual);
        ++pillows;
      }
    }
  // Every hex in a pillowed input cell is level `level`; there is no template.
  std::vector<char> touched(lm.mesh.n_hexes(), 0);
  for (const CellBox& B : zones) {
    CellBox Z = B.grown(layers).clipped(D);
    for (std::uint32_t h = 0; h < lm.mesh.n_hexes(); ++h)
      if (Z.contains(cell_of_input[h])) touched[h] = 1;
  }
  {
    const auto src = source(mesh);
    auto lv = mesh.hex_attributes().get<std::int32_t>("level");
    for (std::uint32_t h = 0; h < mesh.n_hexes(); ++h)
      if (touched[static_cast<std::size_t>(src[h])]) lv[h] = level;
  }
  if (Attribute* ijk = mesh.hex_attributes().find("ijk")) ijk->name = "source_ijk";
  LatticeMesh out;
  out.base_dims = lm.base_dims;
  out.resolution = lm.resolution;
  out.mesh = std::move(mesh);
  out.cell.assign(out.mesh.n_hexes(), Cell{kNoCell, kNoCell, kNoCell});
  out.index_cells();
  return out;
}

}  // namespace hexdual::refine
