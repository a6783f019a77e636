// The conformity checker: is a hex mesh a conforming mesh of its domain, and if not,
// where does it fail? Works on any input, including non-conforming meshes (hanging
// nodes against 2x2 / 3x3 patches of fine faces) and cell lists the kernel refuses
// (a face used three times, neighbours with opposite node order).
//
// What is counted (the contract; every count is over distinct entities):
//
//  * faces_over_shared: faces (sets of 4 vertex ids with the same diagonals) used by
//    three or more hexes. Only check_cells can see them: a HexMesh never has any.
//  * orientation_conflicts: faces used by exactly two hexes that both list the face in
//    the same cyclic order (one of the two hexes is mirrored). check_cells only.
//  * The boundary surface: every face used by exactly one hex. All of them, including
//    the two sides of a non-conforming interface, which ARE boundary faces of the mesh
//    as a cell complex.
//      nonmanifold_edges: edges of boundary faces lying in a number of boundary faces
//        other than 2;
//      nonmanifold_vertices: vertices of boundary faces whose boundary faces do not form
//        one closed fan (the link "previous corner - next corner" of the boundary faces
//        at the vertex is not a single cycle);
//      boundary_euler: V - E + F of the boundary quads (V, E = vertices and edges of
//        boundary faces); boundary_components: connected components of the boundary
//        faces (faces sharing a vertex are connected).
//    The same two numbers are given for the domain boundary (boundary faces minus the
//    interface faces): for a grid with an interior hex refined 1-to-8 the whole
//    boundary has chi = -2 (outer sphere + cavity sphere + refined block's sphere,
//    the last two sharing 8 vertices) but the domain boundary is the outer sphere, chi 2.
//  * The hexes' validity, core's one notion (core/quality.hpp: hex_validity of the scaled
//    Jacobian): inverted (below -kFlatTolerance: some corner's or the centre's Jacobian is
//    negative), degenerate (within kFlatTolerance of 0: a flat corner; or Verdict's 1e30: a
//    zero-length edge or principal axis) and undefined (NaN: a node without coordinates,
//    as in a thesis node table). Each hex is in one list at most.
//  * collapsed_edges: pairs of distinct vertices of one hex at one position (squared
//    distance <= kVerdictDblMin, the length Verdict counts as zero): the two ends of a
//    zero-length edge, or two corners of a hex that no edge joins (a collapsed face or body
//    diagonal). Each pair once, with the lowest hex that has both. An edge's or a face
//    diagonal's two ends at one point make the hex degenerate or inverted; a body
//    diagonal's can coincide in a hex whose scaled Jacobian is positive (its nine terms do
//    not see it), which is why the pairs are found from the positions. Found with the
//    validity (check_conformity, check_cells; record_validity with the mesh).
//  * Non-conforming interfaces, found geometrically (hash grid on boundary vertex
//    positions, cell size the mean boundary edge length, so the search is linear for
//    meshes of bounded grading). A boundary face G is a fine face of a boundary face F
//    (the coarse face) when G != F, all 4 vertices of G lie on the closed bilinear patch
//    of F (within 1e-6 of F's longest edge) and G faces F (their normals are opposite).
//    The fine faces of F form a pattern:
//      2x2 or 3x3: exactly k*k fine faces, each one cell of the k x k lattice of F's
//        (u,v) parameters, together covering F;
//      1x1 ("coincident"): one fine face with the positions of F's corners but other
//        vertex ids (duplicated nodes: two blocks touching without sharing nodes);
//      anything else is no pattern (pairing.pattern = 0). A face F on whose interior
//    lies a vertex of a facing boundary face G that is not wholly on F is a partial
//    overlap.
//    interface_faces: boundary faces that are the coarse or a fine face of some pairing,
//    or a side of a partial overlap. The others are the domain boundary.
//    unmatched_faces: interface faces that are not the coarse or a fine face of a
//    1x1, 2x2 or 3x3 pattern, or that are a side of a partial overlap.
//  * hanging_nodes: boundary vertices lying in the relative interior of a boundary face,
//    or in the relative interior of an edge of a boundary face, without being a vertex
//    of it. Every vertex is counted once. A vertex at the position of a corner of the face
//    (squared distance <= kVerdictDblMin) is at that corner, not inside, even where the
//    face is degenerate (a zero-length edge makes its bilinear patch's parameters along
//    that edge arbitrary); and the vertices of a collapsed edge are never hanging nodes:
//    they are reported as the collapsed edge. A hanging node has a boundary face facing
//    the face it lies on (normals opposite: a fine face of an interface, or a side of a
//    partial overlap). (An edge midpoint of a refined hex on an edge shared with an
//    unrefined neighbour lies on that neighbour's boundary face's edge: it is hanging. A
//    face centre of a refined hex on the domain boundary is not: no coarse face is there.)
//  * boundary_contacts: the other boundary vertices lying on a boundary face (as above)
//    that are not a vertex of it: none of their boundary faces faces it, so the boundary
//    touches or crosses itself there (as where a pillow's new layer folds against a
//    curved boundary). Each vertex is a hanging node or a contact, not both.
//  * chords: classes of faces under "opposite in a hex" (the dual curves; on a HexMesh
//    the same classes as compute_dual's chords). dangling_chords: chords having at least
//    one end face that is an interface face. Each chord is counted ONCE, whether one or
//    both of its ends lie on interfaces; a closed chord never dangles. Both sides count:
//    at a 2x2 interface the fine chords ending on the fine faces and the coarse chord
//    ending on the coarse face all dangle.
//
// conforming = faces_over_shared == 0, orientation_conflicts == 0, no non-manifold
// boundary edge or vertex, no interface face (hence no dangling chord, no unmatched
// face), no hanging node, no boundary contact. Invalid hexes (inverted, degenerate) and collapsed edges do not
// make a mesh non-conforming; they are reported next to it (the CLI's exit status needs
// both: `hexdual check` exits 0 only for a conforming mesh with no inverted or degenerate
// hex and no collapsed edge).
//
// Lists hold every offending entity (ascending), named so that both entry points can
// fill them: half-face ids 6*hex+local_face for faces, vertex ids, hex ids.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "hexdual/core/handles.hpp"
#include "hexdual/core/hex_mesh.hpp"

