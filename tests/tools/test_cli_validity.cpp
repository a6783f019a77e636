// The validity rule of the commands that write meshes, for grid, convert and quality -o
// (the sheet operations' in tests/dual, smooth's in test_cli_smooth.cpp, the templates'
// in tests/templates), and quality's report of what its statistics leave out.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <string>

#include "../cli_run.hpp"
#include "../validity_rule.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/hex_tables.hpp"
#include "hexdual/core/io.hpp"

namespace fs = std::filesystem;
using namespace hexdual;
using cli_test::has;
using cli_test::run;

namespace {

// Four disjoint unit cubes, one of each kind (values by hand):
//  0 a cube: 1;
//  1 corner 4 at corner 0 + (-1/2, -1/2, 5e-10): corner 0's term 5e-10 / |(-1/2,-1/2,5e-10)|
//    = 7.07e-10, the lowest: flat, degenerate but scored;
//  2 corner 1 at corner 0's point: a zero-length edge, Verdict's 1e30: degenerate, not scored;
//  3 mirrored: every term -1, inverted.
HexMesh four_kinds() {
  std::vector<Vec3> pts;
  std::vector<HexCell> cells;
  for (int c = 0; c < 4; ++c) {
    HexCell cell{};
    for (int k = 0; k < 8; ++k) {
      const auto& cc = hex::kCornerCoords[static_cast<std::size_t>(k)];
      pts.push_back({3.0 * c + cc[0], 0.0 + cc[1], 0.0 + cc[2]});
      cell[static_cast<std::size_t>(k)] = static_cast<std::uint32_t>(8 * c + k);
    }
    cells.push_back(cell);
  }
  pts[8 + 4] = pts[8] + Vec3{-0.5, -0.5, 5e-10};
  pts[16 + 1] = pts[16];
  const HexCell h = cells[3];
  for (int i = 0; i < 8; ++i) cells[3][static_cast<std::size_t>(i)] = h[static_cast<std::size_t>(hex::kMirrorX[static_cast<std::size_t>(i)])];
  return HexMesh(std::move(pts), std::move(cells));
}

double json_number(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\":");
  if (at == std::string::npos) FAIL("no key " << key << " in " << json);
  return std::stod(json.substr(at + key.size() + 3));
}

}  // namespace

TEST_CASE("cli: quality leaves the zero-length hexes out of its statistics and says so", "[tools][cli][validity]") {
  const fs::path d = cli_test::scratch("validity_quality");
  const std::string mesh = (d / "four.vtk").string();
  write_mesh(four_kinds(), mesh);
  cli_test::Run r = run("quality " + mesh + " --json", d);
  REQUIRE(r.code == 0);
  INFO(r.out);
  // 4 hexes with a value, 3 scored (1, 7.07e-10, -1): ave 2.4e-10, sample std
  // sqrt((1 + 1) / 2) = 1, min -1, max 1; the 1e30 is left out, not averaged.
  CHECK(json_number(r.out, "elements") == 4);
  CHECK(json_number(r.out, "scored") == 3);
  CHECK(json_number(r.out, "ave") == Approx(7.0710678e-10 / 3).margin(1e-12));
  CHECK(json_number(r.out, "std") == Approx(1.0).epsilon(1e-9));
  CHECK(json_number(r.out, "min") == -1);
  CHECK(json_number(r.out, "max") == 1);
  CHECK(has(r.out, "\"inverted\":1,\"degenerate\":2"));
  CHECK(json_number(r.out, "zero_length") == 1);
  CHECK(json_number(r.out, "undefined") == 0);
  CHECK(json_number(r.out, "left_out") == 1);
  r = run("quality " + mesh, d);
  CHECK(r.code == 0);
  CHECK(has(r.out, "inverted: 1, degenerate: 2 (1 flat, 1 with a zero-length edge or axis)"));
  CHECK(has(r.out, "left out of Ave/Std Dev/Min/Max: 1 of 4 hexes (1 with a zero-length edge or axis"));

  // quality -o writes a mesh too: the report is printed, the file refused without
  // --allow-invalid (exit 1), written with it (exit 3); a grid's is written (exit 0).
  const fs::path out = d / "q.vtu";
  r = run("quality " + mesh + " -o " + out.string(), d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "# Elements"));
  CHECK(has(r.out, "hexdual quality: the result has 2 degenerate and 1 inverted hexes (first: 1 degenerate, 2 degenerate, 3 inverted)"));
  CHECK_FALSE(fs::exists(out));
  r = run("quality " + mesh + " -o " + out.string() + " --allow-invalid", d);
  CHECK(r.code == 3);
  CHECK(fs::exists(out));
  CHECK(run("quality " + mesh + " --allow-invalid", d).code == 2);  // nothing to write
  const std::string grid = (d / "g.vtk").string();
  write_mesh(box_grid({2, 2, 2}, {2, 2, 2}), grid);
  validity_rule::expect_valid("quality " + grid, out, d);
}

TEST_CASE("cli: grid and convert refuse to write invalid hexes unless --allow-invalid", "[tools][cli][validity]") {
  const fs::path d = cli_test::scratch("validity_grid");
  const fs::path out = d / "out.vtk";
  // Cells 1e-16 long along x: their x edges have squared length 1e-32, at or below
  // Verdict's 1e-30, so every hex has a zero-length edge; at 1e-14 (1e-28) they are thin
  // boxes, valid (every term 1).
  const auto t = validity_rule::expect_refused_then_written("grid", "grid --box 2x1x1 --spacing 1e-16,1,1", out, d);
  CHECK(t.degenerate == 2);
  validity_rule::expect_valid("grid --box 2x1x1 --spacing 1e-14,1,1", out, d);

  const std::string four = (d / "four.vtk").string();
  write_mesh(four_kinds(), four);
  const auto c = validity_rule::expect_refused_then_written("convert", "convert " + four + " {out}", out, d);
  CHECK(c.invalid == std::vector<std::size_t>{1, 2, 3});
  const std::string grid = (d / "g.vtk").string();
  write_mesh(box_grid({2, 2, 2}, {2, 2, 2}), grid);
  validity_rule::expect_valid("convert " + grid + " {out}", out, d);
}
