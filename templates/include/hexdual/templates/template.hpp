// The template model: a template is data (hexes on the unit cube, their boundary
// pattern, directional entities, the sheets they insert), stored as a versioned text
// file, validated on load, instantiated into a mesh hex under a cube symmetry and placed
// by the hex's trilinear map; pieces of several hexes are welded on a lattice.
//
// File format (templates/data/*.tmpl), one item per line, '#' starts a comment:
//
//   hexdual-template 1                  header, version 1
//   name edge-pillow                    [A-Za-z0-9_-]+
//   family 2-refinement                 2-refinement | 3-refinement | ...
//   label b                             optional: the thesis's figure label
//   description free text               optional
//   pattern 000011001100                12 characters, character e = local edge e split
//   lattice 2                           points are integers over this denominator
//   directional-edges 0                 optional: local edges (0..11)
//   directional-nodes                   optional: local corners (0..7)
//   sheet free text                     optional, repeatable: one new sheet each
//   points N                            then N lines "i j k", each in 0..lattice
//   hexes M                             then M lines of 8 point ids in VTK order
//
// Points are lattice coordinates rather than floats so that symmetries, welding and
// the pattern check are exact: for 2-refinement every node is on the half lattice.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "hexdual/core/geometry.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/templates/pattern.hpp"

namespace hexdual::templates {

/// Integer coordinates on a lattice of step 1/lattice.
using LatticePoint = std::array<std::int32_t, 3>;

inline constexpr int kTemplateFormatVersion = 1;

struct Template {
  std::string name;
  std::string family;       ///< "2-refinement" for a-f, "3-refinement" for the baseline
  std::string label;        ///< thesis label ("a".."f") or ""
  std::string description;
  SplitPattern pattern;     ///< the split (refined) edges of the unit cube
  int lattice = 2;
  std::vector<LatticePoint> points;  ///< in [0, lattice]^3
  std::vector<HexCell> hexes;        ///< VTK order, positive orientation
  std::vector<int> directional_edges;
  std::vector<int> directional_nodes;
  std::vector<std::string> sheets;   ///< one short description per new sheet

  /// Point i on the unit cube.
  [[nodiscard]] Vec3 point(std::size_t i) const;
  [[nodiscard]] std::vector<Vec3> unit_points() const;
  /// The template as a mesh of the unit cube.
  [[nodiscard]] HexMesh mesh() const;
};

/// Parses the text form; `source` names it in errors. Throws ParseError (source:line)
/// for syntax errors and for a template that fails check_template.
[[nodiscard]] Template parse_template(std::string_view text, const std::string& source);
/// Reads and parses a .tmpl file.
[[nodiscard]] Template load_template(const std::string& path);
/// The text form (parse_template(format_template(t)) reproduces t).
[[nodiscard]] std::string format_template(const Template& t);
/// Writes the text form through a temporary file and a rename.
void save_template(const Template& t, const std::string& path);

/// The split edges as the mesh shows them: cube edge e is split when some point lies
/// strictly inside it.
[[nodiscard]] SplitPattern measured_pattern(const Template& t);

/// Everything wrong with a template, one line each (empty when valid):
///   lattice and points in range, no repeated or unused point, the kernel accepts the
///   cells (no face over-shared, consistent orientation), every hex of positive volume,
///   volumes summing to the cube's, every boundary face on the cube's boundary and
///   covering it, measured_pattern == pattern, each refined edge split into equal parts
///   (2-refinement: halves, 3-refinement: thirds, at nodes and nowhere else);
///   for family 2-refinement also: every face a valid 2-D pattern, even parity, and each
///   cube face subdivided exactly as its 2-D pattern (Figure A-1) on the half lattice.
[[nodiscard]] std::vector<std::string> check_template(const Template& t);

// ---- instantiation ----

/// One template placed into one mesh hex.
struct Piece {
  int lattice = 2;
  int symmetry = 0;                   ///< kCubeSymmetries index applied to the template
  SplitPattern pattern;               ///< the pattern in the target hex's local frame
  std::vector<LatticePoint> local;    ///< lattice coordinates in the target hex's frame
  std::vector<Vec3> points;           ///< placed by the hex's trilinear map
  std::vector<HexCell> hexes;         ///< indices into points, positive orientation
  std::vector<int> directional_edges; ///< the template's, mapped into the target's local edges
  std::vector<int> directional_nodes; ///< the template's, mapped into the target's local corners
};

/// Places t under symmetry s into the hex with corners `corners` (VTK order): points are
/// mapped by s, cells of an orientation-reversing s are reordered by kMirrorX, then the
/// trilinear map of `corners` places every point.
[[nodiscard]] Piece instantiate(const Template& t, int symmetry, const HexPoints& corners);
/// Same, with the symmetry found by find_symmetry(t.pattern, target) (orientation
/// preserving preferred). Throws Error if target is not in the orbit of t.pattern.
[[nodiscard]] Piece instantiate(const Template& t, SplitPattern target, const HexPoints& corners);

/// Welds pieces of the cells of a structured grid into one HexMesh. A node's key is
/// lattice * (i,j,k) + its local lattice coordinates, so coincident nodes are found
/// exactly (no floating point comparison). The piece's local frame must be the grid's:
/// the cell's corner 0 at (i,j,k) and its local x, y, z along i, j, k (VTK order of a
/// structured grid cell). The first piece to reach a node gives its position.
class PieceWelder {
 public:
  explicit PieceWelder(int lattice = 2) : lattice_(lattice) {}

  /// Adds the piece of coarse cell (i,j,k); each index within +-2^20 / lattice.
  void add(const Piece& piece, std::array<std::int32_t, 3> cell);
  /// Adds one unrefined hex (8 corner points) of cell (i,j,k).
  void add_hex(const HexPoints& corners, std::array<std::int32_t, 3> cell);

  [[nodiscard]] std::size_t n_vertices() const { return points_.size(); }
  [[nodiscard]] std::size_t n_hexes() const { return cells_.size(); }
  [[nodiscard]] std::span<const Vec3> points() const { return points_; }
  [[nodiscard]] std::span<const HexCell> cells() const { return cells_; }
  /// The welded mesh (throws TopologyError if the pieces do not fit together).
  [[nodiscard]] HexMesh build() const;

 private:
  std::uint32_t node(const LatticePoint& global, const Vec3& p);
  int lattice_;
  std::unordered_map<std::uint64_t, std::uint32_t> index_;
  std::vector<Vec3> points_;
  std::vector<HexCell> cells_;
};

}  // namespace hexdual::templates
