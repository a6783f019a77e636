// Block templates: templates that fill a block of several coarse cells with free (real)
// node positions, such as the thesis's two-concave template (Appendix B: 21 hexes in a
// 2x1x2 block of coarse cells) and three-concave template (Appendix D: 200 hexes in a
// tripod of 2x2x2 pieces). They are not one-hex refinement patterns, so they are kept
// apart from the one-hex library (library.hpp): the placement table and the pattern
// searches never see them. Their node positions were completed from the thesis's partial
// tables by complete.hpp and smoothed (`hexdual templates complete`).
//
// File format (templates/data/blocks/*.tmpl), one item per line, '#' starts a comment:
//
//   hexdual-block-template 1     header, version 1
//   name two-concave             [A-Za-z0-9_-]+
//   family 2-refinement          the refinement it belongs to
//   label B                      optional: the thesis's appendix
//   description free text        optional
//   source free text             optional, repeatable: where the positions came from
//   block 2 1 2                  coarse cells of the block's bounding box along x, y, z
//   cell 2                       table units per coarse cell (the thesis table's scale)
//   known 42 43 ...              optional: points (0-based) whose positions are the table's
//   points N                     then N lines "x y z": block units (a coarse cell = 1)
//   hexes M                      then M lines of 8 point ids in VTK order
#pragma once

#include <array>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hexdual/core/geometry.hpp"
#include "hexdual/core/hex_mesh.hpp"

namespace hexdual::templates {

inline constexpr int kBlockTemplateFormatVersion = 1;

struct BlockTemplate {
  std::string name;
  std::string family;
  std::string label;
  std::string description;
  std::vector<std::string> sources;
  std::array<int, 3> block{1, 1, 1};  ///< coarse cells of the bounding box
  double cell = 1;                    ///< table units per coarse cell
  std::vector<std::uint32_t> known;   ///< points whose positions are the source table's, ascending
  std::vector<Vec3> points;           ///< block units, in [0, block]
  std::vector<HexCell> hexes;         ///< VTK order, positive orientation

