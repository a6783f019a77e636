// hexdual extract-sheet: collapses one sheet's layer of hexes (dual/sheet_ops.hpp).
#include <cstdlib>
#include <iostream>

#include "cli.hpp"
#include "side_set_cli.hpp"
#include "mesh_args.hpp"
#include "sheet_op_cli.hpp"
#include "validity_cli.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/dual/sheet_ops.hpp"

namespace {

using namespace hexdual;

constexpr const char* kHelp =
    "usage: hexdual extract-sheet MESH --sheet N -o OUT [--format NAME] [--binary] [--allow-invalid] [--json] [--orient]\n"
    "\n"
    "Removes sheet N (numbered as `hexdual dual` lists them): its hexes are deleted and each\n"
    "of its edges collapses to its midpoint.\n"
    "Refused (exit 1, no OUT written) with the reason: N out of range, a self-intersecting or\n"
    "self-touching sheet, a result that would not be a valid mesh, or one with an inverted or\n"
    "degenerate hex (as where the collapsed edges' midpoints fold a curved layer):\n"
    HEXDUAL_OUTPUT_FORMAT_HELP
    HEXDUAL_ALLOW_INVALID_HELP
    "Prints \"wrote OUT: H hexes (-N), S sheets\"; --json prints {\"hexes\",\"removed_hexes\",\"sheets\"}.\n"
    HEXDUAL_ORIENT_HELP
    "Exit status: 0 written, 1 refused or bad input, 2 bad usage, 3 written with --allow-invalid\n"
    "and invalid hexes.\n";

int run(int argc, char** argv) {
  const cli::Args args(argc, argv, {"orient", "allow-invalid", "binary"});
  if (args.help()) return cli::print_help(kHelp);
  args.allow({"orient", "sheet", "o", "allow-invalid", "format", "binary"});
  if (args.positional().size() != 1) throw cli::UsageError("expected one MESH");
  const SheetId sheet = cli::parse_sheet_id(args.require("sheet"));
  const std::string out = args.require("o");
  const WriteOptions wo = cli::output_options(args, out);  // a bad output name fails before any work

  const HexMesh mesh = cli::read_mesh_arg(args, args.positional()[0], MeshFormat::Auto, "extract-sheet");
  // The library hands over what its local repair left; validity_cli.hpp's rule decides.
  SheetOpOptions options;
  options.allow_invalid = true;
  const SheetOpResult r = cli::run_sheet_op([&] { return extract_sheet(mesh, sheet, options); });
  const int status = cli::check_before_write(r.mesh, args, "extract-sheet", r.doublet);
  cli::warn_side_set_losses(cli::side_set_faces(mesh), r.mesh, "extract-sheet");
  write_mesh(r.mesh, out, wo);
  const std::size_t removed = mesh.n_hexes() - r.mesh.n_hexes();
  if (args.has("json")) {
    cli::Json j;
    j.begin_object().key("hexes").value(r.mesh.n_hexes()).key("removed_hexes").value(removed);
    j.key("sheets").value(r.dual.n_sheets()).end_object();
    std::cout << j.str() << '\n';
  } else {
    std::cout << "wrote " << out << ": " << r.mesh.n_hexes() << " hexes (-" << removed << "), " << r.dual.n_sheets()
              << " sheets\n";
  }
  return status;
}

}  // namespace

HEXDUAL_COMMAND("extract-sheet", "collapse a sheet's layer of hexes", run);
