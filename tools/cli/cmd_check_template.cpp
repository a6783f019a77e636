// hexdual check-template: the verdict on a hand-built template (templates/checker.hpp),
// as a human report or one JSON object. Exit status 0 only for a valid template.
// Under --orient a mesh file's cells are oriented first (core/orient.hpp): the flip count
// goes to stderr and to the report's notes; cells orient refuses are checked as stored.

#include <iostream>
#include <sstream>

#include "cli.hpp"
#include "mesh_args.hpp"
#include "reports.hpp"
#include "hexdual/templates/checker.hpp"

namespace hexdual::cli {
namespace {

using namespace hexdual::templates;

constexpr const char* kHelp =
    "usage: hexdual check-template FILE [--block NX,NY,NZ] [--cell HX,HY,HZ] [--pattern P] [--json] [--orient]\n"
    "\n"
    "Checks a hand-built template: FILE is a mesh in any supported format (.vtk .vtu .mesh\n"
    ".msh .ovm) or a thesis node table (.txt), meant to fill a block of NX x NY x NZ coarse\n"
    "cells (default 1,1,1: the mesh's bounding box is the one cell; for a larger block the\n"
    "cells are cubes of edge max(extent / N), anchored at the bounding box's minimum, unless\n"
    "--cell gives the cell size).\n"
    "\n"
    "Checked: the kernel builds the cells (faces used at most twice, consistent orientation);\n"
    "every hex valid (none inverted, scaled Jacobian below -1e-9, or degenerate: flat within\n"
    "1e-9 or with a zero-length edge; a flat hex makes a template invalid); volumes sum to the block's; every boundary face lies\n"
    "on the block's boundary and covers it; the boundary is a closed 2-manifold with Euler\n"
    "characteristic 2, without hanging nodes or dangling chords; every coarse face of the\n"
    "block carries a 2-D pattern of the thesis's Figure A-1 on the half lattice (0, 2 or 4\n"
    "split edges, subdivided into 1, 2, 3 or 4 quads as drawn); the number of boundary\n"
    "quads is even; the measured pattern equals --pattern if given.\n"
    "Reported besides: the dual signature (per block side: boundary quads = chord ends,\n"
    "chords, sheets meeting it; closed sheets inside the block vs open ones), the quality\n"
    "table, and the library template the pattern is equivalent to under the 48 cube\n"
    "symmetries.\n"
    "\n"
    "--pattern P: for a 1x1x1 block, 12 characters 0/1, character e = local edge e split\n"
    "  (edges 0-3 along x, 4-7 along y, 8-11 along z); for any block, the split boundary\n"
    "  coarse edges as AXIS@I,J,K separated by ';' (the edge from coarse lattice point\n"
    "  (I,J,K) one cell along AXIS), e.g. \"x@0,0,0;x@1,0,0\"; \"\" for no split edge.\n"
    "--json: {\"valid\",\"reasons\",\"pattern\",\"equivalent_to\",\"notes\",\"parity\",\"faces\",\n"
    "  \"signature\",\"quality\",\"inverted\",...}; \"pattern\" is the measured pattern in the\n"
    "  --pattern syntax of the block (null when positions are missing or the kernel refused).\n"
    "Nodes without coordinates (nan in node tables): the topological checks run, the\n"
    "geometric ones are skipped and the template is not valid.\n"
    "Exit status: 0 for a valid template, 1 otherwise.\n"
    HEXDUAL_ORIENT_HELP
    "               and the notes too (a node table is oriented by its reader anyway)\n";

constexpr std::size_t kListMax = 200;

std::string sides_str(const std::vector<int>& sides) {
  std::string s;
  for (int x : sides) {
    if (!s.empty()) s += ' ';
    s += side_name(x);
  }
  return s.empty() ? "-" : s;
}

void human(const std::string& path, const TemplateReport& r) {
  std::ostream& os = std::cout;
  os << path << ": " << (r.valid ? "VALID template" : "NOT a valid template") << " of a " << r.block[0] << "x"
     << r.block[1] << "x" << r.block[2] << " block; " << r.hexes << " hexes, " << r.vertices << " nodes, "
     << r.boundary_quads << " boundary quads\n";
  if (!r.reasons.empty()) {
    os << "reasons:\n";
    for (const auto& s : r.reasons) os << "  - " << s << '\n';
  }
  for (const auto& s : r.notes) os << "note: " << s << '\n';
  if (!r.kernel_ok) return;
  if (r.geometry_checked) {
    const std::string p = template_pattern_text(r);
    os << "pattern: " << (p.empty() ? "(no split edge)" : p) << "  (" << r.measured_edges.size()
       << " split coarse edges; Figure A-1 quads " << r.figure_quads << ", block boundary quads "
       << r.block_boundary_quads << ", parity " << (r.parity_even ? "even" : "ODD") << ")\n";
    os << "volume: " << r.volume << " of " << r.block_volume << " coarse cells\n";
    os << "block faces:\n";
    for (const auto& f : r.faces) {
      os << "  " << side_name(f.side) << " of cell (" << f.cell[0] << "," << f.cell[1] << "," << f.cell[2]
         << "): " << f.split_edges << " split, " << to_string(f.pattern) << ", " << f.quads << " quads"
         << (f.matches_figure ? "" : " (NOT Figure A-1)") << ", " << f.chords << " chords ending\n";
    }
  }
  os << "dual signature: " << r.sheets << " sheets (" << r.closed_sheets << " closed inside the block, "
     << r.sheets - r.closed_sheets << " crossing its boundary), " << r.chords << " chords (" << r.closed_chords
     << " closed)\n";
  for (const auto& s : r.sides) {
    os << "  side " << side_name(s.side) << ": " << s.quads << " quads = chord ends, " << s.chords << " chords, sheets";
    for (auto id : s.sheets) os << ' ' << id;
    os << '\n';
  }
  for (std::size_t i = 0; i < r.sheet_list.size() && i < 40; ++i) {
    const auto& s = r.sheet_list[i];
    os << "  sheet " << s.id << ": " << (s.open ? "open" : "closed") << ", " << s.hexes << " hexes"
       << (s.self_intersecting ? ", self-intersecting" : "") << (s.open && r.geometry_checked ? std::string(", sides ").append(sides_str(s.sides)) : std::string())
       << '\n';
  }
  if (r.sheet_list.size() > 40) os << "  ... " << r.sheet_list.size() - 40 << " more sheets\n";
  os << "quality (scaled Jacobian):\n" << format_quality_table(r.quality);
  if (r.quality.undefined) os << "  (" << r.quality.undefined << " hexes without positions not in the table)\n";
  os << "inverted hexes: " << r.inverted.size();
  for (std::size_t i = 0; i < r.inverted.size() && i < 20; ++i) os << ' ' << r.inverted[i].idx();
  os << '\n';
  os << "degenerate hexes: " << r.flat.size() + r.zero_length.size() << " (" << r.flat.size()
     << " flat, scaled Jacobian 0 within 1e-9; " << r.zero_length.size() << " with a zero-length edge)\n";
  os << "equivalent to: " << (r.equivalent_to.empty() ? "(no library template)" : r.equivalent_to) << '\n';
}

// check_hand_template_file after orienting the file's cells (--orient), saying so on
// stderr and in the notes.
TemplateReport check_oriented(const std::string& path, const CheckOptions& opt) {
  RawMesh raw = read_raw_mesh(path);
  std::string note;
  try {
    note = "oriented on reading: " + orient_summary(orient(raw));
  } catch (const TopologyError& e) {  // nothing changed: checked as stored
    note = std::string("not oriented (") + e.what() + "): checked as stored";
  }
  std::cerr << "hexdual check-template: " << escape_text(path, 200) << ": " << note << '\n';
  TemplateReport r = check_hand_template(std::span<const Vec3>(raw.points), std::span<const HexCell>(raw.cells), opt);
  r.notes.insert(r.notes.begin(), note);
  return r;
}

int run(int argc, char** argv) {
  const Args args(argc, argv, {"orient"});
  if (args.help()) return print_help(kHelp);
  args.allow({"block", "cell", "pattern", "orient"});
  if (args.positional().size() != 1) throw UsageError("expected one FILE");
  const std::string& path = args.positional()[0];

  CheckOptions opt;
  if (const auto b = args.get("block")) {
    const auto d = parse_dims(*b, 3, "--block");
    for (int a = 0; a < 3; ++a) opt.block[static_cast<std::size_t>(a)] = static_cast<int>(d[static_cast<std::size_t>(a)]);
  }
  if (const auto c = args.get("cell")) {
    const auto v = parse_numbers(*c, "--cell");
    if (v.size() != 3 || !(v[0] > 0 && v[1] > 0 && v[2] > 0)) throw UsageError("--cell expects three sizes > 0");
    opt.cell = Vec3{v[0], v[1], v[2]};
  }
  if (const auto p = args.get("pattern")) {
    const bool one_cell = opt.block == std::array<int, 3>{1, 1, 1};
    const bool bits = p->size() == 12 && p->find_first_not_of("01") == std::string::npos;
    try {
      if (bits) {
        if (!one_cell) throw UsageError("a 12-bit --pattern is for a 1x1x1 block; use AXIS@I,J,K;... for larger blocks");
        opt.pattern = pattern_from_bits(*p);
      } else {
        opt.split_edges = parse_coarse_edges(*p);
      }
    } catch (const UsageError&) {
      throw;
    } catch (const Error& e) {
      throw UsageError(std::string("--pattern: ") + e.what());
    }
  }
  const TemplateReport r =
      args.has("orient") && !is_node_table_path(path) ? check_oriented(path, opt) : check_hand_template_file(path, opt);
  if (args.has("json")) std::cout << template_report_json(path, r, kListMax) << '\n';
  else human(path, r);
  return r.valid ? 0 : 1;
}

}  // namespace
}  // namespace hexdual::cli

HEXDUAL_COMMAND("check-template", "verdict on a hand-built template: block, Figure A-1 patterns, dual signature, quality",
                hexdual::cli::run);
