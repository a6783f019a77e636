// The Python module `hexdual`: hexdual's library for Python, next to NumPy, meshio, VTK
// and Gmsh. Each layer registers its part (py_<layer>.cpp); errors become Python
// exceptions carrying the C++ message.
#include "hexdual/core/budget.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/dual/sheet_ops.hpp"
#include "hexdual_py.hpp"

namespace hexdual::python {

#define HEXDUAL_PY_LAYER(name) void register_##name(py::module_& m);
#include "hexdual_py_layers.inc"
#undef HEXDUAL_PY_LAYER

namespace {

// The exception types, created once at import and kept for the interpreter's lifetime.
PyObject* g_memory_limit_error = nullptr;
PyObject* g_error = nullptr;
PyObject* g_parse_error = nullptr;
PyObject* g_topology_error = nullptr;
PyObject* g_sheet_op_error = nullptr;

const char* kind_name(TopologyError::Kind k) {
  switch (k) {
    case TopologyError::Kind::NodeCount: return "node_count";
    case TopologyError::Kind::IdOutOfRange: return "id_out_of_range";
    case TopologyError::Kind::RepeatedNode: return "repeated_node";
    case TopologyError::Kind::FaceOverShared: return "face_over_shared";
    case TopologyError::Kind::InconsistentOrientation: return "inconsistent_orientation";
    case TopologyError::Kind::NotAHexMesh: return "not_a_hex_mesh";
  }
  return "unknown";
}

const char* reason_name(SheetOpError::Reason r) {
  using R = SheetOpError::Reason;
  switch (r) {
    case R::EmptySet: return "empty_set";
    case R::HexOutOfRange: return "hex_out_of_range";
    case R::FaceNotOnSetBoundary: return "face_not_on_set_boundary";
    case R::NothingToPillow: return "nothing_to_pillow";
    case R::UncoveredFace: return "uncovered_face";
    case R::NonManifoldEdge: return "non_manifold_edge";
    case R::NonManifoldVertex: return "non_manifold_vertex";
    case R::BadParameter: return "bad_parameter";
    case R::SheetOutOfRange: return "sheet_out_of_range";
    case R::SelfIntersecting: return "self_intersecting";
    case R::SelfTouching: return "self_touching";
    case R::ChordOutOfRange: return "chord_out_of_range";
    case R::ChordSelfIntersecting: return "chord_self_intersecting";
    case R::ChordTwisted: return "chord_twisted";
    case R::InvalidResult: return "invalid_result";
    case R::InvalidHexes: return "invalid_hexes";
  }
  return "unknown";
}

PyObject* new_type(py::module_& m, const char* name, PyObject* base, const char* doc) {
  const std::string qualified = std::string("hexdual.") + name;
  PyObject* t = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, base, nullptr);
  if (!t) throw py::error_already_set();
  m.add_object(name, py::reinterpret_borrow<py::object>(t));
  return t;  // the new reference is kept for the interpreter's lifetime
}

void raise(PyObject* type, const char* message, const py::dict& attrs) {
  py::object e = py::reinterpret_borrow<py::object>(type)(message);
  for (auto [k, v] : attrs) e.attr(k) = v;
  PyErr_SetObject(type, e.ptr());
}

}  // namespace

void register_errors(py::module_& m) {
  g_error = new_type(m, "Error", PyExc_RuntimeError,
                     "Base of every hexdual error; str(e) is the complete one-line message of the C++ library "
                     "(the file and line for input errors, the entity for topology errors).");
  g_parse_error = new_type(m, "ParseError", g_error,
                           "A file could not be read or parsed. str(e) is 'FILE:LINE: message' (LINE omitted when 0); "
                           "e.file and e.line give the two.");
  g_topology_error = new_type(m, "TopologyError", g_error,
                              "The cells do not form a valid hex mesh. e.kind says which rule broke (node_count, "
                              "id_out_of_range, repeated_node, face_over_shared, inconsistent_orientation, "
                              "not_a_hex_mesh); e.hex is the first offending hex (its index in the cell list).");
  g_sheet_op_error = new_type(m, "SheetOpError", g_error,
                              "A sheet operation was refused (it has no effect). e.reason names why (empty_set, "
                              "hex_out_of_range, nothing_to_pillow, non_manifold_edge, non_manifold_vertex, "
                              "bad_parameter, sheet_out_of_range, self_intersecting, self_touching, "
                              "chord_out_of_range, chord_self_intersecting, chord_twisted, invalid_result, invalid_hexes: hexes the "
                              "operation made inverted or degenerate that its local repair could not mend).");
  {
    // A MemoryError too, so that `except MemoryError` catches the budget's refusals.
    py::tuple bases = py::make_tuple(py::reinterpret_borrow<py::object>(g_error),
                                     py::reinterpret_borrow<py::object>(PyExc_MemoryError));
    g_memory_limit_error = new_type(m, "MemoryLimitError", bases.ptr(),
                                    "A request refused by the memory budget before allocating (set_memory_limit): "
                                    "str(e) names what it needs; e.needed and e.limit are the bytes.");
  }
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const MemoryLimitError& e) {
      py::dict a;
      a["needed"] = e.needed();
      a["limit"] = e.limit();
      raise(g_memory_limit_error, e.what(), a);
    } catch (const py::cast_error& e) {
      // pybind's "Unable to cast Python instance of type X to C++ type Y": a wrong argument type.
      PyErr_SetString(PyExc_TypeError, (std::string("an argument has the wrong type: ") + e.what()).c_str());
    } catch (const ParseError& e) {
      py::dict a;
      a["file"] = e.file();
      a["line"] = e.line();
      raise(g_parse_error, e.what(), a);
    } catch (const TopologyError& e) {
      py::dict a;
      a["kind"] = kind_name(e.kind());
      a["hex"] = e.hex();
      raise(g_topology_error, e.what(), a);
    } catch (const SheetOpError& e) {
      py::dict a;
      a["reason"] = reason_name(e.reason());
      raise(g_sheet_op_error, e.what(), a);
    } catch (const Error& e) {
      raise(g_error, e.what(), py::dict());
    }
  });
}

}  // namespace hexdual::python

PYBIND11_MODULE(hexdual, m) {
  m.doc() =
      "hexdual: the dual topology of all-hexahedral meshes (sheets, chords, sheet operations, conformity "
      "checks), the 2-refinement templates, and conforming 2-refinement of structured grids (refine, plan).\n\n"
      "Meshes go in and out as NumPy arrays: points (n, 3) float64, cells (m, 8) uint32 in VTK corner "
      "order. Reports that the command line prints with --json come back as the same dicts.";
  m.attr("__version__") = "0.1.0";
  hexdual::python::register_errors(m);
#define HEXDUAL_PY_LAYER(name) hexdual::python::register_##name(m);
#include "hexdual_py_layers.inc"
#undef HEXDUAL_PY_LAYER
}
