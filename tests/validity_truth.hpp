// An independent count of a mesh's invalid hexes, for the tests of the validity rule
// (written out here from the definition, not from core/quality.cpp): a hex is inverted
// where a corner's (or the centre's) normalised determinant a.(b x c) / (|a||b||c|) is
// below -1e-9, degenerate where one is within 1e-9 of 0 or a vector has zero length, and
// undefined where a coordinate is not finite. Corner c's vectors run to its three edge
// neighbours in the right-handed order of the unit cube; the centre's are the three sums
// of parallel edges.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

#include "hexdual/core/hex_mesh.hpp"

namespace validity_truth {

struct Count {
  std::size_t inverted = 0, degenerate = 0, undefined = 0;
  std::vector<std::size_t> invalid;  ///< ids of every hex that is not valid, ascending
  [[nodiscard]] std::size_t total() const { return inverted + degenerate + undefined; }
};

enum class Kind { Valid, Degenerate, Inverted, Undefined };

inline Kind classify(const std::array<std::array<double, 3>, 8>& p) {
  using V = std::array<double, 3>;
  for (const V& x : p)
    for (double c : x)
      if (!std::isfinite(c)) return Kind::Undefined;
  auto sub = [](V a, V b) { return V{a[0] - b[0], a[1] - b[1], a[2] - b[2]}; };
  auto add = [](V a, V b) { return V{a[0] + b[0], a[1] + b[1], a[2] + b[2]}; };
  auto len2 = [](V a) { return a[0] * a[0] + a[1] * a[1] + a[2] * a[2]; };
  // The smallest normalised determinant seen, and whether a vector had zero length.
  double lowest = 2;
  bool zero = false;
  auto term = [&](V a, V b, V c) {
    const double la = len2(a), lb = len2(b), lc = len2(c);
    if (la <= 1e-30 || lb <= 1e-30 || lc <= 1e-30) {
      zero = true;
      return;
    }
    const double det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
    const double t = det / std::sqrt(la * lb * lc);
    if (t < lowest) lowest = t;
  };
  // Corner c's neighbours along x, y, z of the unit cube (VTK corner order).
  const int nb[8][3] = {{1, 3, 4}, {0, 2, 5}, {3, 1, 6}, {2, 0, 7}, {5, 7, 0}, {4, 6, 1}, {7, 5, 2}, {6, 4, 3}};
  // Corners where x, y, z run backwards an odd number of times: the order flips the sign.
  const bool flip[8] = {false, true, false, true, true, false, true, false};
  for (int c = 0; c < 8; ++c) {
    const V a = sub(p[nb[c][0]], p[c]), b = sub(p[nb[c][1]], p[c]), d = sub(p[nb[c][2]], p[c]);
    if (flip[c]) term(b, a, d);
    else term(a, b, d);
  }
  const V x1 = add(add(sub(p[1], p[0]), sub(p[2], p[3])), add(sub(p[5], p[4]), sub(p[6], p[7])));
  const V x2 = add(add(sub(p[3], p[0]), sub(p[2], p[1])), add(sub(p[7], p[4]), sub(p[6], p[5])));
  const V x3 = add(add(sub(p[4], p[0]), sub(p[5], p[1])), add(sub(p[6], p[2]), sub(p[7], p[3])));
  term(x1, x2, x3);
  if (zero) return Kind::Degenerate;
  if (lowest < -1e-9) return Kind::Inverted;
  if (lowest <= 1e-9) return Kind::Degenerate;
  return Kind::Valid;
}

inline Count count(std::span<const hexdual::Vec3> points, std::span<const hexdual::HexCell> cells) {
  Count r;
  for (std::size_t h = 0; h < cells.size(); ++h) {
    std::array<std::array<double, 3>, 8> p{};
    for (int i = 0; i < 8; ++i) {
      const hexdual::Vec3& v = points[cells[h][static_cast<std::size_t>(i)]];
      p[static_cast<std::size_t>(i)] = {v.x, v.y, v.z};
    }
    const Kind k = classify(p);
    if (k == Kind::Valid) continue;
    r.invalid.push_back(h);
    if (k == Kind::Inverted) ++r.inverted;
    if (k == Kind::Degenerate) ++r.degenerate;
    if (k == Kind::Undefined) ++r.undefined;
  }
  return r;
}

inline Count count(const hexdual::HexMesh& m) { return count(m.points(), m.cells()); }

}  // namespace validity_truth
