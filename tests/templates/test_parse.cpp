// Template files: every malformed or invalid template is refused with file:line and the
// reason.
#include <catch2/catch.hpp>

#include <string>

#include "hexdual/core/error.hpp"
#include "hexdual/templates/template.hpp"

using namespace hexdual;
using namespace hexdual::templates;

namespace {

// The face pillow, written by hand; line numbers below refer to this text.
const std::string kGood =
    "hexdual-template 1\n"                // 1
    "# a comment line\n"                  // 2
    "name slab\n"                         // 3
    "family 2-refinement\n"               // 4
    "pattern 111100000000  # x-edges\n"   // 5
    "lattice 2\n"                         // 6
    "directional-edges 8 10\n"            // 7
    "sheet x = 1/2\n"                     // 8
    "points 12\n"                         // 9
    "0 0 0\n1 0 0\n1 2 0\n0 2 0\n0 0 2\n1 0 2\n1 2 2\n0 2 2\n"  // 10-17
    "2 0 0\n2 2 0\n2 0 2\n2 2 2\n"        // 18-21
    "hexes 2\n"                           // 22
    "0 1 2 3 4 5 6 7\n"                   // 23
    "1 8 9 2 5 10 11 6\n";                // 24

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

// The ParseError's line and message for `text`.
std::pair<std::size_t, std::string> error_of(const std::string& text) {
  try {
    (void)parse_template(text, "t.tmpl");
  } catch (const ParseError& e) {
    CHECK(e.file() == "t.tmpl");
    CHECK(std::string(e.what()).rfind("t.tmpl", 0) == 0);
    return {e.line(), e.what()};
  }
  FAIL("no ParseError");
  return {};
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("a hand-written template parses", "[templates][parse]") {
  const Template t = parse_template(kGood, "t.tmpl");
  CHECK(t.name == "slab");
  CHECK(t.points.size() == 12);
  CHECK(t.hexes.size() == 2);
  CHECK(t.directional_edges == std::vector<int>{8, 10});
  CHECK(t.sheets == std::vector<std::string>{"x = 1/2"});
  CHECK(t.point(1).x == 0.5);
}

TEST_CASE("syntax errors name the line", "[templates][parse]") {
  auto [l1, m1] = error_of(replace(kGood, "hexdual-template 1", "hexdual-tmpl 1"));
  CHECK(l1 == 1);
  auto [l2, m2] = error_of(replace(kGood, "hexdual-template 1", "hexdual-template 2"));
  CHECK(l2 == 1);
  CHECK(contains(m2, "version"));
  auto [l3, m3] = error_of(replace(kGood, "sheet x = 1/2", "colour red"));
  CHECK(l3 == 8);
  CHECK(contains(m3, "unknown item 'colour'"));
  auto [l4, m4] = error_of(replace(kGood, "111100000000", "1111"));
  CHECK(l4 == 5);
  CHECK(contains(m4, "12 characters"));
  auto [l5, m5] = error_of(replace(kGood, "1 2 0\n0 2 0", "1 3 0\n0 2 0"));
  CHECK(l5 == 12);
  CHECK(contains(m5, "outside"));
  auto [l6, m6] = error_of(replace(kGood, "1 8 9 2 5 10 11 6", "1 8 9 2 5 10 11 12"));
  CHECK(l6 == 24);
  CHECK(contains(m6, "out of range"));
  auto [l7, m7] = error_of(replace(kGood, "0 0 0\n1 0 0", "0 0 0 0\n1 0 0"));
  CHECK(l7 == 10);
  auto [l8, m8] = error_of(replace(kGood, "name slab\n", "name slab\nname other\n"));
  CHECK(l8 == 4);
  CHECK(contains(m8, "twice"));
  auto [l9, m9] = error_of(replace(kGood, "family 2-refinement\n", ""));
  CHECK(contains(m9, "missing 'family'"));
  auto [l10, m10] = error_of(replace(kGood, "hexes 2\n0 1 2 3 4 5 6 7\n", "hexes 3\n0 1 2 3 4 5 6 7\n"));
  CHECK(contains(m10, "end of file"));
  auto [l11, m11] = error_of("");
  CHECK(contains(m11, "empty"));
}

TEST_CASE("invalid templates are refused with the reason", "[templates][parse]") {
  // The declared pattern is not the mesh's.
  auto [l1, m1] = error_of(replace(kGood, "111100000000", "000000001111"));
  CHECK(l1 == 5);
  CHECK(contains(m1, "declared pattern 000000001111 but the mesh splits 111100000000"));
  // A hole: one half of the cube is missing.
  auto [l2, m2] = error_of(replace(kGood, "hexes 2\n0 1 2 3 4 5 6 7\n", "hexes 1\n"));
  CHECK(contains(m2, "used by no hex"));
  // An inverted hex (top and bottom swapped) against its neighbour.
  auto [l3, m3] = error_of(replace(kGood, "1 8 9 2 5 10 11 6", "5 10 11 6 1 8 9 2"));
  CHECK(l3 == 22);
  CHECK(contains(m3, "not a valid hex mesh"));
  // Two coinciding points.
  auto [l4, m4] = error_of(replace(kGood, "2 2 2\n", "2 2 0\n"));
  CHECK(contains(m4, "coincide"));
}

TEST_CASE("check_template lists every problem", "[templates][parse]") {
  const Template good = parse_template(kGood, "t.tmpl");
  CHECK(check_template(good).empty());
  auto has = [](const std::vector<std::string>& v, const std::string& part) {
    for (const auto& s : v)
      if (contains(s, part)) return true;
    return false;
  };
  {  // A lone inverted hex.
    Template t;
    t.name = "one";
    t.family = "unrefined";
    t.lattice = 1;
    t.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    t.hexes = {{4, 5, 6, 7, 0, 1, 2, 3}};
    CHECK(has(check_template(t), "inverted"));
    t.hexes = {{0, 1, 2, 3, 4, 5, 6, 7}};
    CHECK(check_template(t).empty());
  }
  {  // A hole: the hexes do not fill the cube.
    Template t = good;
    t.hexes.pop_back();
    t.points.resize(8);
    const auto p = check_template(t);
    CHECK(has(p, "volume"));
    CHECK(has(p, "not on the cube's boundary"));
  }
  {  // A declared face with 3 split edges.
    Template t = good;
    t.pattern = SplitPattern(0b10011);  // edges 0, 1, 4: face z- has three
    const auto p = check_template(t);
    CHECK(has(p, "1 or 3 split edges"));
    CHECK(has(p, "declared pattern"));
  }
  {  // Parity: the odd class 101001101100 (thesis: "no hex mesh").
    Template t = good;
    t.pattern = pattern_from_bits("101001101100");
    CHECK(has(check_template(t), "odd number of boundary quads"));
  }
  {  // A 2-refinement template off the half lattice.
    Template t = good;
    t.lattice = 4;
    for (auto& p : t.points)
      for (auto& c : p) c *= 2;
    CHECK(has(check_template(t), "half lattice"));
  }
}
