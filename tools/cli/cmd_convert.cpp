// hexdual convert: reads a hex mesh in one file format and writes it in another,
// carrying point and cell data along.
#include <iostream>

#include "cli.hpp"
#include "mesh_args.hpp"
#include "hexdual/core/io.hpp"
#include "validity_cli.hpp"

namespace {

constexpr const char* kHelp =
    "usage: hexdual convert IN OUT [--format NAME] [--in-format NAME] [--binary] [--compress] [--orient]\n"
    "                       [--vtk-version V] [--vtu-inline | --vtu-base64] [--allow-invalid]\n"
    "\n"
    "Reads the hex mesh IN and writes it to OUT with its point and cell data. Formats come\n"
    "from the extensions (.vtk .vtu .mesh .msh .ovm, .exo .e .ex2 .g .gen) unless given:\n"
    "  --format NAME     output format: vtk, vtu, mesh, msh2 (Gmsh 2.2), msh4 or msh (Gmsh 4.1), ovm,\n"
    "                    exodus (Exodus II: element blocks from exodus_block, node and side sets)\n"
    "  --in-format NAME  input format (Gmsh input detects 2.2/4.1 by itself)\n"
    "  --binary          binary payload: VTK legacy BINARY, VTU appended raw data, Gmsh 4.1\n"
    "                    binary (file type 1, as gmsh -bin writes it)\n"
    "  --compress        VTU: zlib-compressed binary blocks (implies --binary)\n"
    "  --vtk-version V   VTK legacy header version: 3.0 (default), 4.2 or 5.1\n"
    "  --vtu-inline      VTU binary as inline base64 DataArrays instead of appended data\n"
    "  --vtu-base64      VTU appended data base64-encoded instead of raw\n"
    "  --strict          refuse (exit 1, nothing written) when OUT's format cannot carry an\n"
    "                    attribute as it is; without it each such attribute is a warning on stderr\n"
    "                    (VTK legacy name collisions, Gmsh's 1/3/9 components and :int32 names,\n"
    "                    OVM's 1-4 components, MEDIT's medit_ref only, Exodus's exodus_block only)\n"
    HEXDUAL_ALLOW_INVALID_HELP
    "                 (IN's own hexes: a mesh with an invalid hex is converted only with it)\n"
    "\n"
    "Prints \"wrote OUT: N hexes, M vertices\". The output is written to a temporary file\n"
    "and renamed, so on error no output file is left behind.\n"
    HEXDUAL_ORIENT_HELP
    "Exit status: 0 written, 1 refused or bad input, 2 bad usage, 3 written with --allow-invalid\n"
    "and invalid hexes.\n";

int run(int argc, char** argv) {
  using namespace hexdual;
  const cli::Args args(argc, argv, {"orient", "binary", "compress", "vtu-inline", "vtu-base64", "strict", "allow-invalid"});
  if (args.help()) return cli::print_help(kHelp);
  args.allow({"orient", "format", "in-format", "binary", "compress", "vtk-version", "vtu-inline", "vtu-base64", "strict", "allow-invalid"});
  if (args.positional().size() != 2) throw cli::UsageError("expected IN and OUT");
  const std::string& in = args.positional()[0];
  const std::string& out = args.positional()[1];

  WriteOptions o;
  if (auto f = args.get("format")) o.format = format_from_name(*f);
  o.binary = args.has("binary");
  o.compress = args.has("compress");
  if (o.compress) o.binary = true;
  if (args.has("vtu-inline") && args.has("vtu-base64")) throw cli::UsageError("--vtu-inline and --vtu-base64 exclude each other");
  if (args.has("vtu-inline")) o.vtu_binary = VtuBinary::Inline;
  if (args.has("vtu-base64")) o.vtu_binary = VtuBinary::AppendedBase64;
  if (o.vtu_binary != VtuBinary::AppendedRaw) o.binary = true;
  if (auto v = args.get("vtk-version")) {
    if (*v != "3.0" && *v != "4.2" && *v != "5.1") throw cli::UsageError("--vtk-version must be 3.0, 4.2 or 5.1");
    o.vtk_version = *v;
  }
  const MeshFormat in_format = args.has("in-format") ? format_from_name(*args.get("in-format")) : MeshFormat::Auto;
  // Resolve the output format before reading, so a bad OUT name fails fast.
  if (o.format == MeshFormat::Auto) o.format = format_from_path(out);

  const HexMesh mesh = cli::read_mesh_arg(args, in, in_format, "convert");
  // What the output format cannot carry as it is: a warning each, or with --strict a
  // refusal before anything is written.
  const std::vector<std::string> losses = attribute_losses(mesh, o.format);
  for (const std::string& l : losses)
    std::cerr << "hexdual convert: " << (args.has("strict") ? "" : "warning: ") << escape_text(out, 200) << ": " << l << '\n';
  if (!losses.empty() && args.has("strict"))
    throw Error(escape_text(out, 200) + ": " + std::to_string(losses.size()) +
                " attribute(s) cannot be written as they are (--strict): not written");
  const int status = cli::check_before_write(mesh, args, "convert");
  write_mesh(mesh, out, o);
  std::cout << "wrote " << out << ": " << mesh.n_hexes() << " hexes, " << mesh.n_vertices() << " vertices\n";
  return status;
}

}  // namespace

HEXDUAL_COMMAND("convert", "convert a hex mesh between file formats (vtk vtu mesh msh ovm exo)", run);
