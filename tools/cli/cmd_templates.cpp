// hexdual templates: the template library (list, export) and the exhaustive
// enumeration of one-hex split patterns (thesis Appendix A).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <iostream>
#include <sstream>
#include <string>

#include "cli.hpp"
#include "reports.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/core/node_table.hpp"
#include "hexdual/core/smooth.hpp"
#include "hexdual/templates/block.hpp"
#include "hexdual/templates/complete.hpp"
#include "hexdual/templates/enumerate.hpp"
#include "hexdual/templates/library.hpp"
#include "smooth_cli.hpp"
#include "validity_cli.hpp"

namespace hexdual::cli {
namespace {

constexpr const char* kHelp =
    "usage: hexdual templates enumerate [--json]\n"
    "       hexdual templates list [--json]\n"
    "       hexdual templates export NAME -o OUT [--format vtk|vtu|mesh|msh2|msh4|ovm|tmpl] [--binary]\n"
    "                 [--allow-invalid]\n"
    "       hexdual templates complete TABLE.txt --name NAME --cell S -o OUT.tmpl [--smooth-all]\n"
    "                 [--iterations N] [--label L] [--description TEXT] [--allow-invalid] [--json]\n\n"
    "enumerate  all 2^12 split-edge sets of one hex: those whose faces carry 2-D patterns,\n"
    "           their classes under the 48 cube symmetries, parity, and which the library fills\n"
    "list       the library's templates with hex and node counts, pattern and quality\n"
    "           (scaled Jacobian on the unit cube)\n"
    "export     one template as a mesh of the unit cube (any mesh format, or .tmpl text);\n"
    "           a block template (two-concave, three-concave) as a mesh of its block; the\n"
    "           three-concave's flat hexes (forced by its planes) need --allow-invalid\n"
    "complete   a thesis node table with missing positions (nan) completed from its topology\n"
    "           and block geometry, then smoothed (templates/README.md: the method), written\n"
    "           as a block template: S = table units per coarse cell. The table's own nodes\n"
    "           stay where it puts them unless --smooth-all, which then smooths every node\n"
    "           (boundary nodes in their block planes). Prints the scaled Jacobian per stage\n"
    "           in the thesis's columns: table (hexes with all positions given), completed,\n"
    "           smoothed (--smooth-all). A result with a flat (or inverted) hex, as the\n"
    "           thesis's three-concave table leaves, needs --allow-invalid\n"
    HEXDUAL_ALLOW_INVALID_HELP
    "Exit status: 0 done, 1 refused or bad input, 2 bad usage, 3 written with --allow-invalid\n"
    "and invalid hexes.\n\n"
    "Patterns are 12 characters, character e = 1 when local edge e is split (edges 0-3\n"
    "along x, 4-7 along y, 8-11 along z). The library is compiled in (templates/data at\n"
    "build time); $HEXDUAL_TEMPLATE_DIR, if set, is read instead.\n";

std::string fmt(double v, int digits = 4) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string pad(std::string s, std::size_t w) {
  if (s.size() < w) s.append(w - s.size(), ' ');
  return s;
}

int run_enumerate(const Args& args) {
  args.allow({});
  const templates::Enumeration en = templates::enumerate_patterns();
  if (args.has("json")) {
    std::cout << enumeration_json(en) << '\n';
    return 0;
  }
  std::cout << "pattern       edges orbit none opp adj all quads parity loops label name / template\n";
  for (const auto& c : en.classes) {
    std::string who = c.design_name;
    if (!c.template_name.empty()) who += " -> " + c.template_name;
    else if (c.even && c.representative != 0) who += who.empty() ? "not filled" : " (not filled)";
    std::cout << pad(templates::to_bits(templates::SplitPattern(c.representative)), 14) << pad(std::to_string(c.split_edges), 6)
              << pad(std::to_string(c.orbit_size), 6) << pad(std::to_string(c.face_counts[0]), 5)
              << pad(std::to_string(c.face_counts[1]), 4) << pad(std::to_string(c.face_counts[2]), 4)
              << pad(std::to_string(c.face_counts[3]), 4) << pad(std::to_string(c.boundary_quads), 6)
              << pad(c.even ? "even" : "odd", 7) << pad(std::to_string(c.trace_loops), 6) << pad(c.label, 6) << who << '\n';
  }
  std::cout << '\n'
            << en.masks << " masks, " << en.valid_face_masks << " with valid faces in " << en.valid_face_classes
            << " classes (the empty one included), " << en.odd_parity << " of odd parity, " << en.acceptable
            << " acceptable (even, non-empty; thesis: 10), " << en.filled << " filled by the library (thesis: 6)\n";
  return 0;
}

int run_list(const Args& args) {
  args.allow({});
  const auto lib = templates::default_library();
  if (args.has("json")) {
    std::cout << template_list_json(lib) << '\n';
    return 0;
  }
  std::cout << "name            family        label hexes vertices pattern       min     ave\n";
  for (const auto& t : lib) {
    const QualityTable q = quality_table(t.mesh());
    std::cout << pad(t.name, 16) << pad(t.family, 14) << pad(t.label, 6) << pad(std::to_string(t.hexes.size()), 6)
              << pad(std::to_string(t.points.size()), 9) << pad(templates::to_bits(t.pattern), 14) << pad(fmt(q.min), 8)
              << fmt(q.ave) << '\n';
  }
  const auto blocks = templates::block_library();
  if (!blocks.empty()) {
    std::cout << "\nblock templates (several coarse cells; not placed by split mask)\n"
              << "name            family        label hexes vertices block    min     ave     std       max\n";
    for (const auto& t : blocks) {
      const QualityTable q = quality_table(t.mesh());
      char std_text[32];
      std::snprintf(std_text, sizeof std_text, "%.2E", q.std);
      std::cout << pad(t.name, 16) << pad(t.family, 14) << pad(t.label, 6) << pad(std::to_string(t.hexes.size()), 6)
                << pad(std::to_string(t.points.size()), 9)
                << pad(std::to_string(t.block[0]) + "x" + std::to_string(t.block[1]) + "x" + std::to_string(t.block[2]), 9)
                << pad(fmt(q.min), 8) << pad(fmt(q.ave), 8) << pad(std_text, 10) << fmt(q.max) << '\n';
    }
  }
  return 0;
}

/// Writes a library or block template: in its own .tmpl text (`save`, for OUT.tmpl or
/// --format tmpl), else as a mesh with its scaled Jacobian; --json names what was written.
template <class Tmpl, class Save>
int export_template(const Args& args, const Tmpl& t, const std::string& out, const std::optional<std::string>& format,
                    Save save) {
  const bool tmpl = format ? *format == "tmpl" : out.size() >= 5 && out.compare(out.size() - 5, 5, ".tmpl") == 0;
  HexMesh mesh = t.mesh();
  const int status = check_before_write(mesh, args, "templates");
  if (tmpl) {
    save(t, out);
  } else {
    store_scaled_jacobian(mesh);
    WriteOptions opt;
    if (format) opt.format = format_from_name(*format);
    opt.binary = args.has("binary");
    write_mesh(mesh, out, opt);
  }
  if (args.has("json")) {
    Json j;
    j.begin_object().key("name").value(t.name).key("output").value(out).key("hexes").value(t.hexes.size());
    j.key("vertices").value(t.points.size()).end_object();
    std::cout << j.str() << '\n';
  }
  return status;
}

// One row of the thesis's table with a stage name in the Iteration column.
std::string stage_row(const std::string& stage, const QualityTable& t) {
  char line[200];
  std::snprintf(line, sizeof line, "%-11s%-12zu%-10.4f%-11.2E%-10.4f%.4f", stage.c_str(), t.elements, t.ave, t.std, t.min,
                t.max);
  return line;
}

int run_complete(const Args& args) {
  args.allow({"name", "cell", "o", "smooth-all", "iterations", "label", "description", "family", "allow-invalid"});
  if (args.positional().size() != 2) throw UsageError("complete needs one node table TABLE.txt");
  const std::string path = args.positional()[1];
  const std::string out = args.require("o");
  const std::string name = args.require("name");
  const std::string cell_text = args.require("cell");
  char* end = nullptr;
  const double cell = std::strtod(cell_text.c_str(), &end);
  if (cell_text.empty() || *end != '\0' || !(cell > 0)) throw UsageError("--cell: '" + cell_text + "' is not a positive number");
  const bool smooth_all = args.has("smooth-all");
  templates::CompletionOptions co;
  if (const auto it = args.get("iterations")) co.smooth.iterations = parse_iterations(*it);

  NodeTable table = read_node_table(path);
  std::vector<char> known(table.mesh.n_vertices(), 0);
  for (const VertexId v : table.mesh.vertices()) {
    const Vec3 p = table.mesh.point(v);
    known[v.idx()] = std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
  }
  const QualityTable given = quality_table(table.mesh, table.complete);
  HexMesh mesh = table.mesh;
  co.smooth_all = smooth_all;
  const templates::CompletionReport rep = templates::complete_positions(mesh, known, co);
  const QualityTable completed = rep.untangle.after;
  std::optional<SmoothReport> all;
  if (smooth_all) all = rep.smoothed;

  templates::BlockTemplate t;
  t.name = name;
  t.family = args.get("family").value_or("2-refinement");
  t.label = args.get("label").value_or("");
  t.description = args.get("description").value_or("");
  t.cell = cell;
  const BoundingBox bb = bounding_box(mesh.points());
  for (int a = 0; a < 3; ++a) {
    const double cells = (bb.max[a] - bb.min[a]) / cell;
    const long rounded = std::lround(cells);
    if (std::abs(bb.min[a]) > 1e-9 || std::abs(cells - static_cast<double>(rounded)) > 1e-6 || rounded < 1)
      throw Error(path + ": the completed mesh's bounding box is not [0, n * " + cell_text + "] on axis " + std::to_string(a));
    t.block[static_cast<std::size_t>(a)] = static_cast<int>(rounded);
  }
  for (const Vec3& p : mesh.points()) t.points.push_back(p * (1.0 / cell));
  t.hexes.assign(mesh.cells().begin(), mesh.cells().end());
  for (std::uint32_t v = 0; v < known.size(); ++v)
    if (known[v]) t.known.push_back(v);
  t.sources.push_back(std::to_string(rep.completed + rep.by_symmetry) + " of " + std::to_string(mesh.n_vertices()) +
                      " positions completed by hexdual templates complete (templates/README.md)" +
                      (smooth_all ? ", then every node smoothed" : ", the table's positions kept"));

  if (!args.has("json")) {
    std::cout << path << ": " << mesh.n_hexes() << " hexes, " << mesh.n_vertices() << " nodes, "
              << rep.completed + rep.by_symmetry << " positions completed (" << rep.by_symmetry << " by the block's symmetry "
              << "xyz"[rep.symmetry[0]] << "xyz"[rep.symmetry[1]] << "xyz"[rep.symmetry[2]] << "; of the others: " << rep.completed_by_planes[3] << " corners, " << rep.completed_by_planes[2]
              << " on block edges, " << rep.completed_by_planes[1] << " on block faces, " << rep.completed_by_planes[0]
              << " inside)\n";
    std::cout << "block planes: " << rep.planes.size() << "; boundary faces: " << rep.boundary_quads.size() << " ("
              << rep.quads_by_known << " by their known nodes, " << rep.quads_propagated << " by propagation, "
              << rep.quads_searched << " by search)\n";
    std::cout << "Iteration  # Elements  Ave       Std Dev    Min       Max\n";
    std::cout << stage_row("table", given) << "   (hexes whose 8 positions the table gives)\n";
    std::cout << stage_row("laplacian", rep.laplacian) << "   (" << rep.laplacian.inverted << " inverted)\n";
    std::cout << stage_row("completed", completed) << "   (table positions kept; ours untangled and smoothed)\n";
    if (all) std::cout << stage_row("smoothed", all->after) << "   (every node smoothed, boundary in its planes)\n";
    const auto forced = templates::forced_flat_hexes(mesh);
    std::vector<char> is_forced(mesh.n_hexes(), 0);
    for (HexId h : forced) is_forced[h.idx()] = 1;
    double min_free = 2;
    const auto sj = scaled_jacobians(mesh);
    const QualityTable q = quality_table(sj);
    for (std::size_t h = 0; h < sj.size(); ++h)
      if (!is_forced[h] && sj[h] < kVerdictDblMax) min_free = std::min(min_free, sj[h]);
    std::cout << "minimum over the hexes not forced flat: " << fmt(min_free) << '\n';
    std::cout << "degenerate hexes: " << q.degenerate << " (flat within 1e-9 or with a zero-length edge; " << forced.size()
              << " forced flat by the block planes), inverted: " << q.inverted << '\n' << std::flush;
  }
  // The result must be a valid block template; nothing is written otherwise.
  const auto problems = templates::check_block_template(t);
  if (!problems.empty()) throw Error(path + ": the completed template is not valid: " + problems.front());
  const int status = check_before_write(mesh, args, "templates", smooth_all ? "" : "--smooth-all may lift hexes the block planes do not force flat");
  templates::save_block_template(t, out);
  if (args.has("json")) {
    Json j;
    j.begin_object().key("name").value(name).key("output").value(out).key("hexes").value(mesh.n_hexes());
    j.key("vertices").value(mesh.n_vertices()).key("completed_nodes").value(rep.completed + rep.by_symmetry);
    j.key("by_symmetry").value(rep.by_symmetry);
    j.key("planes").value(rep.planes.size()).key("quads_by_known").value(rep.quads_by_known);
    j.key("quads_propagated").value(rep.quads_propagated).key("quads_searched").value(rep.quads_searched);
    j.key("table");
    json_quality(j, given);
    j.key("laplacian");
    json_quality(j, rep.laplacian);
    j.key("completed");
    json_quality(j, completed);
    if (all) {
      j.key("smoothed");
      json_quality(j, all->after);
    }
    j.end_object();
    std::cout << j.str() << '\n';
    return status;
  }
  std::cout << "wrote " << out << ": block " << t.block[0] << "x" << t.block[1] << "x" << t.block[2] << " of cell " << cell_text
            << "\n";
  return status;
}

int run_export(const Args& args) {
  args.allow({"o", "format", "binary", "allow-invalid"});
  if (args.positional().size() != 2) throw UsageError("export needs one template NAME");
  const std::string name = args.positional()[1];
  const std::string out = args.require("o");
  const auto lib = templates::default_library();
  const templates::Template* t = templates::find_template(lib, name);
  const auto format = args.get("format");
  if (!t) {
    if (const templates::BlockTemplate* b = templates::find_block_template(templates::block_library(), name))
      return export_template(args, *b, out, format, [](const templates::BlockTemplate& x, const std::string& o) {
        templates::save_block_template(x, o);
      });
    std::string names;
    for (const auto& x : lib) names += (names.empty() ? "" : ", ") + x.name;
    for (const auto& x : templates::block_library()) names += ", " + x.name;
    throw Error("no template named '" + name + "' (library: " + names + ")");
  }
  return export_template(args, *t, out, format,
                         [](const templates::Template& x, const std::string& o) { templates::save_template(x, o); });
}

int run_templates(int argc, char** argv) {
  const Args args(argc, argv, {"binary", "smooth-all", "allow-invalid"});
  if (args.positional().empty()) {
    if (args.help()) return print_help(kHelp);
    throw UsageError("missing sub-command: enumerate, list or export");
  }
  if (args.help()) return print_help(kHelp);
  const std::string& sub = args.positional()[0];
  if (sub == "enumerate" || sub == "list") {
    if (args.positional().size() > 1) throw UsageError("unexpected argument '" + args.positional()[1] + "'");
    return sub == "enumerate" ? run_enumerate(args) : run_list(args);
  }
  if (sub == "export") return run_export(args);
  if (sub == "complete") return run_complete(args);
  throw UsageError("unknown sub-command '" + sub + "' (enumerate, list, export, complete)");
}

}  // namespace

HEXDUAL_COMMAND("templates", "template library (list, export) and the enumeration of split patterns", run_templates);

}  // namespace hexdual::cli
