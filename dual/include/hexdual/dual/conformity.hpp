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
//  * inverted: hexes with a negative scaled Jacobian (core/quality.hpp: some corner or
//    centre determinant is negative). Degenerate (zero-length edge) and NaN are not.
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
//    of it. Every vertex is counted once. (An edge midpoint of a refined hex on an edge
//    shared with an unrefined neighbour lies on that neighbour's boundary face's edge:
//    it is hanging. A face centre of a refined hex on the domain boundary is not: no
//    coarse face is there.)
//  * chords: classes of faces under "opposite in a hex" (the dual curves; on a HexMesh
//    the same classes as compute_dual's chords). dangling_chords: chords having at least
//    one end face that is an interface face. Each chord is counted ONCE, whether one or
//    both of its ends lie on interfaces; a closed chord never dangles. Both sides count:
//    at a 2x2 interface the fine chords ending on the fine faces and the coarse chord
//    ending on the coarse face all dangle.
//
// conforming = faces_over_shared == 0, orientation_conflicts == 0, no non-manifold
// boundary edge or vertex, no interface face (hence no dangling chord, no unmatched
// face), no hanging node. Inverted hexes do not make a mesh non-conforming; they are
// reported next to it (the CLI's exit status needs both).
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

  std::size_t inverted = 0;

  std::size_t interface_faces = 0;
  std::size_t patterns_2x2 = 0;  ///< coarse faces matched by 2x2 fine faces
  std::size_t patterns_3x3 = 0;
  std::size_t coincident_pairs = 0;  ///< 1x1 pairs (each pair once)
  std::size_t unmatched_faces = 0;
  std::size_t hanging_nodes = 0;

  std::size_t chords = 0;
  std::size_t dangling_chords = 0;

  // ---- the offending entities ----
  std::vector<HalfFaceId> over_shared_list;          ///< one half-face of each over-shared face
  std::vector<HalfFaceId> orientation_conflict_list;  ///< one half-face of each conflicting face
  std::vector<std::array<VertexId, 2>> nonmanifold_edge_list;  ///< lower vertex id first
  std::vector<VertexId> nonmanifold_vertex_list;
  std::vector<HexId> inverted_list;
  std::vector<VertexId> hanging_node_list;
  std::vector<HalfFaceId> unmatched_list;
  /// One interface half-face (chord end) per dangling chord, ascending.
  std::vector<HalfFaceId> dangling_chord_ends;
  /// Every coarse face with fine faces on it, by coarse half-face (1x1 pairs once,
  /// under the lower half-face).
  std::vector<FacePairing> pairings;

  [[nodiscard]] std::size_t nonmanifold_boundary() const { return nonmanifold_edges + nonmanifold_vertices; }
};

/// Checks a mesh the kernel accepted (so faces_over_shared = orientation_conflicts = 0).
/// Linear time for meshes of bounded grading.
[[nodiscard]] ConformityReport check_conformity(const HexMesh& mesh);

/// The same, with the hexes' scaled Jacobians already computed (scaled_jacobians(mesh),
/// one per hex): inverted hexes are those with a negative value, so a caller that needs
/// the values anyway (a quality table) does not compute them twice. Throws Error on a
/// size mismatch.
[[nodiscard]] ConformityReport check_conformity(const HexMesh& mesh, std::span<const double> scaled_jacobians);

/// check_conformity in two parts, for a caller that computes the scaled Jacobians while
/// the topology is checked: every check but the inverted hexes (inverted = 0, no list),
/// then record_inverted adds those. check_conformity(mesh, sj) is the two in sequence.
[[nodiscard]] ConformityReport check_conformity_topology(const HexMesh& mesh);
/// Sets r.inverted and r.inverted_list from the values (one per hex, Error otherwise).
void record_inverted(ConformityReport& r, std::span<const double> scaled_jacobians);

/// Checks a raw cell list, which need not be a valid HexMesh: faces are matched by their
/// own hashing, so faces used three or more times and orientation conflicts are counted
/// instead of refused, and all other counts are still computed (an over-shared face is
/// neither boundary nor a chord end; the chord classes pass through it).
/// For cells the kernel accepts, the report equals check_conformity(HexMesh(points, cells)).
/// Throws TopologyError (kinds IdOutOfRange, RepeatedNode) for cells that are not hexes
/// at all: a vertex id out of range, or a vertex repeated within a hex.
[[nodiscard]] ConformityReport check_cells(std::span<const Vec3> points, std::span<const HexCell> cells);

}  // namespace hexdual
