// The hand-built template checker (`hexdual check-template`): is a user's mesh a valid
// 2-refinement template of a block of coarse cells, what boundary pattern does it put on
// the block, what does it send across the block's faces (its dual signature), how good
// are its hexes, and which library template (if any) it is equivalent to.
//
// The block. A box of nx x ny x nz coarse cells, anchored at the mesh's bounding-box
// minimum. The size of one coarse cell is CheckOptions::cell when given; otherwise, for a
// 1x1x1 block, the bounding box itself (so a template of any box checks against its own
// box), and for a larger block a cube of edge max_i(extent_i / n_i), the smallest block of
// cubic cells holding the mesh (so a 1-cell mesh checked as a 2x1x1 block is short of
// volume instead of being stretched to fit). All geometric checks run on the mesh mapped
// to block units, where each coarse cell is a unit cube and the half lattice is the set of
// multiples of 1/2 on each axis; coordinates are compared with an absolute tolerance of
// CheckOptions::tolerance (default 1e-6) in those units, volumes and areas with a
// relative tolerance of 1e-9.
//
// The checks (each failure adds one line to TemplateReport::reasons; valid = none):
//  1. Valid hex mesh of the block:
//     - the kernel builds the cells (reason: "the kernel refuses the cells: ..." with the
//       kernel's own message: a face used by more than two hexes, neighbours with mirrored
//       node order, ...);
//     - every hex valid by core's one notion (core/quality.hpp: hex_validity), the others
//       named: "2 inverted hex(es) (scaled Jacobian < -1e-9): 3 7", "1 flat hex(es)
//       (scaled Jacobian 0 within 1e-9 ...): 5" and "1 hex(es) with a zero-length edge
//       (Verdict's 1e30): 6" (flat and zero-length together are the degenerate hexes);
//     - signed hex volumes sum to the block's volume ("... short of the block's ...: the
//       template does not fill its block" / "... exceed ...: hexes overlap");
//     - every boundary face of the mesh lies on the block's boundary ("boundary faces
//       inside the block (a hole): hex 3 face 1, ...") and each side of the block is
//       covered exactly (its boundary faces' area equals the side's area);
//     - the boundary is one closed 2-manifold with Euler characteristic 2, no
//       non-conforming interface, no hanging node and no dangling chord
//       (dual/conformity.hpp check_conformity).
//  2. Boundary pattern: for every coarse face of every block side, the coarse edges with a
//     mesh node at their midpoint (split edges) must number 0, 2 or 4 ("face x- of cell
//     (0,0,0): 3 split edges"), and the mesh's boundary quads on that coarse face must be
//     exactly the Figure A-1 subdivision of that 2-D pattern on the half lattice (none: the
//     face; opposite: 2 halves; adjacent: 3 quads around the face centre; all: 4 quarters).
//     Parity: the number of mesh boundary quads on the block's boundary must be even, and
//     so must the Figure A-1 quad count of the measured pattern (an odd one cannot bound a
//     hex mesh). The measured pattern is reported: for a 1x1x1 block as a SplitPattern
//     (12 bits in the kernel's edge order), for any block as the list of split boundary
//     coarse edges. An intended pattern (CheckOptions::pattern for 1x1x1 blocks,
//     CheckOptions::split_edges for any block) must equal the measured one.
//  3. Dual signature (dual/dual.hpp, informational): per block side and per coarse face
//     the boundary quads (= chord ends), the distinct chords ending there and the sheets
//     meeting it; each sheet as closed (new, inside the block) or open with the sides it
//     meets; each chord as closed or with the sides of its two ends.
//  4. Quality (core/quality.hpp): the quality table of the scaled Jacobian on the mesh's
//     own coordinates, and the inverted hexes.
//  5. Equivalence (1x1x1 blocks with a valid-face measured pattern): the library template
//     of family 2-refinement whose pattern is in the orbit of the measured one under the
//     48 cube symmetries (find_template_for), and a symmetry taking its pattern to the
//     measured one. Not being equivalent to a library template is not a failure.
//
// The checker is for 2-refinement templates (the half lattice, Figure A-1); the
// library's 3-refinement baseline templates are valid hex meshes of their cube (mesh_valid)
// but fail the pattern checks, with a note saying why.
//
// Missing positions (thesis tables with nan coordinates): when some vertex used by a hex
// has a non-finite coordinate, the geometric checks (block, volumes, boundary placement,
// patterns, block sides of the signature) are skipped and the reason "positions missing
// for N nodes: geometric checks skipped" is given (so the template is not valid: it could
// not be verified). The topological checks still run (kernel, closed manifold boundary,
// Euler characteristic, boundary quad parity, sheets and chords); the conformity
// checker's geometric parts see the missing nodes at placeholder positions in general
// position, so they find nothing there. Quality and inverted hexes cover the hexes whose
// nodes all have positions.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hexdual/core/geometry.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/dual/conformity.hpp"
#include "hexdual/templates/pattern.hpp"
#include "hexdual/templates/template.hpp"

