// Smoothing: moves the nodes of a hex mesh to raise its quality; the topology is untouched.
// Every command that moves existing nodes (hexdual smooth, pillow --smooth, refine --smooth,
// pillowing's back-off of flat copies, and the sheet operations' local repair through
// smooth_nodes) goes through this module.
//
// smooth() runs `iterations` rounds, each of a Laplacian pass and quality passes:
//  1. Laplacian: each free node is moved to the mean of its edge neighbours (a boundary
//     node: of its neighbours along boundary edges, a line node: of its two neighbours on
//     the line; then put back on its boundary, below), or, if that is refused, a half or a
//     quarter of the way there. A move is kept only if it lowers neither the minimum nor
//     the mean of the scaled Jacobians of the node's incident hexes.
//  2. Quality (`quality_passes` times, or until one moves nothing): for every hex whose
//     scaled Jacobian is below `optimise_below`, worst first, each of its free nodes is
//     moved by a compass search to raise the minimum scaled Jacobian of its incident
//     hexes (by the objective below). The search polls 14 directions (axes and cube diagonals; 8 in a boundary
//     plane, 2 along a line) a mean edge length long, at a step of 1/4, doubled after a
//     success (up to 1/2), halved after a failed poll down to 1e-4, at most
//     `search_evaluations` trials; after each failed poll the directions are turned by a
//     random rotation (seeded by node and pass: runs are reproducible), because a fixed
//     set stalls at the kinks of a minimum (on 22 pillowed terrain blocks the worst
//     result was 0.12 with a fixed set, 0.65 with rotations). A trial position is kept
//     if it improves, lexicographically, (a) the minimum score of the node's incident
//     hexes, which may not go down, then (b) the number of the terms the node moves that
//     lie within 1e-9 of that minimum (fewer is better). A hex's scaled Jacobian is the
//     minimum of 9 terms (quality.hpp's scaled_jacobian_terms: the centre's and one per
//     corner); the terms a node moves are, in each incident hex, the centre's and those
//     of its own corner and its three edge neighbours. Why (b): a hex with two flat (or
//     equally bad) corners whose terms no one node moves both (Table E-1's tripod, the
//     DEM notch: the nodes are free, interior) stays at the other corner's value whatever
//     one node does, so a rule asking (a) to rise refuses every move of every one of its
//     nodes; by (b) lifting one of the two corners is progress, and the next node's move
//     then raises the hex. (b) only counts terms at the minimum: a third criterion, the
//     lowest moved term above it, was tried and made results worse (the quick start's
//     pillowed block 0.7255 -> 0.7089 with a lower average, Table E-1's averages lower,
//     and the three-concave template's --smooth-all failed its checks, 19 hanging nodes).
//     Started from an inverted hex (negative scaled Jacobian) this untangles where one
//     node's moves can.
// Each kept move leaves every incident hex at or above the old minimum of those hexes,
// and no other hex changes, so the mesh minimum never goes down.
//
// The quality is Verdict's scaled Jacobian (quality.hpp). A degenerate hex (a zero-length
// edge or axis: Verdict's 1e30) counts here as worse than any inverted one (-3), so the
// smoother pulls it apart and never makes one.
//
// Boundary nodes (a node on a boundary face), classified once from the input positions:
//  - plane:  all its boundary faces planar and in one plane: slides in that plane, inside
//    the union of its input boundary faces;
//  - line:   its faces planar, in exactly two planes (a box edge): slides along their
//    intersection, between its two input neighbours on that line;
//  - surface: otherwise (faces in three or more planes, or not planar: terrain) if no feature
//    edge at the node (two boundary faces at an edge whose normals differ by more than
//    `feature_angle_degrees`): slides on its input boundary faces, every position being
//    the closest point of those faces (bilinear patches of their input corners) to the
//    proposed one. On a DEM grid's top, whose faces project onto rectangles in (x, y), a
//    moved node's z is therefore the input surface's height at its (x, y);
//  - fixed:  anything else (corners, feature curves, non-manifold boundary points).
// With BoundaryMode::Fixed every boundary node is fixed.
//
// Cost: each pass is linear in the mesh size: incident hexes come from the kernel's
// vertex -> hex CSR, neighbours from the hex corners, the worst hexes are ordered by a
// counting sort, and each node's trials are bounded (3 step lengths for the Laplacian, at
// most `search_evaluations` compass trials, each scoring the node's incident hexes once).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "hexdual/core/geometry.hpp"
#include "hexdual/core/quality.hpp"

