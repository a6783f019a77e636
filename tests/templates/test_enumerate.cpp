// The exhaustive enumeration against thesis Appendix A, with an independent count of
// the classes by Burnside's lemma as a check of the orbit computation.
#include <catch2/catch.hpp>

#include <set>

#include "hexdual/templates/enumerate.hpp"
#include "hexdual/templates/library.hpp"

using namespace hexdual;
using namespace hexdual::templates;

namespace {
// Number of orbits of the masks satisfying `keep` (a symmetry-invariant property):
// (1/|G|) * sum over g of the masks g fixes.
template <class Pred>
int burnside(Pred keep) {
  int fixed = 0;
  for (int s = 0; s < hex::kSymmetries; ++s)
    for (unsigned m = 0; m <= kAllEdges; ++m)
      if (keep(static_cast<EdgeMask>(m)) && apply_symmetry(s, static_cast<EdgeMask>(m)) == m) ++fixed;
  REQUIRE(fixed % hex::kSymmetries == 0);
  return fixed / hex::kSymmetries;
}
}  // namespace

TEST_CASE("enumeration reproduces thesis Appendix A", "[templates][enumerate]") {
  const Enumeration en = enumerate_patterns();
  CHECK(en.masks == 4096);
  // Even split count on every face: the kernel of a rank-5 map GF(2)^12 -> GF(2)^6
  // (the six face sums add to 0), so 2^7 masks.
  CHECK(en.valid_face_masks == 128);
  CHECK(en.valid_face_classes == 14);  // the empty mask included
  CHECK(en.odd_parity == 3);
  CHECK(en.acceptable == 10);          // 14 - 3 odd - 1 empty: the thesis's "10 acceptable"
  CHECK(en.filled == 6);               // a-f; the thesis's other four are not filled
  REQUIRE(en.classes.size() == 14);
  int total = 0;
  for (const auto& c : en.classes) total += c.orbit_size;
  CHECK(total == 128);
}

TEST_CASE("Burnside's lemma gives the same class counts", "[templates][enumerate]") {
  CHECK(burnside([](EdgeMask m) { return SplitPattern(m).faces_valid(); }) == 14);
  CHECK(burnside([](EdgeMask m) { return SplitPattern(m).acceptable(); }) == 11);  // 10 + the empty one
  CHECK(burnside([](EdgeMask m) { return SplitPattern(m).faces_valid() && !SplitPattern(m).even_parity(); }) == 3);
  // All 4096 masks: 2-colourings of the cube's edges up to the full octahedral group are
  // 144 (218 up to rotations only); the direct orbit count must agree.
  std::set<EdgeMask> reps;
  for (unsigned m = 0; m <= kAllEdges; ++m) reps.insert(canonical(static_cast<EdgeMask>(m)));
  CHECK(reps.size() == 144);
  CHECK(burnside([](EdgeMask) { return true; }) == 144);
}

TEST_CASE("each class: orbit, faces, parity, names and filling", "[templates][enumerate]") {
  const Enumeration en = enumerate_patterns();
  std::set<std::string> labels;
  int unfilled_even = 0;
  for (const auto& c : en.classes) {
    INFO(to_bits(SplitPattern(c.representative)));
    const SplitPattern p(c.representative);
    CHECK(canonical(c.representative) == c.representative);
    CHECK(c.orbit_size == orbit_size(c.representative));
    CHECK(c.face_counts == p.face_counts());
    CHECK(c.face_counts[0] + c.face_counts[1] + c.face_counts[2] + c.face_counts[3] == 6);
    CHECK(c.boundary_quads == c.face_counts[0] + 2 * c.face_counts[1] + 3 * c.face_counts[2] + 4 * c.face_counts[3]);
    CHECK(c.even == (c.boundary_quads % 2 == 0));
    if (!c.label.empty()) {
      labels.insert(c.label);
      CHECK(c.even);
      CHECK(c.filled);
    }
    if (c.even && c.representative != 0 && !c.filled) ++unfilled_even;
    if (!c.even) CHECK_FALSE(c.filled);
  }
  CHECK(labels == std::set<std::string>{"a", "b", "c", "d", "e", "f"});
  CHECK(unfilled_even == 4);
  // The classes of the design's table, by their data.
  auto find = [&](EdgeMask m) -> const PatternClass& {
    for (const auto& c : en.classes)
      if (c.representative == canonical(m)) return c;
    FAIL("class not found");
    return en.classes.front();
  };
  CHECK(find(kDesignPatterns[0].mask).orbit_size == 3);   // face pillow: 3 axes
  CHECK(find(kDesignPatterns[1].mask).orbit_size == 12);  // edge pillow: 12 edges
  CHECK(find(kDesignPatterns[2].mask).orbit_size == 8);   // vertex pillow: 8 corners
  CHECK(find(kDesignPatterns[3].mask).orbit_size == 3);   // two slabs: 3 axis pairs
  CHECK(find(kDesignPatterns[4].mask).orbit_size == 12);  // 1 to 6: 12 directional edges
  CHECK(find(kDesignPatterns[5].mask).orbit_size == 1);
  CHECK(find(kDesignPatterns[2].mask).face_counts == std::array<int, 4>{3, 0, 3, 0});
  CHECK(find(kDesignPatterns[4].mask).boundary_quads == 18);
  // Sheet traces: one loop per new sheet of the design's table.
  CHECK(find(kDesignPatterns[0].mask).trace_loops == 1);
  CHECK(find(kDesignPatterns[1].mask).trace_loops == 1);
  CHECK(find(kDesignPatterns[2].mask).trace_loops == 1);
  CHECK(find(kDesignPatterns[3].mask).trace_loops == 2);
  CHECK(find(kDesignPatterns[4].mask).trace_loops == 2);
  CHECK(find(kDesignPatterns[5].mask).trace_loops == 3);
}

TEST_CASE("the empty class is the trivial template, outside the thesis's 10", "[templates][enumerate]") {
  const Enumeration en = enumerate_patterns();
  REQUIRE(en.classes.front().representative == 0);
  CHECK(en.classes.front().orbit_size == 1);
  CHECK(en.classes.front().even);
  CHECK(en.classes.front().boundary_quads == 6);
}
