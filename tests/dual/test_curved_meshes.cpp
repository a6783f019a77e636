// The curved test meshes of tests/curved_meshes.hpp: each is valid (every hex's scaled
// Jacobian Valid, conforming with no dangling chord by the dual/ checker), its boundary
// where the projection put it, and its hex count, singular edges and their valences are
// the hand-derived numbers of the header, counted here from the cell list alone (edges
// as vertex pairs, boundary faces as vertex quadruples used once), independently of the
// kernel, and checked against the kernel's edge_valences too.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <map>

#include "../curved_meshes.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/dual/conformity.hpp"
#include "hexdual/dual/dual.hpp"

using namespace hexdual;

namespace {

/// Edge valences from the cells alone: per edge (sorted vertex pair) its hexes, and
/// whether it lies on a face used by one hex only.
struct IndependentCount {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> hexes_at;
  std::map<std::pair<std::uint32_t, std::uint32_t>, bool> on_boundary;
  std::map<int, std::size_t> interior, boundary;  // valence -> edges
  std::size_t singular = 0;
};

IndependentCount count_edges(const HexMesh& m) {
  IndependentCount r;
  std::map<std::array<std::uint32_t, 4>, int> face_uses;
  for (const HexCell& c : m.cells()) {
    for (const auto& e : hex::kEdgeCorners) {
      const std::uint32_t a = c[static_cast<std::size_t>(e[0])], b = c[static_cast<std::size_t>(e[1])];
      ++r.hexes_at[{std::min(a, b), std::max(a, b)}];
    }
    for (const auto& f : hex::kFaceCorners) {
      std::array<std::uint32_t, 4> q{};
      for (std::size_t i = 0; i < 4; ++i) q[i] = c[static_cast<std::size_t>(f[i])];
      std::sort(q.begin(), q.end());
      ++face_uses[q];
    }
  }
  for (const HexCell& c : m.cells())
    for (const auto& f : hex::kFaceCorners) {
      std::array<std::uint32_t, 4> q{};
      for (std::size_t i = 0; i < 4; ++i) q[i] = c[static_cast<std::size_t>(f[i])];
      std::array<std::uint32_t, 4> key = q;
      std::sort(key.begin(), key.end());
      if (face_uses[key] != 1) continue;
      for (std::size_t i = 0; i < 4; ++i) {
        const std::uint32_t a = q[i], b = q[(i + 1) % 4];
        r.on_boundary[{std::min(a, b), std::max(a, b)}] = true;
      }
    }
  for (const auto& [e, n] : r.hexes_at) {
    const bool b = r.on_boundary.count(e) > 0;
    ++(b ? r.boundary : r.interior)[n];
    if (b ? n != 2 : n != 4) ++r.singular;
  }
  return r;
}

void require_valid_mesh(const HexMesh& m) {
  const QualityTable q = quality_table(m);
  INFO("min scaled Jacobian " << q.min);
  CHECK(q.invalid() == 0);
  CHECK(q.min > 0.1);  // not merely valid: usable test meshes
  const ConformityReport c = check_conformity(m);
  CHECK(c.conforming);
  CHECK(c.dangling_chords == 0);
  CHECK(c.nonmanifold_boundary() == 0);
}

std::size_t count(const std::map<int, std::size_t>& h, int valence) {
  const auto it = h.find(valence);
  return it == h.end() ? 0 : it->second;
}

}  // namespace

TEST_CASE("curved meshes: the 7-block ball", "[dual][curved]") {
  for (const auto& [n, m] : {std::pair{2, 1}, std::pair{3, 2}, std::pair{4, 3}}) {
    INFO("n " << n << ", m " << m);
    const HexMesh ball = curved_meshes::ball(n, m);
    CHECK(ball.n_hexes() == static_cast<std::size_t>(n * n * n + 6 * n * n * m));
    require_valid_mesh(ball);
    const IndependentCount e = count_edges(ball);
    // Inside: 12 n cube edges and 8 m corner lines of valence 3, nothing else singular.
    CHECK(count(e.interior, 3) == static_cast<std::size_t>(12 * n + 8 * m));
    CHECK(e.interior.size() == 2);  // valences 3 and 4 only
    CHECK(e.boundary.size() == 1);  // every boundary edge has 2 hexes
    CHECK(e.singular == static_cast<std::size_t>(12 * n + 8 * m));
    CHECK(edge_valences(ball).singular.size() == e.singular);
    const ConformityReport c = check_conformity(ball);
    CHECK(c.boundary_euler == 2);
    CHECK(c.boundary_components == 1);
    // The boundary is the unit sphere: every node of a boundary face at radius 1.
    for (std::uint32_t h = 0; h < ball.n_hexes(); ++h)
      for (int f = 0; f < 6; ++f)
        if (ball.is_boundary(half_face(HexId(h), f)))
          for (VertexId v : ball.face_vertices(half_face(HexId(h), f))) CHECK(norm(ball.point(v)) == Approx(1.0));
  }
}

