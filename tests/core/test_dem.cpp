// ESRI ASCII grids: the bundled Jacksboro DEM, hand-written grids with known values,
// malformed files (ParseError with file:line), NODATA filling, geographic detection and
// terrain grids.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "hexdual/core/dem.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/quality.hpp"

using namespace hexdual;

namespace {
const std::string dem_dir = std::string(HEXDUAL_TEST_DATA) + "/dem/";
const std::string jacksboro = std::string(HEXDUAL_EXAMPLES) + "/jacksboro_fault_dem.asc";

// The ParseError of reading `file`, or fails the test.
ParseError parse_error(const std::string& file) {
  try {
    (void)read_esri_ascii(dem_dir + file);
  } catch (const ParseError& e) {
    return e;
  }
  FAIL("no ParseError for " << file);
  throw;  // not reached
}
}  // namespace

TEST_CASE("the bundled Jacksboro DEM", "[core][dem]") {
  const EsriGrid g = read_esri_ascii(jacksboro);
  CHECK(g.ncols == 403);
  CHECK(g.nrows == 344);
  CHECK(g.xll == Approx(-84.41375));
  CHECK(g.yll == Approx(36.44625));
  CHECK(g.cellsize == Approx(0.0008333333));
  CHECK(g.nodata == -9999);
  CHECK(g.z.size() == 403u * 344u);
  CHECK(g.min_elevation() == 236);
  CHECK(g.max_elevation() == 1076);
  CHECK(g.nodata_filled == 0);
  CHECK(g.geographic);
  CHECK(g.geographic_reason == "header ranges");
  // First value of the file is the north-west cell: row from south 343, column 0.
  CHECK(g.at(0, 343) == 483);
}

TEST_CASE("a tiny hand-written grid resampled at known points", "[core][dem]") {
  // File rows north to south: "1 2 3" / "4 5 16", cellsize 10, corner (0,0). Cell
  // centres: south row y=5: (5,5)=4 (15,5)=5 (25,5)=16; north row y=15: 1, 2, 3.
  for (const char* file : {"tiny.asc", "tiny_center_crlf.asc"}) {
    INFO(file);
    const EsriGrid g = read_esri_ascii(dem_dir + file);
    CHECK(g.ncols == 3);
    CHECK(g.nrows == 2);
    CHECK(g.xll == 0);
    CHECK(g.yll == 0);
    CHECK_FALSE(g.geographic);  // cellsize 10 is not degrees
    CHECK(g.at(2, 0) == 16);
    CHECK(g.at(0, 1) == 1);
    CHECK(g.sample(5, 5) == Approx(4));
    CHECK(g.sample(15, 15) == Approx(2));
    // midway between the four centres (15,5) (25,5) (15,15) (25,15): (5+16+2+3)/4
    CHECK(g.sample(20, 10) == Approx(6.5));
    // (22.5, 7.5): s = 0.75, t = 0.25 between those centres:
    // 0.1875*5 + 0.5625*16 + 0.0625*2 + 0.1875*3 = 10.625
    CHECK(g.sample(22.5, 7.5) == Approx(10.625));
    // clamped in the outer half cell
    CHECK(g.sample(0, 0) == Approx(4));
    CHECK(g.sample(30, 20) == Approx(3));
    CHECK(g.sample(30, 10) == Approx(9.5));
  }
  const EsriGrid g = read_esri_ascii(dem_dir + "tiny_center_crlf.asc");
  CHECK(g.nodata == -1);
}

TEST_CASE("terrain grid on the tiny DEM: node positions", "[core][dem]") {
  const EsriGrid g = read_esri_ascii(dem_dir + "tiny.asc");
  TerrainOptions o;
  o.columns_x = 2;
  o.columns_y = 1;
  o.layers = 2;
  o.depth = 5;
  const TerrainGrid t = terrain_grid(g, o);
  CHECK_FALSE(t.geographic);
  CHECK(t.zmin == 1);
  CHECK(t.base == -4);
  const GridDims d{2, 1, 2};
  const HexMesh& m = t.mesh;
  CHECK(m.n_hexes() == 4);
  // surface nodes at x = 0, 15, 30 and y = 0, 20
  CHECK(m.point(VertexId(grid_vertex(d, 1, 0, 2))).z == Approx(5));   // (15,0) -> centre (15,5)
  CHECK(m.point(VertexId(grid_vertex(d, 2, 0, 2))).z == Approx(16));  // (30,0)
  CHECK(m.point(VertexId(grid_vertex(d, 0, 1, 2))).z == Approx(1));   // (0,20)
  CHECK(m.point(VertexId(grid_vertex(d, 1, 1, 2))) == Vec3{15, 20, 2});
  // uniform per column: the middle layer halfway between base -4 and surface 5
  CHECK(m.point(VertexId(grid_vertex(d, 1, 0, 1))).z == Approx(0.5));
  CHECK(m.point(VertexId(grid_vertex(d, 1, 0, 0))).z == Approx(-4));
  CHECK(recognise_structured(m) == std::optional<GridDims>(d));
  // default depth: the relief, 16 - 1
  o.depth.reset();
  CHECK(terrain_grid(g, o).depth == 15);
  o.layers = 0;
  CHECK_THROWS_AS(terrain_grid(g, o), Error);
}

