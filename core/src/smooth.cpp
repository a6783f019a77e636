// Smoothing (smooth.hpp): a guarded Laplacian pass and a compass-search pass that
// improves the lexicographic objective of smooth.hpp (minimum scaled Jacobian, then the
// number of the node's terms at it) around each node of the worst hexes, with boundary
// nodes kept on their input boundary; and pillowing's back-off of flat copies.
//
// How it is fast (every piece changes the cost, none the rule a move is kept by, nor a bit
// of any result: tools/dev/smooth_digest.sh compares two builds' outputs):
//  - Cached scores: every hex's score (scaled Jacobian, degenerate = -3) is kept and
//    refreshed from the values a kept trial computed, so a kept move computes nothing
//    again. Every term is computed with the operations of scaled_jacobian_terms.hpp, the
//    definitions quality.cpp uses, so a cached score is bitwise scaled_jacobian() (tested).
//    The terms themselves are not kept (72 bytes a hex, read from memory at every visit,
//    cost more than they saved): a trial computes all 9 of each hex, the 4 the node does
//    not move with the same bits at every position, and the compass search computes them at
//    the node's position when it loads its star.
//  - Batched trials: a node's star (its incident hexes) is loaded once per visit, the
//    points of its hexes in groups of 8 lanes (HexBlock), and a trial puts the node at its
//    position in each and computes all their terms in one vectorised loop (terms_of_block:
//    AVX-512, AVX2 or SSE2 builds, no fused multiply-add, so the same bits; each edge's
//    squared length once for the two corners that share it). A hex's 9 terms cost little
//    more than the 5 the node moves, without a gather of which 5.
//  - The compass search's trials mostly fail at their first or second term: it computes
//    its first 4 terms one at a time, the lowest first, from values fixed for the visit
//    (StarHex: the centre axes' partial sums in centre_axes' order of addition), and the
//    rest, if they pass, in one batch; the term that failed moves to the front.
//  - The Laplacian's shorter steps: a step that failed names a failing term (the lowest
//    moved term of the first hex that fails); the next step computes that term alone
//    first (one_term_fails, the same bits) and, if it fails again, as it mostly does, the
//    step fails without its batch.
//  - Exact skips: a node's pass is a function of the positions of the nodes of its hexes
//    (its search's random rotations are seeded by the node and its own move count). A node
//    whose last Laplacian trial or search found nothing, and none of whose hexes changed
//    since, would find nothing again: it is skipped. A search also stops (or is not
//    started) when no position can beat the current one: the minimum lies at a term the
//    node does not move and none of its own terms is at it.
//  - Boundary constraints from data made once: each boundary face's corners, box and edge
//    lengths (once per face, however many of its nodes slide), and per sliding node and
//    face the face's convexity in the node's plane. A surface node's projection (the closest point of its patches, Gauss-Newton of
//    up to 24 steps per patch: a chain of dependent divisions, a third of the time on curved
//    meshes) runs up to 4 (patch, point) pairs at once in vector lanes, each lane with the
//    scalar operations (the same bits); the points a pass may try next are projected
//    together (a Laplacian's step lengths, four of a poll's directions); the rule that
//    picks the patch (nearest box first) is replayed on the computed points. (A prism
//    bound per patch, to compute fewer, cost more in fresh pages than it saved.)
//  - Colours: the movable nodes are coloured so that no two nodes of one colour share a
//    hex (greedy, in id order: 8 colours on a grid). A pass visits the colours in turn; the
//    nodes of one colour read and write disjoint hexes, so they are visited in parallel and
//    the result is the same, bit for bit, for any number of threads. Not each colour whole,
//    though (that streamed every hex's data from memory once per colour): in tiles of node
//    ids, a colour's tile once the lower colours' tiles it shares hexes with are done, so the
//    colours follow each other a few tiles apart over the mesh (sweep), in an order every
//    pair of nodes sharing a hex sees as colour by colour. The setup (the
//    classification, the neighbour lists, the scores) runs in parallel chunks too, and the
//    greedy colouring, sequential by nature, beside them.
//  - Prefetches: a pass fetches the next nodes' lists and, a few nodes later, what they
//    point to (the Laplacian: the stars' corners, scores and stamps, the neighbours'
//    points; the quality pass: the scores only, most of its nodes being skipped).
//  - Memory: the per-node, per-hex and boundary arrays come from one arena (huge pages when
//    large): a fresh 4 KiB page costs a fault, about 10 us on the project's virtual machine.
#include "hexdual/core/smooth.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <numbers>
#include <optional>
#include <string>
#include <thread>
#include <utility>

#include <time.h>

#include "hexdual/core/detail/huge_alloc.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/hex_tables.hpp"
#include "scaled_jacobian_terms.hpp"

