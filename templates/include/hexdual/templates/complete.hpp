// Completing the missing node positions of a template table (the thesis's Appendix B and
// D tables, tools/examples/thesis-*-template.txt, print only some coordinates) from the
// mesh's topology and the block's geometry. Nothing is typed in: the method is
//
//  0. Symmetry. The three-concave template's three capstones are identical (thesis
//     Section 3.3) and the missing nodes are one capstone's: of the five axis
//     permutations of the block, the one that places the most unknown nodes at the
//     permuted position of a known node, found by the topology (symmetric_images in
//     complete.cpp: seeds are known nodes whose permuted position is a known node's, then
//     hex by hex the one hex and corner correspondence that fits), without inverting a hex
//     whose positions are all given, gives those nodes their positions; they count as
//     known from then on. The two-concave table has no such seeds: nothing is copied.
//  1. Block planes. The block is a union of axis-aligned boxes (a box for the two-concave
//     piece, a tripod of 2x2x2 pieces for the three-concave one); its faces lie on the
//     planes of the known nodes' bounding box and on the axis planes of the boundary quads
//     whose four nodes are all known.
//  2. Which plane each boundary quad lies on (a labelling of the closed boundary surface):
//     a) a quad whose known nodes lie on exactly one block plane gets it;
//     b) rounds of propagation: an unlabelled quad whose labelled neighbours across
//        non-convex boundary edges all agree (and the label fits its known nodes) takes
//        it. A boundary edge with one incident hex is convex (a box edge: a hex there with
//        two faces in one plane would be flat), one with two or more may lie inside a face;
//     c) what is left forms patches (unlabelled quads joined across non-convex edges);
//        every combination of patch labels (each a plane all the patch's known nodes lie
//        on) is scored, then every quad of a small patch separately, and the best kept.
//        The score: infinite if a vertex gets two parallel planes (opposite sides of the
//        block do not touch), two vertices the same three planes (one corner), or the
//        four nodes of a quad the same two planes (a quad on a line); 4 per convex edge
//        inside one plane; 1 per two-hex edge between two planes (a box edge split by a
//        face at 45 degrees); per boundary
//        vertex |planes - expected|, expected = 3 for a vertex in one hex (a corner), 2 in
//        two hexes (an edge), 1 otherwise (the ideal solid angle: a hex corner fills an
//        eighth of the sphere), doubled; 100 per extra connected region of a plane.
//  3. Positions. A boundary node gets the coordinates of its quads' planes (one plane: a
//     face node, two: a box-edge node, three: a corner, fully placed). Unknown nodes then
//     solve a Laplacian (Gauss-Seidel to convergence): a face node is the mean of its
//     boundary neighbours, an edge node of its neighbours on the same box edge, an
//     interior node of all its edge neighbours; known nodes stay where the table puts
//     them, planes keep their coordinates.
//  4. Untangling and smoothing, the known nodes frozen: (4a) a compass search moves each
//     completed node in its free coordinates to raise the minimum over its hexes that the
//     block's planes do not force flat (block.hpp forced_flat_hexes), which smooth()
//     cannot: a forced flat neighbour pins its minimum at 0; (4b) core smooth() with the
//     boundary nodes sliding in their planes and along their box edges (smooth.hpp),
//     which never lowers the minimum scaled Jacobian.
//  5. Optionally (smooth_all) steps 4a and 4b again with every node free but the corners.
//
// Every step is deterministic (fixed orders, smooth()'s seeded search), so the same table
// gives the same positions bit for bit.
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <vector>

#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/core/smooth.hpp"

namespace hexdual::templates {

/// An axis-aligned plane of the block: coordinate `axis` equals `value`.
struct BlockPlane {
  int axis = 0;
  double value = 0;
};

struct CompletionOptions {
  /// Absolute tolerance for "a known node lies on a plane" (table units; the tables print
  /// two decimals).
  double tolerance = 1e-6;
  /// Gauss-Seidel sweeps at most, and the convergence threshold (largest move, relative to
  /// the bounding box's diagonal).
  int laplacian_sweeps = 100000;
  double laplacian_tolerance = 1e-13;
  /// Labellings scored in step 2c at most (an Error beyond: the boundary is too ambiguous).
  std::size_t max_labellings = std::size_t{1} << 22;
  /// The untangling smooth (step 4); its `frozen` is replaced by the known nodes.
  SmoothOptions smooth;
  /// Step 0: copy positions by an axis permutation of the block where the topology allows.
  bool use_symmetry = true;
  /// Step 5: then smooth every node as step 4 does (boundary nodes in their planes and on
  /// their edges, corners fixed): the table's own positions move too.
  bool smooth_all = false;
};

struct CompletionReport {
  std::size_t by_symmetry = 0;          ///< nodes placed by step 0
  std::array<int, 3> symmetry{0, 1, 2}; ///< step 0's permutation: q[a] = p[symmetry[a]]
  std::vector<BlockPlane> planes;       ///< the block's planes (step 1), by axis and value
  std::vector<int> quad_plane;          ///< per boundary quad (in boundary_quads order): index into planes
  std::vector<std::array<std::uint32_t, 4>> boundary_quads;
  std::size_t quads_by_known = 0, quads_propagated = 0, quads_searched = 0;
  double labelling_score = 0;           ///< the score of step 2c's best labelling (0: no search)
  std::size_t completed = 0;            ///< nodes that got a position in steps 1-3 (not counting step 0's)
  /// Completed nodes by the number of planes they lie on: 0 interior, 1 face, 2 edge, 3 corner.
  std::array<std::size_t, 4> completed_by_planes{};
  QualityTable laplacian;               ///< after step 3
  SmoothReport untangle;                ///< step 4b
  SmoothReport smoothed;                ///< step 5 (before: after step 4), when smooth_all
};

/// Completes the positions of `mesh`'s vertices whose `known` entry is 0 (their input
/// coordinates are ignored; NaN is fine). Known vertices never move, unless
/// options.smooth_all (step 5), which smooths every node.
/// Errors (hexdual::Error, naming the entity): known of the wrong size, a known vertex
/// with a non-finite coordinate, no known vertex, a boundary that is not a closed
/// 2-manifold (a boundary edge not in exactly two boundary quads), a boundary quad whose
/// known nodes lie on no block plane, a labelling search over max_labellings, a known
/// vertex off the planes its quads were given, a vertex on two parallel planes.
[[nodiscard]] CompletionReport complete_positions(HexMesh& mesh, std::span<const char> known,
                                                  const CompletionOptions& options = {});

}  // namespace hexdual::templates
