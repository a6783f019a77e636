// hexdual smooth and pillow --smooth as a user runs them: the before/after table and its
// JSON, the quality of the written file, --freeze-unrefined, the quick start's terrain
// block, and the refusals (exit code, one line, no output file).
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>

#include "hexdual/core/grid.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/quality.hpp"

namespace fs = std::filesystem;
using namespace hexdual;

namespace {

struct Result {
  int rc = -1;
  std::string out, err;
};

const fs::path& dir() {
  static const fs::path d = [] {
    fs::path p = fs::temp_directory_path() / ("hexdual_cli_smooth_" + std::to_string(::getpid()));
    fs::create_directories(p);
    return p;
  }();
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Result run_cli(const std::string& args) {
  const fs::path out = dir() / "stdout.txt", err = dir() / "stderr.txt";
  const std::string cmd = "cd '" + dir().string() + "' && '" + std::string(HEXDUAL_CLI) + "' " + args + " > '" +
                          out.string() + "' 2> '" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  Result r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

/// The number after "key": in `json`, searched from the start of the object "within"
/// (e.g. "after") when given.
double json_number(const std::string& json, const std::string& key, const std::string& within = "") {
  std::size_t from = 0;
  if (!within.empty()) {
    from = json.find(std::string("\"").append(within).append("\":{"));
    if (from == std::string::npos) FAIL("no object " << within << " in " << json);
  }
  const auto at = json.find(std::string("\"").append(key).append("\":"), from);
  if (at == std::string::npos) FAIL("no key " << key << " in " << json);
  return std::stod(json.substr(at + key.size() + 3));
}

/// A 4x4x4 unit grid with its 27 interior nodes displaced by up to 0.45 of a cell (seed
/// fixed), written to `name` in the scratch directory; `level` adds the hex attribute
/// "level" = 0 for the cells with i < 2 and 1 for the others.
HexMesh perturbed_grid(const std::string& name, bool level) {
  const GridDims d{4, 4, 4};
  HexMesh m = box_grid(d, {4, 4, 4});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.45, 0.45);
  auto pts = m.points_mutable();
  for (int k = 1; k < 4; ++k)
    for (int j = 1; j < 4; ++j)
      for (int i = 1; i < 4; ++i) pts[grid_vertex(d, i, j, k)] += Vec3{u(rng), u(rng), u(rng)};
  if (level) {
    auto lv = m.hex_attributes().add<std::int32_t>("level");
    for (int k = 0; k < 4; ++k)
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i) lv[grid_hex(d, i, j, k)] = i < 2 ? 0 : 1;
  }
  write_mesh(m, (dir() / name).string());
  return m;
}

}  // namespace

TEST_CASE("cli: smooth prints the table before and after, and writes the smoothed mesh", "[tools][cli][smooth]") {
  const HexMesh input = perturbed_grid("p.vtk", false);
  const QualityTable q0 = quality_table(input);
  REQUIRE(q0.inverted > 0);  // the displacement folds some hexes: smoothing must untangle

  const Result j = run_cli("smooth p.vtk -o s.vtk --json");
  REQUIRE(j.rc == 0);
  INFO(j.out);
  CHECK(json_number(j.out, "elements", "before") == 64);
  CHECK(json_number(j.out, "min", "before") == Approx(q0.min).epsilon(1e-9));
  CHECK(json_number(j.out, "inverted", "before") == static_cast<double>(q0.inverted));
  CHECK(json_number(j.out, "inverted", "after") == 0);
  CHECK(json_number(j.out, "min", "after") >= json_number(j.out, "min", "before"));
  CHECK(json_number(j.out, "moved") > 0);
  CHECK(json_number(j.out, "iterations") >= 1);
  // The boundary of a 4x4x4 box: 8 corners fixed, 12 edges x 3 nodes on lines, 6 faces x
  // 9 nodes in planes.
  CHECK(json_number(j.out, "fixed", "boundary") == 8);
  CHECK(json_number(j.out, "line", "boundary") == 36);
  CHECK(json_number(j.out, "plane", "boundary") == 54);
  CHECK(has(j.out, "\"output\":\"s.vtk\""));
  // The file holds what the report says, with the input's cells.
  const HexMesh out = read_mesh((dir() / "s.vtk").string());
  CHECK(std::equal(out.cells().begin(), out.cells().end(), input.cells().begin(), input.cells().end()));
  CHECK(quality_table(out).min == Approx(json_number(j.out, "min", "after")).epsilon(1e-9));
  CHECK(run_cli("quality s.vtk --json").rc == 0);

  const Result t = run_cli("smooth p.vtk -o s2.vtu --iterations 2");
  REQUIRE(t.rc == 0);
  CHECK(has(t.out, "p.vtk -> s2.vtu: "));
  CHECK(has(t.out, "        # Elements  Ave"));
  CHECK(has(t.out, "before  64 "));
  CHECK(has(t.out, "after   64 "));
  CHECK(has(t.out, std::string("inverted: ").append(std::to_string(q0.inverted)).append(" -> 0")));
  CHECK(has(t.out, "boundary nodes: 54 in a plane, 36 on a line, 0 on a surface, 8 fixed"));

  SECTION("--iterations 0 moves nothing: the input's inverted hexes stay, so it writes only with --allow-invalid") {
    const Result refused = run_cli("smooth p.vtk -o s0.vtk --iterations 0 --json");
    CHECK(refused.rc == 1);
    CHECK(has(refused.err, std::to_string(q0.inverted) + " inverted"));
    CHECK(has(refused.err, "nothing written (--allow-invalid writes it anyway)"));
    CHECK_FALSE(fs::exists(dir() / "s0.vtk"));
    const Result z = run_cli("smooth p.vtk -o s0.vtk --iterations 0 --allow-invalid --json");
    REQUIRE(z.rc == 3);
    CHECK(has(z.err, "warning: writing a mesh with " + std::to_string(q0.inverted) + " inverted"));
    CHECK(json_number(z.out, "moved") == 0);
    CHECK(json_number(z.out, "min", "after") == json_number(z.out, "min", "before"));
    CHECK(quality_table(read_mesh((dir() / "s0.vtk").string())).inverted == q0.inverted);
  }
  SECTION("--fixed-boundary") {
    const Result f = run_cli("smooth p.vtk -o sf.vtk --fixed-boundary --json");
    REQUIRE(f.rc == 0);
    CHECK(json_number(f.out, "fixed", "boundary") == 98);  // 5^3 - 3^3 boundary nodes
    const HexMesh sf = read_mesh((dir() / "sf.vtk").string());
    for (std::uint32_t v = 0; v < sf.n_vertices(); ++v) {
      const Vec3 p = input.point(VertexId(v));
      const bool boundary = p.x == 0 || p.x == 4 || p.y == 0 || p.y == 4 || p.z == 0 || p.z == 4;
      if (boundary) CHECK(sf.point(VertexId(v)) == p);
    }
  }
}