namespace hexdual {

namespace {

/// The smoother's per-node and per-hex arrays: on 2 MiB pages, and warm when a block
/// released by an earlier array is reused (core/memory.hpp).
template <class T>
using BigVec = detail::BigVector<T>;
/// The same, not initialised by resize (arrays the smoother fills whole before reading).
template <class T>
using BigBuf = detail::BigBuffer<T>;

constexpr double kDegenerateScore = -3;

/// Terms of the scaled Jacobian within this of a node's local minimum count as at it (flat
/// corners of templates come out as 0 or as rounding noise of either sign).
constexpr double kTie = 1e-9;

/// The band above a node's local minimum whose terms the objective's third part counts
/// (smooth.hpp: the deficit). Chosen by measurement (smooth.hpp).
constexpr double kNearMin = 0.03;

/// The closing phase (smooth.hpp): at most this many Laplacian passes, each trying steps of
/// 1, 1/2, ..., 1/32 of the way to the mean.
constexpr int kClosingLaplacianPasses = 10;
constexpr int kClosingLaplacianSteps = 6;  // <= Smoother::kMaxProjected

/// A term's value for the smoother: sj::term_value with kDegenerateScore where a vector has
/// zero length (Verdict's 1e30 for the whole hex) or the term is NaN. A hex's score is the
/// minimum of its 9 values: its scaled Jacobian, with a degenerate hex below every real
/// value (terms lie in [-1, 1]).
inline double term_value(double ax, double ay, double az, double bx, double by, double bz, double cx, double cy,
                         double cz) {
  return sj::term_value(ax, ay, az, bx, by, bz, cx, cy, cz, kDegenerateScore);
}

bool finite(Vec3 p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

/// The moved terms of one incident hex, in the order of the star's arrays: the centre's,
/// then the moved corners' (kCornerSplit[c].moved).
constexpr std::size_t kMovedTerms = 5;

/// The terms terms_of_block gives per hex: the centre's at 0, corner c's at 1 + c.
constexpr std::size_t kBlockTerms = 9;

/// For a node at corner c: the corners whose terms it moves (c and its three edge
/// neighbours) and the four it does not (the face diagonals' and the opposite one).
struct CornerSplit {
  std::array<std::uint8_t, 4> moved{}, fixed{};
};
constexpr std::array<CornerSplit, 8> make_corner_splits() {
  std::array<CornerSplit, 8> s{};
  for (int c = 0; c < 8; ++c) {
    bool is_moved[8] = {};
    is_moved[c] = true;
    for (int a = 0; a < 3; ++a) is_moved[hex::corner_along(c, a)] = true;
    s[static_cast<std::size_t>(c)].moved[0] = static_cast<std::uint8_t>(c);
    for (int a = 0; a < 3; ++a) s[static_cast<std::size_t>(c)].moved[static_cast<std::size_t>(a) + 1] = static_cast<std::uint8_t>(hex::corner_along(c, a));
    int f = 0;
    for (int k = 0; k < 8; ++k)
      if (!is_moved[k]) s[static_cast<std::size_t>(c)].fixed[static_cast<std::size_t>(f++)] = static_cast<std::uint8_t>(k);
  }
  return s;
}
constexpr auto kCornerSplit = make_corner_splits();

/// Where a node at corner c enters the vectors of the 5 terms it moves, so that the compass
/// search rebuilds one term at a trial position p from values fixed for the visit (the
/// star's StarHex) with the operations of sj::centre_axes and sj::corner_vectors:
///  - its own term's vectors are nb[t] - p, t = 0..2, to the corners nb (its kCornerTriples);
///  - the term of its neighbour along axis a (kCornerSplit[c].moved[1 + a]) has one vector
///    p - nb[slot_nb[a]], at position slot_pos[a]; its other two do not involve p;
///  - centre axis a is a sum of 4 edge vectors (sj::kCentreEdges[a]), one of them at p: edge
///    axis_edge[a], p - nb[axis_nb[a]] if p is its head (axis_head[a]), else nb[axis_nb[a]] - p.
struct CornerLayout {
  std::array<std::uint8_t, 3> nb{}, slot_nb{}, slot_pos{}, axis_edge{}, axis_nb{};
  std::array<bool, 3> axis_head{};
};
constexpr std::array<CornerLayout, 8> make_corner_layouts() {
  std::array<CornerLayout, 8> out{};
  for (std::size_t c = 0; c < 8; ++c) {
    CornerLayout& l = out[c];
    const auto& own = sj::kCornerTriples[c];
    const auto index_of = [&](int corner) {
      for (std::size_t t = 0; t < 3; ++t)
        if (own[t + 1] == corner) return static_cast<std::uint8_t>(t);
      return std::uint8_t{255};
    };
    for (std::size_t t = 0; t < 3; ++t) l.nb[t] = static_cast<std::uint8_t>(own[t + 1]);
    for (std::size_t a = 0; a < 3; ++a) {
      const int m = kCornerSplit[c].moved[a + 1];
      l.slot_nb[a] = index_of(m);
      const auto& theirs = sj::kCornerTriples[static_cast<std::size_t>(m)];
      for (std::size_t pos = 0; pos < 3; ++pos)
        if (theirs[pos + 1] == static_cast<int>(c)) l.slot_pos[a] = static_cast<std::uint8_t>(pos);
      const auto& edges = sj::kCentreEdges[a];
      for (std::size_t e = 0; e < 4; ++e)
        if (edges[e][0] == static_cast<int>(c) || edges[e][1] == static_cast<int>(c)) {
          l.axis_edge[a] = static_cast<std::uint8_t>(e);
          l.axis_head[a] = edges[e][0] == static_cast<int>(c);
          l.axis_nb[a] = index_of(l.axis_head[a] ? edges[e][1] : edges[e][0]);
        }
    }
  }
  return out;
}
constexpr auto kCornerLayout = make_corner_layouts();
// Every corner's neighbours along the axes are its term's three corners, each once.
static_assert([] {
  for (const CornerLayout& l : kCornerLayout)
    for (std::size_t a = 0; a < 3; ++a)
      if (l.slot_nb[a] > 2 || l.axis_nb[a] > 2) return false;
  return true;
}());

/// x + kNoTerm == x for every double x (-0 + -0 = -0, +0 + -0 = +0): the identity that
/// pads a centre axis's fixed partial sums (StarHex) to three.
constexpr Vec3 kNoTerm{-0.0, -0.0, -0.0};

/// v at least n long (never shorter: what lies past a star's size is not read).
template <class V>
void grow(V& v, std::size_t n) {
  if (v.size() < n) v.resize(n);
}

/// Hexes' points in groups of kLanes hexes (structure of arrays within a group), for
/// computing the terms of many hexes in one vectorised loop: coordinate a (x, y, z) of corner
/// k of hex j at data[(j / kLanes) * kGroup + (8 a + k) * kLanes + j % kLanes]. The lanes of
/// the last group past the count hold what an earlier use left (finite coordinates or
/// zeros): their terms are computed and not read.
struct HexBlock {
  static constexpr std::size_t kLanes = 8, kGroup = 24 * kLanes;
  std::vector<double> data;
  std::size_t groups = 0;
  void reserve_for(std::size_t count) {
    groups = (count + kLanes - 1) / kLanes;
    if (data.size() < groups * kGroup) data.resize(groups * kGroup);
  }
  /// Where hex j's coordinates are: x of corner k at [k * kLanes], y at [(8 + k) * kLanes], z at [(16 + k) * kLanes].
  [[nodiscard]] double* lane(std::size_t j) { return data.data() + (j / kLanes) * kGroup + j % kLanes; }
  [[nodiscard]] const double* lane(std::size_t j) const { return data.data() + (j / kLanes) * kGroup + j % kLanes; }
  void set(std::size_t j, std::size_t k, Vec3 p) {
    double* l = lane(j);
    l[k * kLanes] = p.x, l[(8 + k) * kLanes] = p.y, l[(16 + k) * kLanes] = p.z;
  }
  [[nodiscard]] Vec3 get(std::size_t j, std::size_t k) const {
    const double* l = lane(j);
    return {l[k * kLanes], l[(8 + k) * kLanes], l[(16 + k) * kLanes]};
  }
};

/// The local edge of corner c's vector i (to sj::kCornerTriples[c][1 + i]), and whether
/// (c, i) is the edge's first use in corner order (where terms_of_block computes its
/// squared length).
constexpr auto kCornerEdge = [] {
  std::array<std::array<std::size_t, 3>, 8> t{};
  for (std::size_t c = 0; c < 8; ++c)
    for (std::size_t i = 0; i < 3; ++i)
      t[c][i] = static_cast<std::size_t>(hex::edge_between(static_cast<int>(c), sj::kCornerTriples[c][i + 1]));
  return t;
}();
constexpr auto kCornerEdgeFirst = [] {
  std::array<std::array<bool, 3>, 8> first{};
  std::array<bool, 12> seen{};
  for (std::size_t c = 0; c < 8; ++c)
    for (std::size_t i = 0; i < 3; ++i) {
      first[c][i] = !seen[kCornerEdge[c][i]];
      seen[kCornerEdge[c][i]] = true;
    }
  return first;
}();

/// The terms out of terms_of_block, in its groups: term i (the centre's at 0, corner c's at
/// 1 + c) of hex j at (j / kLanes) * 9 kLanes + i kLanes + j % kLanes.
[[nodiscard]] inline std::size_t block_term(std::size_t j, std::size_t i) {
  return (j / HexBlock::kLanes) * 9 * HexBlock::kLanes + i * HexBlock::kLanes + j % HexBlock::kLanes;
}

/// The 9 terms of the hexes of a block's first `groups` groups into out (block_term), with
/// the operations of sj::centre_axes, sj::corner_vectors and sj::term_value, so the bits of
/// scaled_jacobian_terms. The loop over a group's lanes is vectorised; also an AVX2 build of
/// it, chosen at load time where the processor has it: the same operations on four lanes
/// instead of two (no FMA: the same bits).
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__) && !defined(HEXDUAL_NO_CLONES)
__attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
#endif
void terms_of_block(const HexBlock& b, std::size_t groups, double* __restrict out) {
  constexpr std::size_t L = HexBlock::kLanes;
  for (std::size_t g = 0; g < groups; ++g) {
    const double* __restrict const d = b.data.data() + g * HexBlock::kGroup;
    double* __restrict const o = out + g * 9 * L;
#if defined(__GNUC__) && !defined(__clang__)  // clang has no ivdep (it warns); restrict says it
#pragma GCC ivdep
#endif
    for (std::size_t l = 0; l < L; ++l) {
      HexPoints p;
#pragma GCC unroll 8
      for (std::size_t k = 0; k < 8; ++k) p[k] = {d[k * L + l], d[(8 + k) * L + l], d[(16 + k) * L + l]};
      const auto ax = sj::centre_axes(p);
      o[l] = term_value(ax[0].x, ax[0].y, ax[0].z, ax[1].x, ax[1].y, ax[1].z, ax[2].x, ax[2].y, ax[2].z);
      // A corner's vectors are its three edges, each shared with the corner at its other end
      // (reversed there: the same squares), so each edge's squared length is computed once.
      std::array<double, 12> len{};
#pragma GCC unroll 8
      for (std::size_t c = 0; c < 8; ++c) {
        const auto w = sj::corner_vectors(p, static_cast<int>(c));
#pragma GCC unroll 3
        for (std::size_t i = 0; i < 3; ++i)
          if (kCornerEdgeFirst[c][i]) len[kCornerEdge[c][i]] = sj::squared_length(w[i].x, w[i].y, w[i].z);
        o[(1 + c) * L + l] = sj::term_value_lengths(w[0].x, w[0].y, w[0].z, w[1].x, w[1].y, w[1].z, w[2].x, w[2].y, w[2].z,
                                                    len[kCornerEdge[c][0]], len[kCornerEdge[c][1]], len[kCornerEdge[c][2]],
                                                    kDegenerateScore);
      }
    }
  }
}

/// The quality pass's objective at a node, compared lexicographically (smooth.hpp): the
/// minimum score of its incident hexes (higher is better), then how many of the terms it
/// moves are within kTie of that minimum (fewer is better), then their deficit: the sum
/// over the terms it moves of how far each lies below the minimum + kNearMin (lower is
/// better).
struct Objective {
  double min = HUGE_VAL;
  std::size_t at_min = 0;
  double deficit = 0;
};

/// a strictly better than b.
bool better(const Objective& a, const Objective& b) {
  if (a.min != b.min) return a.min > b.min;
  if (a.at_min != b.at_min) return a.at_min < b.at_min;
  return a.deficit < b.deficit;
}

Vec3 unit(Vec3 v) {
  const double n = norm(v);
  return n > 0 ? (1.0 / n) * v : v;
}

/// Two unit vectors spanning the plane normal to the unit vector n. For an axis normal
/// they are exact axes (so sliding in x = 0 keeps x exactly 0).
std::array<Vec3, 2> tangent_basis(Vec3 n) {
  int axis = 0;
  for (int i = 1; i < 3; ++i)
    if (std::fabs(n[i]) < std::fabs(n[axis])) axis = i;
  Vec3 e{};
  e[axis] = 1;
  const Vec3 t1 = unit(cross(n, e));
  return {t1, cross(n, t1)};
}

Vec3 bilinear(const std::array<Vec3, 4>& q, double u, double v) {
  return (1 - u) * (1 - v) * q[0] + u * (1 - v) * q[1] + u * v * q[2] + (1 - u) * v * q[3];
}

/// A point of the bilinear patch q (corners in face order) close to p: Gauss-Newton on
/// (u, v) from (1/2, 1/2), clamped to the unit square, at most 24 steps, until a step moves
/// (u, v) by less than 1e-15 (or the normal matrix is singular). Returns (u, v); the point
/// is bilinear(q, u, v), always a point of the patch. One step's operations, per lane of
/// closest_on_bilinears (which must give the same bits: the same expressions, and no
/// fused multiply-add in this file).
struct PatchParam {
  double u = 0.5, v = 0.5;
  bool active = true;  // still iterating
};
[[gnu::always_inline]] inline void gauss_newton_step(const std::array<Vec3, 4>& q, Vec3 e10, Vec3 e23, Vec3 e30, Vec3 e21,
                                                     Vec3 p, PatchParam& s) {
  const double u = s.u, v = s.v;
  const Vec3 r = bilinear(q, u, v) - p;
  const Vec3 su = (1 - v) * e10 + v * e23;
  const Vec3 sv = (1 - u) * e30 + u * e21;
  const double a = dot(su, su), b = dot(su, sv), c = dot(sv, sv);
  const double g1 = dot(su, r), g2 = dot(sv, r);
  const double det = a * c - b * b;
  const bool ok = det > 1e-300;
  const double un = std::clamp(u - (c * g1 - b * g2) / det, 0.0, 1.0);
  const double vn = std::clamp(v - (a * g2 - b * g1) / det, 0.0, 1.0);
  const bool done = std::fabs(un - u) + std::fabs(vn - v) < 1e-15;
  // Where det is not positive the step is not taken (the division's value is not used).
  const bool take = s.active && ok;
  s.u = take ? un : u;
  s.v = take ? vn : v;
  s.active = take && !done;
}
constexpr int kGaussNewtonSteps = 24;

/// closest_on_bilinear's (u, v) for kPatchLanes (patch, point) pairs at once (q[l], p[l];
/// the caller pads with copies and does not read their results): each lane runs gauss_newton_step's
/// operations exactly, written out on coordinates (structure of arrays) so that the loop
/// over the lanes vectorises (a lane that stopped keeps its values), so each result has
/// closest_on_bilinear's bits. One patch's steps form a chain of dependent operations: the
/// lanes run in that chain's time.
constexpr std::size_t kPatchLanes = 4;
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__) && !defined(HEXDUAL_NO_CLONES)
__attribute__((target_clones("avx2", "default")))
#endif
void closest_on_bilinears(const std::array<const std::array<Vec3, 4>*, kPatchLanes>& q,
                          const std::array<Vec3, kPatchLanes>& p, std::array<PatchParam, kPatchLanes>& out) {
  // GCC's vector extensions: each operation is the IEEE operation lane by lane.
  using V = double __attribute__((vector_size(8 * kPatchLanes)));
  using M = std::int64_t __attribute__((vector_size(8 * kPatchLanes)));
  // Per lane: the corners' coordinates, e10, e23, e30, e21 (as closest_on_bilinear).
  V qc[4][3], e[4][3], px, py, pz;
  for (std::size_t l = 0; l < kPatchLanes; ++l) {
    px[l] = p[l].x;
    py[l] = p[l].y;
    pz[l] = p[l].z;
    const auto& x = *q[l];
    const Vec3 d[4] = {x[1] - x[0], x[2] - x[3], x[3] - x[0], x[2] - x[1]};
    for (std::size_t k = 0; k < 4; ++k)
      for (int a = 0; a < 3; ++a) {
        qc[k][a][l] = x[k][a];
        e[k][a][l] = d[k][a];
      }
  }
  const V one = V{} + 1.0, zero = V{};
  V u = V{} + 0.5, v = V{} + 0.5;
  M active = M{} - 1;  // all lanes (a mask: -1 true)
  for (int it = 0; it < kGaussNewtonSteps; ++it) {
    // bilinear(q, u, v) - p: ((w0 q0 + w1 q1) + w2 q2) + w3 q3, per coordinate.
    const V w0 = (one - u) * (one - v), w1 = u * (one - v), w2 = u * v, w3 = (one - u) * v;
    const V rx = (((w0 * qc[0][0] + w1 * qc[1][0]) + w2 * qc[2][0]) + w3 * qc[3][0]) - px;
    const V ry = (((w0 * qc[0][1] + w1 * qc[1][1]) + w2 * qc[2][1]) + w3 * qc[3][1]) - py;
    const V rz = (((w0 * qc[0][2] + w1 * qc[1][2]) + w2 * qc[2][2]) + w3 * qc[3][2]) - pz;
    const V sux = (one - v) * e[0][0] + v * e[1][0], suy = (one - v) * e[0][1] + v * e[1][1],
            suz = (one - v) * e[0][2] + v * e[1][2];
    const V svx = (one - u) * e[2][0] + u * e[3][0], svy = (one - u) * e[2][1] + u * e[3][1],
            svz = (one - u) * e[2][2] + u * e[3][2];
    const V a = sux * sux + suy * suy + suz * suz, b = sux * svx + suy * svy + suz * svz,
            c = svx * svx + svy * svy + svz * svz;
    const V g1 = sux * rx + suy * ry + suz * rz, g2 = svx * rx + svy * ry + svz * rz;
    const V det = a * c - b * b;
    const V tu = u - (c * g1 - b * g2) / det, tv = v - (a * g2 - b * g1) / det;
    // std::clamp(t, 0.0, 1.0): (t < 0) ? 0 : (1 < t) ? 1 : t.
    V un = tu < zero ? zero : tu, vn = tv < zero ? zero : tv;
    un = one < un ? one : un;
    vn = one < vn ? one : vn;
    const V du = un - u, dv = vn - v;
    const V moved = (du < zero ? -du : du) + (dv < zero ? -dv : dv);  // fabs: the same bits
    const M take = active & (det > 1e-300);
    u = take ? un : u;
    v = take ? vn : v;
    active = take & ~(moved < 1e-15);
    bool any = false;
    for (std::size_t l = 0; l < kPatchLanes; ++l) any = any || active[l] != 0;
    if (!any) break;
  }
  for (std::size_t l = 0; l < kPatchLanes; ++l) out[l] = {u[l], v[l], active[l] != 0};
}

/// A point of the bilinear patch q close to p (closest_on_bilinears' steps, one lane).
Vec3 closest_on_bilinear(const std::array<Vec3, 4>& q, Vec3 p) {
  const Vec3 e10 = q[1] - q[0], e23 = q[2] - q[3], e30 = q[3] - q[0], e21 = q[2] - q[1];
  PatchParam s;
  for (int it = 0; it < kGaussNewtonSteps && s.active; ++it) gauss_newton_step(q, e10, e23, e30, e21, p, s);
  return bilinear(q, s.u, s.v);
}

/// A small deterministic generator (splitmix64) for the search's random rotations, seeded
/// by the node and the pass, so that a run is reproducible.
class Random {
 public:
  Random(std::uint32_t a, std::uint32_t b) : s_((std::uint64_t(a) << 32) ^ b ^ 0x9e3779b97f4a7c15ull) {}
  double uniform() {  // in [0, 1)
    std::uint64_t z = (s_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
  }

 private:
  std::uint64_t s_;
};

enum class Kind : std::uint8_t { Free, Frozen, Plane, Line, Surface, Fixed };

/// A sliding boundary node's constraint, from the input positions.
struct Slide {
  Vec3 origin;                  ///< input position
  Vec3 n;                       ///< plane: unit normal; surface: mean normal of its faces
  Vec3 t1, t2;                  ///< plane, surface: tangent basis; line: t1 = direction
  double tmin = 0, tmax = 0;    ///< line: the parameters of its two line neighbours
  std::uint32_t line_nb[2] = {kInvalidIndex, kInvalidIndex};
  double size = 0;              ///< the longest diagonal of its boundary faces
  std::uint32_t patch_begin = 0, patch_end = 0;  ///< its boundary half-faces in patch_
};

/// A fixed set of threads that run the items of one job in chunks (the calling thread
/// takes part). Which thread runs an item is not fixed; the smoother's items do not depend
/// on each other within a job, so that does not change a result. A pass is one job per
/// colour, and in later rounds most of a colour's nodes are skipped at once, so a job can
/// be shorter than a thread's sleep and wake-up: each thread spins a little (kSpin checks)
/// for the next job, or for the others to finish, before it blocks.
class Workers {
 public:
  explicit Workers(int threads) {
    for (int i = 1; i < threads; ++i) threads_.emplace_back([this, i] { loop(i); });
  }
  ~Workers() {
    {
      const std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
      generation_.fetch_add(1, std::memory_order_release);
    }
    wake_.notify_all();
    for (std::thread& t : threads_) t.join();
  }
  Workers(const Workers&) = delete;
  Workers& operator=(const Workers&) = delete;

  [[nodiscard]] int size() const { return static_cast<int>(threads_.size()) + 1; }

  /// A spinning thread's pause (sweep's workers wait for a tile so too).
  static void relax() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }

  /// Calls body(begin, end, worker) over [0, count) in chunks of `chunk`, on every thread
  /// (worker in [0, size())), and returns when all are done. Small jobs run here.
  void run(std::size_t count, std::size_t chunk, const std::function<void(std::size_t, std::size_t, int)>& body) {
    if (threads_.empty() || count <= chunk) {
      if (count) body(0, count, 0);
      return;
    }
    body_ = &body;
    count_ = count;
    chunk_ = chunk;
    next_.store(0, std::memory_order_relaxed);
    pending_.store(threads_.size(), std::memory_order_relaxed);
    {
      const std::lock_guard<std::mutex> lock(m_);
      generation_.fetch_add(1, std::memory_order_release);
    }
    wake_.notify_all();
    work(0);
    for (int i = 0; i < kSpin && pending_.load(std::memory_order_acquire) != 0; ++i) relax();
    if (pending_.load(std::memory_order_acquire) != 0) {
      std::unique_lock<std::mutex> lock(m_);
      finished_.wait(lock, [this] { return pending_.load(std::memory_order_acquire) == 0; });
    }
    body_ = nullptr;
  }

 private:
  static constexpr int kSpin = 1000;  // about 10-50 us of pause instructions
  void loop(int id) {
    std::uint64_t seen = 0;
    for (;;) {
      std::uint64_t g = generation_.load(std::memory_order_acquire);
      for (int i = 0; i < kSpin && g == seen; ++i) {
        relax();
        g = generation_.load(std::memory_order_acquire);
      }
      if (g == seen) {
        std::unique_lock<std::mutex> lock(m_);
        wake_.wait(lock, [&] { return generation_.load(std::memory_order_acquire) != seen; });
        g = generation_.load(std::memory_order_acquire);
      }
      seen = g;
      {
        const std::lock_guard<std::mutex> lock(m_);
        if (stop_) return;
      }
      work(id);
      if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
        const std::lock_guard<std::mutex> lock(m_);
        finished_.notify_one();
      }
    }
  }
  void work(int id) {
    for (;;) {
      const std::size_t b = next_.fetch_add(chunk_, std::memory_order_relaxed);
      if (b >= count_) return;
      (*body_)(b, std::min(b + chunk_, count_), id);
    }
  }

