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
      {unstructured + " --region box:0-1,0-1,0-1", "box: and top: need a structured grid", 1},
      {"--grid 6x6x6 --region box:2-2,2-3,2-3 --no-closure", "closure rule 'pairing'", 1},
      {"--grid 4x4x4 --region top:1 --order xxy", "order 'xxy'", 1},
      {"--grid 4x4x4", "give at least one --region", 2},
      {"--grid 4x4x4 --region top:1 --levels 0", "--levels", 2},
      {"--grid 4x4x4 --region top:1 --iterations 3", "--iterations needs --smooth", 2},
      {"--grid 4x4x4 --region top:1 --smooth --iterations many", "--iterations: 'many'", 2},
      {"--grid 4x4x4 --region top:1 --smooth --plan", "--plan builds none", 2},
      {"--grid 4x4x4 --region top:1 --allow-invalid --plan", "--plan builds none", 2},
  };
  for (const Case& c : cases) {
    INFO(c.args);
    const Run r = run("refine " + c.args + " -o " + out, d);
    CHECK(r.code == c.code);
    CHECK(has(r.out, c.expect));
    CHECK_FALSE(fs::exists(out));
  }
  // Two pillowed boxes meeting at an edge: pillowing takes such a cell set, and since the
  // sheet operations' placement is repaired locally (dual/sheet_ops.hpp) its result is
  // valid, so --no-closure has nothing to refuse (it used to have flat hexes there, and
  // closure's boxes, which merge, were refused). The written file passes hexdual check.
  const std::string edge = (d / "edge.vtu").string();
  const Run e = run("refine --grid 8x8x4 --region box:2-3,2-3,0-1 --region box:4-5,4-5,0-1 --method pillow2 --no-closure -o " + edge, d);
  CHECK(e.code == 0);
  CHECK(has(e.out, "0 inverted, 0 degenerate"));
  CHECK(run("check " + edge, d).code == 0);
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
  CHECK(has(r.out, "\"smoothed_check\":{\"conforming\":true,\"dangling_chords\":0,\"boundary_euler\":2,\"inverted\":0,\"degenerate\":0}"));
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
  CHECK(has(r.out, "check after smoothing: conforming, 0 dangling chords, 0 inverted, 0 degenerate"));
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

namespace {

/// The number of vertices of a mesh that no hex uses (counted from the cells).
std::size_t unused_vertices(const hexdual::HexMesh& m) {
  std::vector<char> used(m.n_vertices(), 0);
  for (const hexdual::HexCell& c : m.cells())
    for (std::uint32_t v : c) used[v] = 1;
  return static_cast<std::size_t>(std::count(used.begin(), used.end(), 0));
}

}  // namespace

TEST_CASE("cli refine: issue 21's three-concave arms at level 2 come out valid, without unused vertices", "[refine][cli][concave]") {
  // The case: at level 2 the union is a T in x-z through y 8-9 (finest cells), two
  // concave edges along y that end inside the grid, each an arm of the three-concave
  // template. The one below the bar has its 2 x 2 cells at z 0-1: its face on the domain
  // boundary z = 0 carries hexes the template's planes force flat, which no smoothing can
  // lift (the boundary nodes stay in that plane). Before: 88 hexes of scaled Jacobian 0
  // and 10 vertices no hex used (the lattice nodes on the arms' axes). Now the planner
  // refuses that placement and the part grows to its bounding box; every hex is valid.
  const fs::path d = scratch("issue21");
  const std::string out = (d / "r.vtu").string();
  const std::string args = "refine --grid 11x6x8 --region box:10-10,4-4,0-3 --region box:8-9,4-4,1-1 --levels 2 -o " + out;
  Run r = run(args, d);
  REQUIRE(r.code == 0);
  CHECK(has(r.out, "face on the domain boundary z = 0"));
  CHECK(has(r.out, "0 inverted, 0 degenerate"));
  const hexdual::HexMesh m = hexdual::read_mesh(out);
  const hexdual::QualityTable q = hexdual::quality_table(m);
  CHECK(q.invalid() == 0);
  CHECK(q.min > 0.5);
  CHECK(unused_vertices(m) == 0);
  // With the level-2 region moved one input cell up (box:8-9,4-4,2-2: the arm below the bar
  // has room above the domain boundary), both arms are kept, their templates smoothed in
  // the mesh: every hex valid, at least 0.2 (the README's promise), and the lattice nodes
  // the arms do not keep dropped.
  r = run("refine --grid 11x6x8 --region box:10-10,4-4,0-3 --region box:8-9,4-4,2-2 --levels 2 -o " + out + " --json", d);
  REQUIRE(r.code == 0);
  CHECK(has(r.out, "\"three-concave\":2"));
  CHECK(has(r.out, "\"concave_smoothing\":[{\"zone\":0,"));
  CHECK(has(r.out, "\"check\":{\"conforming\":true,\"dangling_chords\":0,\"boundary_euler\":2,\"inverted\":0,\"degenerate\":0}"));
  const hexdual::HexMesh a = hexdual::read_mesh(out);
  const hexdual::QualityTable qa = hexdual::quality_table(a);
  CHECK(qa.invalid() == 0);
  CHECK(qa.min >= 0.2);
  CHECK(unused_vertices(a) == 0);
}