TEST_CASE("cli: smooth --freeze-unrefined keeps the nodes of level-0 cells", "[tools][cli][smooth]") {
  // level 0 for the cells with i < 2: their nodes are those with i <= 2, 3 x 5 x 5 = 75.
  const HexMesh input = perturbed_grid("lv.vtk", true);
  // The level-0 hexes' 8 nodes are all frozen, so those the displacement inverted stay
  // inverted whatever the smoother does: the result is refused, and written with
  // --allow-invalid (exit 3).
  const std::vector<double> sj = scaled_jacobians(input);
  const auto level = input.hex_attributes().get<std::int32_t>("level");
  std::size_t frozen_inverted = 0;
  for (std::size_t h = 0; h < sj.size(); ++h) frozen_inverted += level[h] == 0 && hex_validity(sj[h]) == HexValidity::Inverted ? 1 : 0;
  REQUIRE(frozen_inverted > 0);
  const Result refused = run_cli("smooth lv.vtk -o lvs.vtk --freeze-unrefined --json");
  CHECK(refused.rc == 1);
  CHECK(has(refused.err, "hexdual smooth: the result has " + std::to_string(frozen_inverted) + " inverted"));
  CHECK_FALSE(fs::exists(dir() / "lvs.vtk"));
  const Result j = run_cli("smooth lv.vtk -o lvs.vtk --freeze-unrefined --allow-invalid --json");
  REQUIRE(j.rc == 3);
  CHECK(json_number(j.out, "inverted", "after") == static_cast<double>(frozen_inverted));
  CHECK(json_number(j.out, "frozen") == 75);
  CHECK(json_number(j.out, "moved") > 0);
  const HexMesh out = read_mesh((dir() / "lvs.vtk").string());
  std::size_t kept = 0;
  for (std::uint32_t v = 0; v < out.n_vertices(); ++v)
    if (input.point(VertexId(v)).x < 2.5) {  // i <= 2 (displaced by at most 0.45)
      CHECK(out.point(VertexId(v)) == input.point(VertexId(v)));
      ++kept;
    }
  CHECK(kept == 75);
  CHECK(has(slurp(dir() / "lvs.vtk"), "level"));  // cell data goes out with the mesh
}

TEST_CASE("cli: pillow --smooth", "[tools][cli][smooth]") {
  // The L-shaped set of the back-off case: cells (1,1,1), (2,1,1), (1,2,1) of a 4x4x3
  // grid, ids i + 4 (j + 4 k) = 21, 22, 25. Pillowing alone: min 0.5094 (the back-off).
  REQUIRE(run_cli("grid --box 4x4x3 -o l.vtk").rc == 0);
  const Result j = run_cli("pillow l.vtk --cells 21,22,25 -o lp.vtk --smooth --json");
  REQUIRE(j.rc == 0);
  INFO(j.out);
  CHECK(json_number(j.out, "hexes") == 48 + 14);
  CHECK(json_number(j.out, "min", "before") == Approx(0.5094).epsilon(1e-3));
  CHECK(json_number(j.out, "min", "after") > 0.6);
  CHECK(quality_table(read_mesh((dir() / "lp.vtk").string())).min == Approx(json_number(j.out, "min", "after")).epsilon(1e-9));
  const Result t = run_cli("pillow l.vtk --cells 21,22,25 -o lp2.vtk --smooth --iterations 1");
  REQUIRE(t.rc == 0);
  CHECK(has(t.out, "smoothed: 1 iterations"));
  CHECK(has(t.out, "before  62 "));
  const Result r = run_cli("pillow l.vtk --cells 21,22,25 -o lp3.vtk --iterations 3");
  CHECK(r.rc == 2);
  CHECK(has(r.err, "--iterations needs --smooth"));
  CHECK_FALSE(fs::exists(dir() / "lp3.vtk"));
}

