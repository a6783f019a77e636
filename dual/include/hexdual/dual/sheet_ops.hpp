// Sheet operations on hex meshes: insert a sheet by pillowing, dice a sheet into two,
// extract (collapse) a sheet, collapse a chord. Each takes a mesh (and, optionally, its
// DualStructure), never edits it in place, and returns the new mesh with what changed.
// Invalid requests are refused with a SheetOpError carrying a Reason and a message that
// names the offending entity; a refused operation has no effect.
//
// The dual of the result. An operation given the input's DualStructure (every overload
// that takes one; the others compute it first, except pillow/pillow_faces without it)
// updates it with update_dual: only the sheets and chords through new, deleted or edited
// hexes are recomputed (SheetOpResult::updated_sheets/updated_chords), the others are
// carried over with their classification. The result is element by element what
// compute_dual of the new mesh gives. What each operation does to the sheets is stated
// below and reported in SheetOpResult (new_sheets).
//
// Attributes: hex attributes are carried (a new hex takes the values of the hex it was
// made from: the shrink-set hex for a pillow hex, the split hex for both halves of a
// diced hex), vertex attributes too (a copied vertex takes its original's values, a
// merged vertex those of its lower-id original, an edge midpoint those of the edge's
// lower vertex). Face and edge attributes are dropped (the kernel renumbers them).
//
// Validity (core/quality.hpp's hex_validity): an operation never returns, unasked, a hex
// it made invalid: a result hex that is not Valid although the input hex it comes from
// (origin_of_new) was. The operations place vertices (pillow copies, dicing midpoints,
// merged vertices at their class's centroid); where that leaves hexes invalid, or below
// scaled Jacobian 0.05 (and below their input hex) — a pillow whose set meets a curved
// boundary or has a saddle, a chord collapsed on a curved mesh — the nodes around them
// are smoothed locally (the local repair: core's smooth_nodes in three widening stages,
// on the placed vertices of those hexes, then of their neighbours, then on every vertex of
// those hexes; boundary nodes stay on their boundary; the hexes around those that started
// it are aimed at 0.2). If hexes are still invalid the operation is refused
// (Reason::InvalidHexes, naming them, and a doublet — two hexes sharing two faces, which
// no placement makes valid — as such) unless the options' allow_invalid asks for the
// result anyway (then SheetOpResult::invalid_hexes counts them: the repaired result, or
// the placement alone where the repair left more invalid hexes than it had, smoothing
// having traded valid neighbours for a better worst hex); repair = false skips the
// repair (the placement alone). A result with no such hex is exactly the placement
// described below: the repair moves no node then. Hexes already invalid in the input are
// not the operation's to repair and are not counted.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "hexdual/core/error.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/dual/dual.hpp"

namespace hexdual {

class SheetOpError : public Error {
 public:
  enum class Reason {
    EmptySet,              ///< pillow: no hex given
    HexOutOfRange,         ///< pillow: a hex id >= n_hexes
    FaceNotOnSetBoundary,  ///< pillow_faces: a half-face not of a set hex, or between two set hexes
    NothingToPillow,       ///< pillow: the set has no face to pillow (e.g. it is the whole mesh)
    UncoveredFace,         ///< pillow_faces: a set hex's face towards a hex outside the set has a
                           ///< pillowed vertex but is not pillowed itself
    NonManifoldEdge,       ///< pillow: more than 2 pillowed faces at an edge
    NonManifoldVertex,     ///< pillow: the pillowed faces at a vertex form several fans
    BadParameter,          ///< pillow: shrink not in (0, 1); collapse_chord: diagonal not 0 or 1
    SheetOutOfRange,       ///< dice/extract: sheet id >= n_sheets
    SelfIntersecting,      ///< dice/extract: a hex carries the sheet on two axes
    SelfTouching,          ///< extract: two sheet edges share a vertex outside a common hex
    ChordOutOfRange,       ///< collapse_chord: chord id >= n_chords
    ChordSelfIntersecting, ///< collapse_chord: the chord passes a hex twice
    ChordTwisted,          ///< collapse_chord: a closed chord comes back with the other diagonal
    InvalidResult,         ///< the result would not be a valid mesh (kernel refusal, empty,
                           ///< or a non-manifold boundary where the input had none)
    InvalidHexes,          ///< the result would have hexes the operation made degenerate or
                           ///< inverted that the local repair could not make valid (file comment)
  };
  SheetOpError(Reason reason, const std::string& message) : Error(message), reason_(reason) {}
  [[nodiscard]] Reason reason() const { return reason_; }

