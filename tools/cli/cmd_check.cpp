// hexdual check: the conformity report of a mesh (dual/conformity.hpp), as text or JSON.
// Exit status 0 only for a conforming mesh with no inverted hex.
//
// Files the kernel refuses (a face used by three hexes, mirrored neighbours) are still
// checked: read_mesh throws a TopologyError for them, so the file is read again raw
// (read_raw_mesh, any format) and its points and cells go to check_cells.
#include <iostream>
#include <sstream>

#include "cli.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/node_table.hpp"
#include "hexdual/dual/conformity.hpp"

namespace {

using namespace hexdual;

constexpr const char* kHelp =
    "usage: hexdual check MESH [--json]\n"
    "\n"
    "Checks that MESH is a conforming hex mesh and reports:\n"
    "  faces used by more than two hexes, orientation conflicts between neighbours,\n"
    "  non-manifold boundary edges and vertices, the boundary's Euler characteristic and\n"
    "  components, inverted hexes (negative scaled Jacobian), non-conforming interfaces\n"
    "  (coarse faces covered by 2x2 or 3x3 fine faces, coincident duplicated faces, anything\n"
    "  else unmatched), hanging nodes and dangling chords (chords ending at an interface).\n"
    "--json prints one JSON object with the keys conforming, dangling_chords, hanging_nodes,\n"
    "faces_over_shared, nonmanifold_boundary, boundary_euler, inverted and more; id lists are\n"
    "truncated to 100 entries.\n"
    "MESH is any format read_mesh knows, or a thesis node table (.txt; nodes without\n"
    "coordinates take part in the topology only).\n"
    "Exit status: 0 when conforming and nothing is inverted, 1 otherwise.\n";

constexpr std::size_t kListMax = 100;

template <class T, class F>
void list(cli::Json& j, const std::string& key, const std::vector<T>& v, F&& fn) {
  j.key(key).begin_array();
  for (std::size_t i = 0; i < v.size() && i < kListMax; ++i) fn(v[i]);
  j.end_array();
}

void half_face(cli::Json& j, HalfFaceId hf) {
  j.begin_array().value(static_cast<long long>(hex_of(hf).idx())).value(local_face_of(hf)).end_array();
}

std::string to_json(const ConformityReport& r, bool kernel_refused) {
  cli::Json j;
  j.begin_object();
  j.key("conforming").value(r.conforming);
  j.key("dangling_chords").value(r.dangling_chords);
  j.key("hanging_nodes").value(r.hanging_nodes);
  j.key("faces_over_shared").value(r.faces_over_shared);
  j.key("nonmanifold_boundary").value(r.nonmanifold_boundary());
  j.key("boundary_euler").value(static_cast<long long>(r.boundary_euler));
  j.key("inverted").value(r.inverted);
  j.key("hexes").value(r.hexes);
  j.key("vertices").value(r.vertices);
  j.key("boundary_faces").value(r.boundary_faces);
  j.key("boundary_components").value(r.boundary_components);
  j.key("domain_boundary_euler").value(static_cast<long long>(r.domain_boundary_euler));
  j.key("domain_boundary_components").value(r.domain_boundary_components);
  j.key("nonmanifold_edges").value(r.nonmanifold_edges);
  j.key("nonmanifold_vertices").value(r.nonmanifold_vertices);
  j.key("orientation_conflicts").value(r.orientation_conflicts);
  j.key("interface_faces").value(r.interface_faces);
  j.key("patterns_2x2").value(r.patterns_2x2);
  j.key("patterns_3x3").value(r.patterns_3x3);
  j.key("coincident_pairs").value(r.coincident_pairs);
  j.key("unmatched_faces").value(r.unmatched_faces);
  j.key("chords").value(r.chords);
  j.key("kernel_refused").value(kernel_refused);
  // Faces as [hex, local face]; edges as [vertex, vertex].
  list(j, "hanging_node_list", r.hanging_node_list, [&](VertexId v) { j.value(static_cast<long long>(v.idx())); });
  list(j, "dangling_chord_ends", r.dangling_chord_ends, [&](HalfFaceId hf) { half_face(j, hf); });
  list(j, "unmatched_list", r.unmatched_list, [&](HalfFaceId hf) { half_face(j, hf); });
  list(j, "over_shared_list", r.over_shared_list, [&](HalfFaceId hf) { half_face(j, hf); });
  list(j, "orientation_conflict_list", r.orientation_conflict_list, [&](HalfFaceId hf) { half_face(j, hf); });
  list(j, "nonmanifold_edge_list", r.nonmanifold_edge_list, [&](const std::array<VertexId, 2>& e) {
    j.begin_array().value(static_cast<long long>(e[0].idx())).value(static_cast<long long>(e[1].idx())).end_array();
  });
  list(j, "nonmanifold_vertex_list", r.nonmanifold_vertex_list, [&](VertexId v) { j.value(static_cast<long long>(v.idx())); });
  list(j, "inverted_list", r.inverted_list, [&](HexId h) { j.value(static_cast<long long>(h.idx())); });
  j.end_object();
  return j.str();
}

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
  row("inverted hexes", r.inverted, ids(r.inverted_list, [](HexId h) { return std::to_string(h.idx()); }));
  row("interface faces", r.interface_faces,
      std::to_string(r.patterns_2x2) + " 2x2, " + std::to_string(r.patterns_3x3) + " 3x3, " +
          std::to_string(r.coincident_pairs) + " coincident");
  row("unmatched faces", r.unmatched_faces, ids(r.unmatched_list, hf_str));
  row("hanging nodes", r.hanging_nodes, ids(r.hanging_node_list, [](VertexId v) { return std::to_string(v.idx()); }));
  row("dangling chords", r.dangling_chords, "of " + std::to_string(r.chords) + " chords");
}

int run(int argc, char** argv) {
  const cli::Args args(argc, argv, {});
  if (args.help()) return cli::print_help(kHelp);
  args.allow({});
  if (args.positional().size() != 1) throw cli::UsageError("expected one MESH");
  const std::string& path = args.positional()[0];

  ConformityReport r;
  bool refused = false;
  try {
    r = check_conformity(is_node_table_path(path) ? read_node_table(path).mesh : read_mesh(path));
  } catch (const TopologyError& e) {
    if (e.kind() != TopologyError::Kind::FaceOverShared && e.kind() != TopologyError::Kind::InconsistentOrientation)
      throw;
    if (is_node_table_path(path)) throw;
    const RawMesh raw = read_raw_mesh(path);
    r = check_cells(raw.points, raw.cells);
    refused = true;
  }
  if (args.has("json")) std::cout << to_json(r, refused) << '\n';
  else human(path, r, refused);
  return r.conforming && r.inverted == 0 ? 0 : 1;
}

}  // namespace

HEXDUAL_COMMAND("check", "conformity report: hanging nodes, dangling chords, manifold boundary, inverted hexes", run);