namespace hexdual::templates {

/// One coarse edge of the block: from coarse lattice point `start` one cell along `axis`.
struct CoarseEdge {
  int axis = 0;
  std::array<int, 3> start{};
  friend bool operator==(const CoarseEdge&, const CoarseEdge&) = default;
  friend auto operator<=>(const CoarseEdge&, const CoarseEdge&) = default;
};

/// Text form "x@i,j,k" (axis letter, '@', the start point).
[[nodiscard]] std::string to_string(const CoarseEdge& e);
/// A list of coarse edges "x@0,0,0;y@1,0,0" (';' or whitespace separated, sorted on
/// output). Throws hexdual::Error naming the bad item.
[[nodiscard]] std::vector<CoarseEdge> parse_coarse_edges(const std::string& text);
[[nodiscard]] std::string format_coarse_edges(std::span<const CoarseEdge> edges);
/// The coarse edges of a 1x1x1 block that mask m splits (local edge e -> its coarse edge).
[[nodiscard]] std::vector<CoarseEdge> coarse_edges_of(SplitPattern p);

/// Side names "x-", "x+", "y-", "y+", "z-", "z+" (hex_tables.hpp face numbering).
[[nodiscard]] const char* side_name(int side);

struct CheckOptions {
  /// Coarse cells of the block along x, y, z (each >= 1).
  std::array<int, 3> block{1, 1, 1};
  /// Size of one coarse cell; unset: see the file comment.
  std::optional<Vec3> cell;
  /// Intended pattern of a 1x1x1 block.
  std::optional<SplitPattern> pattern;
  /// Intended split boundary coarse edges (any block; for 1x1x1 the same as `pattern`).
  std::optional<std::vector<CoarseEdge>> split_edges;
  /// Absolute coordinate tolerance in block units.
  double tolerance = 1e-6;
  /// Templates to find an equivalent in; unset: default_library().
  std::optional<std::span<const Template>> library;
};

/// One coarse face of one block side.
struct BlockFaceReport {
  int side = 0;                    ///< 0..5: x- x+ y- y+ z- z+
  std::array<int, 3> cell{};       ///< the coarse cell it bounds
  int split_edges = 0;             ///< its coarse edges with a node at the midpoint
  FacePattern pattern = FacePattern::None;  ///< Invalid for 1 or 3 split edges
  std::size_t quads = 0;           ///< mesh boundary faces on it (= chords ending on it)
  bool matches_figure = false;     ///< quads are exactly the Figure A-1 subdivision
  std::size_t off_lattice_nodes = 0;  ///< nodes of its quads off the half lattice
  std::size_t chords = 0;          ///< distinct chords ending on it
  std::vector<std::uint32_t> sheets;  ///< sheets crossing its quads, ascending
};

/// The dual signature on one block side.
struct SideSignature {
  int side = 0;
  std::size_t quads = 0;       ///< boundary quads on the side (each one chord end)
  std::size_t chords = 0;      ///< distinct chords ending on it
  std::vector<std::uint32_t> sheets;  ///< sheets meeting it (crossing one of its quads), ascending
};

struct SheetSignature {
  std::uint32_t id = 0;
  bool open = false;          ///< crosses the mesh boundary (else a closed sheet inside the block)
  bool self_intersecting = false;
  std::uint32_t hexes = 0;
  std::vector<int> sides;     ///< block sides it meets, ascending (empty if closed or unknown)
};

struct ChordSignature {
  std::uint32_t id = 0;
  bool closed = false;
  std::uint32_t length = 0;
  /// Sides of the two ends (-1: an end on a boundary face not on the block's boundary, or
  /// geometry unknown); both -1 for a closed chord.
  std::array<int, 2> ends{-1, -1};
};

struct TemplateReport {
  bool valid = false;
  std::vector<std::string> reasons;  ///< every failed check, one line each
  std::vector<std::string> notes;    ///< informational lines (equivalence, skipped parts)

