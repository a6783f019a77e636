// The local tables of one hexahedron: corners, edges, faces, parallel groups,
// opposite faces and the 48 symmetries of the cube.
//
// This is the one place these tables live; every layer uses them. Corners are in
// VTK order on the unit cube:
//
//        7-------6          corner  (x,y,z)
//       /|      /|            0 (0,0,0)  4 (0,0,1)
//      4-------5 |            1 (1,0,0)  5 (1,0,1)
//      | 3-----|-2            2 (1,1,0)  6 (1,1,1)
//      |/      |/             3 (0,1,0)  7 (0,1,1)
//      0-------1      z^ y/ ->x
//
// Faces are numbered by axis and side, so that the opposite of face f is f^1 and
// its normal axis is f/2:  0 x-, 1 x+, 2 y-, 3 y+, 4 z-, 5 z+.  Each face lists its
// corners counter-clockwise seen from outside (outward normal by the right-hand rule).
//
// Edges are numbered by axis, so that edge e is parallel to axis e/4 and the three
// parallel groups are {0..3}, {4..7}, {8..11}. Within a group the edges are ordered
// by the other two coordinates (lower axis first): (0,0), (1,0), (0,1), (1,1).
// Each edge runs from its lower to its upper corner along its axis.
#pragma once

#include <array>
#include <cstdint>