TEST_CASE("cli: the quick start's pillowed terrain block comes out clearly better with --smooth", "[tools][cli][smooth]") {
  // tools/quickstart.sh: the 40x34x10 terrain grid, the 2x2x2 block of cells i, j in
  // {10, 11}, k in {1, 2} (ids i + 40 (j + 34 k)) pillowed: min 0.0502 alone; smoothed
  // (measured 0.7447) it must be well above.
  const std::string dem = std::string(HEXDUAL_EXAMPLES) + "/jacksboro_fault_dem.asc";
  REQUIRE(run_cli("grid --dem '" + dem + "' --columns 40x34 --layers 10 -o jb.vtu").rc == 0);
  std::string cells;
  for (int k = 1; k <= 2; ++k)
    for (int j = 10; j <= 11; ++j)
      for (int i = 10; i <= 11; ++i) {
        if (!cells.empty()) cells += ',';
        cells += std::to_string(i + 40 * (j + 34 * k));
      }
  const Result r = run_cli("pillow jb.vtu --cells " + cells + " -o jbp.vtu --smooth --json");
  REQUIRE(r.rc == 0);
  INFO(r.out);
  CHECK(json_number(r.out, "min", "before") == Approx(0.0502).margin(1e-4));
  CHECK(json_number(r.out, "min", "after") > 0.5);
  CHECK(json_number(r.out, "ave", "after") >= json_number(r.out, "ave", "before"));
  CHECK(json_number(r.out, "inverted", "after") == 0);
  CHECK(json_number(r.out, "surface", "boundary") > 1000);  // the terrain top slides on itself
}

TEST_CASE("cli: smooth refuses bad input with one line and no output file", "[tools][cli][smooth][errors]") {
  (void)perturbed_grid("e.vtk", false);
  struct Case {
    std::string args, out, words;
    int rc;
  };
  const Case cases[] = {
      {"smooth e.vtk -o x1.vtk --freeze-unrefined", "x1.vtk", "e.vtk: no cell data \"level\"", 1},
      {"smooth e.vtk -o x2.vtk --iterations -1", "x2.vtk", "--iterations: '-1'", 2},
      {"smooth e.vtk -o x3.vtk --iterations abc", "x3.vtk", "--iterations: 'abc'", 2},
      {"smooth e.vtk -o x4.vtk --iterations 2.5", "x4.vtk", "--iterations", 2},
      {"smooth e.vtk -o x5.vtk --iterations 100001", "x5.vtk", "[0, 100000]", 2},
      {"smooth missing.vtk -o x6.vtk", "x6.vtk", "missing.vtk", 1},
      {"smooth e.vtk -o x7.nope", "x7.nope", "extension", 2},  // usage (issue 26)
      {"smooth e.vtk -o x8.vtk --bogus 1", "x8.vtk", "unknown option --bogus", 2},
      {"smooth e.vtk -o x9.vtk --threads 0", "x9.vtk", "--threads: '0' is not an integer in [1, 256]", 2},
      {"smooth e.vtk -o x10.vtk --threads two", "x10.vtk", "--threads: 'two'", 2},
      {"pillow e.vtk --cells 0 -o x11.vtk --threads 2", "x11.vtk", "--threads needs --smooth", 2},
  };
  for (const auto& c : cases) {
    INFO(c.args);
    const Result r = run_cli(c.args);
    CHECK(r.rc == c.rc);
    CHECK_FALSE(fs::exists(dir() / c.out));
    CHECK(has(r.err, c.words));
    CHECK(r.err.find('\n') == r.err.size() - 1);
  }
  // --threads is accepted, and the file written is the same for any count.
  REQUIRE(run_cli("smooth e.vtk -o t1.vtk --threads 1").rc == 0);
  REQUIRE(run_cli("smooth e.vtk -o t2.vtk --threads 2").rc == 0);
  const auto slurp = [](const fs::path& f) {
    std::ifstream in(f, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  CHECK(slurp(dir() / "t1.vtk") == slurp(dir() / "t2.vtk"));
  CHECK(run_cli("smooth e.vtk").rc == 2);  // no -o
  CHECK(run_cli("smooth -o y.vtk").rc == 2);
  const Result h = run_cli("smooth --help");
  CHECK(h.rc == 0);
  CHECK(has(h.out, "usage: hexdual smooth MESH -o OUT"));
  CHECK(has(run_cli("pillow --help").out, "--smooth"));
}
