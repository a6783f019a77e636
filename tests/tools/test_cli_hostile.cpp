// Issue 26, "Hostile input": each case the fuzzing campaign found, run as the user ran it,
// with the result it must have now (exit code, one-line message naming the file or the
// argument and the cause, no output file or temporary left behind). The sizes in the
// memory-budget messages are checked against counts derived here.
// GCC 12 reports a false -Wrestrict inside std::string's operator+ (GCC bug 105651).
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#pragma GCC diagnostic ignored "-Wrestrict"
#endif

#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "../cli_run.hpp"

namespace fs = std::filesystem;
using cli_test::has;

namespace {

void write_text(const fs::path& p, const std::string& s) {
  std::ofstream(p, std::ios::binary) << s;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

/// No "NAME.tmp-PID-N" file left in `d`.
bool no_temporaries(const fs::path& d) {
  for (const auto& e : fs::directory_iterator(d))
    if (e.path().filename().string().find(".tmp-") != std::string::npos) return false;
  return true;
}

/// One line: the message is the whole output and has no line break before its end.
bool one_line(const std::string& out) { return !out.empty() && out.find('\n') == out.size() - 1; }

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

}  // namespace

TEST_CASE("hostile: DEM extents and elevations that overflow are refused, naming the header line", "[tools][hostile]") {
  const fs::path d = cli_test::scratch("hostile_dem");
  // cellsize 1e308 x 2 columns = inf: every sample was NaN, cast to an index (SIGSEGV).
  write_text(d / "h.asc", "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1e308\n1 2\n3 4\n");
  auto r = cli_test::run("grid --dem " + q(d / "h.asc") + " --columns 2x2 --layers 2 -o " + q(d / "d.vtu"), d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "h.asc:5: cellsize 1e308 x ncols 2 overflows"));
  CHECK(one_line(r.out));
  CHECK_FALSE(fs::exists(d / "d.vtu"));
  // Elevations +-1e308: their range (2e308) is not a double.
  write_text(d / "e.asc", "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1e308 -1e308\n3 4\n");
  r = cli_test::run("grid --dem " + q(d / "e.asc") + " --columns 2x2 --layers 2 --depth 1 -o " + q(d / "e.vtu"), d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "e.asc: elevations -1e+308..1e+308"));
  CHECK(has(r.out, "overflow"));
  CHECK_FALSE(fs::exists(d / "e.vtu"));
  // A box whose far corner is origin 1e308 + extent 1e308 = inf.
  r = cli_test::run("grid --box 2x2x2 --origin 1e308,0,0 --extent 1e308,1,1 -o " + q(d / "o.vtu"), d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "origin x + extent x (1e+308 + 1e+308) overflows a double"));
  CHECK_FALSE(fs::exists(d / "o.vtu"));
}

