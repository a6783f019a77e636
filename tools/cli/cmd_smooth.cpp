// hexdual smooth: moves the nodes of a mesh to raise its quality (core/smooth.hpp) and
// prints the scaled Jacobian table before and after.
#include <iostream>

#include "cli.hpp"
#include "mesh_args.hpp"
#include "smooth_cli.hpp"
#include "validity_cli.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/smooth.hpp"

namespace {

using namespace hexdual;

constexpr const char* kHelp =
    "usage: hexdual smooth MESH -o OUT [--format NAME] [--binary] [--iterations N] [--freeze-unrefined] [--orient]\n"
    "                      [--fixed-boundary] [--threads N]\n"
    "                      [--allow-invalid] [--json]\n"
    "\n"
    "Moves the nodes (the topology is untouched) in N rounds (default 10; fewer if a round\n"
    "moves nothing) of: a Laplacian pass (each node towards the mean of its neighbours) and a\n"
    "quality pass (each node of a hex with scaled Jacobian below 0.8, worst first, moved to\n"
    "maximise the minimum scaled Jacobian of its hexes; this also untangles inverted hexes).\n"
    "A move is kept only if the minimum scaled Jacobian of the node's hexes does not go down:\n"
    "the Laplacian's if their mean does not go down either, the quality pass's if that\n"
    "minimum rises or, staying equal, fewer of the corners the node moves are at it (so a\n"
    "hex with two flat corners is lifted one node at a time). The mesh minimum never goes\n"
    "down.\n"
    "Boundary nodes stay on the input boundary: in their plane (box faces), on their line\n"
    "(box edges), or on the input boundary faces (a curved surface such as a DEM's terrain);\n"
    "corners and feature curves (faces meeting at more than 30 degrees) stay fixed.\n"
    "--freeze-unrefined  the nodes of hexes whose cell data \"level\" is 0 (input cells a\n"
    "                    refinement left untouched) do not move; refused if MESH has no \"level\"\n"
    "--fixed-boundary    no boundary node moves\n"
    "--threads N         threads (default 2, at most the hardware's); the result is the same for any N\n"
    "A move never makes a valid hex invalid, so the number of invalid (inverted or degenerate)\n"
    "hexes never rises. On a terminal a progress line goes to stderr (hexdual --quiet: none).\n"
    HEXDUAL_OUTPUT_FORMAT_HELP
    HEXDUAL_ALLOW_INVALID_HELP
    "                 (a smoothed mesh with an inverted or degenerate hex left, e.g. one\n"
    "                 whose nodes are frozen or fixed, is refused without it)\n"
    "Prints the table before and after in the thesis's columns (# Elements, Ave, Std Dev,\n"
    "Min, Max) and the inverted counts; --json prints {\"before\":{\"elements\",\"ave\",\"std\",\n"
    "\"min\",\"max\",\"inverted\",\"degenerate\"},\"after\":{...},\"iterations\",\"moved\",\"frozen\",\n"
    "\"boundary\":{\"plane\",\"line\",\"surface\",\"fixed\"},\"output\"}.\n"
    HEXDUAL_ORIENT_HELP
    "Exit status: 0 written, 1 refused or bad input, 2 bad usage, 3 written with --allow-invalid\n"
    "and invalid hexes.\n";

int run(int argc, char** argv) {
  const cli::Args args(argc, argv, {"orient", "freeze-unrefined", "fixed-boundary", "allow-invalid", "binary"});
  if (args.help()) return cli::print_help(kHelp);
  args.allow({"orient", "o", "iterations", "freeze-unrefined", "fixed-boundary", "threads", "allow-invalid", "format", "binary"});
  if (args.positional().size() != 1) throw cli::UsageError("expected one MESH");
  const std::string& path = args.positional()[0];
  const std::string out = args.require("o");
  SmoothOptions o;
  if (auto n = args.get("iterations")) o.iterations = cli::parse_iterations(*n);
  if (args.has("fixed-boundary")) o.boundary = BoundaryMode::Fixed;
  if (auto t = args.get("threads")) o.threads = cli::parse_threads(*t);
  const WriteOptions wo = cli::output_options(args, out);  // a bad output name fails before any work

  HexMesh mesh = cli::read_mesh_arg(args, path, MeshFormat::Auto, "smooth");
  if (args.has("freeze-unrefined")) {
    if (!mesh.hex_attributes().has(keys::level))
      throw Error(path + ": no cell data \"level\" (refinement writes it, 0 = an untouched input cell), which "
                         "--freeze-unrefined needs");
    o.frozen = unrefined_vertices(mesh);
  }
  const SmoothReport r = cli::smooth_with_progress(mesh, o, path);
  const int status = cli::check_before_write(mesh, args, "smooth");
  write_mesh(mesh, out, wo);
  if (args.has("json")) {
    cli::Json j;
    j.begin_object();
    cli::json_smooth_members(j, r);
    j.key("output").value(out).end_object();
    std::cout << j.str() << '\n';
    return status;
  }
  std::cout << path << " -> " << out << ": " << r.iterations << " iterations, " << r.moved << " of "
            << mesh.n_vertices() << " nodes moved";
  if (r.frozen) std::cout << " (" << r.frozen << " frozen)";
  std::cout << "; boundary nodes: " << r.boundary.plane << " in a plane, " << r.boundary.line << " on a line, "
            << r.boundary.surface << " on a surface, " << r.boundary.fixed << " fixed\n";
  std::cout << "scaled Jacobian\n" << cli::format_before_after(r);
  return status;
}

}  // namespace

HEXDUAL_COMMAND("smooth", "move nodes to raise the scaled Jacobian; before/after table", run);
