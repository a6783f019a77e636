// hexdual info: counts, bounding box and whether a mesh is one structured block.
// Reads every mesh format of read_mesh, and the thesis's node tables (.txt).
#include <iostream>
#include <sstream>

#include "cli.hpp"
#include "refine_pvtu_cli.hpp"
#include "mesh_args.hpp"
#include "reports.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/node_table.hpp"

namespace {

using namespace hexdual;

constexpr const char* kHelp =
    "usage: hexdual info MESH [--json] [--format NAME] [--orient]\n"
    "\n"
    "Prints the numbers of hexes, vertices, faces, edges and boundary faces, the bounding box,\n"
    "and whether MESH is one structured block (box topology: then its cell counts NXxNYxNZ,\n"
    "matched to the coordinate axes where the geometry allows), and the file's format.\n"
    "MESH is any format read_mesh knows (.vtk .vtu .mesh .msh .ovm .exo, or --format NAME), or a\n"
    "thesis node table (.txt: \"nodes N\" / \"hexes M\" tables); for a table the bounding box\n"
    "covers the nodes that have coordinates, and the hexes with all 8 are counted.\n"
    "--json prints {\"hexes\",\"vertices\",\"faces\",\"edges\",\"boundary_faces\",\n"
    "\"bbox\":[[xmin,ymin,zmin],[xmax,ymax,zmax]] or null,\"structured\":[nx,ny,nz] or null}\n"
    "(and for tables \"complete_hexes\", \"nodes_without_coordinates\"), \"side_sets\":[{\"id\",\"name\",\n"
    "\"faces\"}], \"node_sets\":[{\"id\",\"name\",\"vertices\"}] and \"notes\" (what the read skipped or\n"
    "turned into side sets, also printed on stderr).\n"
    "Side sets (the quads of a mixed file, Exodus side sets) and node sets are listed with\n"
    "their id, name and size.\n"
    HEXDUAL_ORIENT_HELP;

int run(int argc, char** argv) {
  const cli::Args args(argc, argv, {"orient"});
  if (args.help()) return cli::print_help(kHelp);
  args.allow({"orient", "format"});
  if (args.positional().size() != 1) throw cli::UsageError("expected one MESH");
  const std::string& path = args.positional()[0];

  AnyMesh in = cli::read_input(args, path, "info");
  const HexMesh& mesh = in.mesh;
  const bool table = in.table.has_value();
  const std::size_t complete = table ? in.table->complete.size() : 0;
  const std::size_t no_coords = table ? in.table->nodes_without_coordinates : 0;
  if (args.has("json")) {
    std::cout << cli::info_json(mesh, table ? std::optional(std::pair(complete, no_coords)) : std::nullopt,
                                &cli::read_notes())
              << '\n';
    return 0;
  }
  const BoundingBox bb = bounding_box(mesh.points());
  const auto structured = recognise_structured(mesh);
  std::ostringstream os;
  os << path << ": " << mesh.n_hexes() << " hexes, " << mesh.n_vertices() << " vertices, " << mesh.n_faces()
     << " faces, " << mesh.n_edges() << " edges, " << mesh.n_boundary_faces() << " boundary faces\n";
  if (bb.empty()) os << "bounding box: none (no coordinates)\n";
  else
    os << "bounding box: [" << bb.min.x << ", " << bb.min.y << ", " << bb.min.z << "] - [" << bb.max.x << ", "
       << bb.max.y << ", " << bb.max.z << "]\n";
  if (structured) os << "structured block: " << (*structured)[0] << "x" << (*structured)[1] << "x" << (*structured)[2] << '\n';
  else os << "structured block: no\n";
  // The format read (a .msh file's version is the reader's to detect: "Gmsh").
  // A .pvtu is VTU pieces glued (io.hpp), no format of its own.
  const bool pvtu = !args.has("format") && !table && cli::is_pvtu_path(path);
  const MeshFormat format =
      args.has("format") ? cli::format_option(args) : table || pvtu ? MeshFormat::Auto : format_from_path(path);
  if (pvtu) os << "format: parallel VTU (VTU pieces glued by global_node_id)\n";
  else if (!table)
    os << "format: "
       << (!args.has("format") && (format == MeshFormat::Gmsh22 || format == MeshFormat::Gmsh41) ? "Gmsh" : format_title(format))
       << '\n';
  const auto set_line = [&os](const char* what, std::int32_t id, const std::string& name, std::size_t n, const char* unit) {
    os << what << ' ' << id;
    if (!name.empty()) os << ' ' << quote(name);
    os << ": " << n << ' ' << unit << '\n';
  };
  for (const SideSet& s : mesh.side_sets()) set_line("side set", s.id, s.name, s.faces.size(), "faces");
  for (const NodeSet& s : mesh.node_sets()) set_line("node set", s.id, s.name, s.vertices.size(), "vertices");
  if (table)
    os << "node table: " << complete << " of " << mesh.n_hexes() << " hexes have all 8 coordinates ("
       << mesh.n_hexes() - complete << " skipped by quality), " << no_coords << " nodes without coordinates\n";
  std::cout << os.str();
  return 0;
}

}  // namespace

HEXDUAL_COMMAND("info", "counts, bounding box and structured-block recognition of a mesh", run);