TEST_CASE("hostile: memory bombs are refused before allocating, with the size they would need", "[tools][hostile]") {
  const fs::path d = cli_test::scratch("hostile_bombs");
  // A 59-byte header declaring 10^6 x 200 cells: 2 bytes a value at least, so the file
  // cannot hold them (before: 1.76 GB allocated, then "only 0 of nrows").
  write_text(d / "bomb.asc", "ncols 1000000\nnrows 200\nxllcorner 0\nyllcorner 0\ncellsize 1\n");
  auto r = cli_test::run("grid --dem " + q(d / "bomb.asc") + " --columns 2x2 --layers 2 -o " + q(d / "b.vtu"), d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "bomb.asc:1: ncols x nrows = 200000000 values cannot fit in the 59 bytes"));
  // A node table declaring 10^8 nodes in 24 bytes (before: 2.45 GB).
  write_text(d / "n.txt", "nodes 100000000\nhexes 1\n");
  r = cli_test::run("info " + q(d / "n.txt"), d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "n.txt:1: nodes 100000000 cannot fit in the 24 bytes"));
  // Generators: 2000 x 2000 x 1000 = 4e9 hexes, (2001 x 2001 x 1001) points.
  r = cli_test::run("grid --box 2000x2000x1000 -o " + q(d / "x.vtu"), d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "2000x2000x1000 is 4000000000 hexes and 4008005001 points, which need about"));
  CHECK(has(r.out, "the limit is"));
  CHECK(has(r.out, "(--max-memory / HEXDUAL_MAX_MEMORY)"));
  write_text(d / "ok.asc", "ncols 3\nnrows 3\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n4 5 6\n7 8 9\n");
  r = cli_test::run("grid --dem " + q(d / "ok.asc") + " --columns 20000x20000 --layers 2 -o " + q(d / "c.vtu"), d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "20000x20000x2 is 800000000 hexes and 1200120003 points"));
  // Refinement, sized before the grid is built: top:1 of 2x2x2 refines 4 cells at level 1
  // and 4x as many each level after (4^10 x 4 at level 11).
  r = cli_test::run("refine --grid 2x2x2 --region top:1 --levels 12 -o " + q(d / "r.vtu"), d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "refine: level "));
  CHECK(has(r.out, "on the 2x2x2 grid would make about"));
  CHECK(has(r.out, "the limit is"));
  r = cli_test::run("refine --grid 216x216x216 --region top:1 --levels 5 -o " + q(d / "r.vtu"), d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "on the 216x216x216 grid would make about"));
  CHECK_FALSE(fs::exists(d / "r.vtu"));
  // check-template: 2 (10^10 + 10^10 + 10^10) = 6e10 coarse boundary faces.
  REQUIRE(cli_test::run("grid --box 2x2x2 --extent 1,1,1 -o " + q(d / "cube.vtu"), d).code == 0);
  r = cli_test::run("check-template " + q(d / "cube.vtu") + " --block 100000,100000,100000", d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "block has 60000000000 coarse boundary faces"));
  // A stream with no size: /dev/zero is refused at its first byte, a pipe at the limit.
  r = cli_test::run("info /dev/zero --format vtk", d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "/dev/zero:1: a NUL byte in the first 64 bytes"));
  const int rc = std::system(("cd " + q(d) + " && yes '# vtk' | head -c 3000000 | " + HEXDUAL_CLI +
                              " --max-memory 1M info /dev/stdin --format vtk > pipe.txt 2>&1").c_str());
  CHECK(WEXITSTATUS(rc) == 1);
  CHECK(has(read_text(d / "pipe.txt"), "a stream with no size (not a regular file) gave more than 1.0 MiB"));
}

TEST_CASE("hostile: --max-memory and HEXDUAL_MAX_MEMORY set the limit for every command", "[tools][hostile]") {
  const fs::path d = cli_test::scratch("hostile_limit");
  // 20^3 = 8000 hexes, 9261 points: about 8000 x (320 + 44) + 9261 x 48 bytes = 3.3 MB.
  auto r = cli_test::run("grid --box 20x20x20 -o " + q(d / "g.vtu") + " --max-memory 1M", d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "the limit is 1.0 MiB"));
  CHECK_FALSE(fs::exists(d / "g.vtu"));
  r = cli_test::run("--max-memory=100M grid --box 20x20x20 -o " + q(d / "g.vtu"), d);
  CHECK(r.code == 0);
  r = cli_test::run("info " + q(d / "g.vtu") + " --max-memory 2M", d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "the file declares 9261 points"));
  r = cli_test::run("info " + q(d / "g.vtu"), d);
  CHECK(r.code == 0);
  const std::string env = "HEXDUAL_MAX_MEMORY=1M ";
  r = cli_test::run("grid --box 20x20x20 -o " + q(d / "h.vtu"), d);  // the default: 3/4 of RAM
  CHECK(r.code == 0);
  const int rc = std::system(("cd " + q(d) + " && " + env + HEXDUAL_CLI + " grid --box 20x20x20 -o e.vtu > env.txt 2>&1").c_str());
  CHECK(WEXITSTATUS(rc) == 1);
  CHECK(has(read_text(d / "env.txt"), "the limit is 1.0 MiB"));
  r = cli_test::run("--max-memory lots info " + q(d / "g.vtu"), d);
  CHECK(r.code == 2);
  CHECK(has(r.out, "--max-memory: 'lots' is not a size"));
}

