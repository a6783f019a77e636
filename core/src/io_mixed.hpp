// Mixed files: the cells other than hexahedra that meshers write beside them (issue 23).
//
// Every reader hands the non-hex cells it meets to a MixedCells, which decides, in one
// place for every format, what becomes of them:
//  * quads (VTK 9, Gmsh 3, MEDIT Quadrilaterals / Quads) are matched by their 4 points to
//    faces of the hexes and become side sets, one per distinct id (the file's cell-data
//    value, physical tag or reference). A quad on a face shared by two hexes names the
//    half-face whose corner cycle (kFaceCorners: counter-clockwise seen from outside its
//    hex) is the quad's, else the lower half-face. A quad that matches no face is a
//    ParseError naming the file, the quad and its points (with --hexes-only, where the
//    quads of dropped cells cannot match, it is dropped and counted instead);
//  * points, lines and 2-D cells other than linear quads are skipped and counted;
//  * other 3-D cells (tetrahedra, prisms, pyramids, ...) are counted: the file is refused
//    naming the counts by type, unless ReadOptions::hexes_only, which drops them and says so.
// Points used only by dropped cells are kept (point data stays as the file has it).
// What was skipped or dropped reaches the user as RawMesh::notes.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "io_common.hpp"

namespace hexdual::io {

/// The kinds of non-hex cells, as the notes and refusals count them.
enum class CellKind : std::uint8_t { Point, Line, Triangle, Other2D, Tetrahedron, Prism, Pyramid, Other3D, kCount };
/// "1 tetrahedron", "12 tetrahedra".
[[nodiscard]] std::string count_phrase(std::uint64_t n, CellKind kind);
[[nodiscard]] constexpr bool is_volume(CellKind k) {
  return k == CellKind::Tetrahedron || k == CellKind::Prism || k == CellKind::Pyramid || k == CellKind::Other3D;
}

/// The ReadOptions::hexes_only of the read running on this thread (read_input sets it).
[[nodiscard]] bool reading_hexes_only();
struct HexesOnlyScope {
  explicit HexesOnlyScope(bool on);
  ~HexesOnlyScope();
  HexesOnlyScope(const HexesOnlyScope&) = delete;
  HexesOnlyScope& operator=(const HexesOnlyScope&) = delete;
  bool previous;
};

class MixedCells {
 public:
  /// `label` names a quad in errors, followed by its index: "cell" (VTK), "element" (Gmsh
  /// tag), "quadrilateral" (MEDIT, 1-based).
  explicit MixedCells(std::string label) : label_(std::move(label)) {}
  /// A quad on points v (0-based, the file's order), in side set `id`; `index` names it.
  void add_quad(const std::array<std::uint32_t, 4>& v, std::int32_t id, std::uint64_t index) {
    quads_.push_back(v);
    ids_.push_back(id);
    where_.push_back(index);
  }
  /// n cells of `kind` left out; `line` (0: unknown) locates the refusal of 3-D cells.
  void count(CellKind kind, std::uint64_t n = 1, std::size_t line = 0) {
    counts_[static_cast<int>(kind)] += n;
    if (n && is_volume(kind) && !volume_line_) volume_line_ = line;
  }
  /// True while no line locates the 3-D cells yet (callers whose line costs a scan ask first).
  [[nodiscard]] bool wants_line(CellKind kind) const { return is_volume(kind) && !volume_line_; }
  /// The name of side set `id` (Gmsh $PhysicalNames).
  void name(std::int32_t id, std::string name) { names_[id] = std::move(name); }
  [[nodiscard]] bool empty() const;

  /// After the hexes are in raw.cells: refuses other 3-D cells (unless hexes_only), turns
  /// the quads into raw.side_sets and writes the notes. Throws ParseError naming `file`.
  void finish(const std::string& file, RawMesh& raw);

 private:
  std::string label_;
  std::vector<std::array<std::uint32_t, 4>> quads_;
  std::vector<std::int32_t> ids_;
  std::vector<std::uint64_t> where_;
  std::uint64_t counts_[static_cast<int>(CellKind::kCount)] = {};
  std::map<std::int32_t, std::string> names_;
  std::size_t volume_line_ = 0;
};

/// The kind of a VTK cell type with n points: 12 (8 points) is a hex, 9 (4 points) a quad
/// (both returned as false with ok set), others their kind. False with a message in
/// `error` for an unknown type or a point count the type cannot have.
struct VtkCellClass {
  enum { Hex, Voxel, Quad, Other, Bad } what;
  CellKind kind;
};
[[nodiscard]] VtkCellClass classify_vtk_cell(std::int64_t type, std::uint64_t n_points);

/// The cells of a VTK or VTU file of several types: types, offsets (n + 1, from 0) and
/// connectivity. split_vtk_cells keeps the hexes (and voxels, reordered) as raw.cells, the
/// hexes' rows of every cell array (which span all the file's cells), and hands the rest
/// to a MixedCells, then finishes it. A quad's side-set id is its value in the cell array
/// named "side_set" (what hexdual writes), else "gmsh:physical", "cell_tags",
/// "medit:ref", "CellEntityIds" (meshio's and VTK's names), else the first 1-component
/// integer cell array, else 1. hexdual's own "side_set" array (0 on every hex) is not
/// kept as a hex attribute. Errors name the file and the cell's index.
struct FileCells {
  std::vector<std::int64_t> types, offsets, connectivity;
};
/// `line` (the cell types' array) locates its errors in the file.
void split_vtk_cells(const std::string& file, std::size_t line, RawMesh& raw, const FileCells& cells);

/// The name of the side-set id array hexdual writes in VTK and VTU files (0 on hexes).
inline constexpr const char* kSideSetArray = "side_set";

/// For writers: the side-set faces of `mesh` in order (set by set, face by face), each
/// as the 4 points of its half-face in kFaceCorners order (outward from its hex).
struct SideQuad {
  std::array<std::uint32_t, 4> v;
  std::int32_t id;
};
[[nodiscard]] std::vector<SideQuad> side_quads(const HexMesh& mesh);

}  // namespace hexdual::io
