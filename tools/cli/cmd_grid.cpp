// hexdual grid: writes a structured box grid or a terrain-conforming grid built on an
// ESRI ASCII DEM, with the "ijk" cell data (and the scaled Jacobian on request).
#include <cmath>
#include <cstdio>
#include <iostream>

#include "cli.hpp"
#include "mesh_args.hpp"
#include "hexdual/core/dem.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/quality.hpp"
#include "validity_cli.hpp"

namespace {

using namespace hexdual;

constexpr const char* kHelp =
    "usage: hexdual grid --box NXxNYxNZ [--extent X,Y,Z | --spacing X,Y,Z] [--origin X,Y,Z] -o OUT\n"
    "       hexdual grid --dem FILE.asc --columns CXxCY --layers N [--depth D] -o OUT\n"
    "       common options: [--quality] [--format NAME] [--binary] [--allow-invalid] [--json]\n"
    "\n"
    "--box      an axis-aligned box of NX x NY x NZ hexes, [origin, origin + extent]\n"
    "           (default extent: the cell counts, i.e. unit cells; default origin 0,0,0)\n"
    "--dem      a terrain grid: the ESRI ASCII DEM resampled (bilinear on cell centres) to\n"
    "           CX x CY columns over its full extent, N hex layers per column from the\n"
    "           surface down to a flat base at (minimum elevation - D); uniform vertical\n"
    "           spacing per column. Default D: the DEM's relief (max - min elevation).\n"
    "           Geographic DEMs (degrees) are converted to metres by a local equirectangular\n"
    "           projection at the centre latitude (WGS84 metres per degree, printed).\n"
    "--quality  also write the per-hex scaled Jacobian as cell data \"scaled_jacobian\"\n"
    "--format   output format (vtk, vtu, mesh, msh2, msh4, ovm; default from OUT's extension)\n"
    "--binary   binary payload where the format has one\n"
    "--json     print {\"hexes\",\"vertices\",\"dims\",\"output\",...} instead of the summary line\n"
    HEXDUAL_ALLOW_INVALID_HELP
    "                 (a grid's hexes are degenerate only where a spacing is so small that\n"
    "                 Verdict counts the edge as zero-length: squared length <= 1e-30)\n"
    "\n"
    "Every grid carries the cell data \"ijk\" (3 integers per hex). The output is written to a\n"
    "temporary file and renamed: on error no output file is left behind.\n"
    "Exit status: 0 written, 1 refused or bad input, 2 bad usage, 3 written with --allow-invalid\n"
    "and invalid hexes.\n";

Vec3 three_numbers(const cli::Args& args, const std::string& key, bool positive) {
  const auto v = cli::parse_numbers(*args.get(key), "--" + key);
  if (v.size() != 3) throw cli::UsageError("--" + key + ": expected three numbers X,Y,Z");
  if (positive)
    for (double x : v)
      if (!(x > 0)) throw cli::UsageError("--" + key + ": values must be positive");
  return {v[0], v[1], v[2]};
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

int run(int argc, char** argv) {
  const cli::Args args(argc, argv, {"quality", "binary", "allow-invalid"});
  if (args.help()) return cli::print_help(kHelp);
  args.allow({"box", "extent", "spacing", "origin", "dem", "columns", "layers", "depth", "o", "quality", "format",
              "binary", "allow-invalid"});
  if (!args.positional().empty()) throw cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
  const bool box = args.has("box"), dem = args.has("dem");
  if (box == dem) throw cli::UsageError("give exactly one of --box and --dem");
  const std::string out = args.require("o");
  const WriteOptions wo = cli::output_options(args, out);

  HexMesh mesh;
  GridDims dims{};
  cli::Json j;
  j.begin_object();
  std::string summary, note;
  if (box) {
    for (const char* k : {"columns", "layers", "depth"})
      if (args.has(k)) throw cli::UsageError(std::string("--") + k + " belongs to --dem");
    const auto d = cli::parse_dims(*args.get("box"), 3, "--box");
    for (int a = 0; a < 3; ++a) {
      if (d[a] > 100000) throw cli::UsageError("--box: cell counts must be at most 100000");
      dims[a] = static_cast<int>(d[a]);
    }
    if (args.has("extent") && args.has("spacing")) throw cli::UsageError("--extent and --spacing exclude each other");
    const Vec3 origin = args.has("origin") ? three_numbers(args, "origin", false) : Vec3{0, 0, 0};
    if (args.has("spacing")) {
      mesh = box_grid_spacing(dims, three_numbers(args, "spacing", true), origin);
    } else {
      const Vec3 extent = args.has("extent") ? three_numbers(args, "extent", true)
                                             : Vec3{double(dims[0]), double(dims[1]), double(dims[2])};
      mesh = box_grid(dims, extent, origin);
    }
    const BoundingBox bb = bounding_box(mesh.points());
    summary = "box grid " + std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" + std::to_string(dims[2]) +
              " [" + fmt("%g", bb.min.x) + "," + fmt("%g", bb.min.y) + "," + fmt("%g", bb.min.z) + "]-[" +
              fmt("%g", bb.max.x) + "," + fmt("%g", bb.max.y) + "," + fmt("%g", bb.max.z) + "]";
  } else {
    for (const char* k : {"extent", "spacing", "origin"})
      if (args.has(k)) throw cli::UsageError(std::string("--") + k + " belongs to --box");
    const auto c = cli::parse_dims(args.require("columns"), 2, "--columns");
    const auto l = cli::parse_dims(args.require("layers"), 1, "--layers");
    if (c[0] > 20000 || c[1] > 20000 || l[0] > 20000) throw cli::UsageError("--columns/--layers: at most 20000");
    TerrainOptions o;
    o.columns_x = static_cast<int>(c[0]);
    o.columns_y = static_cast<int>(c[1]);
    o.layers = static_cast<int>(l[0]);
    if (args.has("depth")) {
      const auto dv = cli::parse_numbers(*args.get("depth"), "--depth");
      if (dv.size() != 1 || !(dv[0] > 0)) throw cli::UsageError("--depth: expected one positive number");
      o.depth = dv[0];
    }
    const EsriGrid g = read_esri_ascii(*args.get("dem"));
    TerrainGrid t = terrain_grid(g, o);
    mesh = std::move(t.mesh);
    dims = {o.columns_x, o.columns_y, o.layers};
    summary = "terrain grid " + std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" +
              std::to_string(dims[2]) + " from " + g.path + " (" + std::to_string(g.ncols) + "x" +
              std::to_string(g.nrows) + " cells, elevations " + fmt("%g", t.zmin) + ".." + fmt("%g", t.zmax) +
              ", base " + fmt("%g", t.base) + ", depth " + fmt("%g", t.depth) + ")";
    if (g.nodata_filled) summary += ", " + std::to_string(g.nodata_filled) + " NODATA cells filled";
    if (t.geographic)
      note = "geographic DEM (" + g.geographic_reason +
             "): degrees converted to metres by a local equirectangular projection at latitude " +
             fmt("%.6f", t.centre_latitude) + ", " + fmt("%.2f", t.metres_per_degree_x) + " m per degree of longitude, " +
             fmt("%.2f", t.metres_per_degree_y) + " m per degree of latitude; extent " + fmt("%.1f", t.extent_x) +
             " x " + fmt("%.1f", t.extent_y) + " m, origin at the south-west corner";
    j.key("geographic").value(t.geographic);
    if (t.geographic) {
      j.key("centre_latitude").value(t.centre_latitude);
      j.key("metres_per_degree").begin_array().value(t.metres_per_degree_x).value(t.metres_per_degree_y).end_array();
    }
    j.key("zmin").value(t.zmin).key("zmax").value(t.zmax).key("base").value(t.base).key("depth").value(t.depth);
    j.key("nodata_filled").value(g.nodata_filled);
  }
  const int status = cli::check_before_write(mesh, args, "grid");
  if (args.has("quality")) store_scaled_jacobian(mesh);
  write_mesh(mesh, out, wo);

  j.key("hexes").value(mesh.n_hexes()).key("vertices").value(mesh.n_vertices());
  j.key("dims").begin_array().value(dims[0]).value(dims[1]).value(dims[2]).end_array();
  j.key("output").value(out);
  j.end_object();
  if (args.has("json")) {
    std::cout << j.str() << '\n';
  } else {
    std::cout << summary << ": " << mesh.n_hexes() << " hexes, " << mesh.n_vertices() << " vertices -> " << out << '\n';
    if (!note.empty()) std::cout << note << '\n';
  }
  return status;
}

}  // namespace

HEXDUAL_COMMAND("grid", "write a structured box grid or a terrain grid from an ESRI ASCII DEM", run);