TEST_CASE("hostile: outputs onto links, FIFOs, devices and stdout, no temporary left on SIGINT", "[tools][hostile]") {
  const fs::path d = cli_test::scratch("hostile_out");
  REQUIRE(cli_test::run("grid --box 2x2x2 -o " + q(d / "g.vtu"), d).code == 0);
  // A symbolic link: the target is written, the link stays a link.
  write_text(d / "target.vtu", "old");
  fs::create_symlink("target.vtu", d / "link.vtu");
  auto r = cli_test::run("convert " + q(d / "g.vtu") + " " + q(d / "link.vtu"), d);
  CHECK(r.code == 0);
  CHECK(fs::is_symlink(d / "link.vtu"));
  CHECK(cli_test::run("info " + q(d / "target.vtu"), d).code == 0);
  // A FIFO: written through, not replaced by a regular file.
  REQUIRE(::mkfifo((d / "fifo.vtk").c_str(), 0600) == 0);
  const int rc = std::system(("cd " + q(d) + " && (cat fifo.vtk > from_fifo.vtk &) && " + HEXDUAL_CLI +
                              " convert g.vtu fifo.vtk > conv.txt 2>&1 && sleep 0.3").c_str());
  CHECK(WEXITSTATUS(rc) == 0);
  struct stat st {};
  REQUIRE(::lstat((d / "fifo.vtk").c_str(), &st) == 0);
  CHECK(S_ISFIFO(st.st_mode));
  CHECK(cli_test::run("info " + q(d / "from_fifo.vtk"), d).code == 0);
  // A character device stays one: a null device node of our own (as root; /dev/null
  // itself is never the target of a test, a regression would replace it for the machine).
  if (::mknod((d / "null").c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0) {
    r = cli_test::run("convert " + q(d / "g.vtu") + " " + q(d / "null") + " --format vtk", d);
    CHECK(r.code == 0);
    REQUIRE(::lstat((d / "null").c_str(), &st) == 0);
    CHECK(S_ISCHR(st.st_mode));
  } else {
    WARN("not root: the character-device case is not run");
  }
  // Standard output through a pipe: VTK legacy, and uncompressed appended VTU (its
  // offsets written in place); the report goes to stderr. Read back: 8 hexes.
  for (const std::string fmt : {"vtk --binary", "vtu --binary", "vtu"}) {
    const int c = std::system(("cd " + q(d) + " && " + HEXDUAL_CLI + " convert g.vtu - --format " + fmt +
                               " 2>/dev/null | cat > piped.out").c_str());
    CHECK(WEXITSTATUS(c) == 0);
    const std::string ext = fmt.substr(0, 3);
    fs::rename(d / "piped.out", d / ("piped." + ext));
    r = cli_test::run("info " + q(d / ("piped." + ext)), d);
    INFO(fmt << ": " << r.out);
    CHECK(r.code == 0);
    CHECK(has(r.out, "8 hexes"));
  }
  // zlib-compressed VTU patches its block sizes: refused before the first byte on a pipe.
  const int zc = std::system(("cd " + q(d) + " && " + HEXDUAL_CLI + " convert g.vtu - --format vtu --compress 2> z.txt | cat > z.vtu").c_str());
  CHECK(WEXITSTATUS(zc) == 0);  // the pipeline's status is cat's
  CHECK(has(read_text(d / "z.txt"), "cannot seek"));
  CHECK(fs::file_size(d / "z.vtu") == 0);
  // SIGINT during a long write: the temporary file is removed by the handler.
  std::system(("cd " + q(d) + " && timeout -s INT 0.6 " + HEXDUAL_CLI + " grid --box 160x160x80 -o big.vtu > /dev/null 2>&1").c_str());
  CHECK(no_temporaries(d));
}

TEST_CASE("hostile: numbers never truncated, components named, usage errors exit 2", "[tools][hostile]") {
  const fs::path d = cli_test::scratch("hostile_usage");
  REQUIRE(cli_test::run("grid --box 2x2x2 -o " + q(d / "g.vtu"), d).code == 0);
  // 4294967297 = 2^32 + 1 ran as 1 (a wrapped int).
  auto r = cli_test::run("check-template " + q(d / "g.vtu") + " --block 4294967297,1,1", d);
  CHECK(r.code == 2);
  CHECK(has(r.out, "--block: '4294967297' is too large"));
  // field:ijk (3 components) used the first one silently.
  r = cli_test::run("refine " + q(d / "g.vtu") + " --region field:ijk -o " + q(d / "r.vtu"), d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "the attribute 'ijk' has 3 components: name one, field:ijk[0] to field:ijk[2]"));
  // field:ijk[2]: the cells with k != 0, the top layer of 2x2x2 (4 cells): the same mesh
  // as top:1.
  r = cli_test::run("refine " + q(d / "g.vtu") + " --region 'field:ijk[2]' -o " + q(d / "r2.vtu") + " --json", d);
  REQUIRE(r.code == 0);
  auto r_top = cli_test::run("refine --grid 2x2x2 --region top:1 -o " + q(d / "r3.vtu") + " --json", d);
  REQUIRE(r_top.code == 0);
  auto counts = [&](const char* f) {  // "PATH: N hexes, M vertices, ...": from the ':' on
    const std::string o = cli_test::run("info " + q(d / f), d).out;
    return o.substr(o.find(": "), 60);
  };
  CHECK(counts("r2.vtu") == counts("r3.vtu"));
  r = cli_test::run("refine " + q(d / "g.vtu") + " --region 'field:ijk[3]' -o " + q(d / "r4.vtu"), d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "has 3 components, no component 3"));
  // Usage: a bad format, an unknown extension, an empty -o.
  for (const std::string args : {"convert g.vtu y.vtu --format bogus", "convert g.vtu y.xyz", "convert g.vtu ''",
                                  "grid --box 2x2x2 -o ''", "pillow g.vtu --cells 0 --shrink '' -o p.vtu"}) {
    const int c = std::system(("cd " + q(d) + " && " + HEXDUAL_CLI + " " + args + " > u.txt 2>&1").c_str());
    const std::string out = read_text(d / "u.txt");
    INFO(args << ": " << out);
    CHECK(WEXITSTATUS(c) == 2);
    CHECK(one_line(out));
    CHECK_FALSE(has(out, "vector::"));
  }
  // A spec with a newline: one line, the newline shown as \n.
  r = cli_test::run("refine --grid 2x2x2 --region \"$(printf 'box:0-1\\n,0')\" -o " + q(d / "r.vtu"), d);
  CHECK(r.code == 1);
  CHECK(one_line(r.out));
  CHECK(has(r.out, "region 'box:0-1\\n,0'"));
}

