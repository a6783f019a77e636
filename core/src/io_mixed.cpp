// Mixed files: quads to side sets, other cells skipped, refused or dropped (io_mixed.hpp).
#include "io_mixed.hpp"

#include <algorithm>
#include <unordered_map>

#include "hexdual/core/hex_tables.hpp"

namespace hexdual::io {

namespace {
thread_local bool t_hexes_only = false;

/// "a, b and c".
std::string join_and(const std::vector<std::string>& parts) {
  std::string s;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) s += i + 1 == parts.size() ? " and " : ", ";
    s += parts[i];
  }
  return s;
}

using QuadKey = std::array<std::uint32_t, 4>;
struct QuadKeyHash {
  std::size_t operator()(const QuadKey& k) const noexcept {
    std::uint64_t h = 0x9E3779B97F4A7C15ull;
    for (auto v : k) h = (h ^ v) * 0x100000001B3ull;
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};
QuadKey sorted(QuadKey k) {
  std::sort(k.begin(), k.end());
  return k;
}
/// True if `face` (a half-face's corners) runs through the quad's points in the quad's order.
bool same_cycle(const QuadKey& face, const QuadKey& quad) {
  for (int s = 0; s < 4; ++s) {
    if (face[static_cast<std::size_t>(s)] != quad[0]) continue;
    for (int i = 1; i < 4; ++i)
      if (face[static_cast<std::size_t>((s + i) % 4)] != quad[static_cast<std::size_t>(i)]) return false;
    return true;
  }
  return false;
}
}  // namespace

std::string count_phrase(std::uint64_t n, CellKind kind) {
  const bool one = n == 1;
  const char* noun = "cells";
  switch (kind) {
    case CellKind::Point: noun = one ? "point" : "points"; break;
    case CellKind::Line: noun = one ? "line" : "lines"; break;
    case CellKind::Triangle: noun = one ? "triangle" : "triangles"; break;
    case CellKind::Other2D: noun = one ? "other 2-D cell" : "other 2-D cells"; break;
    case CellKind::Tetrahedron: noun = one ? "tetrahedron" : "tetrahedra"; break;
    case CellKind::Prism: noun = one ? "prism" : "prisms"; break;
    case CellKind::Pyramid: noun = one ? "pyramid" : "pyramids"; break;
    case CellKind::Other3D: noun = one ? "other 3-D cell" : "other 3-D cells"; break;
    case CellKind::kCount: break;
  }
  return std::to_string(n) + " " + noun;
}

bool reading_hexes_only() { return t_hexes_only; }
HexesOnlyScope::HexesOnlyScope(bool on) : previous(t_hexes_only) { t_hexes_only = on; }
HexesOnlyScope::~HexesOnlyScope() { t_hexes_only = previous; }

bool MixedCells::empty() const {
  if (!quads_.empty()) return false;
  for (auto c : counts_)
    if (c) return false;
  return true;
}

