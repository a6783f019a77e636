// hexdual's templates layer for Python (submodule hexdual.templates): the template
// library, the Appendix A enumeration, export, and the hand-built template checker.
#include "hexdual/core/io.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual/templates/checker.hpp"
#include "hexdual/templates/enumerate.hpp"
#include "hexdual/templates/library.hpp"
#include "hexdual_py.hpp"
#include "reports.hpp"

namespace hexdual::python {
namespace {

using namespace hexdual::templates;

const Template& find(const std::string& name) {
  const auto lib = default_library();
  if (const Template* t = find_template(lib, name)) return *t;
  std::string names;
  for (const auto& x : lib) names += (names.empty() ? "" : ", ") + x.name;
  throw Error("no template named '" + name + "' (library: " + names + ")");
}

HexMesh template_mesh(const Template& t) {
  HexMesh mesh = t.mesh();
  (void)store_scaled_jacobian(mesh);
  return mesh;
}

CheckOptions check_options(std::array<int, 3> block, std::optional<std::array<double, 3>> cell,
                           std::optional<std::string> pattern) {
  CheckOptions o;
  o.block = block;
  if (cell) {
    if (!((*cell)[0] > 0 && (*cell)[1] > 0 && (*cell)[2] > 0)) throw py::value_error("cell sizes must be > 0");
    o.cell = Vec3{(*cell)[0], (*cell)[1], (*cell)[2]};
  }
  if (pattern) {
    const bool bits = pattern->size() == 12 && pattern->find_first_not_of("01") == std::string::npos;
    if (bits) {
      if (block != std::array<int, 3>{1, 1, 1})
        throw py::value_error("a 12-bit pattern is for a 1x1x1 block; use 'AXIS@I,J,K;...' for larger blocks");
      o.pattern = pattern_from_bits(*pattern);
    } else {
      o.split_edges = parse_coarse_edges(*pattern);
    }
  }
  return o;
}

}  // namespace

void register_templates(py::module_& parent) {
  py::module_ m = parent.def_submodule(
      "templates",
      "The 2-refinement templates (thesis Figure 3-1, a-f) and the 3-refinement baseline, the "
      "exhaustive enumeration of one-hex split patterns (thesis Appendix A), and the hand-built "
      "template checker (`hexdual templates`, `hexdual check-template`). Patterns are 12 characters "
      "0/1, character e = 1 when local edge e is split (edges 0-3 along x, 4-7 along y, 8-11 along z).");
  m.def("names", [] {
        std::vector<std::string> out;
        for (const auto& t : default_library()) out.push_back(t.name);
        return out;
      },
        "Names of the library's templates, sorted by file name (templates/data, or $HEXDUAL_TEMPLATE_DIR).");
  m.def("list", [] { return report([](cli::RecordWriter& w) { cli::template_list_record(w, default_library()); }); },
        "What `hexdual templates list --json` reports: {'templates': [per template: name, family, label, "
        "hexes, vertices, pattern, min, ave, std, max (scaled Jacobian on the unit cube), "
        "directional_edges, directional_nodes, sheets]}.");
  m.def("enumerate", [] { return report([](cli::RecordWriter& w) { cli::enumeration_record(w, enumerate_patterns()); }); },
        "The thesis's Appendix A search, as `hexdual templates enumerate --json`: of the 4096 split-edge "
        "sets of a hex, those whose faces all carry a 2-D pattern (valid_face_masks, 128), their classes "
        "under the 48 cube symmetries (valid_face_classes, 14 with the empty one), odd_parity (3), "
        "acceptable (even, non-empty: 10), filled (by the library: 6), and classes (per class: pattern, "
        "mask, orbit, split_edges, faces {none, opposite, adjacent, all}, boundary_quads, parity, "
        "acceptable, trace_loops, label, name, filled, template).");
  m.def(
      "mesh", [](const std::string& name) { return template_mesh(find(name)); }, py::arg("name"),
      "The template `name` as a mesh of the unit cube, with its cell data 'scaled_jacobian'. Raises "
      "hexdual.Error for an unknown name (listing the library).");
  m.def(
      "export",
      [](const std::string& name, const std::string& path, std::optional<std::string> format, bool binary) {
        const Template& t = find(name);
        const bool tmpl = format ? *format == "tmpl" : path.size() >= 5 && path.compare(path.size() - 5, 5, ".tmpl") == 0;
        if (tmpl) {
          save_template(t, path);
          return;
        }
        WriteOptions o;
        if (format) o.format = format_from_name(*format);
        o.binary = binary;
        write_mesh(template_mesh(t), path, o);
      },
      py::arg("name"), py::arg("path"), py::arg("format") = py::none(), py::arg("binary") = false,
      "As `hexdual templates export NAME -o PATH`: the template as a mesh of the unit cube in any mesh "
      "format (with 'scaled_jacobian' cell data), or its .tmpl text (format 'tmpl' or a .tmpl path).");
  m.def(
      "check",
      [](const py::object& what, std::array<int, 3> block, std::optional<std::array<double, 3>> cell,
         std::optional<std::string> pattern) {
        const CheckOptions o = check_options(block, cell, pattern);
        const std::size_t all = static_cast<std::size_t>(-1);
        if (py::isinstance<HexMesh>(what))
          return report([&](cli::RecordWriter& w) {
            cli::template_report_record(w, "<mesh>", check_hand_template(what.cast<const HexMesh&>(), o), all);
          });
        const std::string path = what.cast<std::string>();
        return report([&](cli::RecordWriter& w) { cli::template_report_record(w, path, check_hand_template_file(path, o), all); });
      },
      py::arg("mesh_or_path"), py::kw_only(), py::arg("block") = std::array<int, 3>{1, 1, 1},
      py::arg("cell") = py::none(), py::arg("pattern") = py::none(),
      "The verdict on a hand-built template, as `hexdual check-template --json` (complete lists): "
      "valid, reasons (every failed check, one line each), pattern (the measured one in the syntax of "
      "`pattern`), equivalent_to (a library template under the 48 symmetries, or None), symmetry, "
      "notes, kernel_ok, geometry_checked, missing_positions, block, hexes, vertices, boundary_quads, "
      "volume, block_volume, parity, conformity, faces (per coarse face: Figure A-1 check), signature "
      "(sheets and chords per block side), quality, inverted, flat.\n"
      "mesh_or_path: a Mesh, or a file (a node table for .txt). block: coarse cells (nx, ny, nz). "
      "cell: the coarse cell size (default: see templates/include/hexdual/templates/checker.hpp). "
      "pattern: the intended pattern, 12 bits for a 1x1x1 block or 'x@0,0,0;y@1,0,0' coarse edges.");
}

}  // namespace hexdual::python
