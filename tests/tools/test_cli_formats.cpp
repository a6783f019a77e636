// The CLI's output-format rule (tools/cli/mesh_args.hpp): a given --format wins over OUT's
// extension for every command that writes a mesh, one case per command family. The
// truth each case checks against is the same command written to an OUT whose extension
// names that format: the two files must be the same bytes (the extension path is the
// reader's own, tested by the core I/O tests), and OUT.dat alone is refused (exit 2,
// nothing written).
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../cli_run.hpp"

namespace fs = std::filesystem;
using cli_test::has;

namespace {

std::string q(const fs::path& p) {
  std::string out = "'";  // built by appends: GCC 12 warns (-Wrestrict) on "'" + string + "'"
  out += p.string();
  out += '\'';
  return out;
}

std::string bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Runs `command -o OUT.dat --format FORMAT [extra]` and `command -o OUT.EXT [extra]`
/// and checks both succeed with the same bytes; then that OUT.dat without --format is a
/// usage error that writes nothing.
void same_as_extension(const fs::path& d, const std::string& command, const std::string& format, const std::string& ext,
                       const std::string& extra = "") {
  const fs::path by_format = d / ("f_" + format + ".dat"), by_ext = d / ("e_" + format + "." + ext);
  const auto a = cli_test::run(command + " -o " + q(by_format) + " --format " + format + " " + extra, d);
  INFO(command << " --format " << format << ": " << a.out);
  REQUIRE(a.code == 0);
  const auto b = cli_test::run(command + " -o " + q(by_ext) + " " + extra, d);
  REQUIRE(b.code == 0);
  CHECK(bytes(by_format) == bytes(by_ext));
  CHECK(bytes(by_format).size() > 100);
  const fs::path plain = d / "plain.dat";
  const auto c = cli_test::run(command + " -o " + q(plain) + " " + extra, d);
  CHECK(c.code == 2);
  CHECK(has(c.out, "unknown mesh file extension 'dat'"));
  CHECK_FALSE(fs::exists(plain));
}

}  // namespace

TEST_CASE("output format: --format wins over OUT's extension: grid, quality (meshes)", "[tools][cli][formats]") {
  const fs::path d = cli_test::scratch("formats_meshes");
  same_as_extension(d, "grid --box 3x2x2", "vtu", "vtu");
  same_as_extension(d, "grid --box 3x2x2", "vtk", "vtk", "--binary");
  REQUIRE(cli_test::run("grid --box 3x3x3 -o " + q(d / "g.vtu"), d).code == 0);
  // quality: --format names MESH's format and OUT's.
  REQUIRE(cli_test::run("convert " + q(d / "g.vtu") + " " + q(d / "g.msh"), d).code == 0);
  same_as_extension(d, "quality " + q(d / "g.msh"), "msh4", "msh");
  CHECK(bytes(d / "f_msh4.dat").rfind("$MeshFormat\n4.1 0 8", 0) == 0);
}

TEST_CASE("output format: --format wins over OUT's extension: pillow, dice, extract-sheet, collapse-chord, smooth (dual)",
          "[tools][cli][formats]") {
  const fs::path d = cli_test::scratch("formats_dual");
  REQUIRE(cli_test::run("grid --box 4x4x4 -o " + q(d / "g.vtu"), d).code == 0);
  const std::string g = q(d / "g.vtu");
  same_as_extension(d, "pillow " + g + " --cells 21,22,25,26,37,38,41,42", "vtu", "vtu");
  same_as_extension(d, "dice " + g + " --sheet 3", "vtk", "vtk");
  same_as_extension(d, "extract-sheet " + g + " --sheet 5", "ovm", "ovm");
  same_as_extension(d, "collapse-chord " + g + " --chord 7", "mesh", "mesh");
  same_as_extension(d, "smooth " + g + " --iterations 1", "vtu", "vtu", "--binary");
  // --binary reaches the writer: VTU appended raw data.
  CHECK(has(bytes(d / "f_vtu.dat"), "<AppendedData encoding=\"raw\">"));
}

TEST_CASE("output format: --format wins over OUT's extension: refine (refinement)", "[tools][cli][formats]") {
  const fs::path d = cli_test::scratch("formats_refine");
  same_as_extension(d, "refine --grid 4x4x4 --region box:1-2,1-2,1-2", "vtu", "vtu");
  REQUIRE(cli_test::run("grid --box 4x4x4 -o " + q(d / "g.vtu"), d).code == 0);
  same_as_extension(d, "refine " + q(d / "g.vtu") + " --region top:1", "msh4", "msh");
}

TEST_CASE("output format: --format wins over OUT's extension: templates export (templates)", "[tools][cli][formats]") {
  const fs::path d = cli_test::scratch("formats_templates");
  same_as_extension(d, "templates export one-to-eight", "vtk", "vtk");
  // tmpl is the templates' own text format.
  REQUIRE(cli_test::run("templates export face-pillow -o " + q(d / "t.dat") + " --format tmpl", d).code == 0);
  REQUIRE(cli_test::run("templates export face-pillow -o " + q(d / "t.tmpl"), d).code == 0);
  CHECK(bytes(d / "t.dat") == bytes(d / "t.tmpl"));
}

TEST_CASE("output format: a --format name that names no format is a usage error that writes nothing", "[tools][cli][formats]") {
  const fs::path d = cli_test::scratch("formats_bad");
  REQUIRE(cli_test::run("grid --box 2x2x2 -o " + q(d / "g.vtu"), d).code == 0);
  for (const std::string cmd : {"smooth g.vtu -o x.vtu --format vtx", "dice g.vtu --sheet 0 -o x.vtu --format vtx",
                                "refine --grid 2x2x2 --region top:1 -o x.vtu --format vtx",
                                "quality g.vtu -o x.vtu --format vtx"}) {
    const auto r = cli_test::run(cmd, d);
    INFO(cmd << ": " << r.out);
    CHECK(r.code == 2);
    CHECK_FALSE(fs::exists(d / "x.vtu"));
  }
}
