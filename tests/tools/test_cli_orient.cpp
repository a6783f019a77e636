// hexdual orient and --orient, as a user runs them, on files that store cells mirrored:
// published meshes with a seeded subset of cells mirrored (the number mirrored is the
// truth the flip count must match), and a twisted ring no orientation repairs.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "../cli_run.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/orient.hpp"
#include "hexdual/core/quality.hpp"

using namespace hexdual;
using cli_test::has;
namespace fs = std::filesystem;

namespace {

// Writes points and cells as VTK legacy ASCII by hand: write_mesh takes only meshes the
// kernel builds, and these cells are what the kernel refuses.
void write_raw_vtk(const fs::path& path, const std::vector<Vec3>& points, const std::vector<HexCell>& cells) {
  std::ofstream o(path);
  o.precision(17);
  o << "# vtk DataFile Version 3.0\nmirrored cells\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS " << points.size()
    << " double\n";
  for (const Vec3& p : points) o << p.x << ' ' << p.y << ' ' << p.z << '\n';
  o << "CELLS " << cells.size() << ' ' << 9 * cells.size() << '\n';
  for (const HexCell& c : cells) {
    o << 8;
    for (std::uint32_t v : c) o << ' ' << v;
    o << '\n';
  }
  o << "CELL_TYPES " << cells.size() << '\n';
  for (std::size_t i = 0; i < cells.size(); ++i) o << "12\n";
}

// The published mesh `name` with about 4 in 7 cells mirrored (top and bottom swapped), as
// in the 500 of 875; returns how many were mirrored.
std::size_t write_mirrored(const std::string& name, const fs::path& out) {
  RawMesh raw = read_raw_mesh(std::string(HEXDUAL_TEST_DATA) + "/published/" + name);
  std::mt19937 rng(875);
  std::size_t n = 0;
  for (HexCell& c : raw.cells)
    if (rng() % 7 < 4) {
      c = {c[4], c[5], c[6], c[7], c[0], c[1], c[2], c[3]};
      ++n;
    }
  write_raw_vtk(out, raw.points, raw.cells);
  return n;
}

double min_scaled_jacobian(const HexMesh& m) {
  const auto q = scaled_jacobians(m);
  return *std::min_element(q.begin(), q.end());
}

}  // namespace

TEST_CASE("hexdual orient repairs a published mesh stored partly mirrored", "[cli][orient][published]") {
  const fs::path d = cli_test::scratch("orient_published");
  const std::string in = (d / "double_hinge_mirrored.vtk").string(), out = (d / "fixed.vtu").string();
  const std::size_t mirrored = write_mirrored("double_hinge.mesh", in);
  REQUIRE(mirrored > 1000);

  // As it is, only check reads it: the other commands refuse it, check says orient repairs it.
  auto r = cli_test::run("info " + in, d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "mirrored order"));
  r = cli_test::run("check " + in, d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "refused by the kernel"));
  CHECK(has(r.out, "hexdual orient repairs this"));

  r = cli_test::run("orient " + in + " -o " + out, d);
  REQUIRE(r.code == 0);
  CHECK(has(r.out, "flipped " + std::to_string(mirrored) + " of 3770 cells (1 component)"));
  CHECK(has(r.out, "wrote " + out + ": 3770 hexes"));
  r = cli_test::run("check " + out, d);
  CHECK(r.code == 0);
  CHECK(has(r.out, ": conforming, 3770 hexes"));
  // The published mesh's quality, unchanged by the mirror and its repair.
  const HexMesh original = read_mesh(std::string(HEXDUAL_TEST_DATA) + "/published/double_hinge.mesh");
  CHECK(min_scaled_jacobian(read_mesh(out)) == Approx(min_scaled_jacobian(original)).epsilon(1e-12));

  // Other commands read it with --orient and say what they flipped.
  r = cli_test::run("info --orient " + in, d);
  CHECK(r.code == 0);
  CHECK(has(r.out, "hexdual info: " + in + ": oriented on reading: flipped " + std::to_string(mirrored) + " of 3770"));
  CHECK(has(r.out, "3770 hexes"));
  r = cli_test::run("convert --orient " + in + " " + (d / "c.mesh").string(), d);
  CHECK(r.code == 0);
  CHECK(read_mesh((d / "c.mesh").string()).n_hexes() == 3770);

  r = cli_test::run("orient " + in + " -o " + (d / "j.vtk").string() + " --json", d);
  REQUIRE(r.code == 0);
  CHECK(has(r.out, "\"cells\":3770,\"flipped\":" + std::to_string(mirrored) + ",\"components\":1,"));
  CHECK(has(r.out, "\"component_list\":[{\"first_cell\":0,\"cells\":3770,"));
}

