// hexdual quality: the scaled Jacobian table of a mesh in the thesis's columns
// (# Elements, Ave, Std Dev, Min, Max), optionally a histogram and the per-hex values
// written out as cell data.
#include <iostream>

#include "cli.hpp"
#include "mesh_args.hpp"
#include "reports.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/node_table.hpp"
#include "hexdual/core/quality.hpp"
#include "validity_cli.hpp"

namespace {

using namespace hexdual;

constexpr const char* kHelp =
    "usage: hexdual quality MESH [--json] [--histogram] [--bins N] [--format NAME] [-o OUT [--binary] [--allow-invalid]] [--orient]\n"
    "\n"
    "The scaled Jacobian (as Verdict defines it: minimum over the 8 corners and the centre)\n"
    "of every hex, summarised in the thesis's columns: # Elements, Ave, Std Dev (sample,\n"
    "n-1), Min, Max; and the invalid hexes (core's one notion): inverted (below -1e-9: some\n"
    "corner's Jacobian negative) and degenerate (within 1e-9 of 0, a flat corner; or a\n"
    "zero-length edge or axis, for which Verdict returns 1e30).\n"
    "Ave, Std Dev, Min and Max run over the hexes whose scaled Jacobian is a number: those\n"
    "with a zero-length edge (1e30 is a sentinel, not a quality) and those without\n"
    "coordinates are left out, and the text says how many and why. # Elements counts every\n"
    "hex with a value (the zero-length ones included).\n"
    "MESH is any format read_mesh knows, or a thesis node table (.txt): then only the hexes\n"
    "whose 8 nodes all have coordinates are evaluated, and the others are counted as skipped.\n"
    "--histogram  also the counts in --bins equal bins over [-1, 1] (default 20)\n"
    "--format NAME  MESH's format (then a .txt is not read as a node table), and OUT's\n"
    "-o OUT       write the mesh with the cell data \"scaled_jacobian\" (NaN for skipped hexes;\n"
    "             --binary: a binary payload where OUT's format has one);\n"
    "             a mesh with an invalid hex is written only with --allow-invalid (exit 3)\n"
    HEXDUAL_ALLOW_INVALID_HELP
    "--json       {\"elements\",\"scored\",\"ave\",\"std\",\"min\",\"max\",\"inverted\",\"degenerate\",\n"
    "             \"zero_length\",\"undefined\",\"left_out\",\"skipped\"\n"
    "             [,\"histogram\":{\"lo\",\"hi\",\"counts\",\"below\",\"above\"}]}: scored = the hexes in\n"
    "             ave/std/min/max, left_out = elements - scored + undefined (zero_length +\n"
    "             undefined), degenerate includes zero_length\n"
    HEXDUAL_ORIENT_HELP
    "Exit status: 0 (the report is printed whatever the hexes), 1 bad input or -o refused,\n"
    "2 bad usage, 3 OUT written with --allow-invalid and invalid hexes.\n";

int run(int argc, char** argv) {
  const cli::Args args(argc, argv, {"orient", "histogram", "allow-invalid", "binary"});
  if (args.help()) return cli::print_help(kHelp);
  args.allow({"orient", "histogram", "bins", "format", "o", "allow-invalid", "binary"});
  if (args.has("binary") && !args.has("o")) throw cli::UsageError("--binary needs -o OUT");
  if (args.has("allow-invalid") && !args.has("o")) throw cli::UsageError("--allow-invalid needs -o OUT");
  if (args.positional().size() != 1) throw cli::UsageError("expected one MESH");
  const std::string& path = args.positional()[0];
  int bins = 20;
  if (auto b = args.get("bins")) {
    const auto v = cli::parse_dims(*b, 1, "--bins");
    if (v[0] > 1000) throw cli::UsageError("--bins: at most 1000");
    bins = static_cast<int>(v[0]);
  }
  std::optional<std::string> out = args.get("o");
  WriteOptions wo;
  if (out) wo = cli::output_options(args, *out);  // fail on a bad name before the work

  AnyMesh in = cli::read_input(args, path, "quality");
  HexMesh& mesh = in.mesh;
  const bool table = in.table.has_value();
  const std::vector<double> q = scaled_jacobians(mesh);  // NaN where a table's node lacks coordinates
  std::size_t skipped = table ? mesh.n_hexes() - in.table->complete.size() : 0;
  const QualityTable t = quality_table(q);
  if (!table) skipped = t.undefined;  // hexes with non-finite coordinates
  const QualityHistogram h = quality_histogram(q, bins);

  // The report first: it is what was asked for, and it names the invalid hexes that a
  // refused -o is refused for.
  if (args.has("json")) {
    cli::Json j;
    j.begin_object();
    cli::quality_fields(j, t);
    j.key("skipped").value(skipped);
    if (args.has("histogram")) {
      j.key("histogram");
      cli::histogram_record(j, h);
    }
    j.end_object();
    std::cout << j.str() << '\n';
  } else {
    std::cout << path << ": scaled Jacobian\n" << format_quality_table(t);
    std::cout << "inverted: " << t.inverted << ", degenerate: " << t.degenerate;
    if (t.degenerate)
      std::cout << " (" << t.degenerate - t.zero_length << " flat, " << t.zero_length << " with a zero-length edge or axis)";
    std::cout << '\n';
    if (t.left_out()) {
      std::cout << "left out of Ave/Std Dev/Min/Max: " << t.left_out() << " of " << mesh.n_hexes() << " hexes (";
      if (t.zero_length) std::cout << t.zero_length << " with a zero-length edge or axis: Verdict's 1e30 is no quality";
      if (t.zero_length && t.undefined) std::cout << "; ";
      if (t.undefined)
        std::cout << t.undefined << " without a value: "
                  << (table ? "nodes without coordinates in the table" : "non-finite coordinates");
      std::cout << ")\n";
    }
    if (skipped)
      std::cout << "skipped: " << skipped << " of " << mesh.n_hexes() << " hexes ("
                << (table ? "nodes without coordinates in the table" : "non-finite coordinates") << ")\n";
    if (args.has("histogram")) std::cout << format_histogram(h);
  }
  if (!out) return 0;
  std::cout << std::flush;
  const int status = cli::check_before_write(q, args.has("allow-invalid"), "quality");
  auto stored = mesh.hex_attributes().add(keys::scaled_jacobian);
  std::copy(q.begin(), q.end(), stored.begin());
  write_mesh(mesh, *out, wo);
  if (!args.has("json")) std::cout << "wrote " << *out << " with cell data scaled_jacobian\n";
  return status;
}

}  // namespace

HEXDUAL_COMMAND("quality", "scaled Jacobian quality table (thesis columns), histogram", run);