void MixedCells::finish(const std::string& file, RawMesh& raw) {
  const bool hexes_only = reading_hexes_only();
  std::vector<std::string> volumes, skipped;
  for (int k = 0; k < static_cast<int>(CellKind::kCount); ++k) {
    if (!counts_[k]) continue;
    const auto kind = static_cast<CellKind>(k);
    (is_volume(kind) ? volumes : skipped).push_back(count_phrase(counts_[k], kind));
  }
  if (!volumes.empty() && !hexes_only)
    throw ParseError(file, volume_line_, join_and(volumes) + " beside " + std::to_string(raw.cells.size()) +
                                  (raw.cells.size() == 1 ? " hexahedron" : " hexahedra") + ": hexdual reads all-hex meshes (--hexes-only keeps the hexes)");
  if (!volumes.empty()) raw.notes.push_back("dropped " + join_and(volumes) + " (--hexes-only)");
  if (!skipped.empty()) raw.notes.push_back("skipped " + join_and(skipped) + " (not hexahedra or boundary quads)");
  if (quads_.empty()) return;

  // Quads by their sorted points (a face may be listed more than once, in several sets):
  // first[key] -> quad, next[quad] -> the next quad with the same points.
  std::unordered_map<QuadKey, std::uint32_t, QuadKeyHash> first;
  first.reserve(quads_.size());
  std::vector<std::uint32_t> next(quads_.size(), kInvalidIndex);
  for (std::size_t q = quads_.size(); q-- > 0;) {
    auto [it, fresh] = first.try_emplace(sorted(quads_[q]), static_cast<std::uint32_t>(q));
    if (!fresh) {
      next[q] = it->second;
      it->second = static_cast<std::uint32_t>(q);
    }
  }
  // Each quad's half-face: the first matching one whose cycle is the quad's, else the lowest.
  std::vector<std::uint32_t> chosen(quads_.size(), kInvalidIndex);
  std::vector<bool> cycle_ok(quads_.size(), false);
  for (std::size_t h = 0; h < raw.cells.size(); ++h) {
    const HexCell& c = raw.cells[h];
    for (int f = 0; f < 6; ++f) {
      QuadKey face;
      for (int i = 0; i < 4; ++i) face[static_cast<std::size_t>(i)] = c[hex::kFaceCorners[f][i]];
      const auto it = first.find(sorted(face));
      if (it == first.end()) continue;
      const auto hf = static_cast<std::uint32_t>(6 * h + static_cast<std::size_t>(f));
      for (std::uint32_t q = it->second; q != kInvalidIndex; q = next[q]) {
        if (cycle_ok[q]) continue;
        const bool same = same_cycle(face, quads_[q]);
        if (chosen[q] == kInvalidIndex || same) chosen[q] = hf;
        cycle_ok[q] = same;
      }
    }
  }
  std::map<std::int32_t, std::size_t> set_of;  // id -> index in raw.side_sets
  std::uint64_t unmatched = 0;
  for (std::size_t q = 0; q < quads_.size(); ++q) {
    if (chosen[q] == kInvalidIndex) {
      if (hexes_only) {
        ++unmatched;
        continue;
      }
      const auto& v = quads_[q];
      throw ParseError(file, 0, label_ + " " + std::to_string(where_[q]) + ", a quad on points " + std::to_string(v[0]) +
                                    " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + " " + std::to_string(v[3]) +
                                    " (0-based), matches no face of the hexahedra");
    }
    auto [it, fresh] = set_of.try_emplace(ids_[q], 0);
    if (fresh) {
      it->second = raw.side_sets.size();
      SideSet s;
      s.id = ids_[q];
      if (const auto n = names_.find(ids_[q]); n != names_.end()) s.name = n->second;
      raw.side_sets.push_back(std::move(s));
    }
    raw.side_sets[it->second].faces.push_back(HalfFaceId(chosen[q]));
  }
  std::sort(raw.side_sets.begin(), raw.side_sets.end(), [](const SideSet& a, const SideSet& b) { return a.id < b.id; });
  normalise(raw.side_sets);
  const std::size_t n_sets = set_of.size();
  raw.notes.push_back(std::to_string(quads_.size() - unmatched) + " quads became faces of " + std::to_string(n_sets) +
                      " side set" + (n_sets == 1 ? "" : "s"));
  if (unmatched)
    raw.notes.push_back("dropped " + std::to_string(unmatched) + " quads that match no face of the hexahedra kept (--hexes-only)");
}

VtkCellClass classify_vtk_cell(std::int64_t type, std::uint64_t n) {
  const auto fixed = [n](std::uint64_t want, CellKind k, decltype(VtkCellClass::what) w = VtkCellClass::Other) {
    return n == want ? VtkCellClass{w, k} : VtkCellClass{VtkCellClass::Bad, k};
  };
  switch (type) {
    case 12: return fixed(8, CellKind::Other3D, VtkCellClass::Hex);
    case 11: return fixed(8, CellKind::Other3D, VtkCellClass::Voxel);
    case 9: return fixed(4, CellKind::Other2D, VtkCellClass::Quad);
    case 1: return fixed(1, CellKind::Point);
    case 2: return {VtkCellClass::Other, CellKind::Point};  // poly-vertex
    case 3: return fixed(2, CellKind::Line);
    case 4: case 68: return {VtkCellClass::Other, CellKind::Line};  // poly-line, Lagrange curve
    case 21: return fixed(3, CellKind::Line);
    case 35: return fixed(4, CellKind::Line);
    case 5: return fixed(3, CellKind::Triangle);
    case 22: return fixed(6, CellKind::Triangle);
    case 6: case 7: case 69: case 70: return {VtkCellClass::Other, CellKind::Other2D};  // strips, polygons, Lagrange
    case 8: return fixed(4, CellKind::Other2D);  // pixel
    case 23: return fixed(8, CellKind::Other2D);
    case 28: return fixed(9, CellKind::Other2D);
    case 30: return fixed(6, CellKind::Other2D);
    case 10: return fixed(4, CellKind::Tetrahedron);
    case 24: return fixed(10, CellKind::Tetrahedron);
    case 13: return fixed(6, CellKind::Prism);
    case 26: return fixed(15, CellKind::Prism);
    case 32: return fixed(18, CellKind::Prism);
    case 14: return fixed(5, CellKind::Pyramid);
    case 27: return fixed(13, CellKind::Pyramid);
    case 25: case 29: case 31: case 33: case 15: case 16: case 42: case 71: case 72: case 73: case 74:
      return {VtkCellClass::Other, CellKind::Other3D};
    default: return {VtkCellClass::Bad, CellKind::kCount};
  }
}