TEST_CASE("hostile: convert names what the target format cannot carry, --strict refuses", "[tools][hostile]") {
  const fs::path d = cli_test::scratch("hostile_convert");
  // A VTU with cell data 'a b' and 'a%20b' (the same VTK legacy name once escaped), 'two'
  // (2 components), 'six' (6), 'x:int32' (float64) and an int32 'medit_ref'-less mesh.
  write_text(d / "attrs.vtu", R"(<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">
  <UnstructuredGrid>
    <Piece NumberOfPoints="8" NumberOfCells="1">
      <CellData>
        <DataArray type="Float64" Name="a b" NumberOfComponents="1" format="ascii">1</DataArray>
        <DataArray type="Float64" Name="a%20b" NumberOfComponents="1" format="ascii">2</DataArray>
        <DataArray type="Float64" Name="two" NumberOfComponents="2" format="ascii">1 2</DataArray>
        <DataArray type="Float64" Name="six" NumberOfComponents="6" format="ascii">1 2 3 4 5 6</DataArray>
        <DataArray type="Float64" Name="x:int32" NumberOfComponents="1" format="ascii">1</DataArray>
      </CellData>
      <Points>
        <DataArray type="Float64" Name="Points" NumberOfComponents="3" format="ascii">0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1</DataArray>
      </Points>
      <Cells>
        <DataArray type="Int32" Name="connectivity" NumberOfComponents="1" format="ascii">0 1 2 3 4 5 6 7</DataArray>
        <DataArray type="Int32" Name="offsets" NumberOfComponents="1" format="ascii">8</DataArray>
        <DataArray type="UInt8" Name="types" NumberOfComponents="1" format="ascii">12</DataArray>
      </Cells>
    </Piece>
  </UnstructuredGrid>
</VTKFile>
)");
  auto r = cli_test::run("convert " + q(d / "attrs.vtu") + " " + q(d / "a.vtk"), d);
  CHECK(r.code == 0);
  CHECK(has(r.out, "warning:"));
  CHECK(has(r.out, "cell data 'a%20b'"));
  CHECK(has(r.out, "is another attribute's too"));
  r = cli_test::run("convert " + q(d / "attrs.vtu") + " " + q(d / "a.msh"), d);
  CHECK(r.code == 0);
  CHECK(has(r.out, "cell data 'two' (2 components, float64): Gmsh views hold 1, 3 or 9 components: dropped"));
  CHECK(has(r.out, "cell data 'six'"));
  CHECK(has(r.out, "cell data 'x:int32'"));
  r = cli_test::run("convert " + q(d / "attrs.vtu") + " " + q(d / "a.ovm"), d);
  CHECK(has(r.out, "cell data 'six' (6 components, float64): OVM properties hold 1 to 4 components: dropped"));
  CHECK_FALSE(has(r.out, "'two'"));
  r = cli_test::run("convert " + q(d / "attrs.vtu") + " " + q(d / "a.mesh"), d);
  CHECK(has(r.out, "MEDIT carries only"));
  r = cli_test::run("convert " + q(d / "attrs.vtu") + " " + q(d / "b.vtu"), d);
  CHECK(r.code == 0);
  CHECK_FALSE(has(r.out, "warning"));
  r = cli_test::run("convert " + q(d / "attrs.vtu") + " " + q(d / "s.msh") + " --strict", d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "(--strict): not written"));
  CHECK_FALSE(fs::exists(d / "s.msh"));
}

