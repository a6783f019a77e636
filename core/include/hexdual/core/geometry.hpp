// Points and the small vector algebra the rest of hexdual uses, plus hex volume,
// bounding boxes and the trilinear map of a hex.
#pragma once

#include <array>
#include <cmath>
#include <span>

namespace hexdual {

struct Vec3 {
  double x = 0, y = 0, z = 0;

  constexpr double& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  constexpr double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  friend constexpr Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
  friend constexpr Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
  friend constexpr Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
  friend constexpr Vec3 operator*(Vec3 a, double s) { return s * a; }
  constexpr Vec3& operator+=(Vec3 b) { x += b.x; y += b.y; z += b.z; return *this; }
  friend constexpr bool operator==(Vec3 a, Vec3 b) = default;
};

[[nodiscard]] constexpr double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
[[nodiscard]] constexpr Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
[[nodiscard]] inline double norm(Vec3 a) { return std::sqrt(dot(a, a)); }

/// The 8 corner positions of one hex, in VTK order.
using HexPoints = std::array<Vec3, 8>;

struct BoundingBox {
  Vec3 min{HUGE_VAL, HUGE_VAL, HUGE_VAL};
  Vec3 max{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  void add(Vec3 p) {
    for (int i = 0; i < 3; ++i) {
      min[i] = std::fmin(min[i], p[i]);
      max[i] = std::fmax(max[i], p[i]);
    }
  }
  [[nodiscard]] bool empty() const { return min.x > max.x; }
};

[[nodiscard]] BoundingBox bounding_box(std::span<const Vec3> points);

/// Volume of a hex with (possibly non-planar) faces: the integral of the trilinear
/// map's Jacobian determinant, exact for trilinear hexes. Negative when inverted.
[[nodiscard]] double hex_volume(const HexPoints& p);

/// The trilinear map of a hex: the image of (u,v,w) in [0,1]^3.
[[nodiscard]] Vec3 trilinear(const HexPoints& p, Vec3 uvw);

}  // namespace hexdual
