// The stored 2-refinement templates a-f: each a conforming hex mesh of the unit cube
// with exactly its claimed boundary pattern, the design's hex count, and quality at
// least the thesis's 0.5774.
#include <catch2/catch.hpp>

#include <cstdio>
#include <map>

#include "hexdual/core/quality.hpp"
#include "hexdual/dual/conformity.hpp"
#include "hexdual/templates/enumerate.hpp"
#include "hexdual/templates/library.hpp"
#include "test_templates_common.hpp"

using namespace hexdual;
using namespace hexdual::templates;

TEST_CASE("library holds a-f with the design's patterns and hex counts", "[templates][library]") {
  const auto lib = default_library();
  for (const NamedPattern& n : kDesignPatterns) {
    INFO(n.name);
    const Template* t = find_template(lib, std::string(n.name));
    REQUIRE(t != nullptr);
    CHECK(t->family == "2-refinement");
    CHECK(t->label == n.label);
    // Stored exactly in the design's representative placement.
    CHECK(t->pattern.mask == n.mask);
    CHECK(measured_pattern(*t) == t->pattern);
    CHECK(t->hexes.size() == static_cast<std::size_t>(n.hexes));
    CHECK(check_template(*t).empty());
    CHECK(find_template_for(lib, apply_symmetry(29, t->pattern)) == t);
  }
}

TEST_CASE("a-f are conforming meshes of the cube with min scaled Jacobian >= 0.5773", "[templates][library]") {
  const auto lib = default_library();
  // Quality on the unit cube, recorded in docs/thesis.md (min, ave).
  const std::map<std::string, std::pair<double, double>> expect{
      {"face-pillow", {1.0, 1.0}},           {"edge-pillow", {0.70711, 0.80474}}, {"vertex-pillow", {0.57735, 0.68301}},
      {"two-slabs", {1.0, 1.0}},             {"one-to-six", {0.70711, 0.80474}},  {"one-to-eight", {1.0, 1.0}}};
  for (const NamedPattern& n : kDesignPatterns) {
    INFO(n.name);
    const Template& t = *find_template(lib, std::string(n.name));
    const HexMesh mesh = t.mesh();
    const ConformityReport r = templates_test::check_refinement_result(mesh);
    CHECK(r.boundary_faces == static_cast<std::size_t>(t.pattern.boundary_quads()));
    const QualityTable q = quality_table(mesh);
    CHECK(q.inverted == 0);
    CHECK(q.min >= 0.5773);
    CHECK(q.min == Approx(expect.at(t.name).first).epsilon(1e-4));
    CHECK(q.ave == Approx(expect.at(t.name).second).epsilon(1e-4));
  }
}

TEST_CASE("the minimum over a-f is the thesis's 1/sqrt(3), at the vertex pillow", "[templates][library]") {
  double worst = 2;
  std::string where;
  for (const Template& t : default_library()) {
    if (t.family != "2-refinement") continue;
    const double m = quality_table(t.mesh()).min;
    if (m < worst) {
      worst = m;
      where = t.name;
    }
  }
  CHECK(worst == Approx(0.5774).epsilon(1e-4));
  CHECK(where == "vertex-pillow");
}

TEST_CASE("enumeration marks exactly the library's classes filled", "[templates][library]") {
  const Enumeration en = enumerate_patterns();
  for (const auto& c : en.classes) {
    if (c.representative == 0) continue;
    const Template* t = find_template_for(default_library(), SplitPattern(c.representative));
    CHECK(c.filled == (t != nullptr));
    if (t) CHECK(c.template_name == t->name);
  }
}

TEST_CASE("templates round-trip through their text form", "[templates][library]") {
  for (const Template& t : default_library()) {
    INFO(t.name);
    const std::string text = format_template(t);
    const Template u = parse_template(text, "roundtrip.tmpl");
    CHECK(u.name == t.name);
    CHECK(u.family == t.family);
    CHECK(u.label == t.label);
    CHECK(u.description == t.description);
    CHECK(u.pattern == t.pattern);
    CHECK(u.lattice == t.lattice);
    CHECK(u.points == t.points);
    CHECK(u.hexes == t.hexes);
    CHECK(u.directional_edges == t.directional_edges);
    CHECK(u.directional_nodes == t.directional_nodes);
    CHECK(u.sheets == t.sheets);
    CHECK(format_template(u) == text);
  }
  // save_template writes through a temporary file.
  const Template& t = default_library().front();
  const std::string path = "roundtrip-test.tmpl";
  save_template(t, path);
  CHECK(load_template(path).points == t.points);
  std::remove(path.c_str());
}

TEST_CASE("3-refinement baseline: full 1-to-27 and the 13-hex face transition", "[templates][library]") {
  const auto lib = default_library();
  const Template* full = find_template(lib, "full-27");
  const Template* face = find_template(lib, "face-13");
  REQUIRE(full != nullptr);
  REQUIRE(face != nullptr);
  CHECK(full->family == "3-refinement");
  CHECK(full->hexes.size() == 27);
  CHECK(full->pattern.mask == kAllEdges);
  CHECK(face->hexes.size() == 13);
  // The refined face is z+ (5): its 4 edges, split in thirds.
  CHECK(face->pattern.mask == face_mask(kAllEdges, 5));
  for (const Template* t : {full, face}) {
    INFO(t->name);
    CHECK(check_template(*t).empty());
    const ConformityReport r = check_conformity(t->mesh());
    CHECK(r.conforming);
    CHECK(r.inverted == 0);
    CHECK(r.domain_boundary_euler == 2);
  }
  // The thesis's Figure 3-2: 0.3077 for the common 3-refinement templates; with the side
  // faces' inner nodes at half height the face transition's worst hex is exactly 4/13.
  const QualityTable q = quality_table(face->mesh());
  CHECK(q.min == Approx(4.0 / 13.0).epsilon(1e-6));
  CHECK(q.ave == Approx(0.5791).epsilon(1e-3));
  CHECK(quality_table(full->mesh()).min == Approx(1.0));
  // Its side faces carry 4 quads (the 2-D one-edge template), the refined face 9, the far face 1.
  CHECK(check_conformity(face->mesh()).boundary_faces == 9 + 4 * 4 + 1);
}
