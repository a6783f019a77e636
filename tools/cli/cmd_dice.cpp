// hexdual dice: splits one sheet into two parallel sheets (dual/sheet_ops.hpp).
#include <cstddef>
#include <iostream>

#include "cli.hpp"
#include "sheet_op_cli.hpp"
#include "hexdual/dual/sheet_ops.hpp"

namespace {

using namespace hexdual;

constexpr const char* kHelp =
    "usage: hexdual dice MESH --sheet N -o OUT [--format NAME] [--binary] [--allow-invalid] [--json] [--orient]\n"
    "\n"
    "Splits every hex of sheet N (numbered as `hexdual dual` lists them) in two across the\n"
    "sheet, each of its edges at the midpoint: the sheet becomes two parallel sheets.\n"
    "Refused (exit 1, no OUT written) with the reason: N out of range, a self-intersecting sheet,\n"
    "or a result with an inverted or degenerate hex (as where the sheet passes through one):\n"
    HEXDUAL_OUTPUT_FORMAT_HELP
    HEXDUAL_ALLOW_INVALID_HELP
    "Prints \"wrote OUT: H hexes (+N), S sheets\"; --json prints {\"hexes\",\"added_hexes\",\"sheets\",\n"
    "\"new_sheets\":[ids]}.\n"
    HEXDUAL_ORIENT_HELP
    "Exit status: 0 written, 1 refused or bad input, 2 bad usage, 3 written with --allow-invalid\n"
    "and invalid hexes.\n";

void report(const HexMesh&, const SheetOpResult& r, const std::string& out, bool json) {
  if (json) {
    cli::Json j;
    j.begin_object().key("hexes").value(r.mesh.n_hexes()).key("added_hexes").value(r.created.size());
    j.key("sheets").value(r.dual.n_sheets()).key("new_sheets").begin_array();
    for (SheetId s : r.new_sheets) j.value(static_cast<long long>(s.idx()));
    j.end_array().end_object();
    std::cout << j.str() << '\n';
  } else {
    std::cout << "wrote " << out << ": " << r.mesh.n_hexes() << " hexes (+" << r.created.size() << "), "
              << r.dual.n_sheets() << " sheets\n";
  }
}

int run(int argc, char** argv) {
  const auto op = [](const HexMesh& m, SheetId s, const SheetOpOptions& o) { return dice(m, s, o); };
  return cli::run_one_sheet_command(argc, argv, kHelp, "dice", op, report);
}

}  // namespace

HEXDUAL_COMMAND("dice", "split a sheet into two parallel sheets", run);
