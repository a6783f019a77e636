// The check / pillow / extract-sheet / dice / collapse-chord commands end to end: exit
// codes, JSON keys, and no output file when an operation is refused.
#include <catch2/catch.hpp>

#include "../cli_run.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "hexdual/core/io.hpp"
#include "hexdual/dual/dual.hpp"
#include "test_dual_fixtures.hpp"
#include "../validity_rule.hpp"

namespace fs = std::filesystem;

using cli_test::has;
using cli_test::run;
using cli_test::Run;

namespace {
std::filesystem::path scratch(const std::string& name) { return cli_test::scratch("sheet_ops_" + name); }
}  // namespace

TEST_CASE("cli: check, pillow, extract-sheet, dice", "[dual][cli]") {
  const fs::path d = scratch("ops");
  const std::string grid = (d / "g.vtk").string();
  hexdual::write_mesh(fixtures::grid(3, 3, 3), grid);

  Run r = run("check " + grid + " --json", d);
  CHECK(r.code == 0);
  for (const char* key : {"\"conforming\":true", "\"dangling_chords\":0", "\"hanging_nodes\":0", "\"faces_over_shared\":0",
                          "\"nonmanifold_boundary\":0", "\"boundary_euler\":2", "\"inverted\":0"})
    CHECK(has(r.out, key));

  const std::string pillowed = (d / "p.vtk").string();
  r = run("pillow " + grid + " --cells 13 -o " + pillowed, d);
  CHECK(r.code == 0);
  CHECK(has(r.out, "33 hexes (+6), 10 sheets (+1)"));
  CHECK(run("check " + pillowed, d).code == 0);

  const std::string extracted = (d / "e.vtk").string();
  r = run("extract-sheet " + pillowed + " --sheet 9 -o " + extracted + " --json", d);
  CHECK(r.code == 0);
  CHECK(has(r.out, "\"hexes\":27"));
  CHECK(has(r.out, "\"sheets\":9"));

  const std::string diced = (d / "d.vtk").string();
  r = run("dice " + grid + " --sheet 0 -o " + diced + " --json", d);
  CHECK(r.code == 0);
  CHECK(has(r.out, "\"hexes\":36"));
  CHECK(has(r.out, "\"sheets\":10"));
  CHECK(run("check " + diced, d).code == 0);

  SECTION("refusals: exit 1, the reason, no output file") {
    const fs::path bad = d / "bad.vtk";
    r = run("pillow " + grid + " --cells 0,13 -o " + bad.string(), d);
    CHECK(r.code == 1);
    CHECK(has(r.out, "non-manifold"));
    CHECK_FALSE(fs::exists(bad));
    r = run("extract-sheet " + grid + " --sheet 99 -o " + bad.string(), d);
    CHECK(r.code == 1);
    CHECK(has(r.out, "out of range"));
    CHECK_FALSE(fs::exists(bad));
    r = run("dice " + grid + " --sheet x -o " + bad.string(), d);
    CHECK(r.code == 2);
    CHECK_FALSE(fs::exists(bad));
  }
  SECTION("help") {
    for (const char* cmd : {"check", "pillow", "extract-sheet", "dice", "collapse-chord"}) {
      r = run(std::string(cmd) + " --help", d);
      CHECK(r.code == 0);
      CHECK(has(r.out, "usage: hexdual"));
    }
  }
}