TEST_CASE("cli refine: a result with invalid hexes is refused naming them, and --allow-invalid writes it with exit 3", "[refine][cli]") {
  // An 8 x 2 x 2 grid of unit cells, refined in its 2^3 block at x = 0-1 (its transition in
  // x = 2-3). Cells x = 7 are made invalid: flat (the x = 8 face moved onto x = 7: 4 cells
  // of zero thickness, zero-length edges) or inverted (the interior node (7,1,1) moved to
  // x = 8.5, beyond the far face of its 4 cells x = 7-8; the 4 cells x = 6-7 it also belongs
  // to only stretch). No refinement touches them, so the result has exactly those 4.
  const fs::path d = scratch("invalid");
  auto made = [&](const std::string& name, bool flat) {
    hexdual::HexMesh g = hexdual::box_grid({8, 2, 2}, {8, 2, 2});
    const auto p = g.points_mutable();
    if (flat) {
      for (auto& q : p)
        if (q.x == 8) q.x = 7;
    } else {
      p[hexdual::grid_vertex({8, 2, 2}, 7, 1, 1)].x = 8.5;
    }
    const std::string path = (d / name).string();
    hexdual::write_mesh(g, path);
    return path;
  };
  // The baselines follow the same rule: their transitions (3-refinement's one layer,
  // pillowing's one or two) stay in x <= 3 too, and no pillow repair reaches x = 7 (the
  // cells no pillow went through are the input's), nor does the pillowed cell set fall
  // back to closure's boxes for the input's own hexes.
  for (const std::string method : {"2-refinement", "3-refinement", "pillow1", "pillow2"})
  for (const bool flat : {true, false}) {
    const std::string in = made(flat ? "flat.vtk" : "inverted.vtk", flat);
    const std::string kind = flat ? "degenerate" : "inverted";
    const std::string out = (d / (kind + ".vtu")).string();
    INFO(method << " " << kind);
    fs::remove(out);
    Run r = run("refine " + in + " --method " + method + " --region box:0-1,0-1,0-1 -o " + out, d);
    CHECK(r.code == 1);
    CHECK(has(r.out, "hexdual refine: the result has 4 " + kind + " hexes (first: "));
    CHECK(has(r.out, "nothing written (--allow-invalid writes it anyway; --smooth may repair it)"));
    CHECK_FALSE(fs::exists(out));
    r = run("refine " + in + " --method " + method + " --region box:0-1,0-1,0-1 --allow-invalid -o " + out + " --json", d);
    CHECK(r.code == 3);
    CHECK_FALSE(has(r.out, "failed the checks"));
    CHECK(has(r.out, "warning: writing a mesh with 4 " + kind + " hexes"));
    CHECK(has(r.out, std::string("\"check\":{\"conforming\":true,\"dangling_chords\":0,\"boundary_euler\":2,\"inverted\":") +
                         (flat ? "0,\"degenerate\":4}" : "4,\"degenerate\":0}")));
    REQUIRE(fs::exists(out));
    const hexdual::QualityTable q = hexdual::quality_table(hexdual::read_mesh(out));
    CHECK((flat ? q.degenerate : q.inverted) == 4);
    CHECK(q.invalid() == 4);
  }
  // A valid result exits 0 with --allow-invalid too.
  const Run ok = run("refine --grid 4x4x4 --region box:0-1,0-1,0-1 --allow-invalid -o " + (d / "ok.vtu").string(), d);
  CHECK(ok.code == 0);
}
