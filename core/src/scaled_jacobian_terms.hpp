// The pieces of Verdict's scaled Jacobian (quality.hpp) one at a time, for the two places
// that compute it: quality.cpp (the whole hex) and smooth.cpp (only the terms a moved
// node changes, each its own early exit). Both use these definitions, so a term computed
// either way has the same bits, and the smoother's cached scores are exactly what
// scaled_jacobian() returns for the same points. Private to core/.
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

/// The centre's term (the principal axes: sums of the four edge vectors of each direction).
inline bool centre_term(const HexPoints& p, double& out) {
  const Vec3 x1 = (p[1] - p[0]) + (p[2] - p[3]) + (p[5] - p[4]) + (p[6] - p[7]);
  const Vec3 x2 = (p[3] - p[0]) + (p[2] - p[1]) + (p[7] - p[4]) + (p[6] - p[5]);
  const Vec3 x3 = (p[4] - p[0]) + (p[5] - p[1]) + (p[6] - p[2]) + (p[7] - p[3]);
  return scaled_term(x1, x2, x3, out);
}

/// Corner c's term.
inline bool corner_term(const HexPoints& p, int c, double& out) {
  const auto& k = kCornerTriples[static_cast<std::size_t>(c)];
  const Vec3 o = p[static_cast<std::size_t>(k[0])];
  return scaled_term(p[static_cast<std::size_t>(k[1])] - o, p[static_cast<std::size_t>(k[2])] - o,
                     p[static_cast<std::size_t>(k[3])] - o, out);
}

}  // namespace hexdual::sj
