// Smoothing: moves the nodes of a hex mesh to raise its quality; the topology is untouched.
// Every command that moves existing nodes (hexdual smooth, pillow --smooth, refine --smooth,
// pillowing's back-off of flat copies, and the sheet operations' local repair through
// smooth_nodes) goes through this module.
//
// smooth() runs `iterations` rounds, each of a Laplacian pass and quality passes, then a
// closing phase. A pass visits the movable nodes colour by colour: the nodes are coloured
// so that no two of one colour share a hex (greedy in id order; 8 colours on a grid), and
// the nodes of one colour, whose moves read and write disjoint hexes, are visited in
// parallel (`threads`): the result is the same, bit for bit, for any number of threads.
//  1. Laplacian: each free node is moved to the mean of its edge neighbours (a boundary
//     node: of its neighbours along boundary edges, a line node: of its two neighbours on
//     the line; then put back on its boundary, below), or, if that is refused, a half or a
//     quarter of the way there. A move is kept only if it lowers neither the minimum nor
//     the sum of the scaled Jacobians of the node's incident hexes, and makes no valid hex
//     invalid (quality.hpp's hex_validity).
//  2. Quality (`quality_passes` times, or until one moves nothing): every node of a hex
//     whose scaled Jacobian is below `optimise_below` is moved by a compass search to raise
//     the minimum scaled Jacobian of its incident hexes (by the objective below). The
//     search polls 14 directions (axes and cube diagonals; 8 in a boundary plane, 2 along
//     a line) a mean edge length long, at a step of 1/4, doubled after a success (up to
//     1/2), halved after a failed poll down to 1e-4, at most `search_evaluations` trials;
//     after each failed poll the directions are turned by a random rotation (seeded by the
//     node and the number of its moves so far: runs are reproducible), because a fixed set
//     stalls at the kinks of a minimum (on 22 pillowed terrain blocks the worst result was
//     0.12 with a fixed set, 0.65 with rotations). A trial position is kept if it makes no
//     valid hex invalid and improves, lexicographically, (a) the minimum score of the
//     node's incident hexes, which may not go down, then (b) the number of the terms the
//     node moves that lie within 1e-9 of that minimum (fewer is better), then (c) their
//     deficit: the sum, over the terms the node moves, of how far each lies below the
//     minimum + 0.03 (lower is better). A hex's scaled Jacobian is the minimum of 9 terms
//     (quality.hpp's scaled_jacobian_terms: the centre's and one per corner); the terms a
//     node moves are, in each incident hex, the centre's and those of its own corner and
//     its three edge neighbours. Why (b): a hex with two flat (or equally bad) corners
//     whose terms no one node moves both (Table E-1's tripod, the DEM notch: the nodes are
//     free, interior) stays at the other corner's value whatever one node does, so a rule
//     asking (a) to rise refuses every move of every one of its nodes; by (b) lifting one
//     of the two corners is progress, and the next node's move then raises the hex. Why
//     (c): where the worst hexes balance each other (every node at a kink of its
//     minimum), a node that cannot raise the minimum still lifts its terms just above it,
//     which gives the next node room; a third criterion counting only the lowest term
//     above the minimum was tried earlier and made results worse. The band, 0.03, was
//     chosen among 0.01-0.08 on the quick start's pillowed block and the README's concave,
//     baseline and Table E-1 cases: on the same inputs the minimum reached is as high as
//     the smoother's before this criterion and the colour order, or higher, on all but
//     three (each within 0.001), and the average higher on all but the quick start's
//     (0.99581 against 0.99585). Results move chaotically with any change of order: the
//     same algorithm with only other random rotations spreads the quick start's block
//     over 0.65-0.74. Started from an inverted hex (negative scaled Jacobian) this
//     untangles where one node's moves can.
//  3. Closing phase (after the rounds, up to as many passes as rounds were run, at most
//     10, until one moves nothing): Laplacian passes whose steps go down to 1/32 of the
//     way. Their rule keeps every local minimum, so they only raise the sum: they give back
//     the average the quality passes traded for the worst hexes.
// Each kept move leaves every incident hex at or above the old minimum of those hexes and
// every valid one valid, and no other hex changes: the mesh minimum never goes down, and
// the number of invalid hexes (QualityTable::invalid(): inverted, degenerate, undefined)
// never goes up.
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
// Cost: each pass is linear in the mesh size. Every hex's score is cached and a kept move
// computes nothing again; a trial recomputes the terms of the node's hexes in one
// vectorised loop (the compass search: its first terms one at a time, most trials failing
// there), with the operations of scaled_jacobian_terms, so the cache holds exactly the
// values scaled_jacobian() gives. A node's pass is a function of the positions of the
// nodes of its hexes, so a node whose last Laplacian trial or search found nothing, none of
// whose hexes changed since, is skipped (it would find nothing again); a search that no
// position can win (the minimum at a term the node does not move, none of its own terms
// within 0.03 of it) is not run. Measured (tools/bench/bench_smooth.cpp): docs/performance.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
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
  /// Threads (>= 1; more than the hardware has are not started): the nodes of one colour
  /// are visited in parallel. The result is the same, bit for bit, for any value.
  int threads = 2;
  /// Called on the calling thread with the fraction done, in [0, 1] (progress reporting).
  std::function<void(double)> progress;
};