TEST_CASE("cli: collapse-chord", "[dual][cli]") {
  const fs::path d = scratch("collapse");
  const std::string grid = (d / "g.vtk").string();
  const hexdual::HexMesh m = fixtures::grid(3, 3, 3);
  hexdual::write_mesh(m, grid);
  // The interior z-chord at (i, j) = (1, 1), numbered as `hexdual dual` numbers it (by
  // lowest slot 3*hex+axis: chord 9, entered first in hex (1,1,0)); its 3 hexes go.
  // sheet_ops.hpp: a grid chord not on a corner column gives chords - 1 and the same
  // sheets: 27 -> 24 hexes, 27 -> 26 chords (3*3*3 grid: 3*9), 9 -> 9 sheets.
  const hexdual::DualStructure dual = hexdual::compute_dual(m);
  const hexdual::ChordId interior = dual.chord_of(hexdual::HexId(4 + 9), 2);
  REQUIRE(interior.idx() == 9);
  REQUIRE(dual.chord(interior).length == 3);
  REQUIRE(dual.n_chords() == 27);
  REQUIRE(dual.n_sheets() == 9);

  for (const char* diagonal : {"", " --diagonal 0", " --diagonal 1"}) {
    INFO("diagonal: '" << diagonal << "'");
    const std::string out = (d / "c.vtk").string();
    fs::remove(out);
    Run r = run("collapse-chord " + grid + " --chord 9" + diagonal + " -o " + out, d);
    CHECK(r.code == 0);
    CHECK(has(r.out, "24 hexes (-3), 9 sheets (+0), 26 chords (-1)"));
    CHECK(run("check " + out, d).code == 0);
    r = run("info " + out + " --json", d);
    CHECK(has(r.out, "\"hexes\":24"));
  }
  // --json, and another output format by extension.
  const std::string vtu = (d / "c.vtu").string();
  Run r = run("collapse-chord " + grid + " --chord 9 --json -o " + vtu, d);
  CHECK(r.code == 0);
  for (const char* key : {"\"hexes\":24", "\"removed_hexes\":3", "\"sheets\":9", "\"chords\":26",
                          "\"sheets_before\":9", "\"chords_before\":27"})
    CHECK(has(r.out, key));
  CHECK(run("check " + vtu, d).code == 0);
  r = run("dual " + vtu + " --json", d);
  CHECK(has(r.out, "\"sheets\":9"));
  CHECK(has(r.out, "\"chords\":26"));

  SECTION("bad input: the error names it, exit != 0, no output file") {
    const fs::path bad = d / "bad.vtk";
    struct Case {
      std::string args;
      int code;
      std::string message;
    };
    const fs::path missing = d / "missing.vtk";
    const fs::path junk = d / "junk.vtk";
    {
      std::ofstream f(junk);
      f << "not a mesh\n";
    }
    for (const Case& c : {Case{grid + " --chord 27", 1, "chord 27 is out of range (27 chords)"},
                          Case{grid + " --chord 1000000", 1, "chord 1000000 is out of range"},
                          Case{grid + " --chord -1", 2, "--chord: '-1' is not a chord id"},
                          Case{grid + " --chord x", 2, "--chord: 'x' is not a chord id"},
                          Case{grid + " --chord 9 --diagonal 2", 2, "--diagonal: '2' is not 0 or 1"},
                          Case{grid + " --chord 9 --diagonal x", 2, "--diagonal: 'x' is not 0 or 1"},
                          Case{grid, 2, "missing option --chord"},
                          Case{missing.string() + " --chord 0", 1, "missing.vtk: cannot open"},
                          Case{junk.string() + " --chord 0", 1, "junk.vtk:1:"}}) {
      INFO(c.args);
      r = run("collapse-chord " + c.args + " -o " + bad.string(), d);
      CHECK(r.code == c.code);
      CHECK(has(r.out, "hexdual collapse-chord: "));
      CHECK(has(r.out, c.message));
      CHECK_FALSE(fs::exists(bad));
    }
  }
}

TEST_CASE("cli: check reports a non-conforming mesh and a face used three times", "[dual][cli]") {
  const fs::path d = scratch("check");
  // A 2x2 refinement interface built by hand: the 1-to-8 fixture is in test_conformity;
  // here the over-shared file, which the kernel refuses, goes through the raw fallback.
  const std::string over = (d / "over.vtk").string();
  {
    std::ofstream f(over);
    f << "# vtk DataFile Version 3.0\nover\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 16 double\n"
         "0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1\n"
         "0 0 2 1 0 2 1 1 2 0 1 2 2 0 2 3 0 2 3 1 2 2 1 2\n"
         "CELLS 3 27\n8 0 1 2 3 4 5 6 7\n8 4 5 6 7 8 9 10 11\n8 4 5 6 7 12 13 14 15\n"
         "CELL_TYPES 3\n12 12 12\n";
  }
  const Run r = run("check " + over + " --json", d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "\"faces_over_shared\":1"));
  CHECK(has(r.out, "\"conforming\":false"));
  CHECK(has(r.out, "\"kernel_refused\":true"));
}

