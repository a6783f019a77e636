// hexdual refine end to end: the thesis-style table, the JSON keys, --plan, and the
// refusals (exit 1, one line naming the fault, no output file).
#include <catch2/catch.hpp>

#include "../cli_run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "hexdual/core/grid.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/quality.hpp"

namespace fs = std::filesystem;

using cli_test::has;
using cli_test::run;
using cli_test::Run;

namespace {
std::filesystem::path scratch(const std::string& name) { return cli_test::scratch("refine_" + name); }
}  // namespace

TEST_CASE("cli refine: the table per iteration and the written mesh", "[refine][cli]") {
  const fs::path d = scratch("table");
  const std::string out = (d / "r.vtu").string();
  Run r = run("refine --grid 20x12x4 --region top:1 --levels 2 -o " + out, d);
  REQUIRE(r.code == 0);
  CHECK(has(r.out, "Iteration  # Elements  Ave"));
  CHECK(has(r.out, "\n0          960 "));
  CHECK(has(r.out, "\n1          4,320 "));
  CHECK(has(r.out, "\n2          17,760 "));
  CHECK(has(r.out, "family order"));
  CHECK(has(r.out, "closure: "));
  const hexdual::HexMesh m = hexdual::read_mesh(out);
  CHECK(m.n_hexes() == 17760);
  for (const char* name : {"level", "source_cell", "template", "scaled_jacobian", "source_ijk"})
    CHECK(m.hex_attributes().has(name));
}

TEST_CASE("cli refine --json and --plan --json carry the documented keys", "[refine][cli]") {
  const fs::path d = scratch("json");
  Run r = run("refine --grid 6x6x6 --region box:2-3,2-3,2-3 -o " + (d / "r.vtk").string() + " --json", d);
  REQUIRE(r.code == 0);
  for (const char* key : {"\"iterations\":[{\"elements\":216,", "\"ave\":", "\"std\":", "\"min\":", "\"max\":",
                          "\"closure_added\":0", "\"levels\":[", "\"zones\":[", "\"order\":", "\"template_counts\":",
                          "\"check\":{\"conforming\":true,\"dangling_chords\":0", "\"output\":"})
    CHECK(has(r.out, key));
  r = run("refine --grid 4x4x4 --region box:0-1,0-1,0-1 --order xyz --plan --json", d);
  REQUIRE(r.code == 0);
  for (const char* key : {"\"closure\":", "\"zones\":[{\"urz\":\"0-1,0-1,0-1\",\"order\":\"xyz\"", "\"families\":[",
                          "\"pieces\":2", "\"rows\":[{\"plane\":1,", "\"slab_cells\":4", "\"uturn_hexes\":",
                          "\"template_counts\":{\"face-pillow\":2,\"edge-pillow\":18,\"vertex-pillow\":6,\"one-to-six\":12,\"one-to-eight\":8}",
                          "\"output_hexes\":236", "\"sound\":true"})
    CHECK(has(r.out, key));
}

TEST_CASE("cli refine: a concave L is kept, its zone and two-concave blocks reported, and --no-concave grows it", "[refine][cli][concave]") {
  const fs::path d = scratch("concave");
  const std::string regions = " --region box:2-9,0-11,2-5 --region box:6-9,0-11,6-9";
  Run r = run("refine --grid 12x12x12" + regions + " -o " + (d / "l.vtu").string() + " --json", d);
  REQUIRE(r.code == 0);
  for (const char* key : {"\"parts\":[\"2-9,0-11,2-5\",\"6-9,0-11,6-9\"]", "\"concave_axis\":\"y\"", "\"concave_edges\":1",
                          "\"two-concave\":12", "\"elements\":8496"})
    CHECK(has(r.out, key));
  r = run("refine --grid 12x12x12" + regions + " --plan", d);
  REQUIRE(r.code == 0);
  CHECK(has(r.out, "(concave: the union of 2-9,0-11,2-5 6-9,0-11,6-9, 1 concave edges along y"));
  CHECK(has(r.out, "two-concave (B) x12"));
  CHECK(has(r.out, "concave: +0 cells"));
  r = run("refine --grid 12x12x12" + regions + " --no-concave -o " + (d / "b.vtu").string() + " --json", d);
  REQUIRE(r.code == 0);
  CHECK_FALSE(has(r.out, "\"parts\""));
  CHECK_FALSE(has(r.out, "two-concave"));
}

TEST_CASE("cli refine --json names the method, and a baseline names its boxes as zones without sheet families", "[refine][cli]") {
  const fs::path d = scratch("json_method");
  Run r = run("refine --grid 6x6x6 --region box:2-3,2-3,2-3 -o " + (d / "r.vtk").string() + " --json", d);
  REQUIRE(r.code == 0);
  CHECK(has(r.out, "{\"method\":\"2-refinement\","));
  // 4x4x4 corner block 0-1: 8 cells x 27 + 3 faces x 4 cells x 13 + 3 edges x 2 cells x 5
  // + 1 vertex cell kept + (64 - 8 - 12 - 6 - 1) = 216 + 156 + 30 + 1 + 37 = 440.
  r = run("refine --grid 4x4x4 --region box:0-1,0-1,0-1 --method 3-refinement -o " + (d / "t.vtk").string() + " --json", d);
  REQUIRE(r.code == 0);
  CHECK(has(r.out, "{\"method\":\"3-refinement\","));
  CHECK(has(r.out, "\"elements\":440,"));
  CHECK(has(r.out, "\"zones\":[{\"urz\":\"0-1,0-1,0-1\"}]"));
  CHECK_FALSE(has(r.out, "\"families\""));
}

