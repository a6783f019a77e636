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
