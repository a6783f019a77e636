// hexdual extract-sheet: collapses one sheet's layer of hexes (dual/sheet_ops.hpp).
#include <cstddef>
#include <iostream>

#include "cli.hpp"
#include "sheet_op_cli.hpp"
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

void report(const HexMesh& mesh, const SheetOpResult& r, const std::string& out, bool json) {
  const std::size_t removed = mesh.n_hexes() - r.mesh.n_hexes();
  if (json) {
    cli::Json j;
    j.begin_object().key("hexes").value(r.mesh.n_hexes()).key("removed_hexes").value(removed);
    j.key("sheets").value(r.dual.n_sheets()).end_object();
    std::cout << j.str() << '\n';
  } else {
    std::cout << "wrote " << out << ": " << r.mesh.n_hexes() << " hexes (-" << removed << "), " << r.dual.n_sheets()
              << " sheets\n";
  }
}

int run(int argc, char** argv) {
  const auto op = [](const HexMesh& m, SheetId s, const SheetOpOptions& o) { return extract_sheet(m, s, o); };
  return cli::run_one_sheet_command(argc, argv, kHelp, "extract-sheet", op, report);
}

}  // namespace

HEXDUAL_COMMAND("extract-sheet", "collapse a sheet's layer of hexes", run);