namespace hexdual {

/// One coarse face and the fine faces lying on it.
struct FacePairing {
  HalfFaceId coarse;
  /// 1 (coincident), 2 (2x2), 3 (3x3), or 0 when the fine faces form no such pattern.
  int pattern = 0;
  std::vector<HalfFaceId> fine;  ///< ascending
};

/// Two distinct vertices of one hex at one position (see collapsed_edges above).
struct CollapsedEdge {
  std::array<VertexId, 2> vertices;  ///< lower id first
  HexId hex;                         ///< the lowest hex that has both as corners
  bool edge = true;                  ///< an edge of that hex (false: two corners no edge joins)
};

struct ConformityReport {
  bool conforming = false;

  std::size_t hexes = 0;
  std::size_t vertices = 0;
  std::size_t boundary_faces = 0;  ///< faces used by exactly one hex

  std::size_t faces_over_shared = 0;
  std::size_t orientation_conflicts = 0;

  std::size_t nonmanifold_edges = 0;
  std::size_t nonmanifold_vertices = 0;
  std::int64_t boundary_euler = 0;
  std::size_t boundary_components = 0;
  std::int64_t domain_boundary_euler = 0;
  std::size_t domain_boundary_components = 0;

  std::size_t inverted = 0;    ///< HexValidity::Inverted
  std::size_t degenerate = 0;  ///< HexValidity::Degenerate (flat, or a zero-length vector)
  std::size_t undefined = 0;   ///< HexValidity::Undefined (NaN: nodes without coordinates)
  std::size_t collapsed_edges = 0;

  std::size_t interface_faces = 0;
  std::size_t patterns_2x2 = 0;  ///< coarse faces matched by 2x2 fine faces
  std::size_t patterns_3x3 = 0;
  std::size_t coincident_pairs = 0;  ///< 1x1 pairs (each pair once)
  std::size_t unmatched_faces = 0;
  std::size_t hanging_nodes = 0;
  std::size_t boundary_contacts = 0;