  std::vector<std::thread> threads_;
  std::mutex m_;
  std::condition_variable wake_, finished_;
  std::atomic<std::uint64_t> generation_{0};
  bool stop_ = false;  // under m_
  // The job: written by run() before generation_ moves (release), read after (acquire).
  const std::function<void(std::size_t, std::size_t, int)>* body_ = nullptr;
  std::size_t count_ = 0, chunk_ = 1;
  alignas(64) std::atomic<std::size_t> next_{0};
  alignas(64) std::atomic<std::size_t> pending_{0};
};

/// The phases' clocks (SmoothPhaseTimes): wall time and the calling thread's CPU time since
/// the last lap, added to one phase's fields.
class PhaseClock {
 public:
  PhaseClock() : wall_(wall_now()), cpu_(cpu_now()) {}
  void lap(double& wall, double& cpu) {
    const double w = wall_now(), c = cpu_now();
    wall += w - wall_;
    cpu += c - cpu_;
    wall_ = w;
    cpu_ = c;
  }

 private:
  static double wall_now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  }
  static double cpu_now() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  }
  double wall_, cpu_;
};

class Smoother {
 public:
  Smoother(HexMesh& mesh, const SmoothOptions& o)
      : mesh_(mesh), o_(o), pts_(mesh.points_mutable()), cells_(mesh.cells()) {}

