// hexdual pillow: sheet insertion by pillowing a shrink set of hexes (dual/sheet_ops.hpp).
#include <cstdlib>
#include <iostream>
#include <optional>
#include <sstream>

#include "cell_set_arg.hpp"
#include "cli.hpp"
#include "side_set_cli.hpp"
#include "mesh_args.hpp"
#include "sheet_op_cli.hpp"
#include "smooth_cli.hpp"
#include "validity_cli.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/smooth.hpp"
#include "hexdual/dual/sheet_ops.hpp"

namespace {

using namespace hexdual;

constexpr const char* kHelp =
    "usage: hexdual pillow MESH --cells SET -o OUT [--format NAME] [--binary] [--shrink T] [--domain-boundary] [--orient]\n"
    "                      [--smooth [--iterations N] [--threads N]] [--allow-invalid] [--json]\n"
    "\n"
    "Inserts a new sheet around the shrink set SET (duplicates ignored): ID,ID,... (0-based hex\n"
    "ids), @FILE (ids one per line; blank lines and # comments allowed) or field:NAME (the hexes\n"
    "whose 1-component hex attribute NAME is not 0; field:NAME=V: equal to the integer V).\n"
    "Every face between a set hex and a hex outside the set gets a new hex, and the set is\n"
    "shrunk by moving its copies of those faces' nodes inward by T (default 1/3) of the set's\n"
    "thickness there (the owning hex's edge leaving each pillowed face). Faces of the set on the domain boundary are not pillowed (the sheet meets\n"
    "the boundary there) unless --domain-boundary is given.\n"
    "Where that placement leaves hexes inverted or degenerate (a set meeting a curved boundary,\n"
    "a saddle of the set), the nodes around them are smoothed locally until they are valid.\n"
    "--smooth  then smooths the whole result as hexdual smooth does (N rounds, default 10:\n"
    "          every node may move, boundary nodes on their boundary; the minimum scaled\n"
    "          Jacobian never goes down, no valid hex becomes invalid; --threads as hexdual\n"
    "          smooth's) and prints the quality table before and after.\n"
    "Refused (exit 1, no OUT written) with the reason: an empty set, an id out of range, a set\n"
    "that is the whole mesh, or one whose boundary is non-manifold (set hexes, or hexes\n"
    "outside it, meeting only along an edge or at a vertex); or a result (after --smooth) with\n"
    "an inverted or degenerate hex that the local repair could not mend (--smooth may; a\n"
    "doublet, two hexes sharing two faces, is named: no smoothing mends it):\n"
    HEXDUAL_OUTPUT_FORMAT_HELP
    HEXDUAL_ALLOW_INVALID_HELP
    "Prints \"wrote OUT: H hexes (+N), S sheets (+K), U of them recomputed, the others carried\n"
    "over\" (U: the sheets through the set and the new ones; the dual is updated, not rebuilt);\n"
    "--json prints {\"hexes\",\"added_hexes\",\"sheets\",\"new_sheets\":[ids],\"updated_sheets\"}, with\n"
    "--smooth also \"smooth\":{\"before\",\"after\",\"iterations\",\"moved\",...} as hexdual smooth --json.\n"
    HEXDUAL_ORIENT_HELP
    "Exit status: 0 written, 1 refused or bad input, 2 bad usage, 3 written with --allow-invalid\n"
    "and invalid hexes.\n";

int run(int argc, char** argv) {
  const cli::Args args(argc, argv, {"orient", "domain-boundary", "smooth", "allow-invalid", "binary"});
  if (args.help()) return cli::print_help(kHelp);
  args.allow({"orient", "cells", "o", "shrink", "domain-boundary", "smooth", "iterations", "threads", "allow-invalid", "format", "binary"});
  if (args.positional().size() != 1) throw cli::UsageError("expected one MESH");
  const std::string cells = args.require("cells");
  PillowOptions o;
  if (auto t = args.get("shrink")) {
    const auto v = cli::parse_numbers(*t, "--shrink");
    if (v.size() != 1) throw cli::UsageError("--shrink: expected one number in (0, 1), got " + quote(*t));
    o.shrink = v[0];
  }
  o.pillow_domain_boundary = args.has("domain-boundary");
  const cli::SheetOpOutput out = cli::sheet_op_output(args, true);
  o.allow_invalid = true;  // sheet_op_cli.hpp: the validity rule decides

  const HexMesh mesh = cli::read_mesh_arg(args, args.positional()[0], MeshFormat::Auto, "pillow");
  const std::vector<HexId> set = cli::parse_cell_set(cells, mesh);
  const DualStructure before = compute_dual(mesh);
  SheetOpResult r = cli::run_sheet_op([&] { return pillow(mesh, before, set, o); });
  const cli::SheetOpWritten w = cli::write_sheet_op_result(r, mesh, args, "pillow", out, true);
  if (args.has("json")) {
    cli::Json j;
    j.begin_object().key("hexes").value(r.mesh.n_hexes()).key("added_hexes").value(r.created.size());
    j.key("sheets").value(r.dual.n_sheets()).key("new_sheets").begin_array();
    for (SheetId s : r.new_sheets) j.value(static_cast<long long>(s.idx()));
    j.end_array().key("updated_sheets").value(r.updated_sheets.size());
    cli::json_smoothed(j, w.smoothed);
    j.end_object();
    std::cout << j.str() << '\n';
  } else {
    std::cout << "wrote " << out.path << ": " << r.mesh.n_hexes() << " hexes (+" << r.created.size() << "), "
              << r.dual.n_sheets() << " sheets (+" << r.dual.n_sheets() - before.n_sheets() << "), "
              << r.updated_sheets.size() << " of them recomputed, the others carried over\n";
    cli::print_smoothed(w.smoothed);
  }
  return w.status;
}

}  // namespace

HEXDUAL_COMMAND("pillow", "insert a sheet by pillowing a shrink set of hexes", run);