  bool kernel_ok = false;            ///< the cells form a HexMesh
  /// Check 1 passed: a valid hex mesh of the block (kernel, no inverted/flat/degenerate hex,
  /// volume, boundary on and covering the block, closed sphere, conforming). Only set when
  /// the geometry was checked. A mesh can be this and still fail the pattern checks (e.g.
  /// a 3-refinement transition, whose nodes are off the half lattice: noted).
  bool mesh_valid = false;
  std::size_t hexes = 0, vertices = 0, boundary_quads = 0;
  std::array<int, 3> block{1, 1, 1};
  Vec3 origin{}, cell{};             ///< the block's min corner and coarse cell size

  bool geometry_checked = false;
  std::size_t missing_positions = 0;  ///< used vertices with a non-finite coordinate

  double volume = 0;                  ///< sum of signed hex volumes, block units
  double block_volume = 0;
  std::vector<HalfFaceId> interior_boundary_faces;  ///< boundary faces inside the block
  std::size_t block_boundary_quads = 0;             ///< boundary quads on the block's sides

  /// Measured split boundary coarse edges, sorted.
  std::vector<CoarseEdge> measured_edges;
  /// The same as a one-cell pattern (1x1x1 blocks only).
  std::optional<SplitPattern> pattern;
  bool faces_valid = false;      ///< every coarse face has 0, 2 or 4 split edges
  int figure_quads = 0;          ///< sum of Figure A-1 quad counts (when faces_valid)
  bool parity_even = false;      ///< block_boundary_quads and figure_quads even
  std::vector<BlockFaceReport> faces;  ///< every coarse face of the block's sides

  std::size_t sheets = 0, closed_sheets = 0, chords = 0, closed_chords = 0;
  std::vector<SideSignature> sides;      ///< 6 entries when geometry was checked
  std::vector<SheetSignature> sheet_list;
  std::vector<ChordSignature> chord_list;

  QualityTable quality;
  // The invalid hexes by kind (hex_validity; undefined ones are quality.undefined):
  std::vector<HexId> inverted;     ///< HexValidity::Inverted
  std::vector<HexId> flat;         ///< Degenerate with |scaled Jacobian| <= kFlatTolerance (a flat corner)
  std::vector<HexId> zero_length;  ///< Degenerate at Verdict's 1e30 (a zero-length edge or axis)
  double min_scaled_jacobian = 0;

  ConformityReport conformity;

  std::string equivalent_to;  ///< library template name, or ""
  int symmetry = -1;          ///< kCubeSymmetries index: template pattern -> measured pattern
};

/// Checks a mesh the kernel built. Never throws for a bad template (every problem is a
/// reason); throws hexdual::Error only for bad options (a block dimension < 1, an intended
/// 12-bit pattern with a block other than 1x1x1) or an unreadable default library.
[[nodiscard]] TemplateReport check_hand_template(const HexMesh& mesh, const CheckOptions& options = {});

/// Checks raw cells: if the kernel refuses them, the report has kernel_ok = false, the
/// kernel's message as a reason and the raw conformity counts (faces used three times,
/// orientation conflicts) from check_cells; otherwise check_hand_template.
[[nodiscard]] TemplateReport check_hand_template(std::span<const Vec3> points, std::span<const HexCell> cells,
                                                 const CheckOptions& options = {});

/// Reads FILE (a node table for ".txt", else read_mesh) and checks it; a TopologyError
/// from reading becomes the reason "the kernel refuses the cells: ...". ParseError (a
/// malformed file) propagates.
[[nodiscard]] TemplateReport check_hand_template_file(const std::string& path, const CheckOptions& options = {});

}  // namespace hexdual::templates