  SmoothReport run() {
    SmoothReport rep;
    PhaseClock clock;
    const std::size_t nv = mesh_.n_vertices(), nh = mesh_.n_hexes();
    std::size_t unfrozen = nv;
    for (const char f : o_.frozen) unfrozen -= f != 0 ? 1 : 0;
    const int threads = std::clamp(o_.threads, 1, static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
    // Threads pay for themselves from a few thousand nodes on; the result is the same.
    if (threads > 1 && unfrozen >= 4096) workers_.emplace(threads);
    scratch_.resize(static_cast<std::size_t>(workers_ ? workers_->size() : 1));
    make_arena();
    classify(rep);
    build_incidence_corners();
    prepare();
    build_tiles();
    rep.before = table();
    rep.min_score_before = nh ? *std::min_element(q_.begin(), q_.end()) : 0.0;
    clock.lap(rep.wall.setup, rep.cpu.setup);
    // Progress: the rounds take the first 85% (each a half for its Laplacian pass and a half
    // for its quality passes), the closing phase the rest.
    const double round_part = (o_.laplacian ? 0.85 : 1.0) / std::max(1, o_.iterations);
    for (int it = 0; it < o_.iterations; ++it) {
      std::size_t moves = 0;
      const double at = it * round_part;
      if (o_.laplacian) moves += sweep(&Smoother::laplacian_move, at, 0.5 * round_part);
      clock.lap(rep.wall.laplacian, rep.cpu.laplacian);
      for (int pass = 0; pass < o_.quality_passes; ++pass) {
        const double part = 0.5 * round_part / o_.quality_passes;
        const std::size_t m = sweep(&Smoother::quality_move, at + 0.5 * round_part + pass * part, part);
        moves += m;
        if (m == 0) break;
      }
      ++rep.iterations;
      if (o_.progress) o_.progress((it + 1) * round_part);
      clock.lap(rep.wall.quality, rep.cpu.quality);
      if (moves == 0) break;
    }
    // The closing phase: guarded Laplacian passes with finer steps, until one moves nothing.
    // Their rule keeps every local minimum, so they raise the average only (the quality
    // passes lower it where they trade a hex's slack for its worst neighbour's).
    if (o_.laplacian && rep.iterations > 0) {
      laplacian_steps_ = kClosingLaplacianSteps;
      std::fill(lap_failed_at_.begin(), lap_failed_at_.end(), 0u);  // another rule: no skip from before
      const int passes = std::min(kClosingLaplacianPasses, rep.iterations);
      const double from = rep.iterations * round_part, part = (1.0 - from) / passes;
      for (int pass = 0; pass < passes; ++pass)
        if (sweep(&Smoother::laplacian_move, from + pass * part, part) == 0) break;
    }
    if (o_.progress) o_.progress(1.0);
    clock.lap(rep.wall.closing, rep.cpu.closing);
    rep.moved = static_cast<std::size_t>(std::count(moved_.begin(), moved_.end(), 1));
    rep.after = table();
    rep.min_score_after = nh ? *std::min_element(q_.begin(), q_.end()) : 0.0;
    clock.lap(rep.wall.finish, rep.cpu.finish);
    return rep;
  }

 private:
  struct Star;
  // Per boundary face in patch_ (once, however many of its nodes slide): its input corners
  // and what the constraints use of them.
  struct FaceQuad {
    std::array<Vec3, 4> q;        // face order
    Vec3 lo, hi;                  // the box of q
    std::array<double, 4> len{};  // |q[e + 1] - q[e]| (plane nodes)
  };
  void parallel(std::size_t count, std::size_t chunk, const std::function<void(std::size_t, std::size_t, int)>& body) {
    if (workers_) {
      workers_->run(count, chunk, body);
    } else if (count) {
      body(0, count, 0);
    }
  }

  /// Scores hexes [b, e) from their points into q_, a block of hexes at a time
  /// (terms_of_block), with the star's buffers.
  void score_hexes(std::size_t b, std::size_t e, Star& s) {
    constexpr std::size_t kBlock = 256;
    s.block.reserve_for(kBlock);
    s.block_terms.resize(kBlockTerms * kBlock);
    const Vec3* const pts = pts_.data();
    for (std::size_t b0 = b; b0 < e; b0 += kBlock) {
      const std::size_t e0 = std::min(e, b0 + kBlock);
      for (std::size_t h = b0; h < e0; ++h)
        for (std::size_t k = 0; k < 8; ++k) s.block.set(h - b0, k, pts[cells_[h][k]]);
      terms_of_block(s.block, (e0 - b0 + HexBlock::kLanes - 1) / HexBlock::kLanes, s.block_terms.data());
      for (std::size_t h = b0; h < e0; ++h) {
        const double* t = s.block_terms.data() + block_term(h - b0, 0);
        double q = t[0];
        for (std::size_t c = 1; c < kBlockTerms; ++c) q = std::min(q, t[c * HexBlock::kLanes]);
        q_[h] = q;
      }
    }
  }

  /// The quality table of the current positions: the cached scores are the scaled
  /// Jacobians, but for the degenerate ones (-3), whose value is recomputed (1e30).
  QualityTable table() const {
    if (std::find(q_.begin(), q_.end(), kDegenerateScore) == q_.end()) return quality_table(q_);
    BigVec<double> sj(q_.begin(), q_.end());
    for (const HexId h : mesh_.hexes())
      if (sj[h.idx()] == kDegenerateScore) sj[h.idx()] = scaled_jacobian(mesh_.hex_points(h));
    return quality_table(sj);
  }

  // ---------------------------------------------------------------- classification

  /// The boundary half-faces at v (each boundary face at v once: it has one hex).
  void boundary_faces_at(std::uint32_t v, std::vector<HalfFaceId>& out) const {
    out.clear();
    for (std::uint32_t h : mesh_.vertex_hexes(VertexId(v))) {
      const int cv = corner_of(cells_[h], v);
      for (int a = 0; a < 3; ++a) {
        const HalfFaceId hf = half_face(HexId(h), hex::kCornerFaces[cv][a]);
        if (mesh_.is_boundary(hf)) out.push_back(hf);
      }
    }
  }

  /// A face's corners at the input positions (only before the first move: the
  /// classification and the patches are made from the input).
  std::array<Vec3, 4> input_quad(HalfFaceId hf) const {
    const auto fv = mesh_.face_vertices(hf);
    return {pts_[fv[0].idx()], pts_[fv[1].idx()], pts_[fv[2].idx()], pts_[fv[3].idx()]};
  }

  /// The arena's size: every array take() gives, at its largest (sliding nodes: at most the
  /// vertices of boundary faces; their patches: at most 3 faces per incidence; the room is
  /// address space, only what is written is touched).
  void make_arena() {
    const std::size_t nv = pts_.size(), nh = cells_.size(), inc = 8 * nh, bf4 = 4 * mesh_.n_boundary_faces();
    // (Each take() starts on a 64-byte boundary: each array is added on its own.)
    const std::size_t slides = std::min(nv, bf4);
    std::size_t bytes = 0;
    const auto add = [&](std::size_t n, std::size_t size) { bytes += (n * size + 63) / 64 * 64; };
    add(nv, sizeof(Kind));                 // kind_
    add(nv, 4);                            // slide_of_
    add(nv, 1);                            // on_boundary (classify)
    add(slides, sizeof(Slide));            // slides_
    add(3 * inc, 4);                       // patch_ (written with gaps, then packed)
    add(slides, 4);                        // slide_vertex_ (classify)
    add(bf4, 4);                           // patch_face_
    add(bf4, 1);                           // patch_convex_
    add(bf4 / 4, sizeof(FaceQuad));        // face_quads_ (one per boundary face)
    add(nh, 8);                            // q_
    add(nh, 4);                            // hex_changed_at_
    add(inc, 1);                           // inc_corner_
    add(nv, 1);                            // moved_
    for (int i = 0; i < 3; ++i) add(nv, 4);  // moves_of_, lap_failed_at_, search_failed_at_
    add(nv + 1, 4);                        // nb_begin_
    add(nv, 4);                            // colour_of_ (build_colours)
    add(nv, 4);                            // colour_nodes_
    add(nv, 4);                            // tile_of_
    add(nv, 4);                            // colour_nodes_ by id (build_tiles)
    arena_.resize(bytes);
    arena_used_ = 0;
  }

  /// The next n elements of the arena (uninitialised; aligned to 64 bytes).
  template <class T>
  std::span<T> take(std::size_t n) {
    const std::size_t at = (arena_used_ + 63) / 64 * 64;
    if (at + n * sizeof(T) > arena_.size()) throw Error("smooth: internal error: arena too small");
    arena_used_ = at + n * sizeof(T);
    return {reinterpret_cast<T*>(arena_.data() + at), n};
  }

  // classify_boundary_node's view of a boundary node: per face its normal and whether it
  // is planar, per boundary neighbour w the (two) faces at the edge (v, w).
  struct FaceInfo {
    Vec3 n;
    double area2;  // |cross of the diagonals|
    bool planar;
    int cluster;
  };
  struct Nb {
    std::uint32_t w;
    int faces[2];
    int count;
  };
  struct NodeScratch {  // reused from node to node
    std::vector<FaceInfo> info;
    std::vector<Nb> nbs;
    std::vector<std::pair<Vec3, Vec3>> clusters;  // (normal, a point of the plane)
  };

  /// The kind of boundary node v (used, not frozen, with the boundary faces bf) and, for
  /// a sliding kind, its slide `s` (but its patch range): Plane where its faces are
  /// planar and coplanar, Line where they form two planes meeting along the line through
  /// its two crease neighbours (v between them), Surface where no feature edge (dihedral
  /// beyond feature_angle_degrees) meets it, else Fixed (also at a degenerate face or a
  /// non-manifold boundary point).
  Kind classify_boundary_node(std::uint32_t v, std::span<const HalfFaceId> bf, double cos_feature, NodeScratch& sc,
                              Slide& s) const {
    // Per face: normal, planarity; per boundary neighbour: the faces at edge (v, w).
    std::vector<FaceInfo>& info = sc.info;
    std::vector<Nb>& nbs = sc.nbs;
    std::vector<std::pair<Vec3, Vec3>>& clusters = sc.clusters;
    info.clear();
    nbs.clear();
    double size = 0;
    bool ok = true, all_planar = true;
    for (std::size_t i = 0; i < bf.size(); ++i) {
      const auto q = input_quad(bf[i]);
      const Vec3 c = cross(q[2] - q[0], q[3] - q[1]);
      const double d0 = norm(q[2] - q[0]), d1 = norm(q[3] - q[1]);
      const double l = std::max(d0, d1);
      size = std::max(size, l);
      if (!(norm(c) > 1e-12 * l * l)) ok = false;  // a degenerate face
      const Vec3 n = unit(c);
      const Vec3 centre = 0.25 * (q[0] + q[1] + q[2] + q[3]);
      bool planar = true;
      for (const Vec3& p : q) planar = planar && std::fabs(dot(p - centre, n)) <= 1e-9 * l;
      all_planar = all_planar && planar;
      info.push_back({n, norm(c), planar, -1});
      const auto fv = mesh_.face_vertices(bf[i]);
      int at = 0;
      while (at < 4 && fv[at].idx() != v) ++at;
      for (const std::uint32_t w : {fv[(at + 1) % 4].idx(), fv[(at + 3) % 4].idx()}) {
        auto it = std::find_if(nbs.begin(), nbs.end(), [&](const Nb& b) { return b.w == w; });
        if (it == nbs.end()) {
          nbs.push_back({w, {static_cast<int>(i), -1}, 1});
        } else {
          if (it->count < 2) it->faces[1] = static_cast<int>(i);
          ++it->count;
        }
      }
    }
    for (const Nb& b : nbs) ok = ok && b.count == 2;  // a manifold boundary point
    Kind k = Kind::Fixed;
    s.origin = pts_[v];
    s.size = size;
    if (ok && all_planar) {
      clusters.clear();
      for (std::size_t i = 0; i < info.size(); ++i) {
        FaceInfo& f = info[i];
        const Vec3 p0 = input_quad(bf[i])[0];
        for (std::size_t c = 0; c < clusters.size() && f.cluster < 0; ++c)
          if (dot(f.n, clusters[c].first) > 1 - 1e-12 && std::fabs(dot(p0 - clusters[c].second, clusters[c].first)) <= 1e-9 * size)
            f.cluster = static_cast<int>(c);
        if (f.cluster < 0) {
          f.cluster = static_cast<int>(clusters.size());
          clusters.push_back({f.n, p0});
        }
      }
      if (clusters.size() == 1) {
        k = Kind::Plane;
        s.n = clusters[0].first;
        const auto t = tangent_basis(s.n);
        s.t1 = t[0];
        s.t2 = t[1];
      } else if (clusters.size() == 2) {
        const Vec3 c = cross(clusters[0].first, clusters[1].first);
        int found = 0;
        for (const Nb& b : nbs)
          if (info[static_cast<std::size_t>(b.faces[0])].cluster != info[static_cast<std::size_t>(b.faces[1])].cluster) {
            if (found < 2) s.line_nb[found] = b.w;
            ++found;
          }
        if (found == 2 && norm(c) > 1e-6) {
          s.t1 = unit(c);
          double t0 = dot(pts_[s.line_nb[0]] - s.origin, s.t1), t1 = dot(pts_[s.line_nb[1]] - s.origin, s.t1);
          if (t0 > t1) {
            std::swap(t0, t1);
            std::swap(s.line_nb[0], s.line_nb[1]);
          }
          if (t0 < 0 && t1 > 0) {
            k = Kind::Line;
            s.tmin = t0;
            s.tmax = t1;
          }
        }
      }
    }
    if (ok && k == Kind::Fixed) {
      // Curved or faceted: a surface node unless a feature edge meets it.
      bool smooth_here = true;
      for (const Nb& b : nbs)
        smooth_here = smooth_here && dot(info[static_cast<std::size_t>(b.faces[0])].n,
                                         info[static_cast<std::size_t>(b.faces[1])].n) >= cos_feature;
      if (smooth_here) {
        Vec3 n{};
        for (const FaceInfo& f : info) n += f.area2 * f.n;
        if (norm(n) > 0) {
          k = Kind::Surface;
          s.n = unit(n);
          const auto t = tangent_basis(s.n);
          s.t1 = t[0];
          s.t2 = t[1];
        }
      }
    }
    return k;
  }

  void classify(SmoothReport& rep) {
    const std::size_t nv = mesh_.n_vertices();
    kind_ = take<Kind>(nv);
    slide_of_ = take<std::uint32_t>(nv);
    const double cos_feature = std::cos(o_.feature_angle_degrees * std::numbers::pi / 180);
    // The vertices of boundary faces, marked in one pass over the half-faces (most nodes
    // are interior: they need no look at their faces).
    const std::span<char> on_boundary = take<char>(nv);
    parallel(nv, 16384, [&](std::size_t b, std::size_t e, int) { std::fill(&on_boundary[b], &on_boundary[0] + e, 0); });
    parallel(mesh_.n_hexes(), 4096, [&](std::size_t b, std::size_t e, int) {
      for (std::size_t hf = 6 * b; hf < 6 * e; ++hf)
        if (mesh_.is_boundary(HalfFaceId(static_cast<std::uint32_t>(hf))))
          for (const VertexId w : mesh_.face_vertices(HalfFaceId(static_cast<std::uint32_t>(hf))))
            std::atomic_ref<char>(on_boundary[w.idx()]).store(1, std::memory_order_relaxed);
    });
    // The nodes in chunks, in parallel. A chunk writes its sliding nodes (ascending) and
    // their patches from its own place in slides_ and patch_ (the room its boundary nodes
    // could take); then they are packed in chunk order, as one pass in id order would
    // have written them.
    struct Chunk {
      std::size_t slide_at = 0, slides = 0, patch_at = 0, patches = 0;
      BoundaryCounts counts;
      std::size_t frozen = 0;
    };
    constexpr std::size_t kChunk = 4096;
    std::vector<Chunk> chunks((nv + kChunk - 1) / kChunk);
    parallel(chunks.size(), 1, [&](std::size_t c0, std::size_t c1, int) {
      for (std::size_t ci = c0; ci < c1; ++ci)
        for (std::size_t v = ci * kChunk; v < std::min(nv, (ci + 1) * kChunk); ++v)
          if (on_boundary[v]) {
            ++chunks[ci].slides;
            chunks[ci].patches += 3 * mesh_.vertex_hexes(VertexId(static_cast<std::uint32_t>(v))).size();
          }
    });
    std::size_t slide_room = 0, patch_room = 0;
    for (Chunk& c : chunks) {
      c.slide_at = slide_room;
      c.patch_at = patch_room;
      slide_room += c.slides;
      patch_room += c.patches;
      c.slides = c.patches = 0;
    }
    const std::span<Slide> slides = take<Slide>(std::min(nv, 4 * mesh_.n_boundary_faces()));
    const std::span<std::uint32_t> slide_vertex = take<std::uint32_t>(slides.size());
    const std::span<HalfFaceId> patch = take<HalfFaceId>(3 * 8 * mesh_.n_hexes());
    if (slide_room > slides.size() || patch_room > patch.size()) throw Error("smooth: internal error: boundary room");
    parallel(chunks.size(), 1, [&](std::size_t c0, std::size_t c1, int) {
      std::vector<HalfFaceId> bf;
      NodeScratch scratch;
      for (std::size_t ci = c0; ci < c1; ++ci) {
        Chunk& out = chunks[ci];
        for (std::size_t v = ci * kChunk; v < std::min(nv, (ci + 1) * kChunk); ++v) {
          kind_[v] = Kind::Free;
          slide_of_[v] = kInvalidIndex;
        }
        for (auto v = static_cast<std::uint32_t>(ci * kChunk); v < std::min(nv, (ci + 1) * kChunk); ++v) {
          if (!o_.frozen.empty() && o_.frozen[v]) {
            kind_[v] = Kind::Frozen;
            ++out.frozen;
            continue;
          }
          if (mesh_.vertex_hexes(VertexId(v)).empty()) {
            kind_[v] = Kind::Fixed;  // unused vertex: nothing to smooth
            continue;
          }
          if (!on_boundary[v]) continue;  // interior: free
          boundary_faces_at(v, bf);
          if (bf.empty()) continue;  // interior: free
          if (o_.boundary == BoundaryMode::Fixed) {
            kind_[v] = Kind::Fixed;
            ++out.counts.fixed;
            continue;
          }
          Slide s;
          const Kind k = classify_boundary_node(v, bf, cos_feature, scratch, s);
          kind_[v] = k;
          switch (k) {
            case Kind::Plane: ++out.counts.plane; break;
            case Kind::Line: ++out.counts.line; break;
            case Kind::Surface: ++out.counts.surface; break;
            default: ++out.counts.fixed; break;
          }
          if (k == Kind::Fixed) continue;
          s.patch_begin = static_cast<std::uint32_t>(out.patch_at + out.patches);
          if (k != Kind::Line) {
            std::copy(bf.begin(), bf.end(), patch.begin() + static_cast<std::ptrdiff_t>(s.patch_begin));
            out.patches += bf.size();
          }
          s.patch_end = static_cast<std::uint32_t>(out.patch_at + out.patches);
          slides[out.slide_at + out.slides] = s;
          slide_vertex[out.slide_at + out.slides] = v;
          ++out.slides;
        }
      }
    });
    // Packed in chunk order (each moves down or stays: in place).
    std::size_t n_slides = 0, n_patch = 0;
    for (Chunk& c : chunks) {
      for (std::size_t i = 0; i < c.slides; ++i) {
        Slide sl = slides[c.slide_at + i];
        std::copy(&patch[sl.patch_begin], &patch[0] + sl.patch_end, &patch[n_patch]);
        sl.patch_end = static_cast<std::uint32_t>(n_patch + (sl.patch_end - sl.patch_begin));
        sl.patch_begin = static_cast<std::uint32_t>(n_patch);
        n_patch = sl.patch_end;
        slide_of_[slide_vertex[c.slide_at + i]] = static_cast<std::uint32_t>(n_slides);
        slide_vertex[n_slides] = slide_vertex[c.slide_at + i];
        slides[n_slides++] = sl;
      }
      rep.frozen += c.frozen;
      rep.boundary.plane += c.counts.plane;
      rep.boundary.line += c.counts.line;
      rep.boundary.surface += c.counts.surface;
      rep.boundary.fixed += c.counts.fixed;
    }
    slides_ = slides.first(n_slides);
    slide_vertex_ = slide_vertex.first(n_slides);
    patch_ = patch.first(n_patch);
    number_patch_faces();
  }

  /// patch_face_ and face_quads_: each boundary face in patch_ (an entry per sliding node
  /// of it: up to 4) gets one FaceQuad, numbered in the order of its owner's entry (the
  /// entry of its lowest-id plane or surface node: a line node has no patches); also each
  /// entry's owner flag, in patch_convex_ until build_patch_quads sets it. (Per entry, the
  /// faces' data took 4 copies of each face: 184 bytes an entry, 48 MB of fresh pages on the
  /// curved benchmark's 678,400 hexes.)
  void number_patch_faces() {
    const std::size_t np = patch_.size();
    patch_face_ = take<std::uint32_t>(np);
    patch_convex_ = take<char>(np);
    const auto owner_of = [&](HalfFaceId hf) {
      std::uint32_t o = kInvalidIndex;
      for (const VertexId w : mesh_.face_vertices(hf))
        if (kind_[w.idx()] == Kind::Plane || kind_[w.idx()] == Kind::Surface) o = std::min(o, w.idx());
      return o;
    };
    constexpr std::size_t kSlideChunk = 256;
    parallel(slides_.size(), kSlideChunk, [&](std::size_t b, std::size_t e, int) {
      for (std::size_t si = b; si < e; ++si)
        for (std::uint32_t i = slides_[si].patch_begin; i < slides_[si].patch_end; ++i) {
          const bool owner = owner_of(patch_[i]) == slide_vertex_[si];
          patch_convex_[i] = owner ? 1 : 0;
          patch_face_[i] = owner ? 0 : kInvalidIndex;
        }
    });
    std::uint32_t faces = 0;
    for (std::size_t i = 0; i < np; ++i)
      if (patch_convex_[i]) patch_face_[i] = faces++;
    if (faces > mesh_.n_boundary_faces()) throw Error("smooth: internal error: patch faces");
    face_quads_ = take<FaceQuad>(faces);
    parallel(slides_.size(), kSlideChunk, [&](std::size_t b, std::size_t e, int) {
      for (std::size_t si = b; si < e; ++si)
        for (std::uint32_t i = slides_[si].patch_begin; i < slides_[si].patch_end; ++i) {
          if (patch_convex_[i]) {  // the owner: the face's data
            FaceQuad& fq = face_quads_[patch_face_[i]];
            const auto& q = fq.q = input_quad(patch_[i]);
            for (int a = 0; a < 3; ++a) {
              fq.lo[a] = std::min(std::min(q[0][a], q[1][a]), std::min(q[2][a], q[3][a]));
              fq.hi[a] = std::max(std::max(q[0][a], q[1][a]), std::max(q[2][a], q[3][a]));
            }
            for (std::size_t k = 0; k < 4; ++k) fq.len[k] = norm(q[(k + 1) % 4] - q[k]);
            continue;
          }
          // Another node's entry: the owner's number (owners' entries are not written here).
          const Slide& o = slides_[slide_of_[owner_of(patch_[i])]];
          for (std::uint32_t j = o.patch_begin; j < o.patch_end; ++j)
            if (patch_[j] == patch_[i]) {
              patch_face_[i] = patch_face_[j];
              break;
            }
        }
    });
  }

  // ---------------------------------------------------------------- constraints

  /// patch_convex_ for slides [b, e): whether the entry's face, seen in its node's plane,
  /// turns left at each corner (in_plane_patch).
  void build_patch_quads(std::size_t b, std::size_t e) {
    for (std::size_t si = b; si < e; ++si) {
      const Slide& s = slides_[si];
      for (std::uint32_t i = s.patch_begin; i < s.patch_end; ++i) {
        const FaceQuad& fq = face_quads_[patch_face_[i]];
        const auto& q = fq.q;
        bool convex = true;
        for (std::size_t k = 0; k < 4; ++k) {
          const Vec3 edge = q[(k + 1) % 4] - q[k];
          convex = convex && fq.len[k] > 0 && dot(s.n, cross(edge, q[(k + 2) % 4] - q[(k + 1) % 4])) > 0;
        }
        patch_convex_[i] = convex ? 1 : 0;
      }
    }
  }

  /// The squared distance from p to pq's box: project_on_patch's order of trial and its
  /// bound (at the rounding level not a lower bound of the distance to the point
  /// closest_on_bilinear gives: the rule's order is kept as it is, for the same results).
  static double box_distance(const FaceQuad& pq, Vec3 p) {
    double box = 0;
    for (int a = 0; a < 3; ++a) {
      const double out = std::max(std::max(pq.lo[a] - p[a], p[a] - pq.hi[a]), 0.0);
      box += out * out;
    }
    return box;
  }

  /// The closest point found on the node's input boundary faces.
  Vec3 project_on_patch(const Slide& s, Vec3 p) const {
    Vec3 out;
    project_on_patch(s, &p, 1, &out);
    return out;
  }

  /// project_on_patch of points ps[0 .. n) (n <= kMaxProjected) into out, at once.
  ///
  /// Each point's result is that of this rule: the patches in order of (box_distance,
  /// index); stop at one whose box is farther than the nearest point found; skip one whose
  /// box is as far and that comes after it; else compute its point (closest_on_bilinear)
  /// and keep it if nearer, or as near and earlier. Each patch's point takes up to 24
  /// Gauss-Newton steps, a chain of dependent divisions whose latency was the cost (a third
  /// of the time on a curved mesh): they are computed kPatchLanes (patch, point) pairs at
  /// once, first each point's first patch, then every other that the rule may reach (box
  /// within the first one's distance); then the rule is replayed on the computed points. So
  /// each result has the bits the rule gives one patch at a time. The callers project the
  /// points they may try next together (a Laplacian's step lengths, a poll's directions):
  /// the unused ones cost little in lanes.
  static constexpr std::size_t kMaxProjected = 8;
  static constexpr std::uint32_t kMaxSorted = 16;
  static_assert(kClosingLaplacianSteps <= static_cast<int>(kMaxProjected), "laplacian_move projects every step at once");
  void project_on_patch(const Slide& s, const Vec3* ps, std::size_t n, Vec3* out) const {
    const std::uint32_t count = s.patch_end - s.patch_begin;
    if (count > kMaxSorted || count == 0) {
      for (std::size_t i = 0; i < n; ++i) out[i] = project_on_patch_each(s, ps[i]);
      return;
    }
    // Per point: the patches in the rule's order (box, local index), and per patch its
    // point and squared distance once computed. Plain arrays, not initialised (Vec3 and
    // std::pair zero themselves: kilobytes per call); only entries of patches computed
    // (computed[i] bit k) are read.
    struct Coords {
      double x, y, z;
    };
    double box[kMaxProjected][kMaxSorted];
    std::uint8_t order[kMaxProjected][kMaxSorted];
    Coords point[kMaxProjected][kMaxSorted];
    double dist[kMaxProjected][kMaxSorted];
    std::array<std::uint32_t, kMaxProjected> computed;
    static_assert(kMaxSorted <= 32);
    std::array<const std::array<Vec3, 4>*, kPatchLanes> lane_q;
    std::array<Vec3, kPatchLanes> lane_p;
    std::size_t lane_point[kPatchLanes];
    std::uint32_t lane_patch[kPatchLanes];
    std::size_t lanes = 0;
    const auto flush = [&] {
      for (std::size_t l = lanes; l < kPatchLanes; ++l) {
        lane_q[l] = lane_q[0];
        lane_p[l] = lane_p[0];
      }
      std::array<PatchParam, kPatchLanes> uv;
      closest_on_bilinears(lane_q, lane_p, uv);
      for (std::size_t l = 0; l < lanes; ++l) {
        const std::size_t i = lane_point[l];
        const std::uint32_t k = lane_patch[l];
        const Vec3 c = bilinear(*lane_q[l], uv[l].u, uv[l].v);
        point[i][k] = {c.x, c.y, c.z};
        dist[i][k] = dot(c - ps[i], c - ps[i]);
        computed[i] |= 1u << k;
      }
      lanes = 0;
    };
    const auto add = [&](std::size_t i, std::uint32_t k) {
      lane_q[lanes] = &patch_quad(s.patch_begin + k).q;
      lane_p[lanes] = ps[i];
      lane_point[lanes] = i;
      lane_patch[lanes++] = k;
      if (lanes == kPatchLanes) flush();
    };
    // The rule's order: (box, index) ascending, by insertion.
    const auto before = [&](std::size_t i, std::uint8_t a, std::uint8_t b) {
      return box[i][a] < box[i][b] || (box[i][a] == box[i][b] && a < b);
    };
    for (std::size_t i = 0; i < n; ++i) {
      computed[i] = 0;
      for (std::uint32_t k = 0; k < count; ++k) {
        box[i][k] = box_distance(patch_quad(s.patch_begin + k), ps[i]);
        order[i][k] = static_cast<std::uint8_t>(k);
        for (std::uint32_t m = k; m > 0 && before(i, order[i][m], order[i][m - 1]); --m) std::swap(order[i][m], order[i][m - 1]);
      }
      add(i, order[i][0]);
    }
    if (lanes > 0) flush();
    for (std::size_t i = 0; i < n; ++i) {
      const double reach = dist[i][order[i][0]];
      for (std::uint32_t r = 1; r < count; ++r) {
        const std::uint32_t k = order[i][r];
        // (A NaN distance leaves the nearest at HUGE_VAL: then every patch may be reached.)
        if (!(reach < HUGE_VAL) || box[i][k] <= reach) add(i, k);
      }
    }
    if (lanes > 0) flush();
    for (std::size_t i = 0; i < n; ++i) {
      Vec3 best = s.origin;
      double best_d = HUGE_VAL;
      std::uint32_t best_k = 0;
      for (std::uint32_t r = 0; r < count && box[i][order[i][r]] <= best_d; ++r) {
        const std::uint32_t k = order[i][r];
        if ((box[i][k] == best_d && k > best_k) || (computed[i] >> k & 1u) == 0) continue;
        const double d = dist[i][k];
        if (d < best_d || (d == best_d && k < best_k)) {
          best_d = d;
          best = {point[i][k].x, point[i][k].y, point[i][k].z};
          best_k = k;
        }
      }
      out[i] = best;
    }
  }

  /// project_on_patch for a node with more than kMaxSorted patches: the rule in patch
  /// order (no sort), one patch at a time.
  Vec3 project_on_patch_each(const Slide& s, Vec3 p) const {
    Vec3 best = s.origin;
    double best_d = HUGE_VAL;
    std::uint32_t best_i = 0;
    for (std::uint32_t i = s.patch_begin; i < s.patch_end; ++i) {
      const FaceQuad& pq = patch_quad(i);
      const double box = box_distance(pq, p);
      if (box > best_d || (box == best_d && i > best_i)) continue;
      const Vec3 c = closest_on_bilinear(pq.q, p);
      const double d = dot(c - p, c - p);
      if (d < best_d || (d == best_d && i < best_i)) {
        best_d = d;
        best = c;
        best_i = i;
      }
    }
    return best;
  }

  /// Whether a point p of a plane node's plane lies in the union of its input boundary
  /// faces (to tol = 1e-9 of their size). A convex face decides by its edges: p inside all
  /// four, or outside by at most 1e-3 tol (rounding: then p is within about that of the
  /// face), is in; p more than tol outside one edge of every face is out (no nearer than tol
  /// to any). Otherwise, and for a face that is not convex, the closest point of the
  /// bilinear patches decides (within tol). Targets on the faces' edges (a grid's lines) are
  /// the common case, so the edge test carries the rounding slack.
  [[nodiscard]] bool in_plane_patch(const Slide& s, Vec3 p) const {
    const double tol = 1e-9 * s.size;
    bool undecided = false;
    for (std::uint32_t i = s.patch_begin; i < s.patch_end; ++i) {
      const FaceQuad& pq = patch_quad(i);
      if (!patch_convex_[i]) {
        undecided = true;
        continue;
      }
      const auto& q = pq.q;
      double inside = HUGE_VAL;  // the least signed distance to an edge line (inside > 0)
      for (std::size_t e = 0; e < 4; ++e)
        inside = std::min(inside, dot(s.n, cross(q[(e + 1) % 4] - q[e], p - q[e])) / pq.len[e]);
      if (inside >= -1e-3 * tol) return true;
      if (inside >= -tol) undecided = true;
    }
    if (!undecided) return false;
    return norm(project_on_patch(s, p) - p) <= tol;
  }

  /// Puts a proposed position of v on v's boundary; false if it cannot go there.
  bool constrain(std::uint32_t v, Vec3& p) const {
    switch (kind_[v]) {
      case Kind::Free: return true;
      case Kind::Plane: {
        const Slide& s = slides_[slide_of_[v]];
        p = p - dot(p - s.origin, s.n) * s.n;
        return in_plane_patch(s, p);
      }
      case Kind::Line: {
        const Slide& s = slides_[slide_of_[v]];
        const double t = dot(p - s.origin, s.t1);
        if (!(t > s.tmin && t < s.tmax)) return false;
        p = s.origin + t * s.t1;
        return true;
      }
      case Kind::Surface: p = project_on_patch(slides_[slide_of_[v]], p); return true;
      default: return false;
    }
  }

  [[nodiscard]] bool movable(std::uint32_t v) const {
    const Kind k = kind_[v];
    return k == Kind::Free || k == Kind::Plane || k == Kind::Line || k == Kind::Surface;
  }

  // ---------------------------------------------------------------- neighbours, colours

  /// The neighbours Laplacian averages (ascending, each once), per movable node: for an
  /// interior node, its edge neighbours; for a plane or surface node, its neighbours along
  /// boundary edges; for a line node, its two line neighbours.
  /// v's Laplacian neighbours appended to out: ascending, each once (a line node: its two,
  /// in line order). Returns how many. A node has a handful: each new one is looked for
  /// among those kept, then the kept ones are sorted.
  std::size_t append_neighbours(std::uint32_t v, BigVec<std::uint32_t>& out) const {
    if (!movable(v)) return 0;
    const Kind k = kind_[v];
    if (k == Kind::Line) {
      const Slide& s = slides_[slide_of_[v]];
      out.insert(out.end(), std::begin(s.line_nb), std::end(s.line_nb));
      return 2;
    }
    const std::size_t first = out.size();
    const auto push = [&](std::uint32_t w) {
      for (std::size_t i = first; i < out.size(); ++i)
        if (out[i] == w) return;
      out.push_back(w);
    };
    if (k == Kind::Free) {
      const auto hs = mesh_.vertex_hexes(VertexId(v));
      const std::uint8_t* corners = inc_corner_.data() + (hs.data() - inc_base_);
      for (std::size_t j = 0; j < hs.size(); ++j) {
        const HexCell& c = cells_[hs[j]];
        const CornerLayout& l = kCornerLayout[corners[j]];
        for (std::size_t t = 0; t < 3; ++t) push(c[l.nb[t]]);
      }
    } else {
      const Slide& s = slides_[slide_of_[v]];
      for (std::uint32_t i = s.patch_begin; i < s.patch_end; ++i) {
        const auto fv = mesh_.face_vertices(patch_[i]);
        int at = 0;
        while (at < 4 && fv[at].idx() != v) ++at;
        push(fv[(at + 1) % 4].idx());
        push(fv[(at + 3) % 4].idx());
      }
    }
    for (std::size_t i = first + 1; i < out.size(); ++i) {
      const std::uint32_t x = out[i];
      std::size_t m = i;
      for (; m > first && out[m - 1] > x; --m) out[m] = out[m - 1];
      out[m] = x;
    }
    return out.size() - first;
  }

  /// What the passes need once the nodes are classified, in one job so that the greedy
  /// colouring (one item: sequential by nature) runs beside the rest (chunks): the hexes'
  /// scores and terms, the patches' corners, the sizes of the Laplacian's neighbour lists
  /// (then, in a second job, the lists: nb_begin_, nb_) and the per-node and per-hex state,
  /// zeroed. The same for any number of threads.
  void prepare() {
    const std::size_t nv = pts_.size(), nh = cells_.size();
    constexpr std::size_t kHexChunk = 1024, kNodeChunk = 4096, kSlideChunk = 256;
    const std::size_t hex_items = (nh + kHexChunk - 1) / kHexChunk, node_items = (nv + kNodeChunk - 1) / kNodeChunk,
                      slide_items = (slides_.size() + kSlideChunk - 1) / kSlideChunk;
    q_ = take<double>(nh);
    hex_changed_at_ = take<std::uint32_t>(nh);
    moved_ = take<char>(nv);
    moves_of_ = take<std::uint32_t>(nv);
    lap_failed_at_ = take<std::uint32_t>(nv);
    search_failed_at_ = take<std::uint32_t>(nv);
    nb_begin_ = take<std::uint32_t>(nv + 1);
    nb_begin_[0] = 0;
    // build_colours' (its item runs beside the others: taken here).
    colour_of_ = take<std::uint32_t>(nv);
    colour_nodes_ = take<std::uint32_t>(nv);
    // Each chunk's neighbour lists, appended to its worker's buffer (on huge pages): where.
    std::vector<std::pair<std::size_t, std::size_t>> nb_part(node_items);
    for (Star& s : scratch_) s.neighbours.reserve(7 * nv / scratch_.size() + 64);
    for (Star& s : scratch_) s.reach.assign(nv == 0 ? 0 : (nv + kTile - 1) / kTile, 0);
    parallel(1 + hex_items + node_items + slide_items, 1, [&](std::size_t b, std::size_t e, int w) {
      for (std::size_t item = b; item < e; ++item) {
        if (item == 0) {
          build_colours();
        } else if (item <= hex_items) {
          const std::size_t h0 = (item - 1) * kHexChunk, h1 = std::min(nh, h0 + kHexChunk);
          score_hexes(h0, h1, scratch_[static_cast<std::size_t>(w)]);
          reach_hexes(h0, h1, scratch_[static_cast<std::size_t>(w)]);
          std::fill(&hex_changed_at_[h0], &hex_changed_at_[0] + h1, 0u);
        } else if (item <= hex_items + node_items) {
          const std::size_t c = item - 1 - hex_items, v0 = c * kNodeChunk, v1 = std::min(nv, v0 + kNodeChunk);
          BigVec<std::uint32_t>& list = scratch_[static_cast<std::size_t>(w)].neighbours;
          nb_part[c] = {static_cast<std::size_t>(w), list.size()};
          for (std::size_t v = v0; v < v1; ++v) {
            moved_[v] = 0;
            moves_of_[v] = lap_failed_at_[v] = search_failed_at_[v] = 0;
            nb_begin_[v + 1] = static_cast<std::uint32_t>(append_neighbours(static_cast<std::uint32_t>(v), list));
          }
        } else {
          const std::size_t s0 = (item - 1 - hex_items - node_items) * kSlideChunk;
          build_patch_quads(s0, std::min(slides_.size(), s0 + kSlideChunk));
        }
      }
    });
    for (std::size_t v = 0; v < nv; ++v) nb_begin_[v + 1] += nb_begin_[v];
    nb_.resize(nb_begin_[nv]);
    parallel(node_items, 1, [&](std::size_t b, std::size_t e, int) {
      for (std::size_t c = b; c < e; ++c) {
        const auto [worker, at] = nb_part[c];
        const std::size_t v0 = c * kNodeChunk, v1 = std::min(nv, v0 + kNodeChunk);
        const auto from = scratch_[worker].neighbours.begin() + static_cast<std::ptrdiff_t>(at);
        std::copy(from, from + (nb_begin_[v1] - nb_begin_[v0]), nb_.begin() + nb_begin_[v0]);
      }
    });
    for (Star& s : scratch_) s.neighbours = {};
  }

  /// inc_corner_: each vertex's corner in each of its hexes.
  void build_incidence_corners() {
    const std::size_t nv = pts_.size();
    if (nv == 0) return;
    inc_base_ = mesh_.vertex_hexes(VertexId(0)).data();
    const auto last = mesh_.vertex_hexes(VertexId(static_cast<std::uint32_t>(nv - 1)));
    inc_corner_ = take<std::uint8_t>(static_cast<std::size_t>(last.data() + last.size() - inc_base_));
    tile_of_ = take<std::uint32_t>(nv);
    parallel(nv, 4096, [&](std::size_t b, std::size_t e, int) {
      for (std::size_t v = b; v < e; ++v) {
        const auto hs = mesh_.vertex_hexes(VertexId(static_cast<std::uint32_t>(v)));
        std::uint8_t* out = inc_corner_.data() + (hs.data() - inc_base_);
        auto low = static_cast<std::uint32_t>(v);
        for (std::size_t j = 0; j < hs.size(); ++j) {
          const HexCell& c = cells_[hs[j]];
          out[j] = static_cast<std::uint8_t>(corner_of(c, static_cast<std::uint32_t>(v)));
          for (const std::uint32_t w : c) low = std::min(low, w);
        }
        tile_of_[v] = static_cast<std::uint32_t>(low / kTile);
      }
    });
  }

  /// Greedy colouring of the movable nodes in id order: each takes the lowest colour no
  /// movable node of its hexes has yet. colour_nodes_ lists them by colour, ascending.
  void build_colours() {
    const std::size_t nv = pts_.size();
    constexpr std::uint32_t kNone = kInvalidIndex;
    const std::span<std::uint32_t> colour = colour_of_;
    std::fill(colour.begin(), colour.end(), kNone);
    std::vector<std::uint32_t> used;  // used[c] == v + 1: taken at v
    std::uint32_t colours = 0;
    for (std::uint32_t v = 0; v < nv; ++v) {
      if (!movable(v)) continue;
      for (std::uint32_t h : mesh_.vertex_hexes(VertexId(v)))
        for (std::uint32_t w : cells_[h])
          if (colour[w] != kNone) used[colour[w]] = v + 1;
      std::uint32_t c = 0;
      while (c < colours && used[c] == v + 1) ++c;
      if (c == colours) {
        ++colours;
        used.push_back(0);
      }
      colour[v] = c;
    }
    colour_begin_.assign(colours + 1, 0);
    for (std::uint32_t v = 0; v < nv; ++v)
      if (colour[v] != kNone) ++colour_begin_[colour[v] + 1];
    for (std::uint32_t c = 0; c < colours; ++c) colour_begin_[c + 1] += colour_begin_[c];
    colour_nodes_ = colour_nodes_.first(colour_begin_[colours]);
    std::vector<std::uint32_t> at(colour_begin_.begin(), colour_begin_.end() - 1);
    for (std::uint32_t v = 0; v < nv; ++v)
      if (colour[v] != kNone) colour_nodes_[at[colour[v]]++] = v;
  }

  // ---------------------------------------------------------------- the star of a node

  /// The values of one incident hex that do not move with v, for the search's one-term
  /// trials (CornerLayout says where p enters).
  struct StarHex {
    std::array<Vec3, 3> nb;                  // v's edge neighbours (CornerLayout::nb)
    std::array<std::array<Vec3, 3>, 3> ax;   // per centre axis a: ((ax[a][0] + d) + ax[a][1]) + ax[a][2], d at p
    std::array<std::array<Vec3, 3>, 3> nbv;  // per moved neighbour a: its vectors (the one at p unused)
  };

  /// A node's incident hexes for one visit, with the cached values a trial needs, and the
  /// trial's values. One per thread. The terms v moves are laid out per hex j as
  /// kMovedTerms values at 5j: the centre's, then corner cv's (v's corner), then those of
  /// cv's edge neighbours along axes 0, 1, 2.
  struct alignas(64) Star {  // one per thread, on cache lines of its own
    std::uint32_t v = 0;
    std::size_t n = 0;
    std::vector<std::uint32_t> hex;
    std::vector<std::uint8_t> corner;  // v's corner in each
    HexBlock block;                    // each hex's points; v's slot is set per trial
    std::vector<StarHex> geo;          // for the search (prepare_search)
    std::vector<double> fixed_min;     // min of the 4 corner terms v does not move (load, batch_terms)
    std::vector<char> valid;           // valid at v's current position (may not become invalid)
    std::vector<double> score, terms;  // current: scores, and the moved terms (kMovedTerms per hex)
    std::vector<double> trial_score, trial_terms;  // of the last trial
    std::vector<std::uint16_t> order;  // the order the search computes the moved terms in
    std::vector<double> block_terms;   // terms_of_block's output for block
    std::vector<Vec3> dirs;
    BigVec<std::uint32_t> neighbours;  // Laplacian neighbour lists being made (prepare)
    std::vector<std::uint32_t> reach;  // its part of reach_ (prepare, build_tiles)
    std::array<Vec3, kMaxProjected> unprojected, projected;  // a surface node's trials (project_on_patch)
    double min = HUGE_VAL, sum = 0;    // current minimum and sum of the scores
  };

  /// Fills the star of v from the mesh and the cached scores; with_terms: also the current
  /// moved terms and fixed_min (the search's objective needs them; the Laplacian's rule only
  /// the scores, and its trials set fixed_min).
  void load(Star& s, std::uint32_t v, bool with_terms) const {
    const auto hs = mesh_.vertex_hexes(VertexId(v));
    const std::size_t n = hs.size();
    s.v = v;
    s.n = n;
    const std::uint8_t* corners = inc_corner_.data() + (hs.data() - inc_base_);
    // The star's arrays only grow (a smaller star leaves the rest unused: no clearing).
    grow(s.hex, n);
    grow(s.corner, n);
    std::copy(hs.begin(), hs.end(), s.hex.begin());
    std::copy(corners, corners + n, s.corner.begin());
    s.block.reserve_for(n);
    grow(s.fixed_min, n);
    grow(s.valid, n);
    grow(s.score, n);
    grow(s.trial_score, n);
    grow(s.terms, kMovedTerms * n);
    grow(s.trial_terms, kMovedTerms * n);
    s.min = HUGE_VAL;
    s.sum = 0;
    const Vec3* const pts = pts_.data();
    for (std::size_t j = 0; j < n; ++j) {
      const std::uint32_t h = s.hex[j];
      const HexCell& c = cells_[h];
      double* l = s.block.lane(j);
      for (std::size_t k = 0; k < 8; ++k) {
        const Vec3& q = pts[c[k]];
        l[k * HexBlock::kLanes] = q.x, l[(8 + k) * HexBlock::kLanes] = q.y, l[(16 + k) * HexBlock::kLanes] = q.z;
      }
      s.score[j] = q_[h];
      s.valid[j] = is_valid_hex(q_[h]) ? 1 : 0;
      s.min = std::min(s.min, q_[h]);
      s.sum += q_[h];
    }
    if (with_terms) {  // the terms are not cached: from the points, as a trial computes them
      grow(s.block_terms, kBlockTerms * HexBlock::kLanes * s.block.groups);
      terms_of_block(s.block, s.block.groups, s.block_terms.data());
      split_terms(s, s.terms);
    }
  }

  /// From terms_of_block's output for the star's block (s.block_terms): per hex, the moved
  /// terms into `moved` (kMovedTerms per hex, the star's layout) and the minimum of the
  /// four it does not move into s.fixed_min (those do not depend on v's position: the same
  /// bits at every trial).
  static void split_terms(Star& s, std::vector<double>& moved) {
    constexpr std::size_t L = HexBlock::kLanes;
    for (std::size_t j = 0; j < s.n; ++j) {
      const double* t = s.block_terms.data() + block_term(j, 0);
      const CornerSplit& split = kCornerSplit[s.corner[j]];
      double* m = &moved[kMovedTerms * j];
      m[0] = t[0];
      for (std::size_t a = 0; a < 4; ++a) m[a + 1] = t[(1 + split.moved[a]) * L];
      s.fixed_min[j] = std::min(std::min(t[(1 + split.fixed[0]) * L], t[(1 + split.fixed[1]) * L]),
                                std::min(t[(1 + split.fixed[2]) * L], t[(1 + split.fixed[3]) * L]));
    }
  }

  /// The star's StarHex values, from the points load() put in the block.
  static void prepare_search(Star& s) {
    grow(s.geo, s.n);
    for (std::size_t j = 0; j < s.n; ++j) {
      const std::size_t cv = s.corner[j];
      const CornerLayout& l = kCornerLayout[cv];
      HexPoints hp;
      for (std::size_t k = 0; k < 8; ++k) hp[k] = s.block.get(j, k);
      const auto pt = [&](int k) { return hp[static_cast<std::size_t>(k)]; };
      StarHex& g = s.geo[j];
      for (std::size_t t = 0; t < 3; ++t) g.nb[t] = pt(l.nb[t]);
      for (std::size_t a = 0; a < 3; ++a) {
        // The partial sums of sj::centre_axes around v's edge, in its order of addition.
        const auto& edges = sj::kCentreEdges[a];
        const auto d = [&](std::size_t e) { return pt(edges[e][0]) - pt(edges[e][1]); };
        auto& x = g.ax[a];
        switch (l.axis_edge[a]) {
          case 0: x = {d(1), d(2), d(3)}; break;
          case 1: x = {d(0), d(2), d(3)}; break;
          case 2: x = {d(0) + d(1), d(3), kNoTerm}; break;
          default: x = {(d(0) + d(1)) + d(2), kNoTerm, kNoTerm}; break;
        }
        // The moved neighbour along a: its vectors that do not involve v.
        const int m = kCornerSplit[cv].moved[a + 1];
        const auto& theirs = sj::kCornerTriples[static_cast<std::size_t>(m)];
        for (std::size_t pos = 0; pos < 3; ++pos)
          if (pos != l.slot_pos[a]) g.nbv[a][pos] = pt(theirs[pos + 1]) - pt(m);
      }
    }
  }

  static double term_of(Vec3 a, Vec3 b, Vec3 c) { return term_value(a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z); }

  /// Centre axis a of star hex g with v at p (the bits of sj::centre_axes).
  static Vec3 centre_axis(const StarHex& g, const CornerLayout& l, std::size_t a, Vec3 p) {
    const Vec3 q = g.nb[l.axis_nb[a]];
    const Vec3 d = l.axis_head[a] ? p - q : q - p;
    return ((g.ax[a][0] + d) + g.ax[a][1]) + g.ax[a][2];
  }

  /// One moved term (index in the per-hex layout) with v at p, from prepare_search's values.
  static double term_at(const Star& s, std::size_t idx, Vec3 p) {
    const std::size_t j = idx / kMovedTerms, k = idx % kMovedTerms;
    const StarHex& g = s.geo[j];
    const CornerLayout& l = kCornerLayout[s.corner[j]];
    if (k == 0) return term_of(centre_axis(g, l, 0, p), centre_axis(g, l, 1, p), centre_axis(g, l, 2, p));
    if (k == 1) return term_of(g.nb[0] - p, g.nb[1] - p, g.nb[2] - p);
    const std::size_t a = k - 2;
    std::array<Vec3, 3> x = g.nbv[a];
    x[l.slot_pos[a]] = p - g.nb[l.slot_nb[a]];
    return term_of(x[0], x[1], x[2]);
  }

  /// Whether a trial's term may stand: not below `floor`, and above the flat tolerance in a
  /// hex that is valid now.
  static bool acceptable(const Star& s, std::size_t j, double t, double floor) {
    return !(t < floor || (s.valid[j] && !(t > kFlatTolerance)));
  }

  static void finish_trial(Star& s) {
    for (std::size_t j = 0; j < s.n; ++j) {
      const double* m = &s.trial_terms[kMovedTerms * j];
      s.trial_score[j] = std::min(std::min(std::min(s.fixed_min[j], m[0]), std::min(m[1], m[2])), std::min(m[3], m[4]));
    }
  }

  /// All moved terms of the star with v at p: their vectors, then one loop over them
  /// (vectorised), into s.trial_terms, and the scores into s.trial_score. Returns false if a
  /// term is below `floor`, or at or below the flat tolerance in a hex that is valid now.
  /// If it returns false, `failed` is a term that fails (the index of the lowest moved term
  /// of the first hex that fails, in the star's layout), for one_term_fails.
  static bool try_position(Star& s, Vec3 p, double floor, std::size_t& failed) {
    batch_terms(s, p);
    for (std::size_t j = 0; j < s.n; ++j) {
      const double* m = &s.trial_terms[kMovedTerms * j];
      const double low = std::min(std::min(std::min(m[0], m[1]), std::min(m[2], m[3])), m[4]);
      if (!acceptable(s, j, low, floor)) {
        failed = kMovedTerms * j + static_cast<std::size_t>(std::min_element(m, m + kMovedTerms) - m);
        return false;
      }
    }
    finish_trial(s);
    return true;
  }

  /// Whether term `idx` (the star's layout) with v at p fails (acceptable: no): then so does
  /// try_position at p. One term from the block's points, with terms_of_block's operations
  /// (sj::centre_axes, sj::corner_vectors, term_value; a vector's squared length is the same
  /// from either end), so its bits; the block's other points are the star's, v's slot
  /// aside, which is p here.
  static bool one_term_fails(const Star& s, std::size_t idx, Vec3 p, double floor) {
    const std::size_t j = idx / kMovedTerms, k = idx % kMovedTerms;
    HexPoints hp;
    for (std::size_t c = 0; c < 8; ++c) hp[c] = s.block.get(j, c);
    hp[s.corner[j]] = p;
    std::array<Vec3, 3> x;
    if (k == 0) {
      x = sj::centre_axes(hp);
    } else {
      x = sj::corner_vectors(hp, kCornerSplit[s.corner[j]].moved[k - 1]);
    }
    return !acceptable(s, j, term_of(x[0], x[1], x[2]), floor);
  }

  /// Every moved term of the star with v at p into s.trial_terms: one vectorised loop over
  /// its hexes' points (terms_of_block).
  static void batch_terms(Star& s, Vec3 p) {
    const std::size_t n = s.n;
    for (std::size_t j = 0; j < n; ++j) s.block.set(j, s.corner[j], p);
    grow(s.block_terms, kBlockTerms * HexBlock::kLanes * s.block.groups);
    terms_of_block(s.block, s.block.groups, s.block_terms.data());
    split_terms(s, s.trial_terms);
  }

  /// The same, in s.order, stopping at the first term that fails (then the trial's values
  /// are incomplete): the first kOneByOne terms one at a time (a trial of the compass search
  /// mostly fails at its first or second), the rest, if they pass, in one batch (measured on
  /// the benchmark's ball: of 5.6 M trials 4.8 M fail within 4 terms, 0.54 M pass all 40).
  /// The term that failed goes first in s.order: the next trial, near this one, likely fails
  /// there too. The order changes only how soon a trial fails, never whether it does, nor a
  /// term's value (batch_terms gives term_at's bits).
  static constexpr std::size_t kOneByOne = 4;
  static bool try_position_ordered(Star& s, Vec3 p, double floor) {
    const std::size_t total = kMovedTerms * s.n;
    const auto fail_at = [&](std::size_t i) {
      std::rotate(s.order.begin(), s.order.begin() + static_cast<std::ptrdiff_t>(i),
                  s.order.begin() + static_cast<std::ptrdiff_t>(i) + 1);
      return false;
    };
    const std::size_t single = total <= 2 * kOneByOne ? total : kOneByOne;
    for (std::size_t i = 0; i < single; ++i) {
      const std::size_t idx = s.order[i];
      const double t = term_at(s, idx, p);
      s.trial_terms[idx] = t;
      if (!acceptable(s, idx / kMovedTerms, t, floor)) return fail_at(i);
    }
    if (single < total) {
      batch_terms(s, p);
      for (std::size_t i = single; i < total; ++i) {
        const std::size_t idx = s.order[i];
        if (!acceptable(s, idx / kMovedTerms, s.trial_terms[idx], floor)) return fail_at(i);
      }
    }
    finish_trial(s);
    return true;
  }

  /// The objective (smooth.hpp) from scores and moved terms: the minimum score, how many
  /// moved terms lie within kTie of it (a degenerate hex counts once, at its score), and
  /// the moved terms' deficit below the minimum + kNearMin (a degenerate hex: none).
  [[nodiscard]] Objective objective(const Star& s, const std::vector<double>& score, const std::vector<double>& terms) const {
    Objective o;
    for (std::size_t j = 0; j < s.n; ++j) o.min = std::min(o.min, score[j]);
    const double band = o.min + kTie;
    for (std::size_t j = 0; j < s.n; ++j) {
      if (score[j] == kDegenerateScore) {
        o.at_min += kDegenerateScore <= band ? 1 : 0;
        continue;
      }
      for (std::size_t k = 0; k < kMovedTerms; ++k) {
        const double t = terms[kMovedTerms * j + k];
        o.at_min += t <= band ? 1 : 0;
        o.deficit += std::max(0.0, o.min + kNearMin - t);
      }
    }
    return o;
  }

  /// Moves v to p, with the scores computed there.
  void commit(const Star& s, Vec3 p, const std::vector<double>& score, std::uint32_t now) {
    pts_[s.v] = p;
    moved_[s.v] = 1;
    ++moves_of_[s.v];
    for (std::size_t j = 0; j < s.n; ++j) {
      const std::uint32_t h = s.hex[j];
      q_[h] = score[j];
      hex_changed_at_[h] = now;
    }
  }

  /// Whether no hex of v changed since `stamp` (a step at which v's visit found nothing).
  [[nodiscard]] bool unchanged_since(std::uint32_t v, std::uint32_t stamp) const {
    if (stamp == 0) return false;
    for (std::uint32_t h : mesh_.vertex_hexes(VertexId(v)))
      if (hex_changed_at_[h] >= stamp) return false;
    return true;
  }

  // ---------------------------------------------------------------- passes

  /// One pass: `move` on every movable node, colour by colour as if each colour were
  /// visited whole in turn, its nodes in parallel; returns the number of moves. Progress
  /// runs from `from` over `part` of the whole.
  ///
  /// The order, for locality (a colour visited whole streams every hex's data from memory,
  /// once per colour): the nodes are cut into tiles, a node in tile l / kTile where l is the
  /// lowest node id in its hexes (so that nodes added at the end of the ids, as pillowing's,
  /// sit in the tile of their neighbours), and a colour's tiles are visited in order; tile t
  /// of colour c may start once the tiles of colour c - 1 (and so, by induction, of every
  /// lower colour) up to reach_[t] are done: reach_[t] is the last tile of a node in the
  /// hexes of tile t's nodes, so every node of a lower colour that shares a hex with one of
  /// them has then moved, and none of a higher colour has (those wait for this tile in
  /// turn). Two nodes that share a hex are therefore
  /// visited in the order of their colours, as in a pass colour by colour, and nodes that
  /// share none do not see each other: the result is the same, bit for bit, for any order
  /// the tiles run in and any number of threads. The stamps (now) are one per colour and
  /// pass, as in a pass colour by colour. Among the tiles that may start, the highest
  /// colour's goes first: the colours follow each other a few tiles apart, so a hex's data
  /// is still in cache when its next colour comes.
  std::size_t sweep(bool (Smoother::*move)(Star&, std::uint32_t, std::uint32_t), double from, double part) {
    std::vector<std::size_t> moves(scratch_.size(), 0);
    const std::size_t colours = colour_begin_.empty() ? 0 : colour_begin_.size() - 1, tiles = reach_.size();
    const std::uint32_t base = now_;
    now_ += static_cast<std::uint32_t>(colours);
    if (colours == 0 || tiles == 0) return 0;
    // The Laplacian visits (nearly) every node's star, the quality pass only those with a
    // hex below optimise_below: it reads the scores first.
    const bool whole_stars = move == &Smoother::laplacian_move;
    const auto run_tile = [&](std::size_t c, std::size_t t, Star& s) {
      const std::uint32_t now = base + static_cast<std::uint32_t>(c) + 1;
      std::size_t m = 0;
      const std::size_t b = tile_begin_[c * (tiles + 1) + t], e = tile_begin_[c * (tiles + 1) + t + 1];
      for (std::size_t i = b; i < std::min(e, b + kPrefetchAhead); ++i) prefetch_lists(colour_nodes_[i]);
      for (std::size_t i = b; i < e; ++i) {
        if (i + 2 * kPrefetchAhead < e) prefetch_lists(colour_nodes_[i + 2 * kPrefetchAhead]);
        if (i + kPrefetchAhead < e) prefetch_star(colour_nodes_[i + kPrefetchAhead], whole_stars);
        m += (this->*move)(s, colour_nodes_[i], now) ? 1 : 0;
      }
      return m;
    };
    const std::size_t items = colours * tiles;
    const auto report = [&](std::size_t done) {
      if (o_.progress) o_.progress(from + part * static_cast<double>(done) / static_cast<double>(items));
    };
    // The next tile of each colour to start, and the tiles done from the first on (a prefix).
    std::vector<std::size_t> next(colours, 0), done(colours, 0);
    // The highest colour whose next tile may start, or `colours`.
    const auto pick = [&]() {
      for (std::size_t c = colours; c-- > 0;)
        if (next[c] < tiles && (c == 0 || done[c - 1] > reach_[next[c]])) return c;
      return colours;
    };
    if (!workers_) {
      Star& s = scratch_[0];
      for (std::size_t count = 1; count <= items; ++count) {
        const std::size_t c = pick();  // never `colours` here: colour 0's next tile may always start
        moves[0] += run_tile(c, next[c]++, s);
        done[c] = next[c];
        if ((count & 63) == 0) report(count);
      }
    } else {
      // Shared under `m`: next, done and which tiles past done[c] are finished.
      std::mutex m;
      std::vector<char> finished(items, 0);
      std::size_t count = 0;
      parallel(static_cast<std::size_t>(workers_->size()), 1, [&](std::size_t, std::size_t, int w) {
        Star& s = scratch_[static_cast<std::size_t>(w)];
        std::size_t c = colours, t = 0;
        for (;;) {
          {
            const std::lock_guard<std::mutex> lock(m);
            if (c != colours) {  // the tile just run
              finished[c * tiles + t] = 1;
              while (done[c] < tiles && finished[c * tiles + done[c]]) ++done[c];
              ++count;
              if (w == 0 && (count & 63) == 0) report(count);
            }
            if (count == items) return;
            c = pick();
            if (c != colours) t = next[c]++;
          }
          if (c == colours) {  // nothing may start until a running tile is done
            for (int i = 0; i < 64; ++i) Workers::relax();
            continue;
          }
          moves[static_cast<std::size_t>(w)] += run_tile(c, t, s);
        }
      });
    }
    report(items);
    std::size_t total = 0;
    for (std::size_t x : moves) total += x;
    return total;
  }

  /// Prefetching for a pass (sweep): a visit of v first reads its neighbour list and its
  /// hexes' list, then its neighbours' points and, per hex, its corners, score and stamp:
  /// all in lines a pass touches far apart (waiting for them, the first loads of cells_ in
  /// load() above all, was about half of the Laplacian pass's time). The lists are fetched
  /// 2 kPrefetchAhead nodes ahead, what they point to kPrefetchAhead ahead. Prefetches
  /// change no value read.
  static constexpr std::size_t kPrefetchAhead = 4;
  // Always inlined: GCC finds a function whose only effect is __builtin_prefetch without
  // side effects (pure) and drops its calls.
  [[gnu::always_inline]] static void prefetch(const void* p) { __builtin_prefetch(p); }
  [[gnu::always_inline]] void prefetch_lists(std::uint32_t v) const {
    const auto hs = mesh_.vertex_hexes(VertexId(v));
    prefetch(nb_.data() + nb_begin_[v]);
    prefetch(hs.data());
    prefetch(inc_corner_.data() + (hs.data() - inc_base_));
  }
  [[gnu::always_inline]] void prefetch_star(std::uint32_t v, bool whole) const {
    if (!whole) {
      for (const std::uint32_t h : mesh_.vertex_hexes(VertexId(v))) prefetch(&q_[h]);
      return;
    }
    for (std::uint32_t i = nb_begin_[v]; i < nb_begin_[v + 1]; ++i) prefetch(&pts_[nb_[i]]);
    for (const std::uint32_t h : mesh_.vertex_hexes(VertexId(v))) {
      prefetch(&cells_[h]);
      prefetch(&q_[h]);
      prefetch(&hex_changed_at_[h]);
    }
  }

  /// Hexes [b, e)'s part of reach_ (build_tiles), into s.reach: for each movable node of
  /// each, its tile reaches the last tile of a node of the hex.
  void reach_hexes(std::size_t b, std::size_t e, Star& s) const {
    for (std::size_t h = b; h < e; ++h) {
      const HexCell& c = cells_[h];
      std::uint32_t far = 0;
      for (const std::uint32_t v : c) far = std::max(far, tile_of_[v]);
      for (const std::uint32_t v : c)
        if (movable(v)) s.reach[tile_of_[v]] = std::max(s.reach[tile_of_[v]], far);
    }
  }

  /// The tiles (sweep) from the colours: colour_nodes_ put in order of (colour, tile, id),
  /// tile_begin_ (per colour c and tile t, where its nodes begin in colour_nodes_) and
  /// reach_ (per tile, the last tile of a node in the hexes of its movable nodes: at least
  /// the tile itself).
  void build_tiles() {
    const std::size_t nv = pts_.size(), tiles = nv == 0 ? 0 : (nv + kTile - 1) / kTile;
    const std::size_t colours = colour_begin_.empty() ? 0 : colour_begin_.size() - 1;
    reach_.assign(tiles, 0);
    tile_begin_.assign(colours * (tiles + 1), 0);
    if (tiles == 0) return;
    // The maximum over the workers' parts (prepare: reach_hexes).
    for (std::size_t t = 0; t < tiles; ++t) {
      reach_[t] = t;
      for (const Star& s : scratch_) reach_[t] = std::max<std::size_t>(reach_[t], s.reach[t]);
    }
    for (Star& s : scratch_) s.reach = {};
    // colour_nodes_ by (colour, tile), ascending ids within: a counting sort of each colour's
    // nodes (in id order already) by tile, the colours in parallel.
    const std::span<std::uint32_t> by_id = take<std::uint32_t>(colour_nodes_.size());
    std::copy(colour_nodes_.begin(), colour_nodes_.end(), by_id.begin());
    parallel(colours, 1, [&](std::size_t c0, std::size_t c1, int) {
      for (std::size_t c = c0; c < c1; ++c)
        for (std::size_t i = colour_begin_[c]; i < colour_begin_[c + 1]; ++i) ++tile_begin_[c * (tiles + 1) + tile_of_[by_id[i]] + 1];
    });
    for (std::size_t k = 1; k < tile_begin_.size(); ++k) tile_begin_[k] += tile_begin_[k - 1];
    parallel(colours, 1, [&](std::size_t c0, std::size_t c1, int) {
      for (std::size_t c = c0; c < c1; ++c) {
        std::vector<std::size_t> at(tile_begin_.begin() + static_cast<std::ptrdiff_t>(c * (tiles + 1)),
                                    tile_begin_.begin() + static_cast<std::ptrdiff_t>((c + 1) * (tiles + 1)));
        for (std::size_t i = colour_begin_[c]; i < colour_begin_[c + 1]; ++i) colour_nodes_[at[tile_of_[by_id[i]]]++] = by_id[i];
      }
    });
  }

  /// The Laplacian move of v (smooth.hpp): to the mean of its neighbours, or a half or a
  /// quarter of the way, the first that lowers neither the minimum nor the sum of its
  /// hexes' scores and leaves every valid hex valid.
  bool laplacian_move(Star& s, std::uint32_t v, std::uint32_t now) {
    const std::uint32_t nb0 = nb_begin_[v], nb1 = nb_begin_[v + 1];
    if (nb0 == nb1 || unchanged_since(v, lap_failed_at_[v])) return false;
    Vec3 target{};
    for (std::uint32_t i = nb0; i < nb1; ++i) target += pts_[nb_[i]];
    target = (1.0 / static_cast<double>(nb1 - nb0)) * target;
    const Vec3 p0 = pts_[v];
    bool loaded = false;
    // A failed step's failing term: the next, shorter step is tried on it first (it mostly
    // fails there again, and then the whole trial would fail: not computed).
    constexpr std::size_t kNone = SIZE_MAX;
    std::size_t failed = kNone;
    // A surface node's steps are projected all at once (project_on_patch: in lanes).
    const bool surface = kind_[v] == Kind::Surface;
    std::array<Vec3, kMaxProjected>& on_surface = s.projected;
    if (surface) {
      double r = 1;
      for (int k = 0; k < laplacian_steps_; ++k, r *= 0.5) s.unprojected[static_cast<std::size_t>(k)] = p0 + r * (target - p0);
      project_on_patch(slides_[slide_of_[v]], s.unprojected.data(), static_cast<std::size_t>(laplacian_steps_),
                       on_surface.data());
    }
    double t = 1;
    for (int k = 0; k < laplacian_steps_; ++k, t *= 0.5) {
      Vec3 p = surface ? on_surface[static_cast<std::size_t>(k)] : p0 + t * (target - p0);
      if ((!surface && !constrain(v, p)) || p == p0 || !finite(p)) continue;
      if (!loaded) {
        load(s, v, false);
        loaded = true;
      }
      if (failed != kNone && one_term_fails(s, failed, p, s.min)) continue;
      if (!try_position(s, p, s.min, failed)) continue;
      double sum = 0;
      for (std::size_t j = 0; j < s.n; ++j) sum += s.trial_score[j];
      if (sum >= s.sum) {
        commit(s, p, s.trial_score, now);
        return true;
      }
    }
    lap_failed_at_[v] = now;
    return false;
  }

  /// The compass directions of v, each as long as the mean edge at v: the coordinate
  /// axes and the cube diagonals (14) for an interior node, the two tangents and their
  /// diagonals (8) for a plane or surface node, the line's two directions for a line node.
  void directions(const Star& s, std::vector<Vec3>& out) const {
    out.clear();
    const Vec3 p0 = pts_[s.v];
    double len = 0;
    for (std::size_t j = 0; j < s.n; ++j)
      for (int a = 0; a < 3; ++a) len += norm(s.block.get(j, static_cast<std::size_t>(hex::corner_along(s.corner[j], a))) - p0);
    len /= static_cast<double>(3 * s.n);
    if (!(len > 0)) return;
    const Kind k = kind_[s.v];
    if (k == Kind::Free) {
      for (int a = 0; a < 3; ++a) {
        Vec3 e{};
        e[a] = len;
        out.push_back(e);
        out.push_back(-1.0 * e);
      }
      const double r = len / std::sqrt(3.0);
      for (int m = 0; m < 8; ++m) out.push_back({(m & 1) ? r : -r, (m & 2) ? r : -r, (m & 4) ? r : -r});
      return;
    }
    const Slide& sl = slides_[slide_of_[s.v]];
    out.push_back(len * sl.t1);
    out.push_back(-len * sl.t1);
    if (k == Kind::Line) return;
    out.push_back(len * sl.t2);
    out.push_back(-len * sl.t2);
    const double r = len / std::sqrt(2.0);
    for (int m = 0; m < 4; ++m) out.push_back(((m & 1) ? r : -r) * sl.t1 + ((m & 2) ? r : -r) * sl.t2);
  }

  /// Turns the direction set by a random rotation: about a random axis for an interior
  /// node, about the normal for a plane or surface node (a line node keeps its two).
  void rotate(std::uint32_t v, std::vector<Vec3>& dirs, Random& rng) const {
    const Kind k = kind_[v];
    if (k == Kind::Line) return;
    const double angle = 2 * std::numbers::pi * rng.uniform();
    Vec3 axis;
    if (k == Kind::Free) {
      // A uniform random axis: z uniform in [-1, 1], azimuth uniform.
      const double z = 2 * rng.uniform() - 1, phi = 2 * std::numbers::pi * rng.uniform(), r = std::sqrt(1 - z * z);
      axis = {r * std::cos(phi), r * std::sin(phi), z};
    } else {
      axis = slides_[slide_of_[v]].n;
    }
    const double c = std::cos(angle), sn = std::sin(angle);
    for (Vec3& d : dirs) d = c * d + sn * cross(axis, d) + (1 - c) * dot(axis, d) * axis;  // Rodrigues
  }

  /// The moved terms, the lowest first: the order in which a trial is most likely to fail
  /// early (then try_position_ordered moves each term that fails to the front).
  static void sort_order(Star& s) {
    const std::size_t total = kMovedTerms * s.n;
    grow(s.order, total);
    for (std::size_t i = 0; i < total; ++i) s.order[i] = static_cast<std::uint16_t>(i);
    const auto before = [&](std::uint16_t a, std::uint16_t b) {
      return s.terms[a] < s.terms[b] || (s.terms[a] == s.terms[b] && a < b);
    };
    // Only the first ones need to be the lowest: they are the one-by-one terms.
    const std::size_t head = std::min(total, 2 * kOneByOne);
    std::partial_sort(s.order.begin(), s.order.begin() + static_cast<std::ptrdiff_t>(head),
                      s.order.begin() + static_cast<std::ptrdiff_t>(total), before);
  }

  /// No position of v beats objective f: every trial's minimum is at most the lowest
  /// term v does not move, so if that is f.min and none of v's own terms is at it or
  /// within kNearMin above it (the objective's second and third parts are already 0),
  /// nothing can be better.
  [[nodiscard]] static bool cannot_improve(const Star& s, const Objective& f) {
    if (f.at_min != 0 || f.deficit != 0) return false;
    double bound = HUGE_VAL;
    for (std::size_t j = 0; j < s.n; ++j) bound = std::min(bound, s.fixed_min[j]);
    return bound <= f.min;
  }

  /// The quality move of v (smooth.hpp): if one of its hexes is below optimise_below, a
  /// compass search from its position for a better objective: polls the directions (from
  /// the last successful one) at a fraction of their length, 1/4 at first, doubled (up to
  /// 1/2) after a success and halved after a failed poll, down to 1e-4; commits the best
  /// position found within search_evaluations trials. A trial is kept only if it beats the
  /// objective and leaves every valid hex valid.
  bool quality_move(Star& s, std::uint32_t v, std::uint32_t now) {
    const auto hs = mesh_.vertex_hexes(VertexId(v));
    if (std::none_of(hs.begin(), hs.end(), [&](std::uint32_t h) { return q_[h] < o_.optimise_below; }) ||
        unchanged_since(v, search_failed_at_[v]))
      return false;
    load(s, v, true);
    Objective f = objective(s, s.score, s.terms);
    if (cannot_improve(s, f)) {
      search_failed_at_[v] = now;
      return false;
    }
    directions(s, s.dirs);
    if (s.dirs.empty()) {
      search_failed_at_[v] = now;
      return false;
    }
    sort_order(s);
    prepare_search(s);
    const Vec3 start = pts_[v];
    Vec3 p = start;
    double step = 0.25;
    int evals = 0;
    std::size_t first = 0;
    Random rng(v, moves_of_[v]);
    std::vector<Vec3>& dirs = s.dirs;
    const bool surface = kind_[v] == Kind::Surface;
    while (evals < o_.search_evaluations && step > 1e-4) {
      bool improved = false;
      for (std::size_t i = 0; i < dirs.size() && evals < o_.search_evaluations; ++i) {
        const std::size_t d = (first + i) % dirs.size();
        Vec3 c;
        if (surface) {  // the poll's next kPatchLanes trials projected at once (the same points)
          if (i % kPatchLanes == 0) {
            const std::size_t m = std::min(kPatchLanes, dirs.size() - i);
            for (std::size_t j = 0; j < m; ++j) s.unprojected[j] = p + step * dirs[(first + i + j) % dirs.size()];
            project_on_patch(slides_[slide_of_[v]], s.unprojected.data(), m, s.projected.data());
          }
          c = s.projected[i % kPatchLanes];
        } else {
          c = p + step * dirs[d];
          if (!constrain(v, c)) continue;
        }
        if (c == p) continue;
        ++evals;
        if (!finite(c) || !try_position_ordered(s, c, f.min)) continue;
        const Objective fc = objective(s, s.trial_score, s.trial_terms);
        if (better(fc, f)) {
          p = c;
          f = fc;
          std::swap(s.score, s.trial_score);
          std::swap(s.terms, s.trial_terms);
          for (std::size_t j = 0; j < s.n; ++j) s.valid[j] = is_valid_hex(s.score[j]) ? 1 : 0;
          first = d;
          improved = true;
          break;
        }
      }
      if (improved && cannot_improve(s, f)) break;
      step = improved ? std::min(2 * step, 0.5) : 0.5 * step;
      if (!improved) rotate(v, dirs, rng);
    }
    if (p == start) {
      search_failed_at_[v] = now;
      return false;
    }
    commit(s, p, s.score, now);
    return true;
  }

  HexMesh& mesh_;
  const SmoothOptions& o_;
  std::span<Vec3> pts_;
  std::span<const HexCell> cells_;
  std::span<Kind> kind_;
  std::span<std::uint32_t> slide_of_;
  // The arrays below whose size is known from the mesh: in one block (arena_, on huge pages
  // when large), taken in turn (take()), so that a smoothing touches few fresh pages (a fresh
  // 4 KiB page costs a fault, about 10 us on the project's virtual machine: 2,600 of them
  // were a fifth of the 10^5-hex benchmark).
  BigBuf<std::byte> arena_;
  std::size_t arena_used_ = 0;
  std::span<Slide> slides_;
  std::span<HalfFaceId> patch_;

  std::span<std::uint32_t> slide_vertex_;  // per slide: its node
  // Per entry of patch_: its face's FaceQuad, and whether the face is convex in its node's
  // plane (plane nodes: in_plane_patch).
  std::span<std::uint32_t> patch_face_;
  std::span<char> patch_convex_;
  std::span<FaceQuad> face_quads_;  // per boundary face in patch_ (number_patch_faces)
  [[nodiscard]] const FaceQuad& patch_quad(std::uint32_t entry) const { return face_quads_[patch_face_[entry]]; }
  // Per hex: the score (scaled Jacobian, degenerate -3) and the step at which it last changed.
  std::span<double> q_;
  // Per vertex-hex incidence (in the order of HexMesh::vertex_hexes, from inc_base_): the
  // vertex's corner in the hex.
  std::span<std::uint8_t> inc_corner_;
  const std::uint32_t* inc_base_ = nullptr;
  std::span<std::uint32_t> hex_changed_at_;
  // Per vertex: the Laplacian's neighbours (CSR), whether it moved, how often (its search's
  // seed), and the steps at which its last Laplacian trial and search found nothing.
  std::span<std::uint32_t> nb_begin_;
  BigBuf<std::uint32_t> nb_;
  std::span<char> moved_;
  std::span<std::uint32_t> moves_of_, lap_failed_at_, search_failed_at_;
  // The movable nodes by colour (CSR): no two of one colour share a hex.
  std::vector<std::uint32_t> colour_begin_;
  std::span<std::uint32_t> colour_nodes_, colour_of_;
  // sweep's tiles: kTile node ids each; per colour and tile, where its nodes begin in
  // colour_nodes_ (colour c's at c (tiles + 1)); per tile, the last tile its hexes reach.
  static constexpr std::size_t kTile = 1024;
  std::vector<std::size_t> tile_begin_;
  std::vector<std::size_t> reach_;
  std::span<std::uint32_t> tile_of_;  // per node: the tile of the lowest node id in its hexes
  std::uint32_t now_ = 0;  // the stamp of the last colour of the last pass run; 0 = none yet
  int laplacian_steps_ = 3;  // the Laplacian's step lengths: 1, 1/2, ... of the way
  std::optional<Workers> workers_;
  std::vector<Star> scratch_;  // per worker
};

}  // namespace

