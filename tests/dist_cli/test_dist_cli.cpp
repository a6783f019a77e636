// `hexdual refine -o OUT.pvtu` (a build with MPI and p4est), alone and under mpirun -np 2,
// against `hexdual refine -o OUT.vtu`; convert, info and check reading the .pvtu; the
// refusals. A plain (non-MPI) test process: the CLI starts MPI itself.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <vector>

#include "../cli_run.hpp"
#include "hexdual/core/io.hpp"

using namespace hexdual;
using cli_test::has;

namespace {

/// Sorted hexes as their corners' coordinates with level, template and source_cell: two
/// meshes with the same hexes and points bit for bit, numbered in any order, compare equal.
std::vector<std::pair<std::array<std::array<double, 3>, 8>, std::array<int, 3>>> hexes_by_coordinates(const HexMesh& m) {
  std::vector<std::pair<std::array<std::array<double, 3>, 8>, std::array<int, 3>>> out;
  const auto& lv = m.hex_attributes().get<std::int32_t>("level");
  const auto& tp = m.hex_attributes().get<std::int32_t>("template");
  const auto& sc = m.hex_attributes().get<std::int32_t>("source_cell");
  for (std::uint32_t h = 0; h < m.n_hexes(); ++h) {
    std::array<std::array<double, 3>, 8> c{};
    for (std::size_t k = 0; k < 8; ++k) {
      const Vec3 p = m.points()[m.cell(HexId(h))[k]];
      c[k] = {p.x, p.y, p.z};
    }
    out.push_back({c, {lv[h], tp[h], sc[h]}});
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// mpirun as root (CI) needs OpenMPI's two variables; a sanitized hexdual starting MPI
/// reports OpenMPI's allocations kept until exit as leaks (tests/dist/mpi_main.cpp).
void allow_root() {
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 0);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 0);
#ifdef HEXDUAL_TEST_SANITIZED
  setenv("ASAN_OPTIONS", "detect_leaks=0", 1);
#endif
}

}  // namespace

