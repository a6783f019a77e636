// hexdual collapse-chord: collapses one chord's column of hexes (dual/sheet_ops.hpp).
#include <cstdlib>
#include <iostream>
#include <optional>
#include <sstream>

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
    "usage: hexdual collapse-chord MESH --chord N [--diagonal 0|1] -o OUT [--format NAME] [--binary] [--orient]\n"
    "                              [--smooth [--iterations N] [--threads N]] [--allow-invalid] [--json]\n"
    "\n"
    "Collapses chord N (numbered as `hexdual dual` lists them): in every hex of the chord the\n"
    "two faces it passes through are collapsed along a diagonal (--diagonal 0, the default:\n"
    "corners 0 and 2 of the chord's first entry face; 1: corners 1 and 3), each diagonal's\n"
    "two nodes merging at its midpoint, and the chord's hexes are deleted. Where the merged\n"
    "nodes leave hexes inverted or degenerate (a curved mesh), the nodes around them are\n"
    "smoothed locally until they are valid.\n"
    "--smooth  then smooths the whole result as hexdual smooth does (N rounds, default 10:\n"
    "          every node may move, boundary nodes on their boundary; the minimum scaled\n"
    "          Jacobian never goes down, no valid hex becomes invalid; --threads as hexdual\n"
    "          smooth's) and prints the quality table before and after.\n"
    "Refused (exit 1, no OUT written) with the reason: N out of range, a chord passing a hex\n"
    "twice, a closed chord coming back with the other diagonal, diagonals of the chord that\n"
    "touch, a result that would not be a valid mesh; or one (after --smooth) with an inverted or\n"
    "degenerate hex that the local repair could not mend (--smooth may; a doublet, two hexes\n"
    "sharing two faces, is named: no smoothing mends it). A --diagonal other than 0 or 1 is a\n"
    "usage error (exit 2).\n"
    HEXDUAL_OUTPUT_FORMAT_HELP
    HEXDUAL_ALLOW_INVALID_HELP
    "Prints \"wrote OUT: H hexes (-N), S sheets (+-K), C chords (+-M)\" (changes from MESH);\n"
    "--json prints {\"hexes\",\"removed_hexes\",\"sheets\",\"chords\",\"sheets_before\",\"chords_before\"},\n"
    "with --smooth also \"smooth\":{\"before\",\"after\",\"iterations\",\"moved\",...} as hexdual smooth --json.\n"
    HEXDUAL_ORIENT_HELP
    "Exit status: 0 written, 1 refused or bad input, 2 bad usage, 3 written with --allow-invalid\n"
    "and invalid hexes.\n";

int parse_diagonal(const std::string& text) {
  if (text == "0") return 0;
  if (text == "1") return 1;
  throw cli::UsageError("--diagonal: '" + text + "' is not 0 or 1");
}

/// "+K" or "-K": the change from `before` to `after`.
std::string signed_change(std::size_t after, std::size_t before) {
  std::ostringstream s;
  if (after >= before)
    s << '+' << after - before;
  else
    s << '-' << before - after;
  return s.str();
}

int run(int argc, char** argv) {
  const cli::Args args(argc, argv, {"orient", "smooth", "allow-invalid", "binary"});
  if (args.help()) return cli::print_help(kHelp);
  args.allow({"orient", "chord", "diagonal", "o", "smooth", "iterations", "threads", "allow-invalid", "format", "binary"});
  if (args.positional().size() != 1) throw cli::UsageError("expected one MESH");
  const ChordId chord = cli::parse_chord_id(args.require("chord"));
  const int diagonal = parse_diagonal(args.get("diagonal").value_or("0"));
  const cli::SheetOpOutput out = cli::sheet_op_output(args, true);
  SheetOpOptions options;
  options.allow_invalid = true;  // sheet_op_cli.hpp: the validity rule decides

  const HexMesh mesh = cli::read_mesh_arg(args, args.positional()[0], MeshFormat::Auto, "collapse-chord");
  // Chord closed / self_intersecting, which the collapse needs, are computed without the
  // classification.
  const DualStructure before = compute_dual(mesh, {false});
  SheetOpResult r = cli::run_sheet_op([&] { return collapse_chord(mesh, before, chord, diagonal, options); });
  const cli::SheetOpWritten w = cli::write_sheet_op_result(r, mesh, args, "collapse-chord", out, true);
  const std::size_t removed = mesh.n_hexes() - r.mesh.n_hexes();
  if (args.has("json")) {
    cli::Json j;
    j.begin_object().key("hexes").value(r.mesh.n_hexes()).key("removed_hexes").value(removed);
    j.key("sheets").value(r.dual.n_sheets()).key("chords").value(r.dual.n_chords());
    j.key("sheets_before").value(before.n_sheets()).key("chords_before").value(before.n_chords());
    cli::json_smoothed(j, w.smoothed);
    j.end_object();
    std::cout << j.str() << '\n';
  } else {
    std::cout << "wrote " << out.path << ": " << r.mesh.n_hexes() << " hexes (-" << removed << "), " << r.dual.n_sheets()
              << " sheets (" << signed_change(r.dual.n_sheets(), before.n_sheets()) << "), " << r.dual.n_chords()
              << " chords (" << signed_change(r.dual.n_chords(), before.n_chords()) << ")\n";
    cli::print_smoothed(w.smoothed);
  }
  return w.status;
}

}  // namespace

HEXDUAL_COMMAND("collapse-chord", "collapse a chord's column of hexes", run);