  /// The template as a mesh in block units (a coarse cell = 1).
  [[nodiscard]] HexMesh mesh() const;
  /// The same in the source table's units (points * cell).
  [[nodiscard]] HexMesh table_mesh() const;
};

/// The hexes that are flat whatever the positions, as long as the boundary stays on the
/// block's planes: a corner of the hex and its three neighbours in the hex are boundary
/// nodes in one axis plane (as when two faces of the hex that share an edge lie in one
/// block plane), so that corner's edges stay coplanar (scaled Jacobian 0).
/// The three-concave template has such hexes by design (thesis Section 3.3: "hexes with
/// faces being forced into the same plane"); inside a mesh those faces are interior and the
/// hexes can be smoothed, in the template alone they cannot. Ascending hex ids.
[[nodiscard]] std::vector<HexId> forced_flat_hexes(const HexMesh& mesh, double tolerance = 1e-9);
/// The same corner by corner: every corner (VTK order) of a hex that is flat so, with the
/// axis of the plane holding it and its three neighbours (the first, if several), by hex
/// id then corner. A placement can tell from them which of its faces' nodes must leave
/// their plane (refine/: a forced-flat corner on the domain boundary stays flat).
struct ForcedFlatCorner {
  HexId hex;
  int corner = 0;
  int axis = 0;
};
[[nodiscard]] std::vector<ForcedFlatCorner> forced_flat_corners(const HexMesh& mesh, double tolerance = 1e-9);

/// Everything wrong with a block template, one line each (empty when valid): block >= 1
/// and cell > 0, points finite and inside [0, block] (tolerance 1e-9), known ids in range,
/// no unused point, the kernel builds the cells, no inverted, zero-length or undefined hex
/// (core's hex_validity; flat hexes, within kFlatTolerance of 0, are allowed here: the
/// thesis's three-concave template has 129 by design, to be smoothed inside a mesh; the
/// CLI commands that write templates refuse them without --allow-invalid), every boundary face
/// in one axis plane at a multiple of 1/2 block units, the boundary one closed 2-manifold
/// with Euler characteristic 2, no hanging node (dual/ check_conformity).
[[nodiscard]] std::vector<std::string> check_block_template(const BlockTemplate& t);

/// The template with the nodes on its block faces normal to the axes in `snap` moved onto
/// the half lattice of its coarse cells (the positions where the one-hex templates a-f
/// put their nodes, so that it welds exactly to them), and every other node smoothed
/// with those fixed (smooth.hpp; nodes on the other faces slide in their planes). A
/// node's planes are those of the boundary quads it is in; a node inside a box edge
/// keeps its order along the edge between the edge's corners (every integer position is
/// a node, the halves that fit best are taken), one inside a face goes to the nearest
/// half-lattice point. Throws Error when the nodes do not fit (an edge with more nodes
/// than half-lattice positions, two nodes snapped to one point). The thesis's
/// two-concave template fitted on its faces across the edge (x and z): min scaled
/// Jacobian 0.6667, ave 0.7277.
[[nodiscard]] BlockTemplate fit_to_half_lattice(const BlockTemplate& t, std::array<bool, 3> snap);

/// The template with its slab lo < x_axis < hi (block units, integers; the hexes whose
/// centroids lie there) repeated `copies` times along `axis` (0 removes it), the hexes
/// beyond the slab moved by (copies - 1) * (hi - lo) and the block grown by as much. The
/// slab's two faces, the quads it shares with the hexes below lo and those beyond hi,
/// must be the same quad mesh: their nodes on the template's outer faces at the same
/// positions across the axis, and every other node told by the outer-face positions of
/// the quads around it. Copy j + 1 then takes copy j's far-face nodes as its near-face
/// nodes, so the copies weld node for node (geometry: each copy is the slab moved, its
/// near face at the positions of the far face it is welded to; with no copy the part
/// beyond takes the part below's nodes there, at its own face's positions). Used to lengthen the
/// three-concave template's legs along longer two-concave edges (thesis Section 3.3:
/// the legs are repeated). Throws Error when the two faces differ or a node cannot be
/// told. Postcondition: the result's block is t.block grown along `axis`; positions on
/// the outer faces stay on the half lattice when t's are.
[[nodiscard]] BlockTemplate repeat_slab(const BlockTemplate& t, int axis, int lo, int hi, int copies);

/// The hexes of t whose centroids lie inside the box lo-hi (block units), as a template of
/// that box (points moved by -lo); the nodes of the faces the box cuts through t's inside
/// (between a hex inside and one beyond a box plane) are moved onto that plane, as such a
/// face need not be flat. Throws Error when no hex lies there.
[[nodiscard]] BlockTemplate extract_block(const BlockTemplate& t, std::array<int, 3> lo, std::array<int, 3> hi);
/// t reflected across the middle of its block along `axis` (hexes listed so that they stay
/// positively oriented).
[[nodiscard]] BlockTemplate mirror_block(const BlockTemplate& t, int axis);
/// b placed after a along `axis`, b's face on its block's plane 0 welded node for node to
/// a's face on its far plane (the faces must be the same quad mesh, matched as in
/// repeat_slab; a's positions kept there). Throws Error when the blocks differ across
/// the axis or the faces differ.
[[nodiscard]] BlockTemplate glue_blocks(const BlockTemplate& a, const BlockTemplate& b, int axis);

/// Parses the text form (`source` names it in errors); throws ParseError (source:line)
/// for syntax errors and for a template that fails check_block_template.
[[nodiscard]] BlockTemplate parse_block_template(std::string_view text, const std::string& source);
[[nodiscard]] BlockTemplate load_block_template(const std::string& path);
/// The text form; points with 17 significant digits, so parsing it gives the same doubles.
[[nodiscard]] std::string format_block_template(const BlockTemplate& t);
/// Writes the text form through a temporary file and a rename.
void save_block_template(const BlockTemplate& t, const std::string& path);

/// The block templates compiled into the library (templates/data/blocks/*.tmpl at build
/// time), or those of $HEXDUAL_TEMPLATE_DIR/blocks if that is set; read once (thread-safe).
[[nodiscard]] std::span<const BlockTemplate> block_library();
/// Every *.tmpl of `dir`, sorted by file name (a missing directory is an empty library).
[[nodiscard]] std::vector<BlockTemplate> load_block_library(const std::string& dir);
/// The block template named `name`, or nullptr.
[[nodiscard]] const BlockTemplate* find_block_template(std::span<const BlockTemplate> library, const std::string& name);

}  // namespace hexdual::templates