TEST_CASE("refine -o .pvtu alone and on 2 ranks is refine -o .vtu, and convert, info and check read it", "[dist]") {
  allow_root();
  const auto dir = cli_test::scratch("dist_refine");
  const std::string region = "--grid 6x5x4 --region box:1-3,1-2,1-2 --region box:4-4,3-3,0-0 --no-concave";
  auto r = cli_test::run("refine " + region + " -o " + (dir / "s.vtu").string(), dir);
  REQUIRE(r.code == 0);
  const HexMesh one = read_mesh((dir / "s.vtu").string());

  r = cli_test::run("refine " + region + " -o " + (dir / "a.pvtu").string() + " --json", dir);
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(has(r.out, "\"ranks\":1"));
  CHECK(has(r.out, "\"hexes\":" + std::to_string(one.n_hexes())));
  // 120 cells make 120 trees of one cell (at most 1024 trees: level 0), an octant each;
  // one rank shares no face.
  CHECK(has(r.out, "\"forest_octants\":120"));
  CHECK(has(r.out, "\"shared_faces\":[0]"));
  CHECK(hexes_by_coordinates(read_mesh((dir / "a.pvtu").string())) == hexes_by_coordinates(one));

  const std::string mpirun = "mpirun --oversubscribe -np 2 " + std::string(HEXDUAL_CLI) + " refine " + region + " -o " +
                             (dir / "b.pvtu").string() + " > " + (dir / "mpirun.txt").string() + " 2>&1";
  REQUIRE(std::system(mpirun.c_str()) == 0);
  {
    std::ifstream in(dir / "mpirun.txt");
    r.out.assign(std::istreambuf_iterator<char>(in), {});
  }
  CHECK(std::filesystem::exists(dir / "b_0.vtu"));
  CHECK(std::filesystem::exists(dir / "b_1.vtu"));
  CHECK(has(r.out, "in 2 pieces"));
  r = cli_test::run("convert " + (dir / "b.pvtu").string() + " " + (dir / "glued.vtu").string(), dir);
  REQUIRE(r.code == 0);
  CHECK(hexes_by_coordinates(read_mesh((dir / "glued.vtu").string())) == hexes_by_coordinates(one));
  r = cli_test::run("check " + (dir / "b.pvtu").string(), dir);
  CHECK(r.code == 0);
  CHECK(has(r.out, "conforming"));
  r = cli_test::run("info " + (dir / "b.pvtu").string(), dir);
  CHECK(r.code == 0);
  CHECK(has(r.out, "format: parallel VTU"));
  CHECK(has(r.out, std::to_string(one.n_hexes()) + " hexes, " + std::to_string(one.n_vertices()) + " vertices"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("refine --levels 2 and 3 -o .pvtu on 2 ranks is refine -o .vtu, and convert and check read it", "[dist]") {
  allow_root();
  const auto dir = cli_test::scratch("dist_levels");
  // The README's levels example, scaled down: a box, and a box inside it at level 2; then
  // three levels of top:1 (the finest layer at every level).
  for (const std::string& region : {std::string("--grid 8x7x6 --region box:1-6,1-5,1-4 --region box:3-4,2-3,2-2 --levels 2 --no-concave"),
                                   std::string("--grid 5x4x3 --region top:1 --levels 3")}) {
    INFO(region);
    auto r = cli_test::run("refine " + region + " -o " + (dir / "s.vtu").string(), dir);
    REQUIRE(r.code == 0);
    const HexMesh one = read_mesh((dir / "s.vtu").string());
    const std::string mpirun = "mpirun --oversubscribe -np 2 " + std::string(HEXDUAL_CLI) + " refine " + region + " -o " +
                               (dir / "b.pvtu").string() + " > " + (dir / "mpirun.txt").string() + " 2>&1";
    REQUIRE(std::system(mpirun.c_str()) == 0);
    CHECK(std::filesystem::exists(dir / "b_1.vtu"));
    r = cli_test::run("convert " + (dir / "b.pvtu").string() + " " + (dir / "glued.vtu").string(), dir);
    REQUIRE(r.code == 0);
    const HexMesh glued = read_mesh((dir / "glued.vtu").string());
    CHECK(glued.n_vertices() == one.n_vertices());
    CHECK(hexes_by_coordinates(glued) == hexes_by_coordinates(one));
    r = cli_test::run("check " + (dir / "b.pvtu").string(), dir);
    CHECK(r.code == 0);
    CHECK(has(r.out, "conforming"));
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("refine -o .pvtu refuses what it does not distribute yet, writing nothing", "[dist]") {
  allow_root();
  const auto dir = cli_test::scratch("dist_refuse");
  const std::string out = (dir / "r.pvtu").string();
  // Two levels of an L prism: the second keeps the L concave (box zones only).
  auto r = cli_test::run("refine --grid 6x6x2 --region box:0-3,0-1,0-1 --region box:0-1,0-3,0-1 --levels 2 -o " + out, dir);
  CHECK(r.code == 1);
  CHECK(has(r.out, "level 2 keeps the concave zone"));
  r = cli_test::run("refine --grid 4x4x4 --region box:1-2,1-2,1-2 --smooth -o " + out, dir);
  CHECK(r.code == 1);
  CHECK(has(r.out, "--smooth"));
  r = cli_test::run("refine --grid 4x4x4 --region box:1-2,1-2,1-2 --format vtu -o " + out, dir);
  CHECK(r.code == 2);
  r = cli_test::run("refine --grid 6x6x2 --region box:0-3,0-1,0-1 --region box:0-1,0-3,0-1 -o " + out, dir);
  CHECK(r.code == 1);
  CHECK(has(r.out, "--no-concave"));
  CHECK_FALSE(std::filesystem::exists(out));
  CHECK_FALSE(std::filesystem::exists(dir / "r_0.vtu"));
  // Other commands do not write a .pvtu.
  r = cli_test::run("grid --box 2x2x2 -o " + out, dir);
  CHECK(r.code == 2);
  CHECK(has(r.out, "mpirun -np N hexdual refine"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("refine -o .pvtu of a --dem grid (points by index) on 2 ranks, and of a field: region (the grid built), is refine -o .vtu",
          "[dist]") {
  allow_root();
  const auto dir = cli_test::scratch("dist_refine_dem");
  // A terrain grid of 8 x 7 columns of 5 layers (heights from the DEM, every column's own
  // spacing): the points each rank generates must be terrain_grid's, bit for bit. A box by
  // coordinates (the cells' centroids 9-20 km east, 8-20 km north: a box inside the grid,
  // its family order chosen by the placed templates' quality on the terrain's cells).
  const std::string dem = std::string(HEXDUAL_EXAMPLES) + "/jacksboro_fault_dem.asc";
  const std::string region = "--dem " + dem + " --columns 8x7 --layers 5 --region aabb:9000,8000,-1e9,20000,20000,1e9 --no-concave";
  auto r = cli_test::run("refine " + region + " -o " + (dir / "s.vtu").string(), dir);
  REQUIRE(r.code == 0);
  const HexMesh one = read_mesh((dir / "s.vtu").string());
  CHECK(one.n_hexes() > 8 * 7 * 5);  // (something was refined)
  CHECK(one.n_hexes() < 8 * 8 * 7 * 5);  // (not everything)
  const std::string mpirun = "mpirun --oversubscribe -np 2 " + std::string(HEXDUAL_CLI) + " refine " + region + " -o " +
                             (dir / "b.pvtu").string() + " > " + (dir / "mpirun.txt").string() + " 2>&1";
  REQUIRE(std::system(mpirun.c_str()) == 0);
  CHECK(hexes_by_coordinates(read_mesh((dir / "b.pvtu").string())) == hexes_by_coordinates(one));

  // field: needs the grid's attributes ("ijk"): the grid is built, the result the same.
  const std::string field = "--grid 5x4x3 --region field:ijk[0] --region box:0-1,1-2,1-1 --no-concave";
  r = cli_test::run("refine " + field + " -o " + (dir / "f.vtu").string(), dir);
  REQUIRE(r.code == 0);
  r = cli_test::run("refine " + field + " -o " + (dir / "f.pvtu").string(), dir);
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(hexes_by_coordinates(read_mesh((dir / "f.pvtu").string())) == hexes_by_coordinates(read_mesh((dir / "f.vtu").string())));
  std::filesystem::remove_all(dir);
}
