// Split patterns: per-face 2-D patterns, bit strings, and the action of the 48 cube
// symmetries on masks (a group action; canonical forms are orbit invariants).
#include <catch2/catch.hpp>

#include <set>

#include "hexdual/core/error.hpp"
#include "hexdual/templates/pattern.hpp"

using namespace hexdual;
using namespace hexdual::templates;

TEST_CASE("face patterns of Figure A-1 and their quad counts", "[templates][pattern]") {
  // Face z- (4) has edges 4, 1, 5, 0 in order: 0 and 1 are opposite, 0 and 4 adjacent.
  CHECK(face_pattern(0, 4) == FacePattern::None);
  CHECK(face_pattern(0b11, 4) == FacePattern::Opposite);
  CHECK(face_pattern(0b10001, 4) == FacePattern::Adjacent);
  CHECK(face_pattern(0b110011, 4) == FacePattern::All);
  CHECK(face_pattern(0b1, 4) == FacePattern::Invalid);
  CHECK(face_pattern(0b10011, 4) == FacePattern::Invalid);
  CHECK(face_quads(FacePattern::None) == 1);
  CHECK(face_quads(FacePattern::Opposite) == 2);
  CHECK(face_quads(FacePattern::Adjacent) == 3);
  CHECK(face_quads(FacePattern::All) == 4);
  CHECK(face_quads(FacePattern::Invalid) == 0);
  // The face mask keeps only the face's edges.
  CHECK(face_mask(kAllEdges, 4) == ((1u << 0) | (1u << 1) | (1u << 4) | (1u << 5)));
  // An unsplit hex: 6 single quads. A fully split one: 24.
  CHECK(SplitPattern(0).boundary_quads() == 6);
  CHECK(SplitPattern(kAllEdges).boundary_quads() == 24);
  CHECK(SplitPattern(kAllEdges).face_counts() == std::array<int, 4>{0, 0, 0, 6});
}

TEST_CASE("pattern bit strings round-trip and reject bad text", "[templates][pattern]") {
  for (unsigned m = 0; m <= kAllEdges; m += 37) {
    const SplitPattern p(static_cast<EdgeMask>(m));
    CHECK(pattern_from_bits(to_bits(p)) == p);
  }
  CHECK(to_bits(SplitPattern(1u << 11)) == "000000000001");
  CHECK_THROWS_AS(pattern_from_bits("0101"), Error);
  CHECK_THROWS_AS(pattern_from_bits("00000000000x"), Error);
}

TEST_CASE("the symmetries act on masks as a group", "[templates][pattern]") {
  // Identity, composition and inverses: apply(compose(a,b)) = apply(a) o apply(b).
  const EdgeMask samples[] = {0x001, 0x111, 0x0F0, 0x333, 0xA5A, 0x8C3, kAllEdges};
  for (EdgeMask m : samples) CHECK(apply_symmetry(0, m) == m);
  for (int a = 0; a < hex::kSymmetries; ++a) {
    CHECK(compose(a, inverse(a)) == 0);
    CHECK(compose(inverse(a), a) == 0);
    for (int b = 0; b < hex::kSymmetries; ++b) {
      const int ab = compose(a, b);
      REQUIRE(ab >= 0);
      for (EdgeMask m : samples) CHECK(apply_symmetry(ab, m) == apply_symmetry(a, apply_symmetry(b, m)));
    }
  }
  // Each symmetry permutes the 12 single-edge masks.
  for (int s = 0; s < hex::kSymmetries; ++s) {
    std::set<EdgeMask> images;
    for (int e = 0; e < hex::kEdges; ++e) images.insert(apply_symmetry(s, static_cast<EdgeMask>(1u << e)));
    CHECK(images.size() == 12);
  }
}

