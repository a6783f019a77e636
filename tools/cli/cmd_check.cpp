// hexdual check: the conformity report of a mesh (dual/conformity.hpp), as text or JSON.
// Exit status 0 only for a conforming mesh with no inverted or degenerate hex and no
// collapsed edge (two corners of a hex at one point can hide from the scaled Jacobian).
//
// Files the kernel refuses (a face used by three hexes, mirrored neighbours) are still
// checked: read_mesh throws a TopologyError for them, so the file is read again raw
// (read_raw_mesh, any format) and its points and cells go to check_cells. When its
// orientation conflicts are cells stored mirrored (orienting them gives a mesh the kernel
// builds), the text report ends with a hint that `hexdual orient` repairs it.
// Under --orient the cells are oriented first (core/orient.hpp) and stderr says how many
// were flipped before the report; cells orient refuses (a face used three times, a
// component that cannot be oriented) are checked as stored, stderr saying why.
#include <iostream>
#include <sstream>

#include "cli.hpp"
#include "mesh_args.hpp"
#include "reports.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/node_table.hpp"
#include "hexdual/core/orient.hpp"
#include "hexdual/dual/conformity.hpp"

namespace {

using namespace hexdual;

constexpr const char* kHelp =
    "usage: hexdual check MESH [--json] [--orient]\n"
    "\n"
    "Checks that MESH is a conforming hex mesh of valid hexes and reports:\n"
    "  faces used by more than two hexes, orientation conflicts between neighbours,\n"
    "  non-manifold boundary edges and vertices, the boundary's Euler characteristic and\n"
    "  components, invalid hexes (inverted: scaled Jacobian below -1e-9, some corner's\n"
    "  Jacobian negative; degenerate: within 1e-9 of 0, a flat corner, or a zero-length edge\n"
    "  or axis), collapsed edges (\"collapsed edge V0-V1 in hex H\": two vertices of a hex\n"
    "  at one point), non-conforming interfaces (coarse faces covered by 2x2 or 3x3 fine\n"
    "  faces, coincident duplicated faces, anything else unmatched), hanging nodes (a\n"
    "  vertex inside a boundary face or its edge, with a boundary face of its own facing\n"
    "  it, as at an interface; the vertices of a collapsed edge are not), boundary contacts\n"
    "  (such a vertex with no face of its own facing it: the boundary touches itself) and\n"
    "  dangling chords (chords ending at an interface).\n"
    "--json prints one JSON object with the keys conforming, dangling_chords, hanging_nodes,\n"
    "faces_over_shared, nonmanifold_boundary, boundary_euler, inverted, degenerate,\n"
    "collapsed_edges and more, and the lists inverted_list, degenerate_list,\n"
    "collapsed_edge_list ([v0, v1, hex] each), hanging_node_list, ...; id lists are\n"
    "truncated to 100 entries.\n"
    "MESH is any format read_mesh knows, or a thesis node table (.txt; nodes without\n"
    "coordinates take part in the topology only, their hexes counted as undefined).\n"
    "Exit status: 0 when conforming, no hex is inverted or degenerate and no edge is\n"
    "collapsed, 1 otherwise (and for a file that cannot be read), 2 for bad usage.\n"
    HEXDUAL_ORIENT_HELP
    "               (cells that cannot be oriented are checked as stored, stderr says why)\n";

constexpr std::size_t kListMax = 100;

template <class T, class F>
std::string ids(const std::vector<T>& v, F&& fn) {
  std::ostringstream os;
  for (std::size_t i = 0; i < v.size() && i < 10; ++i) os << (i ? " " : "") << fn(v[i]);
  if (v.size() > 10) os << " ...";
  return os.str();
}

std::string hf_str(HalfFaceId hf) {
  return "hex " + std::to_string(hex_of(hf).idx()) + " face " + std::to_string(local_face_of(hf));
}

void human(const std::string& path, const ConformityReport& r, bool kernel_refused) {
  std::cout << path << ": " << (r.conforming ? "conforming" : "NOT conforming") << ", " << r.hexes << " hexes, "
            << r.vertices << " vertices" << (kernel_refused ? " (refused by the kernel; checked as raw cells)" : "")
            << '\n';
  auto row = [](const std::string& what, auto n, const std::string& detail = {}) {
    std::cout << "  " << what;
    for (std::size_t i = what.size(); i < 28; ++i) std::cout << ' ';
    std::cout << n;
    if (!detail.empty()) std::cout << "   " << detail;
    std::cout << '\n';
  };
  row("faces over-shared", r.faces_over_shared, ids(r.over_shared_list, hf_str));
  row("orientation conflicts", r.orientation_conflicts, ids(r.orientation_conflict_list, hf_str));
  row("non-manifold bdry edges", r.nonmanifold_edges,
      ids(r.nonmanifold_edge_list, [](const auto& e) { return std::to_string(e[0].idx()) + "-" + std::to_string(e[1].idx()); }));
  row("non-manifold bdry vertices", r.nonmanifold_vertices,
      ids(r.nonmanifold_vertex_list, [](VertexId v) { return std::to_string(v.idx()); }));
  row("boundary Euler char.", r.boundary_euler, std::to_string(r.boundary_components) + " component(s)");
  row("domain boundary Euler", r.domain_boundary_euler, std::to_string(r.domain_boundary_components) + " component(s)");
  const auto hex_id = [](HexId h) { return std::to_string(h.idx()); };
  row("inverted hexes", r.inverted, ids(r.inverted_list, hex_id));
  row("degenerate hexes", r.degenerate, ids(r.degenerate_list, hex_id));
  if (r.undefined) row("undefined hexes", r.undefined, "(nodes without coordinates)");
  row("collapsed edges", r.collapsed_edges);
  for (std::size_t i = 0; i < r.collapsed_edge_list.size() && i < 10; ++i) {
    const CollapsedEdge& e = r.collapsed_edge_list[i];
    std::cout << "    collapsed edge " << e.vertices[0].idx() << "-" << e.vertices[1].idx() << " in hex " << e.hex.idx()
              << (e.edge ? "" : " (two corners no edge joins)") << '\n';
  }
  if (r.collapsed_edge_list.size() > 10) std::cout << "    ...\n";
  row("interface faces", r.interface_faces,
      std::to_string(r.patterns_2x2) + " 2x2, " + std::to_string(r.patterns_3x3) + " 3x3, " +
          std::to_string(r.coincident_pairs) + " coincident");
  row("unmatched faces", r.unmatched_faces, ids(r.unmatched_list, hf_str));
  const auto vertex_id = [](VertexId v) { return std::to_string(v.idx()); };
  row("hanging nodes", r.hanging_nodes, ids(r.hanging_node_list, vertex_id));
  row("boundary contacts", r.boundary_contacts, ids(r.boundary_contact_list, vertex_id));
  row("dangling chords", r.dangling_chords, "of " + std::to_string(r.chords) + " chords");
}

// Whether orienting the file's cells (core/orient.hpp) gives cells the kernel builds: then
// its orientation conflicts are mirrored cells, which `hexdual orient` repairs.
bool orient_repairs(const std::string& path) {
  try {
    RawMesh raw = read_raw_mesh(path);
    (void)orient(raw);
    const HexMesh built(std::move(raw.points), std::move(raw.cells));
    return true;
  } catch (const Error&) {
    return false;
  }
}

// check_file after orienting the cells (--orient): the flip count on stderr first.
std::pair<ConformityReport, bool> check_oriented(const std::string& path) {
  RawMesh raw = read_raw_mesh(path);
  const std::string file = escape_text(path, 200);
  try {
    const OrientResult o = orient(raw);
    std::cerr << "hexdual check: " << file << ": oriented on reading: " << orient_summary(o) << '\n';
  } catch (const TopologyError& e) {  // nothing changed: checked as stored
    std::cerr << "hexdual check: " << file << ": not oriented (" << e.what() << "): checked as stored\n";
  }
  try {
    return {check_conformity(HexMesh(raw.points, raw.cells)), false};
  } catch (const TopologyError& e) {
    if (e.kind() != TopologyError::Kind::FaceOverShared && e.kind() != TopologyError::Kind::InconsistentOrientation)
      throw TopologyError(e.kind(), e.hex(), path + ": " + e.what());
    return {check_cells(raw.points, raw.cells), true};
  }
}

int run(int argc, char** argv) {
  const cli::Args args(argc, argv, {"orient"});
  if (args.help()) return cli::print_help(kHelp);
  args.allow({"orient"});
  if (args.positional().size() != 1) throw cli::UsageError("expected one MESH");
  const std::string& path = args.positional()[0];

  // A node table is oriented by its reader anyway.
  const bool orient_first = args.has("orient") && !is_node_table_path(path);
  const auto [r, refused] = orient_first ? check_oriented(path) : cli::check_file(path);
  if (args.has("json")) {
    std::cout << cli::conformity_json(r, refused, kListMax) << '\n';
  } else {
    human(path, r, refused);
    if (refused && r.orientation_conflicts > 0 && orient_repairs(path))
      std::cout << "  hint: the conflicts are cells stored mirrored; hexdual orient repairs this (or --orient on reading)\n";
  }
  return r.conforming && r.inverted == 0 && r.degenerate == 0 && r.collapsed_edges == 0 ? 0 : 1;
}

}  // namespace

HEXDUAL_COMMAND("check", "conformity report: hanging nodes, dangling chords, manifold boundary, inverted hexes", run);
