// The Verdict scaled Jacobian on hand-computed hexes and against an independent
// evaluation; the memo (bitwise the direct value); the quality table, histogram and the
// "scaled_jacobian" attribute.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <random>

#include "hexdual/core/grid.hpp"
#include "hexdual/core/hex_mesh.hpp"
#include "hexdual/core/quality.hpp"

using namespace hexdual;

namespace {

HexPoints unit_cube() {
  return {Vec3{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
}

// Independent evaluation of Verdict's formula through the trilinear map: at the corners
// the columns of its Jacobian matrix dX/du, dX/dv, dX/dw are the edge vectors along +u,
// +v, +w (the corner triples of Verdict are those three up to order and sign, with the
// same determinant); at the centre they are X1/4, X2/4, X3/4. The determinant is
// expanded by cofactors of an explicit 3x3 matrix.
double det3(const double m[3][3]) {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

/// The normalised Jacobian at the centre (index 0) and at corner c (index 1 + c).
std::array<double, 9> reference_terms(const HexPoints& p) {
  // Shape-function derivatives of the trilinear map at (u,v,w), corner c at kCornerCoords.
  const int cc[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  auto jac = [&](double u, double v, double w, double m[3][3]) {
    const double x[3] = {u, v, w};
    for (int r = 0; r < 3; ++r)
      for (int col = 0; col < 3; ++col) m[r][col] = 0;
    for (int c = 0; c < 8; ++c) {
      double f[3];
      for (int a = 0; a < 3; ++a) f[a] = cc[c][a] ? x[a] : 1 - x[a];
      const double d[3] = {(cc[c][0] ? 1 : -1) * f[1] * f[2], (cc[c][1] ? 1 : -1) * f[0] * f[2],
                           (cc[c][2] ? 1 : -1) * f[0] * f[1]};
      for (int col = 0; col < 3; ++col) {
        m[0][col] += d[col] * p[c].x;
        m[1][col] += d[col] * p[c].y;
        m[2][col] += d[col] * p[c].z;
      }
    }
  };
  std::array<double, 9> out{};
  const double pts[9][3] = {{0.5, 0.5, 0.5}, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                            {0, 0, 1},       {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  for (std::size_t i = 0; i < 9; ++i) {
    double m[3][3];
    jac(pts[i][0], pts[i][1], pts[i][2], m);
    double len = 1;
    for (int col = 0; col < 3; ++col) len *= std::sqrt(m[0][col] * m[0][col] + m[1][col] * m[1][col] + m[2][col] * m[2][col]);
    out[i] = det3(m) / len;
  }
  return out;
}

double reference_scaled_jacobian(const HexPoints& p) {
  const std::array<double, 9> t = reference_terms(p);
  return *std::min_element(t.begin(), t.end());
}

}  // namespace

TEST_CASE("scaled Jacobian of hand-computed hexes", "[core][quality]") {
  SECTION("unit cube and a scaled, translated box: 1") {
    CHECK(scaled_jacobian(unit_cube()) == Approx(1.0));
    HexPoints p = unit_cube();
    for (Vec3& q : p) q = Vec3{3 * q.x + 5, 0.5 * q.y - 2, 7 * q.z};
    CHECK(scaled_jacobian(p) == Approx(1.0));
  }
  SECTION("sheared hex") {
    // x' = x + z, y' = y + z/2: an affine map, so at every corner and at the centre the
    // three vectors are +-a, +-b, +-c with a = (1,0,0), b = (0,1,0), c = (1, 1/2, 1) (the
    // image of the z edge); det = 1 everywhere and |a| = |b| = 1, |c| = sqrt(1 + 1/4 + 1)
    // = 3/2, so the scaled Jacobian is 1 / (3/2) = 2/3.
    HexPoints p = unit_cube();
    for (Vec3& q : p) q = Vec3{q.x + q.z, q.y + 0.5 * q.z, q.z};
    CHECK(scaled_jacobian(p) == Approx(2.0 / 3.0).epsilon(1e-14));
  }
  SECTION("degenerate (flat) corner: 0") {
    // Node 0 moved to (1/2, 1/2, 0), the midpoint of 1-3: its vectors to 1 and 3 are
    // (1/2,-1/2,0) and (-1/2,1/2,0), antiparallel, so the corner's triple product is
    // exactly 0; every other corner and the centre stay positive (e.g. corner 1:
    // (0,1,0).((-1/2,1/2,0) x (0,0,1)) = 1/2; centre 4 * (3.5^2 - 0.5^2) = 48).
    HexPoints p = unit_cube();
    p[0] = {0.5, 0.5, 0};
    CHECK(scaled_jacobian(p) == 0.0);
  }
  SECTION("inverted hexes are negative") {
    HexPoints p = unit_cube();
    for (Vec3& q : p) q.z = -q.z;  // mirrored: every term is -1
    CHECK(scaled_jacobian(p) == Approx(-1.0));
    HexPoints r = unit_cube();
    r[6] = {0.2, 0.2, 0.2};  // node 6 pushed through the hex: corner 6 inverted
    CHECK(scaled_jacobian(r) < 0);
  }
  SECTION("zero-length vector: Verdict's 1e30 for the whole hex") {
    HexPoints p = unit_cube();
    p[1] = p[0];
    CHECK(scaled_jacobian(p) == kVerdictDblMax);
  }
  SECTION("non-finite coordinates give NaN") {
    HexPoints p = unit_cube();
    p[3].y = std::nan("");
    CHECK(std::isnan(scaled_jacobian(p)));
  }
}

TEST_CASE("scaled Jacobian matches an independent evaluation on random hexes", "[core][quality]") {
  std::mt19937 rng(20261213);
  std::uniform_real_distribution<double> jitter(-1, 1), scale(0.2, 5.0);
  int inverted = 0;
  for (int n = 0; n < 40; ++n) {
    HexPoints p = unit_cube();
    const double sx = scale(rng), sy = scale(rng), sz = scale(rng);
    // every third hex is perturbed strongly enough to invert some corners
    const double amp = n % 3 == 0 ? 0.6 : 0.3;
    for (Vec3& q : p)
      q = Vec3{sx * (q.x + amp * jitter(rng)), sy * (q.y + amp * jitter(rng)), sz * (q.z + amp * jitter(rng))};
    const double ours = scaled_jacobian(p), ref = reference_scaled_jacobian(p);
    INFO("hex " << n);
    CHECK(ours == Approx(ref).epsilon(1e-12).margin(1e-14));
    CHECK(ours <= 1.0 + 1e-15);
    CHECK(ours >= -1.0 - 1e-15);
    inverted += ours < 0 ? 1 : 0;
  }
  // The jitter is large enough that some hexes have an inverted corner.
  CHECK(inverted > 0);
}

TEST_CASE("scaled_jacobian_terms: the centre's and each corner's term, their minimum the scaled Jacobian",
          "[core][quality]") {
  std::mt19937 rng(20261221);
  std::uniform_real_distribution<double> jitter(-0.5, 0.5);
  for (int n = 0; n < 40; ++n) {
    HexPoints p = unit_cube();
    for (Vec3& q : p) q = q + Vec3{jitter(rng), jitter(rng), jitter(rng)};
    const ScaledJacobianTerms t = scaled_jacobian_terms(p);
    const std::array<double, 9> ref = reference_terms(p);
    INFO("hex " << n);
    REQUIRE_FALSE(t.degenerate);
    for (std::size_t i = 0; i < 9; ++i) CHECK(t.term[i] == Approx(ref[i]).epsilon(1e-12).margin(1e-14));
    CHECK(*std::min_element(t.term.begin(), t.term.end()) == scaled_jacobian(p));  // bitwise
  }
  // Corner 3 pulled onto the line of its neighbours 0 and 2 (on the cube's diagonal of
  // the bottom face): its term is 0, the others are not.
  HexPoints flat = unit_cube();
  flat[3] = Vec3{0.5, 0.5, 0};
  const ScaledJacobianTerms t = scaled_jacobian_terms(flat);
  CHECK(t.term[1 + 3] == 0.0);
  CHECK(t.term[1 + 0] > 0);
  // A zero-length edge: degenerate, as scaled_jacobian's kVerdictDblMax.
  HexPoints zero = unit_cube();
  zero[1] = zero[0];
  CHECK(scaled_jacobian_terms(zero).degenerate);
  CHECK(scaled_jacobian(zero) == kVerdictDblMax);
}

TEST_CASE("validity: inverted, degenerate (flat or zero-length), undefined, valid", "[core][quality][validity]") {
  SECTION("values against the tolerance") {
    CHECK(hex_validity(1.0) == HexValidity::Valid);
    CHECK(hex_validity(2e-9) == HexValidity::Valid);
    CHECK(hex_validity(1e-9) == HexValidity::Degenerate);  // at the tolerance: flat
    CHECK(hex_validity(0.0) == HexValidity::Degenerate);
    CHECK(hex_validity(-0.0) == HexValidity::Degenerate);
    CHECK(hex_validity(-1e-9) == HexValidity::Degenerate);
    CHECK(hex_validity(-2e-9) == HexValidity::Inverted);
    CHECK(hex_validity(-1.0) == HexValidity::Inverted);
    CHECK(hex_validity(kVerdictDblMax) == HexValidity::Degenerate);
    CHECK(hex_validity(std::nan("")) == HexValidity::Undefined);
    CHECK(std::string(validity_name(HexValidity::Degenerate)) == "degenerate");
  }
  SECTION("hexes: a cube, one squashed flat into a plane, one with a zero-length edge, one mirrored") {
    const HexPoints cube = unit_cube();
    CHECK(hex_validity(scaled_jacobian(cube)) == HexValidity::Valid);
    // All 8 corners in z = 0, the top face a smaller square shifted off the centre (the
    // principal axis X3 = 4*(0.1, 0.2) - 0.5*(2, 2) = (-0.6, -0.2) is not zero): no vector
    // has zero length, but every determinant of three in-plane vectors is 0.
    HexPoints flat = cube;
    for (int c = 4; c < 8; ++c) flat[c] = Vec3{0.1 + 0.5 * cube[c].x, 0.2 + 0.5 * cube[c].y, 0.0};
    CHECK(scaled_jacobian(flat) == 0.0);
    CHECK(hex_validity(scaled_jacobian(flat)) == HexValidity::Degenerate);
    HexPoints collapsed = cube;
    collapsed[5] = collapsed[4];  // edge 4-5 of zero length
    CHECK(hex_validity(scaled_jacobian(collapsed)) == HexValidity::Degenerate);
    HexPoints mirrored = cube;
    for (Vec3& q : mirrored) q.z = -q.z;
    CHECK(scaled_jacobian(mirrored) == -1.0);
    CHECK(hex_validity(scaled_jacobian(mirrored)) == HexValidity::Inverted);
  }
  SECTION("the table leaves 1e30 and NaN out of its statistics and counts them") {
    // 1.0, 0.5, 0 (flat), -0.25 (inverted), 1e30 (zero-length), NaN (undefined)
    const std::vector<double> v{1.0, 0.5, 0.0, -0.25, kVerdictDblMax, std::nan("")};
    const QualityTable t = quality_table(v);
    CHECK(t.elements == 5);
    CHECK(t.scored == 4);
    CHECK(t.ave == Approx(1.25 / 4));
    // deviations .6875, .1875, -.3125, -.5625: squares sum 0.921875, / 3
    CHECK(t.std == Approx(std::sqrt(0.921875 / 3)));
    CHECK(t.min == -0.25);
    CHECK(t.max == 1.0);
    CHECK(t.inverted == 1);
    CHECK(t.degenerate == 2);
    CHECK(t.zero_length == 1);
    CHECK(t.undefined == 1);
    CHECK(t.left_out() == 2);
    CHECK(t.invalid() == 4);
    const QualityTable only_sentinel = quality_table(std::vector<double>{kVerdictDblMax});
    CHECK(only_sentinel.elements == 1);
    CHECK(only_sentinel.scored == 0);
    CHECK(only_sentinel.max == 0);
    CHECK(only_sentinel.degenerate == 1);
  }
}

TEST_CASE("quality table, histogram and the scaled_jacobian attribute", "[core][quality]") {
  SECTION("table of given values (sample std, n - 1)") {
    const std::vector<double> v{0.5, 1.0, -0.25, 0.75};
    const QualityTable t = quality_table(v);
    CHECK(t.elements == 4);
    CHECK(t.ave == Approx(0.5));
    // deviations 0, .5, -.75, .25: squares sum 0.875, / 3
    CHECK(t.std == Approx(std::sqrt(0.875 / 3)));
    CHECK(t.min == -0.25);
    CHECK(t.max == 1.0);
    CHECK(t.inverted == 1);
    const QualityTable one = quality_table(std::vector<double>{0.3});
    CHECK(one.std == 0);
    const QualityTable none = quality_table(std::vector<double>{});
    CHECK(none.elements == 0);
    const QualityTable nan = quality_table(std::vector<double>{0.3, std::nan("")});
    CHECK(nan.elements == 1);
    CHECK(nan.undefined == 1);
  }
  SECTION("formatted in the thesis's columns") {
    QualityTable t;
    t.elements = 4320;
    t.ave = 0.9233;
    t.std = 0.0977;
    t.min = 0.3796;
    t.max = 0.9998;
    const std::string s = format_quality_table(t);
    CHECK(s.find("# Elements") == 0);
    CHECK(s.find("Std Dev") != std::string::npos);
    CHECK(s.find("4,320") != std::string::npos);
    CHECK(s.find("0.9233") != std::string::npos);
    CHECK(s.find("9.77E-02") != std::string::npos);
    CHECK(s.find("0.3796") != std::string::npos);
    CHECK(s.find("0.9998") != std::string::npos);
  }
  SECTION("histogram over [-1, 1]") {
    const std::vector<double> v{-1.0, -0.95, 0.0, 0.99, 1.0, 1.5};
    const QualityHistogram h = quality_histogram(v, 20);
    REQUIRE(h.counts.size() == 20);
    CHECK(h.counts[0] == 2);
    CHECK(h.counts[10] == 1);
    CHECK(h.counts[19] == 2);  // 0.99 and 1.0 (the top edge belongs to the last bin)
    CHECK(h.above == 1);
    CHECK(format_histogram(h).find("[ 0.90,  1.00]") != std::string::npos);
  }
  SECTION("a box grid: all 1, stored as a hex attribute; a subset") {
    HexMesh m = box_grid({3, 2, 2}, {3, 2, 2});
    const QualityTable t = quality_table(m);
    CHECK(t.elements == 12);
    CHECK(t.min == Approx(1.0));
    CHECK(t.std == Approx(0.0).margin(1e-15));
    const auto stored = store_scaled_jacobian(m);
    REQUIRE(stored.size() == 12);
    CHECK(m.hex_attributes().get<double>("scaled_jacobian")[5] == Approx(1.0));
    const std::vector<HexId> sub{HexId(0), HexId(7)};
    CHECK(quality_table(m, sub).elements == 2);
  }
}

namespace {

std::uint64_t bits_of(double x) {
  std::uint64_t b = 0;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

/// Every hex of `mesh` through one memo, in order, against scaled_jacobian bit for bit;
/// returns how many hexes were checked.
std::size_t check_memo_on(const HexMesh& mesh) {
  ScaledJacobianMemo memo;
  for (std::uint32_t h = 0; h < mesh.n_hexes(); ++h) {
    const HexPoints p = mesh.hex_points(HexId(h));
    INFO("hex " << h);
    REQUIRE(bits_of(memo(p)) == bits_of(scaled_jacobian(p)));
  }
  const std::vector<double> all = scaled_jacobians(mesh);
  for (std::uint32_t h = 0; h < mesh.n_hexes(); ++h) REQUIRE(bits_of(all[h]) == bits_of(scaled_jacobian(mesh.hex_points(HexId(h)))));
  return mesh.n_hexes();
}

}  // namespace

TEST_CASE("the scaled Jacobian memo gives scaled_jacobian's bits", "[core][quality]") {
  SECTION("box grids: integer, non-dyadic and offset spacings (translates round differently)") {
    check_memo_on(box_grid({12, 11, 10}, {12, 11, 10}));
    check_memo_on(box_grid_spacing({12, 11, 10}, {0.1, 0.3, 0.7}, {1e3, -2.5e2, 0.3}));
    check_memo_on(box_grid_spacing({9, 9, 9}, {1e-7, 3e5, 1.0 / 3.0}));
  }
  SECTION("sheared DEM-like columns (every hex its own shape) and random grids") {
    std::mt19937 rng(20261215);
    std::uniform_real_distribution<double> u(-0.3, 0.3);
    const GridDims d{20, 18, 12};  // > 4096 hexes: the memo sees its hits stay rare and stops
    std::vector<Vec3> pts;
    std::vector<double> ground((d[0] + 1) * (d[1] + 1));
    for (double& g : ground) g = 40 * u(rng);
    for (int k = 0; k <= d[2]; ++k)
      for (int j = 0; j <= d[1]; ++j)
        for (int i = 0; i <= d[0]; ++i) {
          const double top = 100 + ground[static_cast<std::size_t>(i + (d[0] + 1) * j)];
          pts.push_back({10.0 * i + 3.0 * j, 10.0 * j, top * k / d[2]});
        }
    check_memo_on(structured_grid(d, pts));
    for (Vec3& p : pts) p = p + Vec3{u(rng), u(rng), u(rng)};
    check_memo_on(structured_grid(d, pts));
  }
  SECTION("repeated random hexes, translated, with zero edges, -0.0, inf and NaN") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> jitter(-0.4, 0.4);
    std::vector<HexPoints> shapes;
    for (int n = 0; n < 40; ++n) {
      HexPoints p = unit_cube();
      for (Vec3& q : p) q = q + Vec3{jitter(rng), jitter(rng), jitter(rng)};
      shapes.push_back(p);
    }
    HexPoints flat = unit_cube();
    flat[6] = flat[5];  // a zero-length edge: Verdict's 1e30
    shapes.push_back(flat);
    HexPoints signed_zero = unit_cube();
    signed_zero[1].y = -0.0;  // x - x differs in the sign of 0 by direction
    signed_zero[2].z = -0.0;
    shapes.push_back(signed_zero);
    HexPoints inf = unit_cube();
    inf[3].x = HUGE_VAL;
    shapes.push_back(inf);
    HexPoints nan = unit_cube();
    nan[7].z = std::nan("");
    shapes.push_back(nan);
    HexPoints huge = unit_cube();  // finite points whose differences overflow
    huge[0].x = -1.7e308;
    huge[1].x = 1.7e308;
    shapes.push_back(huge);
    ScaledJacobianMemo memo;
    std::uniform_int_distribution<std::size_t> pick(0, shapes.size() - 1);
    std::uniform_int_distribution<int> shift(-3, 3);
    for (int n = 0; n < 20000; ++n) {
      HexPoints p = shapes[pick(rng)];
      const Vec3 t{0.5 * shift(rng), 0.25 * shift(rng), 1e-3 * shift(rng)};
      if (n % 2) for (Vec3& q : p) q = q + t;
      INFO("draw " << n);
      REQUIRE(bits_of(memo(p)) == bits_of(scaled_jacobian(p)));
    }
  }
}