TEST_CASE("symmetries carry face patterns to the image faces", "[templates][pattern]") {
  for (unsigned m = 0; m <= kAllEdges; ++m)
    for (int s = 0; s < hex::kSymmetries; s += 5) {
      const EdgeMask t = apply_symmetry(s, static_cast<EdgeMask>(m));
      for (int f = 0; f < hex::kFaces; ++f)
        REQUIRE(face_pattern(t, hex::kCubeSymmetries[s].face[f]) == face_pattern(static_cast<EdgeMask>(m), f));
    }
}

TEST_CASE("canonical form is the orbit minimum and its symmetry reaches it", "[templates][pattern]") {
  for (unsigned mm = 0; mm <= kAllEdges; ++mm) {
    const auto m = static_cast<EdgeMask>(mm);
    const EdgeMask c = canonical(m);
    std::set<EdgeMask> orbit;
    for (int s = 0; s < hex::kSymmetries; ++s) orbit.insert(apply_symmetry(s, m));
    REQUIRE(c == *orbit.begin());
    REQUIRE(orbit_size(m) == static_cast<int>(orbit.size()));
    const int s = canonicalizing_symmetry(m);
    REQUIRE(apply_symmetry(s, m) == c);
    // find_symmetry finds a map between any two members, preferring a rotation.
    const EdgeMask other = apply_symmetry(17, m);
    const int f = find_symmetry(m, other);
    REQUIRE(f >= 0);
    REQUIRE(apply_symmetry(f, m) == other);
  }
  CHECK(find_symmetry(0x001, 0x003) == -1);
  // A mask whose orbit needs no reflection gets an orientation-preserving map.
  const int r = find_symmetry(parallel_edges(0), parallel_edges(2));
  REQUIRE(r >= 0);
  CHECK(hex::kCubeSymmetries[r].preserves_orientation);
}

TEST_CASE("the design's named patterns a-f have valid faces and even parity", "[templates][pattern]") {
  // docs/design.md#templates, its table: face pillow = 4 parallel edges; edge pillow = the 4 edges touching
  // an edge at its ends; vertex pillow = the 3 edges at a corner; two slabs = 8 edges of two
  // directions; slab + edge pillow = 4 edges parallel to e + the 4 touching e; full = 12.
  CHECK(parallel_edges(0) == 0x00F);
  CHECK(edges_touching(0) == ((1u << 4) | (1u << 5) | (1u << 8) | (1u << 9)));
  CHECK(corner_edges(0) == ((1u << 0) | (1u << 4) | (1u << 8)));
  for (const NamedPattern& n : kDesignPatterns) {
    INFO(n.name);
    const SplitPattern p(n.mask);
    CHECK(p.faces_valid());
    CHECK(p.even_parity());
  }
  CHECK(SplitPattern(kDesignPatterns[0].mask).n_split() == 4);
  CHECK(SplitPattern(kDesignPatterns[1].mask).n_split() == 4);
  CHECK(SplitPattern(kDesignPatterns[2].mask).n_split() == 3);
  CHECK(SplitPattern(kDesignPatterns[3].mask).n_split() == 8);
  CHECK(SplitPattern(kDesignPatterns[4].mask).n_split() == 8);
  CHECK(SplitPattern(kDesignPatterns[5].mask).n_split() == 12);
  // Every edge and corner choice gives the same class (the reading does not depend on it).
  for (int e = 0; e < hex::kEdges; ++e) {
    CHECK(canonical(edges_touching(e)) == canonical(edges_touching(0)));
    CHECK(canonical(static_cast<EdgeMask>(parallel_edges(hex::edge_axis(e)) | edges_touching(e))) ==
          canonical(kDesignPatterns[4].mask));
  }
  for (int c = 0; c < hex::kCorners; ++c) CHECK(canonical(corner_edges(c)) == canonical(corner_edges(0)));
  // The six are pairwise distinct classes.
  std::set<EdgeMask> classes;
  for (const NamedPattern& n : kDesignPatterns) classes.insert(canonical(n.mask));
  CHECK(classes.size() == 6);
}