TEST_CASE("hostile: refine --plan --levels N sizes every level, bounding Table 4-1", "[tools][hostile]") {
  const fs::path d = cli_test::scratch("hostile_plan");
  // 20x12x4 under its top: 240 top cells at level 1, and each level's top layer of finest
  // cells has 4x as many (2x2 children under each): 240, 960, 3840 refined. The thesis's
  // Table 4-1 counts 4,320, 17,760 and 71,520 hexes after the three levels; the estimate
  // (21 hexes added per refined cell) must bound them from above, within a factor 2.
  const auto r = cli_test::run("refine --grid 20x12x4 --region top:1 --levels 3 --plan --json 2>/dev/null", d);
  REQUIRE(r.code == 0);
  CHECK(has(r.out, "\"level_estimates\":[{\"level\":1,\"refined\":240,\"hexes\":6000},"
                   "{\"level\":2,\"refined\":960,\"hexes\":26160},{\"level\":3,\"refined\":3840,\"hexes\":106800}]"));
  for (const auto& [estimate, table] : {std::pair{6000, 4320}, {26160, 17760}, {106800, 71520}}) {
    CHECK(estimate >= table);
    CHECK(estimate <= 2 * table);
  }
  const auto t = cli_test::run("refine --grid 20x12x4 --region top:1 --levels 3 --plan", d);
  CHECK(has(t.out, "level 3 of 3 (estimated from the region specs): about 3,840 cells refined, 106,800 hexes after it"));
}