namespace {

const std::string kEllipsoid = std::string(HEXDUAL_TEST_DATA) + "/published/ellipsoid.mesh";
const std::string kBone = std::string(HEXDUAL_TEST_DATA) + "/published/bone_octree.vtk";

/// A 3x3x3 unit grid with vertex 0 = (0,0,0) moved onto vertex 1 = (1,0,0): the edge 0-1
/// of hex 0 (the only hex at that corner) has zero length; every other hex is a cube.
std::string collapsed_corner_grid(const fs::path& d) {
  fixtures::Cells c = fixtures::grid_cells(3, 3, 3);
  c.points[0] = c.points[1];
  const std::string path = (d / "collapsed.vtk").string();
  hexdual::write_mesh(c.mesh(), path);
  return path;
}

}  // namespace

TEST_CASE("cli: check names degenerate hexes and collapsed edges and exits 1 on them", "[dual][cli][validity]") {
  const fs::path d = scratch("validity_check");
  const std::string collapsed = collapsed_corner_grid(d);
  Run r = run("check " + collapsed, d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "collapsed.vtk: conforming, 27 hexes"));  // the topology is a grid's
  CHECK(has(r.out, "collapsed edge 0-1 in hex 0"));
  CHECK(has(r.out, "hanging nodes               0"));
  r = run("check " + collapsed + " --json", d);
  CHECK(r.code == 1);
  for (const char* key : {"\"conforming\":true", "\"inverted\":0,\"degenerate\":1", "\"collapsed_edges\":1",
                          "\"degenerate_list\":[0]", "\"inverted_list\":[]", "\"collapsed_edge_list\":[[0,1,0]]",
                          "\"hanging_nodes\":0", "\"boundary_contacts\":0"})
    CHECK(has(r.out, key));

  // One flat hex: corner 4 at corner 0 + (-1/2, -1/2, 5e-10), so corner 0's term is
  // 5e-10 / |(-1/2, -1/2, 5e-10)| = 7.1e-10: positive, but within 1e-9 of 0. check used to
  // pass it (only a negative value counted).
  fixtures::Cells flat = fixtures::grid_cells(1, 1, 1);
  flat.points[4] = {-0.5, -0.5, 5e-10};
  const std::string flat_path = (d / "flat.vtk").string();
  hexdual::write_mesh(flat.mesh(), flat_path);
  r = run("check " + flat_path + " --json", d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "\"degenerate\":1"));
  CHECK(has(r.out, "\"collapsed_edges\":0"));
  r = run("check --help", d);
  CHECK(has(r.out, "Exit status: 0 when conforming, no hex is inverted or degenerate and no edge is"));
}

namespace {

/// The scratch folder of a validity case with a 3x3x3 grid g.vtk and its collapsed-corner copy.
struct OpsCase {
  fs::path d;
  std::string grid, collapsed;
  fs::path out;
  explicit OpsCase(const std::string& name) : d(scratch("validity_" + name)) {
    grid = (d / "g.vtk").string();
    hexdual::write_mesh(fixtures::grid(3, 3, 3), grid);
    collapsed = collapsed_corner_grid(d);
    out = d / "out.vtk";
  }
};

}  // namespace