TEST_CASE("hexdual orient refuses a twisted ring and bad usage, writing nothing", "[cli][orient]") {
  const fs::path d = cli_test::scratch("orient_refused");
  // Four hexes around a ring, the last one joined to the first with its cross-section
  // mirrored: no orientation makes every shared face opposite.
  std::vector<Vec3> pts;
  const double c[4][2] = {{2, 0}, {0, 2}, {-2, 0}, {0, -2}};
  for (const auto& s : c)
    for (const auto& [r, z] : {std::pair{1.0, 0.0}, {1.5, 0.0}, {1.5, 0.5}, {1.0, 0.5}}) pts.push_back({s[0] * r, s[1] * r, z});
  std::vector<HexCell> cells;
  for (std::uint32_t i = 0; i < 4; ++i) {
    const std::uint32_t a = 4 * i, b = 4 * ((i + 1) % 4);
    cells.push_back(i < 3 ? HexCell{a, a + 1, a + 2, a + 3, b, b + 1, b + 2, b + 3}
                          : HexCell{a, a + 1, a + 2, a + 3, b + 1, b, b + 3, b + 2});
  }
  const std::string in = (d / "twisted.vtk").string(), out = (d / "out.vtk").string();
  write_raw_vtk(in, pts, cells);
  auto r = cli_test::run("orient " + in + " -o " + out, d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "hexdual orient: " + in + ": cell "));
  CHECK(has(r.out, "cannot be oriented consistently"));
  CHECK_FALSE(fs::exists(out));
  r = cli_test::run("check " + in, d);
  CHECK(r.code == 1);
  CHECK_FALSE(has(r.out, "orient repairs"));
  // check --orient cannot orient it either: it says so and checks the cells as stored.
  r = cli_test::run("check --orient " + in, d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "hexdual check: " + in + ": not oriented ("));
  CHECK(has(r.out, "checked as stored"));
  CHECK(has(r.out, "refused by the kernel"));

  r = cli_test::run("orient " + in, d);
  CHECK(r.code == 2);
  r = cli_test::run("orient --help", d);
  CHECK(r.code == 0);
  CHECK(has(r.out, "usage: hexdual orient MESH -o OUT"));
  r = cli_test::run("orient " + in + " -o " + out + " --bogus", d);
  CHECK(r.code == 2);
  r = cli_test::run("orient " + (d / "missing.vtk").string() + " -o " + out, d);
  CHECK(r.code == 1);
  CHECK_FALSE(fs::exists(out));
}

namespace {
// A box grid of n^3 unit cells written with every cell whose index is 1 mod 3 mirrored
// (top and bottom swapped; cell 0, the orientation's reference, kept); returns how many.
std::size_t write_mirrored_grid(int n, const fs::path& out, const fs::path& plain) {
  const HexMesh g = box_grid({n, n, n}, {double(n), double(n), double(n)});
  write_mesh(g, plain.string());
  std::vector<HexCell> cells(g.cells().begin(), g.cells().end());
  std::size_t mirrored = 0;
  for (std::size_t i = 0; i < cells.size(); ++i)
    if (i % 3 == 1) {
      const HexCell c = cells[i];
      cells[i] = {c[4], c[5], c[6], c[7], c[0], c[1], c[2], c[3]};
      ++mirrored;
    }
  write_raw_vtk(out, std::vector<Vec3>(g.points().begin(), g.points().end()), cells);
  return mirrored;
}
}  // namespace

TEST_CASE("check, refine and check-template take --orient and say what they flipped", "[cli][orient]") {
  const fs::path d = cli_test::scratch("orient_more");
  const std::string in = (d / "grid_mirrored.vtk").string(), plain = (d / "grid.vtk").string();
  const std::size_t mirrored = write_mirrored_grid(4, in, plain);
  REQUIRE(mirrored == 21);  // 1, 4, ..., 61 of 0..63
  const std::string flipped = "oriented on reading: flipped 21 of 64 cells (1 component)";

  // check: refused as stored; with --orient the flip count first, then a conforming mesh.
  auto r = cli_test::run("check " + in, d);
  CHECK(r.code == 1);
  CHECK(has(r.out, "refused by the kernel"));
  r = cli_test::run("check --orient " + in, d);
  CHECK(r.code == 0);
  const auto note = r.out.find("hexdual check: " + in + ": " + flipped);
  REQUIRE(note != std::string::npos);
  CHECK(r.out.find(": conforming, 64 hexes") > note);
  r = cli_test::run("check --orient --json " + in, d);
  CHECK(r.code == 0);
  CHECK(has(r.out, "\"conforming\":true"));

  // refine MESH --orient: the same hexes as refining the grid stored oriented.
  const std::string region = " --region box:1-2,1-2,1-2 --json -o ";
  auto want = cli_test::run("refine " + plain + region + (d / "a.vtu").string(), d);
  REQUIRE(want.code == 0);
  r = cli_test::run("refine " + in + region + (d / "b.vtu").string(), d);
  CHECK(r.code == 1);
  r = cli_test::run("refine --orient " + in + region + (d / "b.vtu").string(), d);
  REQUIRE(r.code == 0);
  CHECK(has(r.out, "hexdual refine: " + in + ": " + flipped));
  CHECK(read_mesh((d / "b.vtu").string()).n_hexes() == read_mesh((d / "a.vtu").string()).n_hexes());
  CHECK(cli_test::run("refine --grid 2x2x2 --orient --region box:0-1,0-1,0-1 -o " + (d / "c.vtu").string(), d).code == 2);

  // check-template --orient: a 2x2x2 split cube (a valid template) stored partly mirrored.
  const std::string t_in = (d / "t_mirrored.vtk").string(), t_plain = (d / "t.vtk").string();
  REQUIRE(write_mirrored_grid(2, t_in, t_plain) == 3);  // cells 1, 4, 7
  CHECK(cli_test::run("check-template " + t_plain, d).code == 0);
  r = cli_test::run("check-template " + t_in, d);
  CHECK(r.code == 1);
  r = cli_test::run("check-template --orient --json " + t_in, d);
  CHECK(r.code == 0);
  CHECK(has(r.out, "oriented on reading: flipped 3 of 8 cells (1 component)"));
  CHECK(has(r.out, "\"valid\":true"));
  CHECK(has(cli_test::run("check-template --help", d).out, "--orient"));
  CHECK(has(cli_test::run("check --help", d).out, "--orient"));
  CHECK(has(cli_test::run("refine --help", d).out, "--orient"));
}