/// Where the boundary nodes ended up (counted at the classification).
struct BoundaryCounts {
  std::size_t plane = 0, line = 0, surface = 0, fixed = 0;
};

/// Where one smooth() call's time went, in seconds (for profiling: the benchmark prints them).
/// wall: elapsed time of each phase; cpu: the calling thread's CPU time in it (with several
/// threads, wall - cpu is about the time the calling thread waited for the others; a phase
/// whose cpu is about its wall on 2 threads is serial or the calling thread's share of it).
struct SmoothPhaseTimes {
  double setup = 0;      ///< classification, neighbour lists, colouring, first scores, table
  double laplacian = 0;  ///< the rounds' Laplacian passes
  double quality = 0;    ///< the rounds' quality passes
  double closing = 0;    ///< the closing phase
  double finish = 0;     ///< the table after, the moved count
};

struct SmoothReport {
  QualityTable before, after;  ///< scaled Jacobian over all hexes (quality_table)
  int iterations = 0;          ///< rounds run (fewer than asked when a round moved nothing)
  std::size_t moved = 0;       ///< distinct nodes whose position changed
  std::size_t frozen = 0;      ///< nodes frozen by the mask
  BoundaryCounts boundary;
  /// Minimum score (scaled Jacobian, degenerate = -3) before and after: after >= before.
  double min_score_before = 0, min_score_after = 0;
  SmoothPhaseTimes wall, cpu;  ///< per phase: elapsed time, the calling thread's CPU time
};

/// Smooths `mesh` in place (positions only, through points_mutable()).
/// Preconditions, each an Error naming the offending entity or option:
///   options.frozen empty or of size n_vertices(); iterations >= 0; search_evaluations >= 1;
///   quality_passes >= 1; optimise_below not NaN; feature_angle_degrees in (0, 180);
///   threads >= 1; every coordinate finite.
/// Postconditions: topology and attributes unchanged; frozen and fixed nodes exactly where
/// they were; boundary nodes on their boundary as the file comment says; every coordinate
/// finite; every hex valid before (hex_validity) valid after, so
/// report.after.invalid() <= report.before.invalid();
/// report.min_score_after >= report.min_score_before (the mesh minimum scaled Jacobian does
/// not go down; with no zero-length hex (Verdict's 1e30), report.after.min >=
/// report.before.min); the result is the same, bit for bit, for every options.threads.
/// options.progress, if set, is called on the calling thread with fractions that do not
/// decrease, the last 1.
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