TEST_CASE("cli refine: bad input exits 1 naming the fault and writes nothing", "[refine][cli]") {
  const fs::path d = scratch("bad");
  const std::string out = (d / "never.vtu").string();
  const std::string unstructured = (d / "pillowed.vtk").string();
  // A mesh that is not a structured grid: a grid with one hex pillowed.
  REQUIRE(run("grid --box 3x3x3 -o " + (d / "g.vtk").string(), d).code == 0);
  REQUIRE(run("pillow " + (d / "g.vtk").string() + " --cells 13 -o " + unstructured, d).code == 0);
  struct Case {
    std::string args, expect;
    int code;
  };
  const Case cases[] = {
      {"--grid 4x4x4 --region box:0-4,0-1,0-1", "outside the grid's cells 0-3", 1},
      {"--grid 4x4x4 --region box:0-1,0-1", "a box needs exactly three ranges", 1},
      {"--grid 4x4x4 --region cube:1", "unknown kind 'cube'", 1},
      {"--grid 4x4x4 --region field:rock", "no hex attribute 'rock'", 1},
      {"--grid 4x4x4 --region top:9", "only 4 cell layers", 1},
      {unstructured + " --region box:0-1,0-1,0-1", "not a structured grid", 1},
      {"--grid 6x6x6 --region box:2-2,2-3,2-3 --no-closure", "closure rule 'pairing'", 1},
      {"--grid 4x4x4 --region top:1 --order xxy", "order 'xxy'", 1},
      {"--grid 4x4x4", "give at least one --region", 2},
      {"--grid 4x4x4 --region top:1 --levels 0", "--levels", 2},
      {"--grid 4x4x4 --region top:1 --iterations 3", "--iterations needs --smooth", 2},
      {"--grid 4x4x4 --region top:1 --freeze-unrefined", "--freeze-unrefined needs --smooth", 2},
      {"--grid 4x4x4 --region top:1 --smooth --iterations many", "--iterations: 'many'", 2},
      {"--grid 4x4x4 --region top:1 --smooth --plan", "--plan builds none", 2},
  };
  for (const Case& c : cases) {
    INFO(c.args);
    const Run r = run("refine " + c.args + " -o " + out, d);
    CHECK(r.code == c.code);
    CHECK(has(r.out, c.expect));
    CHECK_FALSE(fs::exists(out));
  }
  const Run h = run("refine --help", d);
  CHECK(h.code == 0);
  CHECK(has(h.out, "box:I0-I1,J0-J1,K0-K1"));
}

TEST_CASE("cli refine --smooth raises the minimum, checks the result again and keeps frozen nodes", "[refine][cli][smooth]") {
  const fs::path d = scratch("smooth");
  // 3-refinement of a 2^3 block in a 6^3 grid: its face-13 transitions start at 4/13.
  // 8 x 27 + 6 faces x 4 x 13 + 12 edges x 2 x 5 + 8 corners + (216 - 8 - 24 - 24 - 8) = 808.
  const std::string out = (d / "s.vtu").string();
  Run r = run("refine --grid 6x6x6 --region box:2-3,2-3,2-3 --method 3-refinement --smooth --iterations 2 -o " + out +
                  " --json",
              d);
  REQUIRE(r.code == 0);
  CHECK(has(r.out, "\"smooth\":{\"before\":{\"elements\":808,"));
  CHECK(has(r.out, "\"smoothed_check\":{\"conforming\":true,\"dangling_chords\":0,\"boundary_euler\":2,\"inverted\":0}"));
  const hexdual::HexMesh m = hexdual::read_mesh(out);
  REQUIRE(m.n_hexes() == 808);
  // The stored scaled_jacobian is the smoothed mesh's, and its minimum is above 4/13.
  const auto sj = m.hex_attributes().get<double>("scaled_jacobian");
  double lo = 2;
  for (std::uint32_t h = 0; h < m.n_hexes(); ++h) {
    const double v = hexdual::scaled_jacobian(m.hex_points(hexdual::HexId(h)));
    CHECK(v == Approx(sj[h]).margin(1e-12));
    lo = std::min(lo, v);
  }
  CHECK(lo > 4.0 / 13.0 + 0.1);

  // --freeze-unrefined on unit cells: every node of a level-0 hex keeps its integer
  // grid position, while nodes elsewhere move (the table says how many).
  const std::string fout = (d / "f.vtu").string();
  r = run("refine --grid 8x8x8 --region box:2-5,2-5,2-5 --method pillow1 --smooth --iterations 2 --freeze-unrefined -o " + fout, d);
  REQUIRE(r.code == 0);
  CHECK(has(r.out, "nodes of unrefined cells frozen"));
  CHECK(has(r.out, "check after smoothing: conforming, 0 dangling chords, 0 inverted"));
  const hexdual::HexMesh f = hexdual::read_mesh(fout);
  const auto level = f.hex_attributes().get<std::int32_t>("level");
  std::size_t level0 = 0, off_lattice = 0;
  for (std::uint32_t h = 0; h < f.n_hexes(); ++h) {
    const auto p = f.hex_points(hexdual::HexId(h));
    bool integral = true;
    for (const auto& x : p)
      for (double c : {x.x, x.y, x.z}) integral = integral && c == std::round(c);
    if (level[h] == 0) {
      ++level0;
      CHECK(integral);
    } else if (!integral) {
      ++off_lattice;
    }
  }
  CHECK(level0 > 0);
  CHECK(off_lattice > 0);
}