SmoothReport smooth(HexMesh& mesh, const SmoothOptions& options) {
  if (!options.frozen.empty() && options.frozen.size() != mesh.n_vertices())
    throw Error("smooth: the frozen mask has " + std::to_string(options.frozen.size()) + " entries, the mesh " +
                std::to_string(mesh.n_vertices()) + " vertices");
  if (options.iterations < 0) throw Error("smooth: iterations must be >= 0, got " + std::to_string(options.iterations));
  if (options.search_evaluations < 1)
    throw Error("smooth: search_evaluations must be >= 1, got " + std::to_string(options.search_evaluations));
  if (options.quality_passes < 1)
    throw Error("smooth: quality_passes must be >= 1, got " + std::to_string(options.quality_passes));
  if (!(options.feature_angle_degrees > 0 && options.feature_angle_degrees < 180))
    throw Error("smooth: feature_angle_degrees must be in (0, 180)");
  if (std::isnan(options.optimise_below)) throw Error("smooth: optimise_below is NaN");
  if (options.threads < 1) throw Error("smooth: threads must be >= 1, got " + std::to_string(options.threads));
  const auto pts = mesh.points();
  for (std::size_t v = 0; v < pts.size(); ++v)
    if (!std::isfinite(pts[v].x) || !std::isfinite(pts[v].y) || !std::isfinite(pts[v].z))
      throw Error("smooth: vertex " + std::to_string(v) + " has a non-finite coordinate");
  Smoother s(mesh, options);
  return s.run();
}

