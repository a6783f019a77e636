// The pieces of Verdict's scaled Jacobian (quality.hpp) one at a time, for the two places
// that compute it: quality.cpp (the whole hex) and smooth.cpp (only the terms a moved
// node changes, many at once). Both use these definitions, so a term computed either way
// has the same bits, and the smoother's cached scores are exactly what scaled_jacobian()
// returns for the same points. Private to core/.
#pragma once

#include <array>
#include <cmath>

#include "hexdual/core/geometry.hpp"
#include "hexdual/core/quality.hpp"

namespace hexdual::sj {

// Corner c and the three corners its vectors point to (a right-handed triple for a
// positive hex): the +x, +y, +z neighbours of corner 0 and their rotations.
inline constexpr std::array<std::array<int, 4>, 8> kCornerTriples{{
    {0, 1, 3, 4}, {1, 2, 0, 5}, {2, 3, 1, 6}, {3, 0, 2, 7},
    {4, 7, 5, 0}, {5, 4, 6, 1}, {6, 5, 7, 2}, {7, 6, 4, 3},
}};

/// One term det(a, b, c) / (|a||b||c|); false if a vector has zero length (Verdict's rule:
/// squared length <= kVerdictDblMin).
inline bool scaled_term(Vec3 a, Vec3 b, Vec3 c, double& out) {
  const double la = dot(a, a), lb = dot(b, b), lc = dot(c, c);
  if (la <= kVerdictDblMin || lb <= kVerdictDblMin || lc <= kVerdictDblMin) return false;
  out = dot(a, cross(b, c)) / std::sqrt(la * lb * lc);
  return true;
}

/// The same arithmetic on the vectors' coordinates, without a branch (so that a loop over
/// many terms vectorises): the term, or `degenerate` where a vector has zero length or the
/// term is NaN. Bit for bit scaled_term's value where that returns true.
inline double term_value_lengths(double ax, double ay, double az, double bx, double by, double bz, double cx, double cy,
                                 double cz, double la, double lb, double lc, double degenerate);

/// A vector's squared length, as term_value computes it.
inline double squared_length(double x, double y, double z) { return x * x + y * y + z * z; }

inline double term_value(double ax, double ay, double az, double bx, double by, double bz, double cx, double cy,
                         double cz, double degenerate) {
  return term_value_lengths(ax, ay, az, bx, by, bz, cx, cy, cz, squared_length(ax, ay, az), squared_length(bx, by, bz),
                            squared_length(cx, cy, cz), degenerate);
}

/// term_value with the squared lengths given (squared_length of the same vectors, or of the
/// vectors reversed: the same bits), for a caller that shares them between terms.
inline double term_value_lengths(double ax, double ay, double az, double bx, double by, double bz, double cx, double cy,
                                 double cz, double la, double lb, double lc, double degenerate) {
  const double rx = by * cz - bz * cy, ry = bz * cx - bx * cz, rz = bx * cy - by * cx;
  const double t = (ax * rx + ay * ry + az * rz) / std::sqrt(la * lb * lc);
  const bool ok = (la > kVerdictDblMin) & (lb > kVerdictDblMin) & (lc > kVerdictDblMin) & (t == t);
  return ok ? t : degenerate;
}

/// The edges summed into the centre's vectors: axis a is the sum, left to right, of
/// p[head] - p[tail] over kCentreEdges[a][i] = {head, tail}, i = 0..3 (centre_axes).
inline constexpr std::array<std::array<std::array<int, 2>, 4>, 3> kCentreEdges{{
    {{{1, 0}, {2, 3}, {5, 4}, {6, 7}}},
    {{{3, 0}, {2, 1}, {7, 4}, {6, 5}}},
    {{{4, 0}, {5, 1}, {6, 2}, {7, 3}}},
}};

/// The centre's vectors: the principal axes, sums of the four edge vectors of each direction.
/// (The smoother rebuilds them with one corner moved from partial sums of kCentreEdges in
/// this order of addition, which gives the same bits.)
inline std::array<Vec3, 3> centre_axes(const HexPoints& p) {
  return {(p[1] - p[0]) + (p[2] - p[3]) + (p[5] - p[4]) + (p[6] - p[7]),
          (p[3] - p[0]) + (p[2] - p[1]) + (p[7] - p[4]) + (p[6] - p[5]),
          (p[4] - p[0]) + (p[5] - p[1]) + (p[6] - p[2]) + (p[7] - p[3])};
}

/// Corner c's vectors: to its three neighbours of kCornerTriples, in that order.
inline std::array<Vec3, 3> corner_vectors(const HexPoints& p, int c) {
  const auto& k = kCornerTriples[static_cast<std::size_t>(c)];
  const Vec3 o = p[static_cast<std::size_t>(k[0])];
  return {p[static_cast<std::size_t>(k[1])] - o, p[static_cast<std::size_t>(k[2])] - o, p[static_cast<std::size_t>(k[3])] - o};
}

/// The centre's term.
inline bool centre_term(const HexPoints& p, double& out) {
  const auto x = centre_axes(p);
  return scaled_term(x[0], x[1], x[2], out);
}

/// Corner c's term.
inline bool corner_term(const HexPoints& p, int c, double& out) {
  const auto v = corner_vectors(p, c);
  return scaled_term(v[0], v[1], v[2], out);
}

}  // namespace hexdual::sj