  std::size_t chords = 0;
  std::size_t dangling_chords = 0;

  // ---- the offending entities ----
  std::vector<HalfFaceId> over_shared_list;          ///< one half-face of each over-shared face
  std::vector<HalfFaceId> orientation_conflict_list;  ///< one half-face of each conflicting face
  std::vector<std::array<VertexId, 2>> nonmanifold_edge_list;  ///< lower vertex id first
  std::vector<VertexId> nonmanifold_vertex_list;
  std::vector<HexId> inverted_list;
  std::vector<HexId> degenerate_list;
  std::vector<HexId> undefined_list;
  /// Ascending by vertex pair.
  std::vector<CollapsedEdge> collapsed_edge_list;
  std::vector<VertexId> hanging_node_list;
  std::vector<VertexId> boundary_contact_list;
  std::vector<HalfFaceId> unmatched_list;
  /// One interface half-face (chord end) per dangling chord, ascending.
  std::vector<HalfFaceId> dangling_chord_ends;
  /// Every coarse face with fine faces on it, by coarse half-face (1x1 pairs once,
  /// under the lower half-face).
  std::vector<FacePairing> pairings;

  [[nodiscard]] std::size_t nonmanifold_boundary() const { return nonmanifold_edges + nonmanifold_vertices; }
  /// Hexes that are not valid (inverted, degenerate or undefined).
  [[nodiscard]] std::size_t invalid() const { return inverted + degenerate + undefined; }
};

/// Checks a mesh the kernel accepted (so faces_over_shared = orientation_conflicts = 0).
/// Linear time for meshes of bounded grading.
[[nodiscard]] ConformityReport check_conformity(const HexMesh& mesh);

/// The same, with the hexes' scaled Jacobians already computed (scaled_jacobians(mesh),
/// one per hex): the hexes' validity is read from them (hex_validity), so a caller that
/// needs the values anyway (a quality table) does not compute them twice. Throws Error on
/// a size mismatch.
[[nodiscard]] ConformityReport check_conformity(const HexMesh& mesh, std::span<const double> scaled_jacobians);

/// check_conformity in two parts, for a caller that computes the scaled Jacobians while
/// the topology is checked: every check but the hexes' validity and the collapsed edges
/// (inverted, degenerate, undefined, collapsed_edges = 0, no lists), then record_validity
/// adds them. check_conformity(mesh, sj) is check_conformity_topology and
/// record_validity(r, mesh, sj) in sequence.
[[nodiscard]] ConformityReport check_conformity_topology(const HexMesh& mesh);
/// Sets the validity counts and lists (inverted, degenerate, undefined) from the values,
/// one per hex (Error otherwise), by hex_validity. Collapsed edges need the positions:
/// this form leaves them out (the hot path of a caller that wants the counts only).
void record_validity(ConformityReport& r, std::span<const double> scaled_jacobians);
/// The same, and the collapsed edges of `mesh` (the mesh r was made from), whose vertices
/// then leave the hanging nodes and boundary contacts (`conforming` follows).
void record_validity(ConformityReport& r, const HexMesh& mesh, std::span<const double> scaled_jacobians);
/// Former name of record_validity (refine/ still calls it); the same function.
inline void record_inverted(ConformityReport& r, std::span<const double> scaled_jacobians) {
  record_validity(r, scaled_jacobians);
}

/// Checks a raw cell list, which need not be a valid HexMesh: faces are matched by their
/// own hashing, so faces used three or more times and orientation conflicts are counted
/// instead of refused, and all other counts are still computed (an over-shared face is
/// neither boundary nor a chord end; the chord classes pass through it).
/// For cells the kernel accepts, the report equals check_conformity(HexMesh(points, cells)).
/// Throws TopologyError (kinds IdOutOfRange, RepeatedNode) for cells that are not hexes
/// at all: a vertex id out of range, or a vertex repeated within a hex.
[[nodiscard]] ConformityReport check_cells(std::span<const Vec3> points, std::span<const HexCell> cells);

}  // namespace hexdual