std::vector<char> unrefined_vertices(const HexMesh& mesh) {
  const Attribute* a = mesh.hex_attributes().find(keys::level);
  if (a == nullptr)
    throw Error("the mesh has no hex attribute 'level' (written by refinement: 0 = an untouched input cell)");
  if (a->components != 1) throw Error("hex attribute 'level' has " + std::to_string(a->components) + " components, expected 1");
  std::vector<char> frozen(mesh.n_vertices(), 0);
  for (const HexId h : mesh.hexes()) {
    const bool zero = a->is_int() ? std::get<0>(a->values)[h.idx()] == 0 : std::get<1>(a->values)[h.idx()] == 0.0;
    if (zero)
      for (std::uint32_t v : mesh.cell(h)) frozen[v] = 1;
  }
  return frozen;
}

int back_off_flat(HexMesh& mesh, std::span<const std::uint32_t> vertices, std::span<const Vec3> anchors,
                  std::span<const std::uint32_t> watched, const BackOffOptions& options) {
  if (vertices.size() != anchors.size())
    throw Error("back_off_flat: " + std::to_string(vertices.size()) + " vertices but " +
                std::to_string(anchors.size()) + " anchors");
  const std::size_t nv = mesh.n_vertices();
  std::vector<std::uint32_t> slot(nv, kInvalidIndex);  // vertex -> its index in `vertices`
  for (std::size_t k = 0; k < vertices.size(); ++k) {
    if (vertices[k] >= nv) throw Error("back_off_flat: vertex " + std::to_string(vertices[k]) + " out of range");
    slot[vertices[k]] = static_cast<std::uint32_t>(k);
  }
  for (std::uint32_t h : watched)
    if (h >= mesh.n_hexes()) throw Error("back_off_flat: hex " + std::to_string(h) + " out of range");
  const auto pts = mesh.points_mutable();
  const auto sj = [&](std::uint32_t h) { return scaled_jacobian(mesh.hex_points(HexId(h))); };
  std::vector<Vec3> saved(vertices.size());
  int kept = 0;
  for (int round = 0; round < options.max_rounds; ++round) {
    std::vector<char> back(vertices.size(), 0);
    double worst = HUGE_VAL;
    for (std::uint32_t h : watched) {
      const double q = sj(h);
      worst = std::fmin(worst, q);
      if (q < options.flat)
        for (std::uint32_t v : mesh.cell(HexId(h)))
          if (slot[v] != kInvalidIndex) back[slot[v]] = 1;
    }
    if (worst >= options.flat) break;
    for (std::size_t k = 0; k < vertices.size(); ++k) saved[k] = pts[vertices[k]];
    for (std::size_t k = 0; k < vertices.size(); ++k)
      if (back[k]) pts[vertices[k]] = 0.5 * (pts[vertices[k]] + anchors[k]);
    double after = HUGE_VAL;
    for (std::uint32_t h : watched) after = std::fmin(after, sj(h));
    if (after <= worst) {  // no better: keep the previous round's positions
      for (std::size_t k = 0; k < vertices.size(); ++k) pts[vertices[k]] = saved[k];
      break;
    }
    ++kept;
  }
  return kept;
}

}  // namespace hexdual
