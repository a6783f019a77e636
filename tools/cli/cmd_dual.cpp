// hexdual dual: the sheets and chords of a mesh with their classification, as a table or
// JSON, and optionally every sheet (and the boundary) exported as a surface file.
#include <cstdio>
#include <iostream>
#include <sstream>

#include "cli.hpp"
#include "mesh_args.hpp"
#include "reports.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/node_table.hpp"
#include "hexdual/core/progress.hpp"
#include "hexdual/dual/dual.hpp"
#include "hexdual/dual/surfaces.hpp"

namespace {

using namespace hexdual;

constexpr const char* kHelp =
    "usage: hexdual dual MESH [--json] [--export-sheets DIR] [--sheet-format obj|ply|off|vtk] [--format NAME] [--orient]\n"
    "\n"
    "Finds the sheets (classes of edges under \"opposite in a quad face\") and chords (classes of\n"
    "faces under \"opposite in a hex\") of MESH and classifies them: a sheet is open or closed,\n"
    "self-intersecting (a hex carries it on two axes), self-touching (two of its edges share a\n"
    "vertex but no hex), orientable, with the Euler characteristic, boundary loops and genus of its\n"
    "surface; a chord is open or closed, self-intersecting (passes a hex twice), with its length.\n"
    "Also the singular edges (interior valence != 4, boundary valence != 2).\n"
    "MESH is any format read_mesh knows (or --format NAME), or a thesis node table (.txt).\n"
    "--export-sheets DIR writes DIR/sheet_<id>.<ext> per sheet (OpenMesh I/O for obj/ply/off,\n"
    "VTK polydata with sheet_id/hex_id cell data for vtk; default obj), DIR/boundary.<ext> and\n"
    "DIR/sheets.vtk (all sheets in one file, coloured by sheet_id). A non-orientable sheet is\n"
    "written as its orientable double cover.\n"
    "--json prints {\"sheets\",\"chords\",\"closed_sheets\",\"closed_chords\",\"singular_edges\",\n"
    "\"valence_histogram\":{\"interior\":[..],\"boundary\":[..]},\n"
    "\"sheet_list\":[{\"id\",\"edges\",\"faces\",\"hexes\",\"closed\",\"self_intersecting\",\"self_touching\",\n"
    "\"orientable\",\"manifold\",\"euler\",\"boundary_loops\",\"genus\"}],\n"
    "\"chord_list\":[{\"id\",\"hexes\",\"closed\",\"self_intersecting\",\"sheets\":[a,b]}]}\n"
    "(chord \"hexes\" is its length; genus is null for a non-orientable sheet, which has \"crosscaps\").\n"
    HEXDUAL_ORIENT_HELP;

int run(int argc, char** argv) {
  const cli::Args args(argc, argv, {"orient"});
  if (args.help()) return cli::print_help(kHelp);
  args.allow({"orient", "export-sheets", "sheet-format", "format"});
  if (args.positional().size() != 1) throw cli::UsageError("expected one MESH");
  const std::string ext = args.get("sheet-format").value_or("obj");
  if (ext != "obj" && ext != "ply" && ext != "off" && ext != "vtk")
    throw cli::UsageError("--sheet-format must be obj, ply, off or vtk, not '" + ext + "'");
  const std::string& path = args.positional()[0];
  const HexMesh mesh = cli::read_input(args, path, "dual").mesh;
  // A big mesh takes seconds: say so on a terminal (silent otherwise, and with --quiet).
  std::optional<Progress> progress;
  if (mesh.n_hexes() >= 1'000'000) progress.emplace("computing the dual of " + path, 0);
  const DualStructure d = compute_dual(mesh);
  progress.reset();
  const EdgeValences val = edge_valences(mesh);
  if (auto dir = args.get("export-sheets")) {
    // OpenMesh's writers announce themselves on stdout; keep stdout for the report.
    std::fflush(stdout);
    std::streambuf* saved = std::cout.rdbuf(std::cerr.rdbuf());
    try {
      cli::export_sheets(mesh, d, *dir, ext);
    } catch (...) {
      std::cout.rdbuf(saved);
      throw;
    }
    std::cout.rdbuf(saved);
  }
  if (args.has("json")) {
    std::cout << cli::dual_json(d, val) << '\n';
    return 0;
  }
  std::size_t closed_sheets = 0, closed_chords = 0;
  for (const Sheet& s : d.sheets()) closed_sheets += s.closed() ? 1 : 0;
  for (const Chord& c : d.chords()) closed_chords += c.closed ? 1 : 0;

  std::ostringstream os;
  os << path << ": " << mesh.n_hexes() << " hexes, " << d.n_sheets() << " sheets (" << closed_sheets << " closed), "
     << d.n_chords() << " chords (" << closed_chords << " closed), " << val.singular.size() << " singular edges\n";
  auto hist = [&](const char* name, const std::vector<std::uint64_t>& h) {
    os << name << " edge valences:";
    for (std::size_t k = 0; k < h.size(); ++k)
      if (h[k]) os << ' ' << k << ':' << h[k];
    os << '\n';
  };
  hist("interior", val.interior_histogram);
  hist("boundary", val.boundary_histogram);
  os << "\n  sheet    edges    faces    hexes  closed  self-int  self-touch  orientable  euler  loops  genus\n";
  char line[160];
  for (std::uint32_t i = 0; i < d.n_sheets(); ++i) {
    const Sheet& s = d.sheet(SheetId(i));
    const std::string genus = s.orientable ? std::to_string(s.genus) : "-(" + std::to_string(s.crosscaps) + " cc)";
    std::snprintf(line, sizeof line, "  %5u %8u %8u %8u  %-6s  %-8s  %-10s  %-10s  %5lld  %5u  %s\n", i, s.n_edges,
                  s.n_faces, s.n_hexes, s.closed() ? "yes" : "no", s.self_intersecting ? "yes" : "no",
                  s.self_touching ? "yes" : "no", s.orientable ? "yes" : "no", static_cast<long long>(s.euler),
                  s.boundary_loops, genus.c_str());
    os << line;
  }
  os << "\n  chord   hexes  closed  self-int  sheets\n";
  for (std::uint32_t i = 0; i < d.n_chords(); ++i) {
    const Chord& c = d.chord(ChordId(i));
    std::snprintf(line, sizeof line, "  %5u %7u  %-6s  %-8s  %u,%u\n", i, c.length, c.closed ? "yes" : "no",
                  c.self_intersecting ? "yes" : "no", c.sheets[0].idx(), c.sheets[1].idx());
    os << line;
  }
  std::cout << os.str();
  return 0;
}

}  // namespace

HEXDUAL_COMMAND("dual", "sheets and chords of a mesh, classified; --export-sheets DIR", run);