namespace hexdual::hex {

inline constexpr int kCorners = 8;
inline constexpr int kEdges = 12;
inline constexpr int kFaces = 6;
inline constexpr int kSymmetries = 48;

/// Unit-cube coordinates (0 or 1) of each corner.
inline constexpr std::array<std::array<std::int8_t, 3>, 8> kCornerCoords{{
    {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}};

/// The corner at unit-cube coordinates (x, y, z), each 0 or 1.
[[nodiscard]] constexpr int corner_at(int x, int y, int z) {
  return 4 * z + (y != 0 ? (x != 0 ? 2 : 3) : (x != 0 ? 1 : 0));
}

/// Corners of each face, counter-clockwise seen from outside.
inline constexpr std::array<std::array<std::int8_t, 4>, 6> kFaceCorners{{
    {0, 4, 7, 3},  // x-
    {1, 2, 6, 5},  // x+
    {0, 1, 5, 4},  // y-
    {3, 7, 6, 2},  // y+
    {0, 3, 2, 1},  // z-
    {4, 5, 6, 7},  // z+
}};

/// Endpoints of each edge, lower corner first along the edge's axis.
inline constexpr std::array<std::array<std::int8_t, 2>, 12> kEdgeCorners{{
    {0, 1}, {3, 2}, {4, 5}, {7, 6},   // parallel to x
    {0, 3}, {1, 2}, {4, 7}, {5, 6},   // parallel to y
    {0, 4}, {1, 5}, {3, 7}, {2, 6},   // parallel to z
}};

[[nodiscard]] constexpr int opposite_face(int f) { return f ^ 1; }
[[nodiscard]] constexpr int face_axis(int f) { return f >> 1; }
[[nodiscard]] constexpr int face_side(int f) { return f & 1; }
[[nodiscard]] constexpr int face_of(int axis, int side) { return 2 * axis + side; }
[[nodiscard]] constexpr int edge_axis(int e) { return e >> 2; }

/// The local edge joining corners a and b, or -1 if they are not joined by an edge.
[[nodiscard]] constexpr int edge_between(int a, int b) {
  for (int e = 0; e < kEdges; ++e) {
    if ((kEdgeCorners[e][0] == a && kEdgeCorners[e][1] == b) ||
        (kEdgeCorners[e][0] == b && kEdgeCorners[e][1] == a))
      return e;
  }
  return -1;
}

namespace detail {
constexpr std::array<std::array<std::int8_t, 8>, 8> make_corner_pair_edge() {
  std::array<std::array<std::int8_t, 8>, 8> t{};
  for (int a = 0; a < kCorners; ++a)
    for (int b = 0; b < kCorners; ++b) t[a][b] = static_cast<std::int8_t>(edge_between(a, b));
  return t;
}
}  // namespace detail

namespace detail {
constexpr std::array<std::array<std::int8_t, 8>, 8> make_diagonal_face() {
  std::array<std::array<std::int8_t, 8>, 8> t{};
  for (auto& row : t) row.fill(-1);
  for (int f = 0; f < 6; ++f)
    for (int i = 0; i < 4; ++i) t[kFaceCorners[f][i]][kFaceCorners[f][(i + 2) % 4]] = static_cast<std::int8_t>(f);
  return t;
}
}  // namespace detail

/// kDiagonalFace[a][b]: the face in which corners a and b are diagonally opposite, or -1.
inline constexpr auto kDiagonalFace = detail::make_diagonal_face();

/// kCornerPairEdge[a][b]: the local edge joining corners a and b, or -1 (a table
/// lookup for edge_between on hot paths).
inline constexpr auto kCornerPairEdge = detail::make_corner_pair_edge();

namespace detail {
constexpr std::array<std::array<std::int8_t, 4>, 6> make_face_edges() {
  std::array<std::array<std::int8_t, 4>, 6> t{};
  for (int f = 0; f < kFaces; ++f)
    for (int i = 0; i < 4; ++i)
      t[f][i] = static_cast<std::int8_t>(edge_between(kFaceCorners[f][i], kFaceCorners[f][(i + 1) % 4]));
  return t;
}
constexpr std::array<std::array<std::int8_t, 2>, 12> make_edge_faces() {
  std::array<std::array<std::int8_t, 2>, 12> t{};
  for (auto& row : t) row = {-1, -1};
  const auto fe = make_face_edges();
  for (int f = 0; f < kFaces; ++f)
    for (int i = 0; i < 4; ++i) {
      auto& slot = t[fe[f][i]];
      slot[slot[0] < 0 ? 0 : 1] = static_cast<std::int8_t>(f);
    }
  return t;
}
constexpr std::array<std::array<std::int8_t, 3>, 8> make_corner_edges() {
  std::array<std::array<std::int8_t, 3>, 8> t{};
  for (int e = 0; e < kEdges; ++e)
    for (int k = 0; k < 2; ++k) t[kEdgeCorners[e][k]][edge_axis(e)] = static_cast<std::int8_t>(e);
  return t;
}
constexpr std::array<std::array<std::int8_t, 3>, 8> make_corner_faces() {
  std::array<std::array<std::int8_t, 3>, 8> t{};
  for (int c = 0; c < kCorners; ++c)
    for (int a = 0; a < 3; ++a) t[c][a] = static_cast<std::int8_t>(face_of(a, kCornerCoords[c][a]));
  return t;
}
}  // namespace detail

/// Edges of each face; edge i joins kFaceCorners[f][i] and kFaceCorners[f][i+1].
inline constexpr auto kFaceEdges = detail::make_face_edges();
/// The two faces containing each edge (lower face id first).
inline constexpr auto kEdgeFaces = detail::make_edge_faces();
/// The edge at each corner along each axis: kCornerEdges[c][axis].
inline constexpr auto kCornerEdges = detail::make_corner_edges();
/// The face at each corner normal to each axis: kCornerFaces[c][axis].
inline constexpr auto kCornerFaces = detail::make_corner_faces();
/// The corner joined to corner c by its edge along `axis`.
[[nodiscard]] constexpr int corner_along(int c, int axis) {
  const auto& ec = kEdgeCorners[static_cast<std::size_t>(kCornerEdges[static_cast<std::size_t>(c)][static_cast<std::size_t>(axis)])];
  return ec[0] == c ? ec[1] : ec[0];
}

/// The corner diagonally opposite c in the hex.
[[nodiscard]] constexpr int opposite_corner(int c) {
  return corner_at(1 - kCornerCoords[c][0], 1 - kCornerCoords[c][1], 1 - kCornerCoords[c][2]);
}

/// Position of corner c in face f's corner list, or -1.
[[nodiscard]] constexpr int corner_in_face(int f, int c) {
  for (int i = 0; i < 4; ++i)
    if (kFaceCorners[f][i] == c) return i;
  return -1;
}

/// Position of edge e in face f's edge list, or -1.
[[nodiscard]] constexpr int edge_in_face(int f, int e) {
  for (int i = 0; i < 4; ++i)
    if (kFaceEdges[f][i] == e) return i;
  return -1;
}

/// The edge of face f opposite edge e inside that face (the "opposite in a quad" of sheets).
[[nodiscard]] constexpr int opposite_edge_in_face(int f, int e) {
  const int i = edge_in_face(f, e);
  return i < 0 ? -1 : kFaceEdges[f][(i + 2) % 4];
}

/// A symmetry of the cube: q[i] = flip[i] ? 1 - p[perm[i]] : p[perm[i]].
/// corner/edge/face give the image of each local entity under the map.
struct CubeSymmetry {
  std::array<std::int8_t, 3> perm{};
  std::array<std::int8_t, 3> flip{};
  std::array<std::int8_t, 8> corner{};
  std::array<std::int8_t, 12> edge{};
  std::array<std::int8_t, 6> face{};
  bool preserves_orientation = true;

  /// Image of a point of the unit cube.
  template <class P>
  [[nodiscard]] constexpr P apply(const P& p) const {
    P q = p;
    for (int i = 0; i < 3; ++i) q[i] = flip[i] ? 1 - p[perm[i]] : p[perm[i]];
    return q;
  }
};

namespace detail {
constexpr std::array<CubeSymmetry, 48> make_symmetries() {
  std::array<CubeSymmetry, 48> out{};
  constexpr std::array<std::array<std::int8_t, 3>, 6> perms{{{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  constexpr std::array<bool, 6> perm_even{true, false, false, true, true, false};
  int n = 0;
  for (int p = 0; p < 6; ++p) {
    for (int flips = 0; flips < 8; ++flips) {
      CubeSymmetry s{};
      s.perm = perms[p];
      int nflips = 0;
      for (int i = 0; i < 3; ++i) {
        s.flip[i] = static_cast<std::int8_t>((flips >> i) & 1);
        nflips += s.flip[i];
      }
      s.preserves_orientation = perm_even[p] == (nflips % 2 == 0);
      for (int c = 0; c < kCorners; ++c) {
        int q[3];
        for (int i = 0; i < 3; ++i) {
          const int v = kCornerCoords[c][s.perm[i]];
          q[i] = s.flip[i] ? 1 - v : v;
        }
        s.corner[c] = static_cast<std::int8_t>(corner_at(q[0], q[1], q[2]));
      }
      for (int e = 0; e < kEdges; ++e)
        s.edge[e] = static_cast<std::int8_t>(edge_between(s.corner[kEdgeCorners[e][0]], s.corner[kEdgeCorners[e][1]]));
      for (int f = 0; f < kFaces; ++f) {
        // The image face is the one containing the images of f's corners.
        for (int g = 0; g < kFaces; ++g) {
          int hits = 0;
          for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) hits += (s.corner[kFaceCorners[f][i]] == kFaceCorners[g][j]) ? 1 : 0;
          if (hits == 4) s.face[f] = static_cast<std::int8_t>(g);
        }
      }
      out[n++] = s;
    }
  }
  return out;
}
}  // namespace detail

/// The 48 symmetries of the cube; index 0 is the identity. Index = 8 * permutation + flip bits.
inline constexpr auto kCubeSymmetries = detail::make_symmetries();

/// Corner order that mirrors a hex in x (0<->1, 3<->2, 4<->5, 7<->6): applied after an
/// orientation-reversing symmetry it restores a right-handed (positive volume) node order.
inline constexpr std::array<std::int8_t, 8> kMirrorX{1, 0, 3, 2, 5, 4, 7, 6};

}  // namespace hexdual::hex