TEST_CASE("malformed grids give ParseError with file and line", "[core][dem]") {
  struct Case {
    const char* file;
    std::size_t line;
    const char* words;
  };
  const Case cases[] = {
      {"missing_key.asc", 6, "cellsize"},     // reported where the data starts
      {"short_row.asc", 7, "short row 2"},
      {"letters.asc", 7, "'abc' is not a number"},
      {"negative_ncols.asc", 1, "ncols must be a positive integer"},
      {"too_many_values.asc", 7, "too many values"},
      {"too_many_rows.asc", 8, "too many values"},
      {"too_few_rows.asc", 7, "only 2 of nrows = 3"},
  };
  for (const auto& c : cases) {
    INFO(c.file);
    const ParseError e = parse_error(c.file);
    CHECK(e.file() == dem_dir + c.file);
    CHECK(e.line() == c.line);
    const std::string what = e.what();
    CHECK(what.find(dem_dir + c.file + ":" + std::to_string(c.line) + ": ") == 0);
    CHECK(what.find(c.words) != std::string::npos);
  }
  CHECK_THROWS_AS(read_esri_ascii(dem_dir + "does_not_exist.asc"), ParseError);
  const ParseError all = parse_error("all_nodata.asc");
  CHECK(std::string(all.what()).find("NODATA") != std::string::npos);
}

TEST_CASE("NODATA cells are filled from their nearest valid neighbours", "[core][dem]") {
  // 10 X 30 / X X X / 70 X 90: the first ring takes the mean of its known neighbours
  // (20, 40, 60, 80), the centre the mean of those (50).
  const EsriGrid g = read_esri_ascii(dem_dir + "nodata.asc");
  CHECK(g.nodata_filled == 5);
  CHECK(g.at(1, 2) == Approx(20));  // north middle
  CHECK(g.at(0, 1) == Approx(40));
  CHECK(g.at(2, 1) == Approx(60));
  CHECK(g.at(1, 0) == Approx(80));
  CHECK(g.at(1, 1) == Approx(50));
}

TEST_CASE("geographic detection: .prj beats the header ranges", "[core][dem]") {
  // small numbers and cellsize < 1 look like degrees, but the .prj is a PROJCS
  CHECK_FALSE(read_esri_ascii(dem_dir + "projected.asc").geographic);
  CHECK_FALSE(read_esri_ascii(dem_dir + "utm.asc").geographic);
  // WGS84 at the equator: 110574 m per degree of latitude, 111320 of longitude
  const auto m0 = metres_per_degree(0);
  CHECK(m0[0] == Approx(111319.49).epsilon(1e-6));
  CHECK(m0[1] == Approx(110574.27).epsilon(1e-6));
}

TEST_CASE("terrain grid on the Jacksboro DEM", "[core][dem]") {
  const EsriGrid g = read_esri_ascii(jacksboro);
  TerrainOptions o;
  o.columns_x = 40;
  o.columns_y = 34;
  o.layers = 10;
  const TerrainGrid t = terrain_grid(g, o);
  CHECK(t.geographic);
  CHECK(t.centre_latitude == Approx(36.44625 + 0.5 * 344 * 0.0008333333));
  // about 89.6 km per degree of longitude and 111 km per degree of latitude at 36.6 N
  CHECK(t.metres_per_degree_x == Approx(89600).epsilon(0.01));
  CHECK(t.metres_per_degree_y == Approx(111000).epsilon(0.01));
  CHECK(t.depth == 840);
  CHECK(t.base == 236 - 840);
  const HexMesh& m = t.mesh;
  CHECK(m.n_hexes() == 40u * 34u * 10u);
  CHECK(m.n_vertices() == 41u * 35u * 11u);
  CHECK(m.n_boundary_faces() == 2u * (40 * 34 + 34 * 10 + 40 * 10));
  CHECK(m.hex_attributes().has("ijk"));
  double vmin = 1e300;
  for (std::uint32_t h = 0; h < m.n_hexes(); ++h) vmin = std::min(vmin, hex_volume(m.hex_points(HexId(h))));
  CHECK(vmin > 0);
  const BoundingBox bb = bounding_box(m.points());
  CHECK(bb.min.z == Approx(-604));
  CHECK(bb.max.z <= 1076);
  CHECK(bb.max.x == Approx(403 * 0.0008333333 * t.metres_per_degree_x));
  const QualityTable q = quality_table(m);
  CHECK(q.inverted == 0);
  CHECK(q.min > 0.5);
  WARN("Jacksboro 40x34x10 terrain grid quality:\n" << format_quality_table(q));
}

TEST_CASE("terrain grid of a DEM whose extent is near the largest double", "[core][dem]") {
  // Found by fuzz_dem: 2 cells of 8e307 span 1.6e308, a finite extent, but w * p for the
  // plan's columns overflowed (2 x 1.6e308 = inf) before the division by the column count.
  const std::string path = (std::filesystem::temp_directory_path() / "hexdual_dem_huge_extent.asc").string();
  {
    std::ofstream f(path);
    f << "ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 8e307\n1 2\n";
  }
  const EsriGrid g = read_esri_ascii(path);
  TerrainOptions o;
  o.columns_x = 3;
  o.columns_y = 1;
  o.layers = 1;
  o.depth = 1;
  const TerrainGrid t = terrain_grid(g, o);
  const GridDims d{3, 1, 1};
  // The plan's columns at the thirds of the extent 1.6e308, exactly as (p / 3) * w rounds.
  const double w = 2 * 8e307;
  for (int p = 0; p <= 3; ++p) {
    const Vec3 q = t.mesh.point(VertexId(grid_vertex(d, p, 0, 0)));
    CHECK(std::isfinite(q.x));
    CHECK(q.x == (p == 3 ? w : w * (p / 3.0)));
  }
}
