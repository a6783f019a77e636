// hexdual's refine layer for Python: conforming 2-refinement of structured grids
// (refine/include/hexdual/refine/refine.hpp), the plan alone (plan_grid) and the region
// specs (region.hpp). The reports are the CLI's `hexdual refine --json` and
// `--plan --json` objects (tools/cli/reports.cpp), parsed.
#include <optional>
#include <string>
#include <vector>

#include "hexdual/core/dem.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/refine/refine.hpp"
#include "hexdual_py.hpp"
#include "reports.hpp"

namespace hexdual::python {
namespace {

using namespace hexdual::refine;

// The CLI's bound (--levels: at most 12): every level multiplies the refined cells by 8.
constexpr int kMaxLevels = 12;

const char* kind_name(RegionSpec::Kind k) {
  switch (k) {
    case RegionSpec::Kind::Box: return "box";
    case RegionSpec::Kind::Top: return "top";
    case RegionSpec::Kind::Field: return "field";
    case RegionSpec::Kind::Ball: return "ball";
    case RegionSpec::Kind::Aabb: return "aabb";
    case RegionSpec::Kind::Cells: return "cells";
  }
  return "unknown";
}

/// The region specs from a SPEC string, a RegionSpec, or a sequence of them.
std::vector<RegionSpec> regions_from(const py::handle& regions) {
  std::vector<RegionSpec> out;
  auto one = [&](const py::handle& r) {
    if (py::isinstance<py::str>(r)) out.push_back(parse_region(r.cast<std::string>()));
    else if (py::isinstance<RegionSpec>(r)) out.push_back(r.cast<RegionSpec>());
    else
      throw py::type_error("regions: expected SPEC strings or RegionSpec objects, not " +
                           py::str(py::type::handle_of(r).attr("__name__")).cast<std::string>());
  };
  if (py::isinstance<py::str>(regions) || py::isinstance<RegionSpec>(regions)) {
    one(regions);
  } else {
    if (!py::isinstance<py::iterable>(regions)) throw py::type_error("regions: expected a SPEC string or a list of them");
    for (const py::handle r : regions) one(r);
  }
  return out;
}

/// The grid to refine: a Mesh (copied: the caller's mesh is left as it is), a TerrainGrid
/// (its mesh), or a file path (read, named in errors as the CLI names it).
std::pair<HexMesh, std::string> grid_from(const py::handle& mesh) {
  if (py::isinstance<HexMesh>(mesh)) return {mesh.cast<const HexMesh&>(), "the mesh"};
  if (py::isinstance<TerrainGrid>(mesh)) return {mesh.cast<const TerrainGrid&>().mesh, "the terrain grid"};
  if (py::isinstance<py::str>(mesh) || py::hasattr(mesh, "__fspath__")) {
    const std::string path = py::str(py::module_::import("os").attr("fspath")(mesh)).cast<std::string>();
    return {read_mesh(path), path};
  }
  throw py::type_error("mesh: expected a hexdual.Mesh, a TerrainGrid or a file path");
}

RefineOptions options_from(const py::handle& regions, int levels, bool closure, const std::optional<std::string>& order,
                           const std::string& nesting, bool concave) {
  RefineOptions o;
  o.concave = concave;
  o.regions = regions_from(regions);
  if (levels < 1) throw py::value_error("levels must be at least 1, not " + std::to_string(levels));
  if (levels > kMaxLevels) throw py::value_error("levels: at most " + std::to_string(kMaxLevels));
  o.levels = levels;
  o.closure = closure;
  if (nesting != "grow" && nesting != "shrink")
    throw py::value_error("nesting must be 'grow' or 'shrink', not '" + nesting + "'");
  o.nest_by_growing = nesting == "grow";
  if (order) o.plan.order = parse_order(*order);
  return o;
}

constexpr const char* kRefineDoc =
    "Conforming 2-refinement of a structured grid, or 3-refinement by node marking of any hex mesh "
    "(method='3-refinement'), as `hexdual refine` (C++ refine(), "
    "refine/include/hexdual/refine/refine.hpp): each refined hex is split 1 to 8, with a two-layer "
    "transition of the templates a-f (hexdual.templates), planned as sheet insertions, once per level: "
    "mark -> close -> plan -> validate the plan -> instantiate the templates -> check the mesh.\n\n"
    "mesh: a Mesh holding one structured block (grid_box(), grid_dem(...).mesh, a read grid), a "
    "TerrainGrid, or the path of a file holding one. The mesh given is not changed.\n"
    "regions: a SPEC string, a RegionSpec (parse_region), or a list of them, united:\n"
    "  'box:I0-I1,J0-J1,K0-K1'  input cells I0..I1 x J0..J1 x K0..K1 (inclusive, 0-based)\n"
    "  'top:N'                  the N cell layers of the finest lattice under the +z boundary (on a DEM "
    "grid: under the terrain)\n"
    "  'field:NAME'             cells whose cell data NAME (int32 or float64, first component) is not 0; "
    "refined hexes inherit their parent's value\n"
    "  'ball:X,Y,Z,R'           cells whose centroid (mean of the 8 corners) is in the closed ball\n"
    "  'aabb:X0,Y0,Z0,X1,Y1,Z1' cells whose centroid is in the closed box\n"
    "  'cells:ID,...'           input hexes by id ('cells:@FILE': one id per line, as --cells)\n"
    "A mesh that is not a structured grid (unstructured, curved, singular edges) is refined with "
    "method='3-refinement' by node marking (marked hexes' nodes; an edge with both ends marked split in "
    "thirds; a hex whose split edges fit no template gets its 8 nodes marked, closure step 'nodes'; "
    "templates full-27, face-13, edge-5 by the parent's trilinear map; side sets follow the faces); "
    "box: and top: need a grid; other methods on such a mesh raise RefineError naming the one to use.\n"
    "levels: refinement iterations (1..12); each evaluates the regions again on the finest cells of the "
    "latest level (top:N counts layers of the finest cells; a box is the region its input cells cover).\n"
    "closure: grow the marked cells until they can be planned (each connected part to its bounding box, "
    "parts whose transitions would overlap merged, an odd number of layers along an axis grown by one "
    "unless it ends on the domain boundary; at later levels a box shrinks where its transition would "
    "leave the finest cells). False: refuse a region closure would change (RefineError naming the rule "
    "and the cells).\n"
    "concave: keep a concave part as it is (default True): a union of boxes through the whole grid along "
    "one axis (an L, T or cross in cross-section) gets the two-concave template along each concave edge, "
    "a notch (a three-concave corner) the three-concave template, its legs repeated to the concave edges' "
    "lengths, and a concave edge that ends inside the grid the three-concave template's arm; "
    "False: every part grows to its bounding box.\n"
    "order: the family order f1 f2 f3 for every zone, e.g. 'xyz' (default: per zone, fewest hexes, "
    "then the best minimum scaled Jacobian of the templates as placed).\n"
    "nesting: how levels nest. 'grow': each level also refines what the later levels' transitions need, "
    "so every later level refines its whole region. 'shrink': each level refines its region only, and a "
    "later box loses the layers whose transition would leave the previous level's refined cells.\n"
    "method: '2-refinement' (default), or a baseline on the same boxes, one level only: "
    "'3-refinement' (1 to 27, face-13 and edge-5 transitions), 'pillow1' / 'pillow2' (1 to 8, then "
    "pillowing with one or two transition layers).\n"
    "smooth: None (default), or N: after the last level smooth the result N rounds (as hexdual.smooth / "
    "`refine --smooth --iterations N`; the minimum never goes down) and check it again; the report then "
    "has 'smooth' (before, after, iterations, moved, frozen, boundary) and 'smoothed_check'. "
    "freeze_unrefined: the nodes of cells no level touched stay put (in smooth and in the concave zones' "
    "smoothing).\n"
    "allow_invalid: False (default): a result with an invalid hex (core's one notion: degenerate, flat or "
    "with a zero-length edge, or inverted) raises RefineError naming the first ones (after the concave "
    "zones' smoothing and fallback, and after smooth when asked); True: it is returned, the report counting "
    "them (inverted, degenerate), as `hexdual refine --allow-invalid` writes it.\n"
    "progress: called as progress(phase, fraction) between the phases (fraction in [0, 1]).\n\n"
    "Returns (mesh, report): the refined Mesh, and the dict `hexdual refine --json` prints (iterations [0] "
    "the input: elements, ave, std, min, max, inverted, degenerate of the scaled Jacobian; closure_added; "
    "levels: level, closure {marked, refined, added, steps}, zones, concave_smoothing [{zone, block_hexes, "
    "hexes, moved, min_before, min_after, invalid}], template_counts, check {conforming, dangling_chords, "
    "boundary_euler, inverted, degenerate}, seconds {plan, instantiate, check}; output: None, no file is "
    "written).\n"
    "Cell data of the result: 'level' (0 for an input cell left unchanged, L for every hex a template "
    "of level L made), 'source_cell' (the input cell the hex lies in), 'template' (0 unchanged, else 1 + "
    "the index in hexdual.templates.names() of the template that made it: a-f are 1-6), "
    "'scaled_jacobian', and every cell data of the input carried from parent to children ('ijk' becomes "
    "'source_ijk').\n"
    "Every level's result is checked with the dual/ conformity checker: 0 dangling chords, every face in "
    "at most two hexes, a closed 2-manifold boundary with the input's Euler characteristic, and every hex "
    "valid (unless allow_invalid); a result that fails raises RefineError, never returns. The "
    "three-concave template's forced-flat hexes are smoothed in the mesh at every level; a zone the "
    "smoother cannot make valid grows to its bounding box (closure step 'valid').\n"
    "Raises hexdual.Error for a malformed SPEC, a box outside the grid, a missing field, a region that "
    "selects no cell, a mesh that is not one structured block, a bad order; hexdual.RefineError for a "
    "region that cannot be planned or that closure=False refuses; ValueError for bad levels or nesting.";

constexpr const char* kPlanDoc =
    "The plan of the first level only, no mesh built, as `hexdual refine --plan --json` (C++ plan_mesh; "
    "method='3-refinement' on a mesh that is not a grid: the node-marking closure and template counts): "
    "closure, the plan (per zone: the URZ box, the family order, and per family the sheets normal to its "
    "axis: region, pieces, the rows pairing them, slab cells, U-turn hexes; the orders tried) and its "
    "validation (every mask filled by a template, no edge split by two families, every piece paired "
    "through a row or with the domain boundary, each family's pairing graph bipartite).\n"
    "Arguments as refine() (levels and nesting as `--plan --levels N --nesting ...` takes them). Returns "
    "the dict: closure {marked, refined, added, steps [{rule, cells, detail}]}, closure_added, zones, "
    "template_counts (template name -> hexes), refined_hexes, output_hexes, sound, problems [{rule, where, "
    "detail}]. An unsound plan is reported (sound False), not raised.";

}  // namespace

void register_refine(py::module_& m) {
  auto& refine_error = py::register_exception<RefineError>(m, "RefineError", m.attr("Error"));
  refine_error.attr("__doc__") =
      "A refinement request that cannot be planned (e.g. a region closure=False refuses, naming the closure "
      "rule and the cells) or whose result fails the dual/ checks. A subclass of hexdual.Error; str(e) is "
      "the C++ message.";

  py::class_<RegionSpec>(m, "RegionSpec",
                         "One parsed region SPEC (C++ hexdual::refine::RegionSpec, refine/include/hexdual/refine/"
                         "region.hpp): kind 'box' (lo, hi: inclusive input-cell ranges), 'top' (layers) or "
                         "'field' (field); text is the spec as given. Made by parse_region(); refine() and plan() "
                         "take it or the SPEC string.")
      .def_property_readonly("kind", [](const RegionSpec& r) { return kind_name(r.kind); })
      .def_property_readonly("lo", [](const RegionSpec& r) -> py::object {
        if (r.kind != RegionSpec::Kind::Box) return py::none();
        return py::make_tuple(r.lo[0], r.lo[1], r.lo[2]);
      }, "(i, j, k) of the box's first input cell; None unless kind is 'box'.")
      .def_property_readonly("hi", [](const RegionSpec& r) -> py::object {
        if (r.kind != RegionSpec::Kind::Box) return py::none();
        return py::make_tuple(r.hi[0], r.hi[1], r.hi[2]);
      }, "(i, j, k) of the box's last input cell (inclusive); None unless kind is 'box'.")
      .def_property_readonly("layers", [](const RegionSpec& r) -> py::object {
        if (r.kind != RegionSpec::Kind::Top) return py::none();
        return py::int_(r.layers);
      }, "The cell layers under the +z boundary; None unless kind is 'top'.")
      .def_property_readonly("field", [](const RegionSpec& r) -> py::object {
        if (r.kind != RegionSpec::Kind::Field) return py::none();
        return py::str(r.field);
      }, "The cell data name; None unless kind is 'field'.")
      .def_readonly("text", &RegionSpec::text)
      .def("__str__", [](const RegionSpec& r) { return r.text; })
      .def("__repr__", [](const RegionSpec& r) { return "hexdual.parse_region('" + r.text + "')"; });

  m.def(
      "parse_region", [](const std::string& spec) { return parse_region(spec); }, py::arg("spec"),
      "Parses one region SPEC ('box:I0-I1,J0-J1,K0-K1', 'top:N' or 'field:NAME'; see refine()) into a "
      "RegionSpec. Raises hexdual.Error(\"region 'SPEC': ...\") when malformed: unknown kind, wrong number "
      "of ranges, a range whose end is below its start, a negative index, a non-number, a layer count < 1, "
      "an empty field name. Whether a box lies in the grid is checked by refine() and plan().");

  m.def(
      "refine",
      [](const py::object& mesh, const py::object& regions, int levels, bool closure, std::optional<std::string> order,
         const std::string& nesting, const std::string& method, const py::object& smooth_rounds,
         bool freeze_unrefined, const py::object& progress, bool concave, bool allow_invalid) {
        RefineOptions o = options_from(regions, levels, closure, order, nesting, concave);
        o.method = parse_method(method);
        if (!smooth_rounds.is_none()) {
          SmoothOptions so;
          so.iterations = arg_cast<int>(smooth_rounds, "smooth", "True, False or a number of rounds (int)");
          if (so.iterations < 0) throw Error("refine: smooth must be a number of rounds >= 0");
          o.smooth = so;
        }
        o.freeze_unrefined = freeze_unrefined;
        o.allow_invalid = allow_invalid;
        auto [grid, what] = grid_from(mesh);
        // Ctrl-C stops a long refinement at the next phase; the callback runs with the GIL.
        o.progress = [&progress](const std::string& phase, double fraction) {
          py::gil_scoped_acquire gil;
          if (PyErr_CheckSignals() != 0) throw py::error_already_set();
          if (!progress.is_none()) progress(phase, fraction);
        };
        RefineResult r;
        {
          py::gil_scoped_release release;
          r = hexdual::refine::refine(std::move(grid), o, what);
        }
        py::object rep = report([&](cli::RecordWriter& w) { cli::refine_record(w, r, std::nullopt, o.method); });
        return py::make_tuple(py::cast(std::move(r.mesh)), rep);
      },
      py::arg("mesh"), py::arg("regions"), py::kw_only(), py::arg("levels") = 1, py::arg("closure") = true,
      py::arg("order") = py::none(), py::arg("nesting") = "grow", py::arg("method") = "2-refinement",
      py::arg("smooth") = py::none(), py::arg("freeze_unrefined") = false, py::arg("progress") = py::none(),
      py::arg("concave") = true, py::arg("allow_invalid") = false, kRefineDoc);

  m.def(
      "plan",
      [](const py::object& mesh, const py::object& regions, int levels, bool closure, std::optional<std::string> order,
         const std::string& nesting, bool concave, const std::string& method) {
        RefineOptions o = options_from(regions, levels, closure, order, nesting, concave);
        o.method = parse_method(method);
        auto [grid, what] = grid_from(mesh);
        PlanOnly p;
        {
          py::gil_scoped_release release;
          p = plan_mesh(std::move(grid), o, what);
        }
        return report([&](cli::RecordWriter& w) { cli::refine_plan_record(w, p); });
      },
      py::arg("mesh"), py::arg("regions"), py::kw_only(), py::arg("levels") = 1, py::arg("closure") = true,
      py::arg("order") = py::none(), py::arg("nesting") = "grow", py::arg("concave") = true,
      py::arg("method") = "2-refinement", kPlanDoc);
}

}  // namespace hexdual::python