TEST_CASE("curved meshes: the spherical shell, thin and thick", "[dual][curved]") {
  for (const auto& [n, m] : {std::pair{3, 1}, std::pair{4, 1}, std::pair{3, 3}}) {
    INFO("n " << n << ", m " << m);
    const HexMesh s = curved_meshes::shell(n, m, 1.0, 1.2);
    CHECK(s.n_hexes() == static_cast<std::size_t>(6 * n * n * m));
    require_valid_mesh(s);
    const IndependentCount e = count_edges(s);
    CHECK(count(e.interior, 3) == static_cast<std::size_t>(8 * m));
    CHECK(e.singular == static_cast<std::size_t>(8 * m));
    CHECK(edge_valences(s).singular.size() == e.singular);
    const ConformityReport c = check_conformity(s);
    CHECK(c.boundary_components == 2);  // two spheres
    CHECK(c.boundary_euler == 4);
    for (const Vec3& p : s.points()) {
      const double r = norm(p);
      CHECK((r == Approx(1.0) || r == Approx(1.2) || (r > 1.0 && r < 1.2)));
    }
  }
}

TEST_CASE("curved meshes: the O-grid torus", "[dual][curved]") {
  for (const auto& [around, k, l] : {std::array{8, 2, 1}, std::array{12, 2, 2}, std::array{10, 3, 1}}) {
    INFO("around " << around << ", k " << k << ", l " << l);
    const HexMesh t = curved_meshes::torus(around, k, l);
    CHECK(t.n_hexes() == static_cast<std::size_t>(around * (k * k + 4 * k * l)));
    require_valid_mesh(t);
    const IndependentCount e = count_edges(t);
    CHECK(count(e.interior, 3) == static_cast<std::size_t>(4 * around));
    CHECK(e.singular == static_cast<std::size_t>(4 * around));
    CHECK(edge_valences(t).singular.size() == e.singular);
    const ConformityReport c = check_conformity(t);
    CHECK(c.boundary_components == 1);
    CHECK(c.boundary_euler == 0);  // a torus
    // Boundary nodes on the tube: at distance 1 from the circle of radius 3.
    for (std::uint32_t h = 0; h < t.n_hexes(); ++h)
      for (int f = 0; f < 6; ++f)
        if (t.is_boundary(half_face(HexId(h), f)))
          for (VertexId v : t.face_vertices(half_face(HexId(h), f))) {
            const Vec3 p = t.point(v);
            CHECK(std::hypot(std::hypot(p.x, p.y) - 3.0, p.z) == Approx(1.0));
          }
  }
}

TEST_CASE("curved meshes: the bent polycube L", "[dual][curved]") {
  struct Case {
    int a, b, c, a0, b0;
  };
  for (const Case& k : {Case{4, 4, 2, 2, 2}, Case{6, 5, 3, 3, 2}, Case{5, 3, 1, 2, 1}}) {
    INFO("L " << k.a << "x" << k.b << "x" << k.c << " minus from " << k.a0 << "," << k.b0);
    const HexMesh p = curved_meshes::polycube_l(k.a, k.b, k.c, k.a0, k.b0);
    CHECK(p.n_hexes() == static_cast<std::size_t>(k.a * k.b * k.c - (k.a - k.a0) * (k.b - k.b0) * k.c));
    require_valid_mesh(p);
    const IndependentCount e = count_edges(p);
    // Boundary: 5 c convex vertical edges and 2 (2a + 2b) perimeter edges of valence 1,
    // c concave ones of valence 3; inside, nothing singular.
    CHECK(count(e.boundary, 1) == static_cast<std::size_t>(5 * k.c + 4 * (k.a + k.b)));
    CHECK(count(e.boundary, 3) == static_cast<std::size_t>(k.c));
    CHECK(count(e.interior, 3) + count(e.interior, 5) == 0);
    CHECK(e.singular == static_cast<std::size_t>(6 * k.c + 4 * (k.a + k.b)));
    CHECK(edge_valences(p).singular.size() == e.singular);
    CHECK(check_conformity(p).boundary_euler == 2);
  }
}
