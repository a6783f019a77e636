#include "hexdual/core/geometry.hpp"

namespace hexdual {

BoundingBox bounding_box(std::span<const Vec3> points) {
  BoundingBox b;
  for (const Vec3& p : points) b.add(p);
  return b;
}

Vec3 trilinear(const HexPoints& p, Vec3 uvw) {
  const double u = uvw.x, v = uvw.y, w = uvw.z;
  const double wt[8] = {(1 - u) * (1 - v) * (1 - w), u * (1 - v) * (1 - w), u * v * (1 - w), (1 - u) * v * (1 - w),
                        (1 - u) * (1 - v) * w,       u * (1 - v) * w,       u * v * w,       (1 - u) * v * w};
  Vec3 q{};
  for (int i = 0; i < 8; ++i) q += wt[i] * p[i];
  return q;
}

double hex_volume(const HexPoints& p) {
  // The Jacobian determinant of the trilinear map is a polynomial of degree 2 in each
  // of u, v, w; the 2-point Gauss rule per direction integrates it exactly.
  constexpr double g[2] = {0.21132486540518711775, 0.78867513459481288225};
  double vol = 0;
  for (double u : g)
    for (double v : g)
      for (double w : g) {
        const Vec3 du = (1 - v) * (1 - w) * (p[1] - p[0]) + v * (1 - w) * (p[2] - p[3]) + (1 - v) * w * (p[5] - p[4]) +
                        v * w * (p[6] - p[7]);
        const Vec3 dv = (1 - u) * (1 - w) * (p[3] - p[0]) + u * (1 - w) * (p[2] - p[1]) + (1 - u) * w * (p[7] - p[4]) +
                        u * w * (p[6] - p[5]);
        const Vec3 dw = (1 - u) * (1 - v) * (p[4] - p[0]) + u * (1 - v) * (p[5] - p[1]) + u * v * (p[6] - p[2]) +
                        (1 - u) * v * (p[7] - p[3]);
        vol += dot(du, cross(dv, dw)) / 8.0;
      }
  return vol;
}

}  // namespace hexdual