 private:
  Reason reason_;
};

/// What an operation produced.
struct SheetOpResult {
  HexMesh mesh;
  DualStructure dual;  ///< of `mesh` (updated, see the file comment)
  /// Old hex -> new hex (kInvalidIndex when deleted). A diced hex maps to its lower half.
  std::vector<std::uint32_t> new_hex_of_old;
  /// New hex -> the old hex it was made from or is (kInvalidIndex never occurs: every new
  /// hex comes from one old hex).
  std::vector<std::uint32_t> origin_of_new;
  /// Old vertex -> new vertex (kInvalidIndex when it disappeared; merged vertices map to
  /// the same new vertex).
  std::vector<std::uint32_t> new_vertex_of_old;
  /// Hexes that are new (pillow hexes; the upper halves of diced hexes), ascending.
  std::vector<HexId> created;
  /// Sheets of the result that the operation created: pillow: the inserted sheet(s);
  /// dice: the two halves (lower first). Empty for extract and collapse.
  std::vector<SheetId> new_sheets;
  /// Sheets and chords of the result that the dual update recomputed, ascending (those
  /// through a new, deleted or edited hex); every other one was carried over. Empty when
  /// the input's dual was not given (pillow without it): then the dual is computed whole.
  std::vector<SheetId> updated_sheets;
  std::vector<ChordId> updated_chords;
  /// Old sheet -> its sheet in the result, and old chord -> its chord (kInvalidIndex when
  /// no hex of it survives, e.g. the extracted sheet). Filled when the input's dual was
  /// given (always for dice, extract_sheet and collapse_chord); empty for pillow without
  /// it. Every surviving hex keeps its corner order, so the image of old sheet_of(h, a) is
  /// dual.sheet_of(new_hex_of_old[h], a): two old sheets merged by the operation map to the
  /// same new sheet; the diced sheet maps to the sheet of its lower halves.
  std::vector<std::uint32_t> new_sheet_of_old, new_chord_of_old;
  /// The local repair (file comment, "Validity"): hexes the placement made invalid that it
  /// made valid, the nodes it moved, and the hexes left invalid (nonzero only with
  /// allow_invalid: otherwise the operation is refused).
  std::size_t repaired_hexes = 0, repair_moved_nodes = 0, invalid_hexes = 0;
  /// With invalid_hexes > 0: "hexes A and B would share two faces (...: a doublet, which no
  /// node placement makes valid)" when two of the result's hexes share two faces (the
  /// refusal's reason, for a caller that smooths or reports the result itself); else empty.
  std::string doublet;
};

/// Options of dice, extract_sheet and collapse_chord (the file comment, "Validity").
struct SheetOpOptions {
  /// Return a result that still has hexes the operation made invalid after the local
  /// repair (counted in SheetOpResult::invalid_hexes) instead of refusing it (InvalidHexes).
  bool allow_invalid = false;
  /// Run the local repair. Off, the result is the placement alone (with allow_invalid,
  /// whatever it is: to study the placement, or to smooth the whole result afterwards).
  bool repair = true;
};

struct PillowOptions {
  /// How far each copied node moves inward, as a fraction of its inward direction (an
  /// edge length in a grid: 1/3 puts the new nodes at a third of the set's edges).
  /// Must be in (0, 1). 0.5 puts the copies at edge midpoints (the half lattice of the
  /// 2-refinement templates); it is only safe where the set is not pillowed from two
  /// sides of a one-hex-thick layer (the copies would meet: degenerate hexes).
  double shrink = 1.0 / 3.0;
  /// pillow() only: also pillow the set's faces on the domain boundary, so the sheet
  /// closes around the set inside the domain boundary instead of meeting it.
  bool pillow_domain_boundary = false;
  /// As SheetOpOptions::allow_invalid and SheetOpOptions::repair.
  bool allow_invalid = false;
  bool repair = true;
};

/// Sheet insertion by pillowing the shrink set `set` (hex ids; duplicates ignored).
/// The pillowed faces P are the set's boundary faces: half-faces of set hexes whose
/// neighbour is not in the set, and by default NOT its faces on the domain boundary
/// (the standard choice: the new sheet then meets the domain boundary where the set
/// does; with options.pillow_domain_boundary they are pillowed too). Equivalent to
/// pillow_faces(mesh, set, P).
/// Refuses: EmptySet, HexOutOfRange, NothingToPillow (P empty), BadParameter, and the
/// manifold constraints of pillow_faces (two set hexes sharing only an edge or only a
/// vertex, or two hexes outside the set meeting the set so — e.g. 6 of the 8 hexes at a
/// vertex with the 2 others opposite — would make the sheet non-manifold), and
/// InvalidHexes (file comment, "Validity").
/// Postconditions: hexes + |P|; one new sheet per connected component of the pillowed
/// surface (new_sheets, ascending): one for a set whose interface with the rest is
/// connected, two for e.g. a slab cutting the domain in two. It is closed when the set
/// does not touch the domain boundary (or pillow_domain_boundary), a sphere for a
/// ball-shaped set; every other sheet is kept, extended by the new hexes it crosses.
/// A conforming input gives a conforming result.
[[nodiscard]] SheetOpResult pillow(const HexMesh& mesh, std::span<const HexId> set, const PillowOptions& options = {});
/// The same, updating `dual` (the dual of `mesh`) instead of computing the result's dual.
[[nodiscard]] SheetOpResult pillow(const HexMesh& mesh, const DualStructure& dual, std::span<const HexId> set,
                                   const PillowOptions& options = {});

/// The general pillowing primitive: inserts one hex on each half-face of `faces`,
/// between the set hex owning it (shrunk) and what is outside that face.
/// Every vertex of a pillowed face gets one copy; every set hex uses the copies in
/// place of the originals; each pillowed half-face (c0 c1 c2 c3, counter-clockwise from
/// outside its hex) gets the new hex (c0' c1' c2' c3' c0 c1 c2 c3), right-handed.
/// Placement. Every set hex at v proposes a position: its own trilinear map at v's corner
/// moved by `shrink` along each of its axes whose face at v is pillowed (shrink 1/3: a
/// third of the way across the hex), and along no other, so a face towards another set hex
/// or an unpillowed domain-boundary face keeps the proposal on it. The copy of v is then
///  - inside the domain (no unpillowed domain-boundary face of a set hex at v): the offset
///    that moves v away from each pillowed face plane by the set's thickness there, as
///    long as it agrees with the mean of the proposals (lengths within a factor 4,
///    directions within 60 degrees), else that mean. The thickness solve: the pillowed
///    faces' inward normals at v clustered into directions m_j (within ~25 degrees), and d
///    solving d.m_j = shrink * h_j in their span, h_j the thinnest over cluster j of its
///    faces' hex edge leaving the face at v, projected on m_j. So on a grid of any cell
///    sizes the copy moves one cell step times shrink along each pillowed axis (face: 1,
///    edge: (1,1), corner: (1,1,1), concave edges too), scaling the mesh along the axes
///    scales the copies alike, and the halves of a diced unit hex pillowed at shrink 1/2
///    get their copies on the half lattice; the mean takes over where the solve misreads
///    a sheared hex (an edge nearly along its face: a tiny thickness) or a saddle of the
///    set (opposite normals: a long offset, or none);
///  - on a flat domain boundary (the unpillowed boundary faces at v, clustered into
///    surfaces within ~45 degrees, each planar and in one plane): the mean of the
///    proposals, projected into the plane of one surface, onto the line of two, or v on
///    three or more (a domain corner: the pillow hex there is degenerate and the operation
///    refused unless the repair mends it), so a flat boundary stays exactly flat;
///  - on a curved one: the mean of the proposals, unprojected. Each proposal lies on its
///    hex's boundary faces; where they agree (every set hex at v moving the same way, as
///    away from a concave border of the set) the copy lies on the boundary faces, else
///    within a chord of them. Why not a tangent plane: a plane or line through v misses a
///    curved surface, and the older placement, projecting onto the planes of the boundary
///    faces at v (distinct at 0.999, 2.6 degrees), pushed copies onto the line or point
///    where nearly parallel "planes" meet: 45% of random boundary-touching pillows of the
///    four published curved meshes of tests/data/published came out with degenerate or
///    inverted hexes, 0 with this placement and the repair below (1,600 trials).
/// Then where a hex using copies comes out with scaled Jacobian below 0.05 although the
/// hex it comes from was positive, its copies are moved halfway back to their originals,
/// round after round (at most 8) while that raises the worst such hex (back_off_flat of
/// core/smooth.hpp): the L-shaped one-cell-thick set of the tests, whose bend hex is
/// exactly flat at shrink 1/3, comes out at 0.51. What is still invalid, or below 0.05,
/// the local repair of the file comment ("Validity") mends or the pillow is refused: on
/// the bundled terrain grid's 2x2x2 blocks of layer k = 6, the placement alone leaves 479
/// of 1,287 with inverted hexes, the repair mends all 479.
/// Preconditions (each refused with its Reason):
///   FaceNotOnSetBoundary: each half-face belongs to a set hex and its neighbour (if any)
///     is not in the set;
///   UncoveredFace: a set hex's face whose neighbour is outside the set and which has a
///     pillowed vertex must be pillowed (it would otherwise have the copy on one side and
///     the original on the other); set faces on the domain boundary may stay unpillowed;
///   NonManifoldEdge: at most 2 pillowed faces at any edge;
///   NonManifoldVertex: the pillowed faces at each vertex form one fan (connected through
///     the edges at that vertex);
///   InvalidResult: the kernel accepts the result;
///   InvalidHexes: no hex the placement makes invalid stays so (file comment, "Validity").
/// Use: the single-hex templates pillow chosen faces of one hex whose other faces are on
/// the domain boundary (face, edge and vertex pillows).
[[nodiscard]] SheetOpResult pillow_faces(const HexMesh& mesh, std::span<const HexId> set,
                                         std::span<const HalfFaceId> faces, const PillowOptions& options = {});
/// The same, updating `dual` (the dual of `mesh`) instead of computing the result's dual.
[[nodiscard]] SheetOpResult pillow_faces(const HexMesh& mesh, const DualStructure& dual, std::span<const HexId> set,
                                         std::span<const HalfFaceId> faces, const PillowOptions& options = {});

/// Dicing: splits every hex of sheet s in two across its sheet axis (the axis whose 4
/// edges are in s), each edge of s at its midpoint; the two halves keep the hex's corner
/// order (lower half first in id order: new_hex_of_old gives the lower half, `created`
/// the upper halves).
/// Refuses: SheetOutOfRange, SelfIntersecting (a hex carrying s on two axes would have
/// to be split four ways), InvalidHexes (rare: a half's corners are points of the hex's
/// trilinear map, whose Jacobian can change sign inside a hex valid at its corners).
/// Postconditions: hexes + |hexes of s|; sheet s is replaced by two parallel sheets
/// (new_sheets): sheets + 1; every chord lying in s is doubled, the chords crossing s
/// are lengthened by one step per crossing. Conforming input -> conforming result.
[[nodiscard]] SheetOpResult dice(const HexMesh& mesh, const DualStructure& dual, SheetId s,
                                 const SheetOpOptions& options = {});
[[nodiscard]] SheetOpResult dice(const HexMesh& mesh, SheetId s, const SheetOpOptions& options = {});

/// Sheet extraction: collapses the layer of hexes of sheet s: each edge of s is merged
/// into one vertex at its midpoint, the hexes of s are deleted, unused vertices dropped.
/// Refuses: SheetOutOfRange; SelfIntersecting; SelfTouching (merging would glue more than
/// two vertices together); InvalidResult when the kernel refuses the result (e.g. a hex
/// outside the sheet would get a repeated node, or a face would be used three times),
/// when no hex would remain, or when the result's boundary is non-manifold and the
/// input's was not; InvalidHexes (file comment, "Validity": the merged vertices around a
/// curved sheet, a doublet).
/// Postconditions: hexes - |hexes of s|; sheets - 1 for a sheet whose collapse merges no
/// two other sheets (e.g. grid sheets, pillow sheets); the chords lying in s disappear,
/// the chords crossing it get shorter. Extracting the sheet made by pillow() restores the
/// original topology (node positions move to the midpoints).
[[nodiscard]] SheetOpResult extract_sheet(const HexMesh& mesh, const DualStructure& dual, SheetId s,
                                          const SheetOpOptions& options = {});
[[nodiscard]] SheetOpResult extract_sheet(const HexMesh& mesh, SheetId s, const SheetOpOptions& options = {});

/// Chord collapse: in every hex of chord c, the two faces the chord passes through are
/// collapsed along a diagonal: the chord's first entry face's corners 0 and 2 (diagonal
/// 0) or 1 and 3 (diagonal 1) in kFaceCorners order, carried along the chord by the
/// hexes' edges parallel to it. Each diagonal's two vertices merge at its midpoint and
/// the chord's hexes are deleted; the hexes around the chord then share the faces that
/// met at the collapsed corners.
/// Valid when (else refused): the chord exists (ChordOutOfRange); it does not pass a hex
/// twice (ChordSelfIntersecting); a closed chord comes back to its first face with the
/// same diagonal (ChordTwisted); every merged class has exactly 2 vertices (two diagonals
/// of the chord touching: SelfTouching); the kernel accepts the result, some hex remains
/// and the boundary stays manifold (InvalidResult); no hex is left invalid (InvalidHexes,
/// file comment "Validity": merged vertices on a curved mesh are repaired locally; two
/// hexes glued along two faces, a doublet, cannot be and are named). For a chord ending
/// on the boundary, the boundary quads at its ends are collapsed too.
/// Postconditions: hexes - length of c. The sheet and chord counts depend on where c is:
/// for a chord of a grid not on a corner column (interior, or on a boundary face), chords
/// - 1 and sheets unchanged (the two sheets crossing along c are re-joined: each half of
/// one continues into a half of the other); collapsing a corner column of a grid along
/// the diagonal that avoids the domain corner merges its two sheets (3x3x3: sheets 9 -> 8,
/// chords 27 -> 23). The result's dual has the exact numbers.
[[nodiscard]] SheetOpResult collapse_chord(const HexMesh& mesh, const DualStructure& dual, ChordId c, int diagonal = 0,
                                           const SheetOpOptions& options = {});
[[nodiscard]] SheetOpResult collapse_chord(const HexMesh& mesh, ChordId c, int diagonal = 0,
                                           const SheetOpOptions& options = {});

}  // namespace hexdual
