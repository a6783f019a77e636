// hexdual quality: the scaled Jacobian table of a mesh in the thesis's columns
// (# Elements, Ave, Std Dev, Min, Max), optionally a histogram and the per-hex values
// written out as cell data.
#include <iostream>

#include "cli.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/node_table.hpp"
#include "hexdual/core/quality.hpp"

namespace {

using namespace hexdual;

constexpr const char* kHelp =
    "usage: hexdual quality MESH [--json] [--histogram] [--bins N] [--format NAME] [-o OUT]\n"
    "\n"
    "The scaled Jacobian (as Verdict defines it: minimum over the 8 corners and the centre)\n"
    "of every hex, summarised in the thesis's columns: # Elements, Ave, Std Dev (sample,\n"
    "n-1), Min, Max; and the number of inverted hexes (negative scaled Jacobian).\n"
    "MESH is any format read_mesh knows, or a thesis node table (.txt): then only the hexes\n"
    "whose 8 nodes all have coordinates are evaluated, and the others are counted as skipped.\n"
    "--histogram  also the counts in --bins equal bins over [-1, 1] (default 20)\n"
    "-o OUT       write the mesh with the cell data \"scaled_jacobian\" (NaN for skipped hexes)\n"
    "--json       {\"elements\",\"ave\",\"std\",\"min\",\"max\",\"inverted\",\"degenerate\",\"skipped\"\n"
    "             [,\"histogram\":{\"lo\",\"hi\",\"counts\",\"below\",\"above\"}]}\n"
    "A hex with a zero-length edge or principal axis gets Verdict's 1e30 and is counted as\n"
    "\"degenerate\".\n";

int run(int argc, char** argv) {
  const cli::Args args(argc, argv, {"histogram"});
  if (args.help()) return cli::print_help(kHelp);
  args.allow({"histogram", "bins", "format", "o"});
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
  if (out) wo.format = format_from_path(*out);  // fail on a bad name before the work

  HexMesh mesh;
  std::vector<double> q;
  std::size_t skipped = 0;
  bool table = false;
  if (!args.has("format") && is_node_table_path(path)) {
    NodeTable t = read_node_table(path);
    table = true;
    mesh = std::move(t.mesh);
    q = scaled_jacobians(mesh);  // NaN where a node lacks coordinates
    skipped = mesh.n_hexes() - t.complete.size();
  } else {
    mesh = read_mesh(path, args.has("format") ? format_from_name(*args.get("format")) : MeshFormat::Auto);
    q = scaled_jacobians(mesh);
  }
  const QualityTable t = quality_table(q);
  if (!table) skipped = t.undefined;  // hexes with non-finite coordinates
  const QualityHistogram h = quality_histogram(q, bins);

  if (out) {
    auto stored = mesh.hex_attributes().add<double>("scaled_jacobian", 1);
    std::copy(q.begin(), q.end(), stored.begin());
    write_mesh(mesh, *out, wo);
  }

  if (args.has("json")) {
    cli::Json j;
    j.begin_object();
    j.key("elements").value(t.elements).key("ave").value(t.ave).key("std").value(t.std);
    j.key("min").value(t.min).key("max").value(t.max).key("inverted").value(t.inverted);
    j.key("degenerate").value(t.degenerate).key("skipped").value(skipped);
    if (args.has("histogram")) {
      j.key("histogram").begin_object().key("lo").value(h.lo).key("hi").value(h.hi).key("counts").begin_array();
      for (std::size_t c : h.counts) j.value(c);
      j.end_array().key("below").value(h.below).key("above").value(h.above).end_object();
    }
    j.end_object();
    std::cout << j.str() << '\n';
    return 0;
  }
  std::cout << path << ": scaled Jacobian\n" << format_quality_table(t);
  std::cout << "inverted: " << t.inverted;
  if (t.degenerate) std::cout << ", degenerate (zero-length vector, 1e30): " << t.degenerate;
  std::cout << '\n';
  if (skipped)
    std::cout << "skipped: " << skipped << " of " << mesh.n_hexes() << " hexes ("
              << (table ? "nodes without coordinates in the table" : "non-finite coordinates") << ")\n";
  if (args.has("histogram")) std::cout << format_histogram(h);
  if (out) std::cout << "wrote " << *out << " with cell data scaled_jacobian\n";
  return 0;
}

}  // namespace

HEXDUAL_COMMAND("quality", "scaled Jacobian quality table (thesis columns), histogram", run);