TEST_CASE("cli: pillow refuses an invalid result unless --allow-invalid", "[dual][cli][validity]") {
  const OpsCase c("pillow");
  // The collapsed hex 0 is carried into the result: 1 degenerate hex.
  const auto t = validity_rule::expect_refused_then_written("pillow", "pillow " + c.collapsed + " --cells 13", c.out, c.d);
  CHECK(t.degenerate == 1);
  CHECK(t.invalid == std::vector<std::size_t>{0});
  validity_rule::expect_valid("pillow " + c.grid + " --cells 13", c.out, c.d);
  // Four cells at the ellipsoid's curved boundary: the new layer folds there (today: a
  // zero-length edge in two hexes and an inverted one). Whatever the placement, the CLI's
  // verdict must be the file's; one round of --smooth repairs the fold.
  const std::string cells = " --cells 180,181,182,2357";
  const Run w = run("pillow " + kEllipsoid + cells + " --allow-invalid -o " + c.out.string(), c.d);
  REQUIRE(fs::exists(c.out));
  const auto truth = validity_truth::count(hexdual::read_mesh(c.out.string()));
  CHECK(w.code == (truth.total() ? 3 : 0));
  if (truth.total()) {
    const auto u = validity_rule::expect_refused_then_written("pillow", "pillow " + kEllipsoid + cells, c.out, c.d);
    CHECK(has(run("pillow " + kEllipsoid + cells + " -o " + c.out.string(), c.d).out, "--smooth may repair it"));
    CHECK(u.invalid == truth.invalid);
  } else {
    WARN("the ellipsoid pillow no longer folds: its refusal is not exercised here");
  }
  validity_rule::expect_valid("pillow " + kEllipsoid + cells + " --smooth --iterations 1", c.out, c.d);
}

TEST_CASE("cli: dice refuses an invalid result unless --allow-invalid", "[dual][cli][validity]") {
  // No published mesh dices into an invalid hex (every sheet of the four was tried), so
  // the sheet runs through a mesh that already has one: hex 0 is split or carried.
  const OpsCase c("dice");
  validity_rule::expect_refused_then_written("dice", "dice " + c.collapsed + " --sheet 0", c.out, c.d);
  validity_rule::expect_valid("dice " + c.grid + " --sheet 0", c.out, c.d);
}

TEST_CASE("cli: extract-sheet refuses an invalid result unless --allow-invalid", "[dual][cli][validity]") {
  // Sheet 10 of the hybrid-octree bone runs along its transition templates: collapsing it
  // to its edges' midpoints turns 18 of its neighbours inside out (the placement alone,
  // test_sheet_ops_curved), and glues two of them along two faces, a doublet: the local
  // repair mends some, never adds any, and the refusal names the doublet. Sheet 0 is fine.
  const OpsCase c("extract");
  const std::string cmd = "extract-sheet " + kBone + " --sheet 10";
  const auto t = validity_rule::expect_refused_then_written("extract-sheet", cmd, c.out, c.d);
  CHECK(t.inverted > 0);
  CHECK(t.inverted <= 18);
  CHECK(has(run(cmd + " -o " + c.out.string(), c.d).out, "a doublet, which no node placement makes valid)"));
  validity_rule::expect_valid("extract-sheet " + kBone + " --sheet 0", c.out, c.d);
}

TEST_CASE("cli: collapse-chord refuses an invalid result unless --allow-invalid", "[dual][cli][validity]") {
  // Chord 69 of the ellipsoid: its 44 hexes go and 44 of the hexes around it fold (the
  // merge alone, test_sheet_ops_curved), two of them glued along two faces: the local
  // repair mends some, never adds any; --smooth cannot mend a doublet either.
  const OpsCase c("collapse");
  const std::string cmd = "collapse-chord " + kEllipsoid + " --chord 69";
  const auto t = validity_rule::expect_refused_then_written("collapse-chord", cmd, c.out, c.d);
  CHECK(t.inverted > 0);
  CHECK(t.inverted <= 44);
  fs::remove(c.out);
  const Run smoothed = run(cmd + " --smooth --iterations 1 -o " + c.out.string(), c.d);
  CHECK(smoothed.code == 1);
  CHECK(has(smoothed.out, "a doublet, which no node placement makes valid)"));
  CHECK_FALSE(fs::exists(c.out));
  validity_rule::expect_valid("collapse-chord " + kEllipsoid + " --chord 68", c.out, c.d);
  for (const char* command : {"pillow", "dice", "extract-sheet", "collapse-chord"}) {
    const Run h = run(std::string(command) + " --help", c.d);
    CHECK(has(h.out, "--allow-invalid  write the result even if a hex is inverted"));
    CHECK(has(h.out, "3 written with --allow-invalid"));
  }
}