void split_vtk_cells(const std::string& file, std::size_t line, RawMesh& raw, const FileCells& cells) {
  const std::size_t n = cells.types.size();
  const std::uint64_t np = raw.points.size();
  // The side-set id array: hexdual's, meshio's and VTK's names, else the first int array.
  const Attribute* id_array = nullptr;
  for (const char* name : {kSideSetArray, "gmsh:physical", "cell_tags", "medit:ref", "CellEntityIds"})
    for (const Attribute& a : raw.cell_data)
      if (!id_array && a.name == name && a.is_int() && a.components == 1) id_array = &a;
  for (const Attribute& a : raw.cell_data)
    if (!id_array && a.is_int() && a.components == 1) id_array = &a;
  MixedCells mixed("cell");
  std::vector<HexCell> hexes;
  std::vector<std::size_t> hex_rows;
  hexes.reserve(n);
  hex_rows.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto lo = static_cast<std::size_t>(cells.offsets[i]), hi = static_cast<std::size_t>(cells.offsets[i + 1]);
    const VtkCellClass c = classify_vtk_cell(cells.types[i], hi - lo);
    if (c.what == VtkCellClass::Bad) {
      if (c.kind == CellKind::kCount)
        throw ParseError(file, line, "cell " + std::to_string(i) + " has unknown VTK cell type " + std::to_string(cells.types[i]));
      throw ParseError(file, line, "cell " + std::to_string(i) + " of VTK cell type " + std::to_string(cells.types[i]) + " has " +
                                    std::to_string(hi - lo) + " points, which that type cannot have");
    }
    const bool kept = c.what == VtkCellClass::Hex || c.what == VtkCellClass::Voxel || c.what == VtkCellClass::Quad;
    if (!kept) {
      mixed.count(c.kind, 1, line);
      continue;
    }
    std::uint32_t v[8];
    for (std::size_t k = lo; k < hi; ++k) {
      const std::int64_t p = cells.connectivity[k];
      if (p < 0 || static_cast<std::uint64_t>(p) >= np)
        throw ParseError(file, line, "cell " + std::to_string(i) + " refers to point " + std::to_string(p) + ", out of range [0, " +
                                      std::to_string(np) + ")");
      v[k - lo] = static_cast<std::uint32_t>(p);
    }
    if (c.what == VtkCellClass::Quad) {
      const std::int32_t id = id_array ? std::get<AttributeValues<std::int32_t>>(id_array->values)[i] : 1;
      mixed.add_quad({v[0], v[1], v[2], v[3]}, id, i);
      continue;
    }
    HexCell h;
    // A voxel numbers its corners by x, then y, then z: corners 2 and 3, 6 and 7 swap.
    static constexpr int kVoxel[8] = {0, 1, 3, 2, 4, 5, 7, 6};
    for (int k = 0; k < 8; ++k) h[k] = v[c.what == VtkCellClass::Voxel ? kVoxel[k] : k];
    hexes.push_back(h);
    hex_rows.push_back(i);
  }
  if (hexes.empty()) throw ParseError(file, line, "no hexahedra (VTK cell type 12) among the " + std::to_string(n) + " cells");
  // The hexes' rows of every cell array; hexdual's own side-set array is not a hex attribute.
  std::vector<Attribute> kept;
  for (Attribute& a : raw.cell_data) {
    if (a.components < 1 || a.size() != n * static_cast<std::size_t>(a.components)) {
      kept.push_back(std::move(a));  // assemble reports the size mismatch
      continue;
    }
    const auto k = static_cast<std::size_t>(a.components);
    bool all_zero = true;
    std::visit(
        [&](auto& vals) {
          std::remove_reference_t<decltype(vals)> rows;
          rows.reserve(hex_rows.size() * k);
          for (const std::size_t r : hex_rows)
            for (std::size_t j = 0; j < k; ++j) {
              rows.push_back(vals[r * k + j]);
              if (vals[r * k + j] != 0) all_zero = false;
            }
          vals = std::move(rows);
        },
        a.values);
    if (a.name == kSideSetArray && a.is_int() && all_zero) continue;
    kept.push_back(std::move(a));
  }
  raw.cell_data = std::move(kept);
  raw.cells = std::move(hexes);
  mixed.finish(file, raw);
}

std::vector<SideQuad> side_quads(const HexMesh& mesh) {
  std::vector<SideQuad> out;
  const auto cells = mesh.cells();
  for (const SideSet& s : mesh.side_sets())
    for (const HalfFaceId hf : s.faces) {
      const HexCell& c = cells[hex_of(hf).idx()];
      const int f = local_face_of(hf);
      out.push_back({{c[hex::kFaceCorners[f][0]], c[hex::kFaceCorners[f][1]], c[hex::kFaceCorners[f][2]], c[hex::kFaceCorners[f][3]]}, s.id});
    }
  return out;
}

}  // namespace hexdual::io
