// hexdual templates: the template library (list, export) and the exhaustive
// enumeration of one-hex split patterns (thesis Appendix A).
#ifdef HEXDUAL_HAVE_templates

#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>

#include "cli.hpp"
#include "reports.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/templates/enumerate.hpp"
#include "hexdual/templates/library.hpp"

namespace hexdual::cli {
namespace {

constexpr const char* kHelp =
    "usage: hexdual templates enumerate [--json]\n"
    "       hexdual templates list [--json]\n"
    "       hexdual templates export NAME -o OUT [--format vtk|vtu|mesh|msh2|msh4|ovm|tmpl] [--binary]\n\n"
    "enumerate  all 2^12 split-edge sets of one hex: those whose faces carry 2-D patterns,\n"
    "           their classes under the 48 cube symmetries, parity, and which the library fills\n"
    "list       the library's templates with hex and node counts, pattern and quality\n"
    "           (scaled Jacobian on the unit cube)\n"
    "export     one template as a mesh of the unit cube (any mesh format, or .tmpl text)\n\n"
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
  return 0;
}

int run_export(const Args& args) {
  args.allow({"o", "format", "binary"});
  if (args.positional().size() != 2) throw UsageError("export needs one template NAME");
  const std::string name = args.positional()[1];
  const std::string out = args.require("o");
  const auto lib = templates::default_library();
  const templates::Template* t = templates::find_template(lib, name);
  if (!t) {
    std::string names;
    for (const auto& x : lib) names += (names.empty() ? "" : ", ") + x.name;
    throw Error("no template named '" + name + "' (library: " + names + ")");
  }
  const auto format = args.get("format");
  const bool tmpl = format ? *format == "tmpl" : out.size() >= 5 && out.compare(out.size() - 5, 5, ".tmpl") == 0;
  if (tmpl) {
    templates::save_template(*t, out);
  } else {
    HexMesh mesh = t->mesh();
    store_scaled_jacobian(mesh);
    WriteOptions opt;
    if (format) opt.format = format_from_name(*format);
    opt.binary = args.has("binary");
    write_mesh(mesh, out, opt);
  }
  if (args.has("json")) {
    Json j;
    j.begin_object().key("name").value(t->name).key("output").value(out).key("hexes").value(t->hexes.size());
    j.key("vertices").value(t->points.size()).end_object();
    std::cout << j.str() << '\n';
  }
  return 0;
}

int run_templates(int argc, char** argv) {
  const Args args(argc, argv, {"binary"});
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
  throw UsageError("unknown sub-command '" + sub + "' (enumerate, list, export)");
}

}  // namespace

HEXDUAL_COMMAND("templates", "template library (list, export) and the enumeration of split patterns", run_templates);

}  // namespace hexdual::cli

#endif  // HEXDUAL_HAVE_templates
