// The validity rule for `hexdual templates complete` and `templates export`: a template
// with a flat hex (the thesis's three-concave, whose own planes force some flat) is
// written only with --allow-invalid (exit 3); the two-concave is valid (exit 0).
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include "../cli_run.hpp"
#include "../validity_rule.hpp"
#include "hexdual/templates/block.hpp"

namespace fs = std::filesystem;

namespace {

hexdual::HexMesh read_block(const std::string& path) { return hexdual::templates::load_block_template(path).mesh(); }

const std::string kThree = std::string(HEXDUAL_EXAMPLES) + "/thesis-three-concave-template.txt";
const std::string kTwo = std::string(HEXDUAL_EXAMPLES) + "/thesis-two-concave-template.txt";

}  // namespace

TEST_CASE("cli: templates complete and export refuse a template with flat hexes unless --allow-invalid", "[templates][cli][validity]") {
  const fs::path d = cli_test::scratch("validity_templates");
  SECTION("complete") {
    // The three-concave table completed: its block planes force 108 hexes flat (a corner
    // and its three neighbours in one axis plane, counted by forced_flat_hexes), so the
    // independent count on the written template must be at least that.
    const auto t = validity_rule::expect_refused_then_written(
        "templates", "templates complete " + kThree + " --name t3 --cell 1.25", d / "t3.tmpl", d, read_block);
    CHECK(t.inverted == 0);
    CHECK(t.degenerate >= 108);
    const hexdual::HexMesh m = read_block((d / "t3.tmpl").string());
    CHECK(hexdual::templates::forced_flat_hexes(m).size() == 108);
    validity_rule::expect_valid("templates complete " + kTwo + " --name t2 --cell 2", d / "t2.tmpl", d, read_block);
  }
  SECTION("export") {
    // The library's three-concave (its flat hexes are to be smoothed inside a mesh), as a
    // mesh and as its text; the two-concave is valid.
    for (const char* ext : {".vtu", ".tmpl"}) {
      const fs::path out = d / (std::string("three") + ext);
      const auto t = validity_rule::expect_refused_then_written(
          "templates", "templates export three-concave", out, d,
          std::string(ext) == ".tmpl" ? validity_rule::Reader(read_block) : validity_rule::Reader(validity_rule::read_any));
      CHECK(t.inverted == 0);
      CHECK(t.degenerate > 0);
    }
    validity_rule::expect_valid("templates export two-concave", d / "two.vtu", d);
  }
  SECTION("help") {
    const cli_test::Run h = cli_test::run("templates --help", d);
    CHECK(cli_test::has(h.out, "--allow-invalid  write the result even if a hex is inverted"));
  }
}
