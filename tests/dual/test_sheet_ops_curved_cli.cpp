// pillow and collapse-chord on the published curved meshes, end to end: the cases that
// came out degenerate or inverted now write valid meshes (read back and checked here),
// collapse-chord --smooth, and its usage errors and refusals (no output file).
#include <catch2/catch.hpp>

#include "../cli_run.hpp"
#include "../validity_rule.hpp"

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "hexdual/core/io.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/dual/conformity.hpp"

namespace fs = std::filesystem;

using cli_test::has;
using cli_test::run;
using cli_test::Run;

namespace {

std::string published(const std::string& name) { return std::string(HEXDUAL_TEST_DATA) + "/published/" + name; }

/// The file written is a mesh whose every hex is valid, conforming, with `hexes` hexes.
void check_written(const std::string& path, std::size_t hexes) {
  const hexdual::HexMesh m = hexdual::read_mesh(path);
  CHECK(m.n_hexes() == hexes);
  CHECK(hexdual::quality_table(m).invalid() == 0);
  CHECK(hexdual::check_conformity(m).conforming);
}

}  // namespace

TEST_CASE("cli: pillow of cells at a curved boundary writes valid hexes", "[dual][cli][curved]") {
  // test_sheet_ops_curved's reproductions through the command (4 cells each; before this
  // repair 4 degenerate and 3 inverted hexes): one new hex per face between the set and
  // the rest, counted here on the input.
  const fs::path d = cli_test::scratch("curved_pillow");
  struct Case {
    const char* file;
    std::vector<std::uint32_t> cells;
  };
  for (const Case& c : {Case{"ellipsoid.mesh", {2620, 2909, 2910, 2911}}, Case{"bone_octree.vtk", {2744, 2747, 2748, 7423}}}) {
    INFO(c.file);
    const hexdual::HexMesh m = hexdual::read_mesh(published(c.file));
    std::size_t faces = 0;
    std::string ids;
    for (std::uint32_t h : c.cells) {
      if (!ids.empty()) ids += ',';
      ids += std::to_string(h);
      for (int f = 0; f < 6; ++f) {
        const hexdual::HexId o = m.neighbour(hexdual::HexId(h), f);
        faces += o.is_valid() && std::find(c.cells.begin(), c.cells.end(), o.idx()) == c.cells.end() ? 1 : 0;
      }
    }
    const std::string out = (d / "p.vtu").string();
    fs::remove(out);
    const Run r = run("pillow " + published(c.file) + " --cells " + ids + " -o " + out, d);
    CHECK(r.code == 0);
    CHECK(has(r.out, "wrote " + out + ": " + std::to_string(m.n_hexes() + faces) + " hexes (+" + std::to_string(faces) + ")"));
    check_written(out, m.n_hexes() + faces);
    CHECK(run("check " + out, d).code == 0);
  }
}

TEST_CASE("cli: collapse-chord --smooth", "[dual][cli][curved]") {
  // double_hinge chord 141 (diagonal 0): its merge alone leaves 1 inverted hex, the local
  // repair mends it; --smooth then smooths the whole result (never lowering its minimum).
  const fs::path d = cli_test::scratch("curved_collapse");
  const std::string in = published("double_hinge.mesh");
  const hexdual::HexMesh m = hexdual::read_mesh(in);
  const std::string out = (d / "c.vtu").string();
  Run r = run("collapse-chord " + in + " --chord 141 -o " + out, d);
  REQUIRE(r.code == 0);
  const std::size_t hexes = hexdual::read_mesh(out).n_hexes();
  CHECK(hexes < m.n_hexes());
  check_written(out, hexes);

  fs::remove(out);
  r = run("collapse-chord " + in + " --chord 141 --smooth --iterations 1 -o " + out, d);
  CHECK(r.code == 0);
  CHECK(has(r.out, "smoothed: "));
  CHECK(has(r.out, "before  "));
  CHECK(has(r.out, "after   "));
  check_written(out, hexes);

  fs::remove(out);
  r = run("collapse-chord " + in + " --chord 141 --smooth --iterations 1 --json -o " + out, d);
  CHECK(r.code == 0);
  for (const char* key : {"\"hexes\":", "\"removed_hexes\":", "\"smooth\":{\"before\":{", "\"after\":{", "\"iterations\":",
                          "\"moved\":", "\"boundary\":{"})
    CHECK(has(r.out, key));
  check_written(out, hexes);

}

TEST_CASE("cli: collapse-chord --smooth: usage errors and refusals, no output file", "[dual][cli][curved]") {
  const fs::path d = cli_test::scratch("curved_collapse_bad");
  const std::string in = published("double_hinge.mesh");
  Run r;
  {
    const fs::path bad = d / "bad.vtu";
    r = run("collapse-chord " + in + " --chord 141 --iterations 2 -o " + bad.string(), d);
    CHECK(r.code == 2);
    CHECK(has(r.out, "--iterations needs --smooth"));
    r = run("collapse-chord " + in + " --chord 141 --smooth --iterations x -o " + bad.string(), d);
    CHECK(r.code == 2);
    CHECK(has(r.out, "--iterations: 'x' is not an integer"));
    r = run("collapse-chord " + in + " --chord 141 --threads 2 -o " + bad.string(), d);
    CHECK(r.code == 2);
    CHECK(has(r.out, "--threads needs --smooth"));
    // rockerarm chord 15, diagonal 1 would glue two hexes along two faces (a doublet):
    // refused, naming them, and --smooth cannot help (refused, then written with
    // --allow-invalid, exit 3: the smoothed result; without --smooth, test_sheet_ops_cli's
    // ellipsoid chord).
    const std::string doublet = "collapse-chord " + published("rockerarm.mesh") + " --chord 15 --diagonal 1";
    r = run(doublet + " -o " + bad.string(), d);
    CHECK(r.code == 1);
    CHECK(has(r.out, "hexdual collapse-chord: the result has "));
    CHECK(has(r.out, "nothing written"));
    CHECK(has(r.out, "a doublet, which no node placement makes valid)"));
    CHECK_FALSE(fs::exists(bad));
    const auto t = validity_rule::expect_refused_then_written("collapse-chord", doublet + " --smooth --iterations 1", bad, d);
    CHECK(t.total() > 0);
  }
}