namespace hexdual {

class HexMesh;

enum class BoundaryMode {
  Slide,  ///< boundary nodes slide on their planes, lines and surfaces (see the file comment)
  Fixed,  ///< every boundary node stays where it is
};

struct SmoothOptions {
  /// Rounds of (Laplacian pass, quality passes); >= 0. Smoothing stops early after a
  /// round that moves no node.
  int iterations = 10;
  /// Per vertex, nonzero: the node never moves. Empty: none frozen; otherwise its size
  /// must be the mesh's vertex count.
  std::vector<char> frozen;
  BoundaryMode boundary = BoundaryMode::Slide;
  /// Run the Laplacian pass (off: the quality pass alone).
  bool laplacian = true;
  /// The quality passes work on the nodes of the hexes with scaled Jacobian below this.
  double optimise_below = 0.8;
  /// Compass-search trials per node and pass (>= 1).
  int search_evaluations = 64;
  /// Quality passes per round (>= 1; fewer when one moves nothing): they only visit the
  /// hexes below optimise_below, so repeating them costs little against the Laplacian pass.
  int quality_passes = 3;
  /// Boundary edges whose two faces' normals differ by more than this are feature edges
  /// (their nodes are fixed unless they lie on two planes); in (0, 180).
  double feature_angle_degrees = 30;
};

/// Where the boundary nodes ended up (counted at the classification).
struct BoundaryCounts {
  std::size_t plane = 0, line = 0, surface = 0, fixed = 0;
};

struct SmoothReport {
  QualityTable before, after;  ///< scaled Jacobian over all hexes (quality_table)
  int iterations = 0;          ///< rounds run (fewer than asked when a round moved nothing)
  std::size_t moved = 0;       ///< distinct nodes whose position changed
  std::size_t frozen = 0;      ///< nodes frozen by the mask
  BoundaryCounts boundary;
  /// Minimum score (scaled Jacobian, degenerate = -3) before and after: after >= before.
  double min_score_before = 0, min_score_after = 0;
};

/// Smooths `mesh` in place (positions only, through points_mutable()).
/// Preconditions, each an Error naming the offending entity or option:
///   options.frozen empty or of size n_vertices(); iterations >= 0; search_evaluations >= 1;
///   quality_passes >= 1; optimise_below not NaN; feature_angle_degrees in (0, 180); every
///   coordinate finite.
/// Postconditions: topology and attributes unchanged; frozen and fixed nodes exactly where
/// they were; boundary nodes on their boundary as the file comment says;
/// report.min_score_after >= report.min_score_before (the mesh minimum scaled Jacobian does
/// not go down; with no degenerate hex, report.after.min >= report.before.min).
SmoothReport smooth(HexMesh& mesh, const SmoothOptions& options = {});

/// The nodes of the input cells that a refinement left untouched: every vertex of a hex
/// whose int32 (or float64) hex attribute "level" is 0 gets 1. Throws Error if the mesh
/// has no "level" hex attribute (of one component).
[[nodiscard]] std::vector<char> unrefined_vertices(const HexMesh& mesh);

/// Back-off of flat hexes (pillowing's placement repair): `vertices[k]` may move towards
/// `anchors[k]`. Round after round (at most max_rounds), every listed vertex of a `watched`
/// hex with scaled Jacobian below `flat` moves halfway to its anchor, as long as that
/// raises the minimum over the watched hexes; a round that does not is undone and ends it.
/// Other vertices never move. Returns the number of rounds kept.
/// Preconditions (Error): vertices and anchors of equal size, ids in range, watched hexes
/// in range.
struct BackOffOptions {
  double flat = 0.05;
  int max_rounds = 8;
};
int back_off_flat(HexMesh& mesh, std::span<const std::uint32_t> vertices, std::span<const Vec3> anchors,
                  std::span<const std::uint32_t> watched, const BackOffOptions& options = {});

/// smooth() of the nodes `free` alone (ids, duplicates ignored), every other node fixed,
/// at the cost of the hexes around them: it smooths the submesh of the hexes that have a
/// free node, the others of its nodes frozen, and writes the free nodes back. A free
/// node's hexes, neighbours and boundary faces are all in that submesh (a face at it whose
/// hex were outside would have it as a node), so each is classified and moved as smooth()
/// of the whole mesh with the other nodes frozen would (only the search's random
/// directions, seeded by node ids, differ). For the sheet operations' local repair, where
/// a whole-mesh smooth() would cost O(mesh) per round for a few nodes.
/// `options` as for smooth(), with `frozen` empty (Error otherwise); an empty `free` does
/// nothing. The report's tables are over the submesh's hexes.
/// Postconditions: only free nodes move; the minimum scaled Jacobian of the hexes around
/// them does not go down (smooth()'s guarantee on the submesh).
SmoothReport smooth_nodes(HexMesh& mesh, std::span<const std::uint32_t> free, const SmoothOptions& options = {});

}  // namespace hexdual
