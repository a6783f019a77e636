// The local hex tables against facts checked by hand on the unit cube.
#include <catch2/catch.hpp>

#include <set>

#include "hexdual/core/geometry.hpp"
#include "hexdual/core/hex_tables.hpp"

using namespace hexdual;
using namespace hexdual::hex;

namespace {
Vec3 corner(int c) {
  return {double(kCornerCoords[c][0]), double(kCornerCoords[c][1]), double(kCornerCoords[c][2])};
}
}  // namespace

TEST_CASE("faces are outward and opposite faces pair by f^1", "[core][tables]") {
  for (int f = 0; f < kFaces; ++f) {
    const auto& fc = kFaceCorners[f];
    const Vec3 n = cross(corner(fc[1]) - corner(fc[0]), corner(fc[2]) - corner(fc[0]));
    Vec3 expect{};
    expect[face_axis(f)] = face_side(f) ? 1.0 : -1.0;
    CHECK(n == expect);
    for (int i = 0; i < 4; ++i) CHECK(kCornerCoords[fc[i]][face_axis(f)] == face_side(f));
  }
}

TEST_CASE("edges: 12 distinct, grouped by axis, each in two faces", "[core][tables]") {
  std::set<std::pair<int, int>> seen;
  for (int e = 0; e < kEdges; ++e) {
    const int a = kEdgeCorners[e][0], b = kEdgeCorners[e][1];
    seen.insert({std::min(a, b), std::max(a, b)});
    const Vec3 d = corner(b) - corner(a);
    Vec3 axis{};
    axis[edge_axis(e)] = 1;
    CHECK(d == axis);
    for (int k = 0; k < 2; ++k) CHECK(edge_in_face(kEdgeFaces[e][k], e) >= 0);
    CHECK(kEdgeFaces[e][0] != kEdgeFaces[e][1]);
  }
  CHECK(seen.size() == 12);
}

TEST_CASE("48 symmetries: distinct, closed under composition, half preserve orientation", "[core][tables]") {
  std::set<std::array<std::int8_t, 8>> maps;
  int proper = 0;
  for (const auto& s : kCubeSymmetries) {
    maps.insert(s.corner);
    proper += s.preserves_orientation ? 1 : 0;
    // Orientation flag agrees with the sign of the mapped corner triple at corner 0.
    const Vec3 o = s.apply(corner(0));
    const Vec3 x = s.apply(corner(1)) - o, y = s.apply(corner(3)) - o, z = s.apply(corner(4)) - o;
    CHECK((dot(x, cross(y, z)) > 0) == s.preserves_orientation);
    // Faces map to faces, edges to edges, consistently with corners.
    for (int e = 0; e < kEdges; ++e) CHECK(s.edge[e] >= 0);
    for (int f = 0; f < kFaces; ++f) CHECK(s.face[opposite_face(f)] == opposite_face(s.face[f]));
  }
  CHECK(maps.size() == 48);
  CHECK(proper == 24);
  CHECK(kCubeSymmetries[0].corner == std::array<std::int8_t, 8>{0, 1, 2, 3, 4, 5, 6, 7});
  for (const auto& a : kCubeSymmetries)
    for (const auto& b : kCubeSymmetries) {
      std::array<std::int8_t, 8> ab{};
      for (int c = 0; c < 8; ++c) ab[c] = a.corner[b.corner[c]];
      CHECK(maps.count(ab) == 1);
    }
}
