// hexdual orient: repairs a mesh that stores cells mirrored (inside out), which the
// kernel and so every other command refuse, by orienting its cells consistently per
// component and outward (core/orient.hpp), then writes it like every command that writes
// a mesh (validity_cli.hpp's rule).
#include <iostream>

#include "cli.hpp"
#include "mesh_args.hpp"
#include "reports.hpp"
#include "validity_cli.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/orient.hpp"

namespace {

using namespace hexdual;

constexpr const char* kHelp =
    "usage: hexdual orient MESH -o OUT [--format NAME] [--in-format NAME] [--binary] [--allow-invalid]\n"
    "                      [--json]\n"
    "\n"
    "Makes the orientation of MESH's cells consistent: per connected component (cells joined\n"
    "through shared faces) every shared face is then seen with opposite vertex cycles from its\n"
    "two cells, and the component is turned outward (its signed volume, the sum of its hexes'\n"
    "volumes, positive). A cell is changed only by a mirror of its vertex order (corners\n"
    "0<->1, 3<->2, 4<->5, 7<->6); cell ids, point and cell data stay, side sets are remapped\n"
    "with their cells. Prints the cells flipped and, per component, its first cell, cells,\n"
    "flipped and whether it was turned as a whole.\n"
    "Refused (exit 1, naming a cell): a component that cannot be oriented consistently (a\n"
    "non-orientable arrangement, e.g. a ring of hexes closed with a twist), a face used by\n"
    "three or more cells, a cell with a repeated vertex.\n"
    "--in-format NAME  MESH's format (default: from its extension)\n"
    HEXDUAL_OUTPUT_FORMAT_HELP
    HEXDUAL_ALLOW_INVALID_HELP
    "                 (orientation does not untangle a hex whose corners are geometrically\n"
    "                 inverted: such a result is refused without it)\n"
    "--json prints {\"input\",\"cells\",\"flipped\",\"components\",\"component_list\":[{\"first_cell\",\n"
    "\"cells\",\"flipped\",\"turned\",\"volume\"}],\"output\"} (component_list cut at 100 entries).\n"
    "Other commands orient on reading with --orient.\n"
    "Exit status: 0 written, 1 refused or bad input, 2 bad usage, 3 written with --allow-invalid\n"
    "and invalid hexes.\n";

constexpr std::size_t kListMax = 100;

int run(int argc, char** argv) {
  const cli::Args args(argc, argv, {"allow-invalid", "binary"});
  if (args.help()) return cli::print_help(kHelp);
  args.allow({"o", "format", "in-format", "binary", "allow-invalid"});
  if (args.positional().size() != 1) throw cli::UsageError("expected one MESH");
  const std::string& path = args.positional()[0];
  const std::string out = args.require("o");
  const WriteOptions wo = cli::output_options(args, out);  // a bad output name fails before any work
  const MeshFormat in_format = args.has("in-format") ? format_from_name(*args.get("in-format")) : MeshFormat::Auto;

  OrientResult r;
  const HexMesh mesh = read_mesh_oriented(path, in_format, &r);
  const int status = cli::check_before_write(mesh, args, "orient");
  write_mesh(mesh, out, wo);

  if (args.has("json")) {
    cli::Json j;
    cli::orient_record(j, path, r, out, kListMax);
    std::cout << j.str() << '\n';
    return status;
  }
  std::cout << escape_text(path, 200) << ": " << orient_summary(r) << '\n';
  for (std::size_t i = 0; i < r.components.size() && i < 10; ++i) {
    const OrientedComponent& c = r.components[i];
    std::cout << "  component from cell " << c.first_cell << ": " << c.cells << " cells, " << c.flipped << " flipped"
              << (c.turned ? " (turned outward as a whole)" : "") << '\n';
  }
  if (r.components.size() > 10) std::cout << "  ... " << r.components.size() - 10 << " more components\n";
  std::cout << "wrote " << out << ": " << mesh.n_hexes() << " hexes, " << mesh.n_vertices() << " vertices\n";
  return status;
}

}  // namespace

HEXDUAL_COMMAND("orient", "orient the cells consistently and outward (repairs cells stored mirrored)", run);
