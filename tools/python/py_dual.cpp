// hexdual's dual layer for Python: sheets and chords (hexdual.Dual), sheet surfaces, the
// conformity checker and the sheet operations.
#include <iostream>

#include "hexdual/core/io.hpp"
#include "hexdual/dual/conformity.hpp"
#include "hexdual/dual/dual.hpp"
#include "hexdual/dual/sheet_ops.hpp"
#include "hexdual/dual/surfaces.hpp"
#include "hexdual_py.hpp"
#include "reports.hpp"

namespace hexdual::python {
namespace {

/// The chord record as NumPy sees it (Chord's sheets are handles).
struct ChordRecord {
  std::uint32_t length;
  bool closed;
  bool self_intersecting;
  std::uint32_t sheet0, sheet1;
};


/// A view of a list of handles (one uint32 each) owned by `owner`.
template <class H>
py::array handle_view(std::span<const H> v, py::handle owner) {
  static_assert(sizeof(H) == sizeof(std::uint32_t));
  return view(reinterpret_cast<const std::uint32_t*>(v.data()), v.size(), 0, owner);
}
template <class H>
py::array handle_view(const std::vector<H>& v, py::handle owner) {
  return handle_view(std::span<const H>(v), owner);
}

SheetId sheet_arg(const DualStructure& d, std::int64_t s) {
  if (s < 0 || static_cast<std::uint64_t>(s) >= d.n_sheets())
    throw py::index_error("sheet " + std::to_string(s) + " out of range (" + std::to_string(d.n_sheets()) + " sheets)");
  return SheetId(static_cast<std::uint32_t>(s));
}
ChordId chord_arg(const DualStructure& d, std::int64_t c) {
  if (c < 0 || static_cast<std::uint64_t>(c) >= d.n_chords())
    throw py::index_error("chord " + std::to_string(c) + " out of range (" + std::to_string(d.n_chords()) + " chords)");
  return ChordId(static_cast<std::uint32_t>(c));
}

void check_dual_of(const HexMesh& mesh, const DualStructure& d) {
  // The topology, not only the hex count: a dual of another mesh with as many hexes
  // indexes this one's edges out of range (heap corruption in pillow, before).
  if (!d.is_dual_of(mesh))
    throw py::value_error("the dual has " + std::to_string(d.n_hexes()) + " hexes" +
                          (d.n_hexes() == mesh.n_hexes() ? " but other cells than the mesh" : ", the mesh " + std::to_string(mesh.n_hexes())) +
                          ": not the dual of this mesh (compute_dual(mesh) gives it)");
}

/// Dual.sheet(s): the sheet_list record of `hexdual dual --json`, and the module's older
/// keys quads, links and crosscaps (always: 0 when orientable), which scripts use.
py::object sheet_dict(std::uint32_t id, const Sheet& s) {
  return record(DictWriter::Numbers::Exact, [&](cli::RecordWriter& w) {
    w.begin_object();
    cli::sheet_fields(w, id, s);
    w.key("quads").value(s.n_quads).key("links").value(s.n_links).key("crosscaps").value(s.crosscaps);
    w.end_object();
  });
}

/// Dual.chord(c): the chord_list record of `hexdual dual --json`.
py::object chord_dict(std::uint32_t id, const Chord& c) {
  return record(DictWriter::Numbers::Exact, [&](cli::RecordWriter& w) {
    w.begin_object();
    cli::chord_fields(w, id, c);
    w.end_object();
  });
}

/// Vertices and faces of an OpenMesh surface as arrays, with its int32 properties.
py::dict surface_dict(const SurfaceMesh& m) {
  std::vector<double> v(3 * m.n_vertices());
  for (const auto vh : m.vertices()) {
    const auto& p = m.point(vh);
    for (int a = 0; a < 3; ++a) v[3 * static_cast<std::size_t>(vh.idx()) + static_cast<std::size_t>(a)] = p[a];
  }
  std::vector<std::uint32_t> f;
  f.reserve(4 * m.n_faces());
  for (const auto fh : m.faces()) {
    std::size_t k = 0;
    for (const auto vh : m.fv_range(fh)) {
      f.push_back(static_cast<std::uint32_t>(vh.idx()));
      ++k;
    }
    if (k != 4) throw Error("surface face " + std::to_string(fh.idx()) + " is not a quad");
  }
  py::dict d;
  d["vertices"] = take(std::move(v), 3);
  d["faces"] = take(std::move(f), 4);
  return d;
}

py::array property_array(const SurfaceMesh& m, OpenMesh::FPropHandleT<std::int32_t> h) {
  std::vector<std::int32_t> out;
  for (const auto fh : m.faces()) out.push_back(m.property(h, fh));
  return take(std::move(out));
}
py::array property_array(const SurfaceMesh& m, OpenMesh::VPropHandleT<std::int32_t> h) {
  std::vector<std::int32_t> out;
  for (const auto vh : m.vertices()) out.push_back(m.property(h, vh));
  return take(std::move(out));
}

/// Runs f with std::cout sent to std::cerr: OpenMesh's writers announce themselves on stdout.
template <class F>
void quiet(F&& f) {
  std::cout.flush();
  std::streambuf* saved = std::cout.rdbuf(std::cerr.rdbuf());
  try {
    f();
  } catch (...) {
    std::cout.rdbuf(saved);
    throw;
  }
  std::cout.rdbuf(saved);
}

py::object conformity_dict(const ConformityReport& r, bool refused) {
  return report([&](cli::RecordWriter& w) { cli::conformity_record(w, r, refused, static_cast<std::size_t>(-1)); });
}

std::vector<HexId> hex_set(const HexMesh&, const py::handle& cells) {
  std::vector<HexId> out;
  for (std::uint32_t h : index_list(cells, "cells")) out.push_back(HexId(h));
  return out;
}

constexpr const char* kDualDoc =
    "Sheets and chords of one mesh (C++ hexdual::DualStructure, dual/include/hexdual/dual/dual.hpp).\n\n"
    "A sheet is a class of mesh edges under 'opposite in a quad face': the dual surface crossing "
    "them; inside a hex h it is the quad spanned by h's 4 edges parallel to one local axis. A chord "
    "is a class of faces under 'opposite in a hex': the dual curve through a column of hexes.\n"
    "Numbering: sheets in increasing order of their lowest edge id; chords in increasing order of "
    "their lowest (hex, axis) slot 3*hex+axis. Sheet lists are ascending; a chord's entries are its "
    "walk order. Arrays from a Dual are views of it (no copies); the Dual stays valid as long as the "
    "mesh's topology is not edited.";

/// The NumPy dtypes of the sheet and chord records, registered on first use: importing
/// hexdual does not import NumPy (an interpreter without it can still run what needs no array).
void record_dtypes() {
  static bool done = false;
  if (done) return;
  PYBIND11_NUMPY_DTYPE(Sheet, n_edges, n_faces, n_hexes, n_quads, n_links, open, self_intersecting, self_touching,
                       orientable, manifold, euler, boundary_loops, genus, crosscaps);
  PYBIND11_NUMPY_DTYPE(ChordRecord, length, closed, self_intersecting, sheet0, sheet1);
  done = true;
}

/// The Dual class: counts, arrays and records.
py::class_<DualStructure> register_dual_class(py::module_& m) {
  py::class_<DualStructure> dual(m, "Dual", kDualDoc);
  dual.def_property_readonly("n_sheets", &DualStructure::n_sheets)
      .def_property_readonly("n_chords", &DualStructure::n_chords)
      .def_property_readonly("n_hexes", &DualStructure::n_hexes)
      .def_property_readonly("classified", &DualStructure::classified,
                             "Whether the classification was computed (compute_dual(classify=True)).")
      .def("__repr__", [](const DualStructure& d) {
        return "<hexdual.Dual: " + std::to_string(d.n_sheets()) + " sheets, " + std::to_string(d.n_chords()) + " chords>";
      })
      .def("__eq__", [](const DualStructure& a, const DualStructure& b) { return a == b; },
           "Same sheets, chords, records and lists, element by element.")
      .def_property_readonly(
          "hex_sheets",
          [](py::object self) {
            const auto& d = self.cast<const DualStructure&>();
            return view(d.hex_sheet_ids().data(), d.n_hexes(), 3, self);
          },
          "(m, 3) uint32 view: the sheet of each hex's 4 edges parallel to local axis 0 (x), 1 (y), 2 (z).")
      .def_property_readonly(
          "hex_chords",
          [](py::object self) {
            const auto& d = self.cast<const DualStructure&>();
            return view(d.hex_chord_ids().data(), d.n_hexes(), 3, self);
          },
          "(m, 3) uint32 view: the chord through each hex's two faces normal to local axis 0, 1, 2.")
      .def_property_readonly(
          "edge_sheets",
          [](py::object self) {
            const auto& d = self.cast<const DualStructure&>();
            return view(d.edge_sheet_ids().data(), d.edge_sheet_ids().size(), 0, self);
          },
          "(n_edges,) uint32 view: the sheet of each mesh edge.")
      .def_property_readonly(
          "sheets",
          [](py::object self) {
            record_dtypes();
            const auto& d = self.cast<const DualStructure&>();
            return view(d.sheets().data(), d.n_sheets(), 0, self);
          },
          "Structured array view of the sheet records, one per sheet: n_edges (mesh edges in the class), "
          "n_faces (faces crossed), n_hexes (hexes crossed), n_quads ((hex, axis) slots: > n_hexes "
          "exactly when self-intersecting), n_links, open (crosses the boundary; closed = ~open), "
          "self_intersecting (a hex carries it on two axes), self_touching (two of its edges share a "
          "vertex outside a common hex), orientable, manifold, euler (V - E + F of the sheet surface), "
          "boundary_loops, genus (orientable: (2 - euler - loops) / 2, else -1), crosscaps.")
      .def_property_readonly(
          "chords",
          [](const DualStructure& d) {
            record_dtypes();
            py::array_t<ChordRecord> a(static_cast<py::ssize_t>(d.n_chords()));
            auto* p = a.mutable_data();
            for (std::size_t i = 0; i < d.n_chords(); ++i) {
              const Chord& c = d.chords()[i];
              p[i] = {c.length, c.closed, c.self_intersecting, c.sheets[0].idx(), c.sheets[1].idx()};
            }
            return a;
          },
          "Structured array of the chord records: length (hex steps; a hex passed twice counts twice), "
          "closed, self_intersecting (passes a hex twice), sheet0, sheet1 (the two sheets it lies in, "
          "lower first).");
  return dual;
}

/// The Dual's per-sheet and per-chord queries and its report.
void register_dual_queries(py::class_<DualStructure>& dual) {
  dual.def(
          "sheet",
          [](const DualStructure& d, std::int64_t s) {
            const SheetId id = sheet_arg(d, s);
            return sheet_dict(id.idx(), d.sheet(id));
          },
          py::arg("s"),
          "The record of sheet s as a dict: the keys of `hexdual dual --json`'s sheet_list (id, edges, faces, "
          "hexes, closed, self_intersecting, self_touching, orientable, manifold, euler, boundary_loops, genus: "
          "None when non-orientable), and quads, links and crosscaps (see .sheets).")
      .def(
          "chord",
          [](const DualStructure& d, std::int64_t c) {
            const ChordId id = chord_arg(d, c);
            return chord_dict(id.idx(), d.chord(id));
          },
          py::arg("c"),
          "The record of chord c as a dict, as `hexdual dual --json`'s chord_list: id, hexes (its length), "
          "closed, self_intersecting, sheets (the two sheets it lies in, a list).")
      .def(
          "sheet_edges",
          [](py::object self, std::int64_t s) {
            const auto& d = self.cast<const DualStructure&>();
            return handle_view(d.sheet_edges(sheet_arg(d, s)), self);
          },
          py::arg("s"), "Mesh edge ids of sheet s, ascending (view).")
      .def(
          "sheet_faces",
          [](py::object self, std::int64_t s) {
            const auto& d = self.cast<const DualStructure&>();
            return handle_view(d.sheet_faces(sheet_arg(d, s)), self);
          },
          py::arg("s"), "Mesh face ids crossed by sheet s, ascending (view).")
      .def(
          "sheet_hexes",
          [](py::object self, std::int64_t s) {
            const auto& d = self.cast<const DualStructure&>();
            return handle_view(d.sheet_hexes(sheet_arg(d, s)), self);
          },
          py::arg("s"), "Hex ids crossed by sheet s, ascending (view).")
      .def(
          "chord_entries",
          [](py::object self, std::int64_t c) {
            const auto& d = self.cast<const DualStructure&>();
            return handle_view(d.chord_entries(chord_arg(d, c)), self);
          },
          py::arg("c"),
          "The half-faces (6*hex + local face) through which chord c enters each hex of its walk, in "
          "order; it leaves through entry ^ 1. For an open chord the first entry and the last exit are "
          "boundary half-faces (view).")
      .def(
          "chord_hexes", [](const DualStructure& d, std::int64_t c) { return ids(d.chord_hexes(chord_arg(d, c))); },
          py::arg("c"), "The hexes of chord c in walk order (a hex passed twice appears twice).")
      .def(
          "chord_ends",
          [](const DualStructure& d, std::int64_t c) -> py::object {
            const auto e = d.chord_ends(chord_arg(d, c));
            if (!e[0].is_valid()) return py::none();
            return py::make_tuple(e[0].idx(), e[1].idx());
          },
          py::arg("c"), "The boundary half-faces where an open chord starts and ends, or None when closed.")
      .def(
          "report",
          [](const DualStructure& d, const HexMesh& mesh) {
            check_dual_of(mesh, d);
            return report([&](cli::RecordWriter& w) { cli::dual_record(w, d, edge_valences(mesh)); });
          },
          py::arg("mesh"),
          "What `hexdual dual --json` reports, as a dict: sheets, chords, closed_sheets, closed_chords, "
          "singular_edges, valence_histogram {interior, boundary}, sheet_list (per sheet: id, edges, "
          "faces, hexes, closed, self_intersecting, self_touching, orientable, manifold, euler, "
          "boundary_loops, genus (None and crosscaps when non-orientable)), chord_list (per chord: id, "
          "hexes, closed, self_intersecting, sheets). `mesh` is the mesh this is the dual of.");

}

/// compute_dual, update_dual, edge_valences.
void register_dual_functions(py::module_& m) {
  m.def(
      "compute_dual",
      [](const HexMesh& mesh, bool classify) {
        DualOptions o;
        o.classify = classify;
        return compute_dual(mesh, o);
      },
      py::arg("mesh"), py::arg("classify") = true,
      "Sheets and chords of a mesh in linear time (any valid mesh: boundary, non-manifold edges and "
      "self-intersecting sheets are fine). Every edge gets a sheet, every (hex, axis) a sheet and a "
      "chord. classify=False computes only the extraction (labels, lists, sizes, open, and the "
      "chords' closed / self_intersecting / sheets).");
  m.def(
      "update_dual",
      [](const DualStructure& old_dual, const HexMesh& old_mesh, const HexMesh& mesh, const py::handle& new_hex_of_old,
         const py::handle& new_vertex_of_old, bool classify) {
        check_dual_of(old_mesh, old_dual);
        // kInvalidIndex (deleted) is given as -1 or 2^32-1.
        auto mapping = [](const py::handle& h, const char* what) {
          const auto a = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(
              py::module_::import("numpy").attr("asarray")(h));
          if (!a || a.ndim() != 1) throw py::value_error(std::string(what) + " must be a 1-D array");
          std::vector<std::uint32_t> out(static_cast<std::size_t>(a.size()));
          for (std::size_t i = 0; i < out.size(); ++i) {
            const std::int64_t x = a.data()[i];
            if (x < -1 || x > static_cast<std::int64_t>(kInvalidIndex)) throw py::value_error(std::string(what) + ": bad id " + std::to_string(x));
            out[i] = x < 0 ? kInvalidIndex : static_cast<std::uint32_t>(x);
          }
          return out;
        };
        const auto hexes = mapping(new_hex_of_old, "new_hex_of_old");
        const auto vertices = mapping(new_vertex_of_old, "new_vertex_of_old");
        DualOptions o;
        o.classify = classify;
        DualUpdate u = update_dual(old_dual, old_mesh, mesh, MeshChange{hexes, vertices}, o);
        return py::make_tuple(std::move(u.dual), ids(u.updated_sheets), ids(u.updated_chords));
      },
      py::arg("old_dual"), py::arg("old_mesh"), py::arg("mesh"), py::arg("new_hex_of_old"),
      py::arg("new_vertex_of_old"), py::arg("classify") = true,
      "The dual of an edited mesh from the old one: only the sheets and chords touched by the edit are "
      "recomputed, the others carried over. new_hex_of_old / new_vertex_of_old map old ids to new ones "
      "(-1 when deleted). Returns (dual, updated_sheets, updated_chords); dual == compute_dual(mesh). "
      "Raises hexdual.Error for mappings of the wrong size or range, or a hex mapped twice.");
  m.def(
      "edge_valences",
      [](const HexMesh& mesh) {
        EdgeValences v = edge_valences(mesh);
        py::dict d;
        d["valence"] = take(std::move(v.valence));
        py::array_t<bool> b(static_cast<py::ssize_t>(v.boundary.size()));
        for (std::size_t i = 0; i < v.boundary.size(); ++i) b.mutable_data()[i] = v.boundary[i];
        d["boundary"] = b;
        d["interior_histogram"] = take(std::move(v.interior_histogram));
        d["boundary_histogram"] = take(std::move(v.boundary_histogram));
        d["singular"] = ids(v.singular);
        return d;
      },
      py::arg("mesh"),
      "Edge valences: dict valence (hexes at each edge, by edge id), boundary (bool per edge), "
      "interior_histogram / boundary_histogram ([k] = edges of valence k), singular (interior edges "
      "of valence != 4 and boundary edges of valence != 2, ascending).");

}

/// Sheet and boundary surfaces, export_sheets.
void register_surfaces(py::module_& m) {
  m.def(
      "sheet_surface",
      [](const HexMesh& mesh, const DualStructure& d, std::int64_t s) {
        check_dual_of(mesh, d);
        const SheetSurface surf = sheet_surface(mesh, d, sheet_arg(d, s));
        py::dict out = surface_dict(surf.mesh);
        out["edge"] = property_array(surf.mesh, surf.edge);
        out["hex"] = property_array(surf.mesh, surf.hex);
        out["axis"] = property_array(surf.mesh, surf.axis);
        out["copy"] = property_array(surf.mesh, surf.copy);
        out["orientable"] = surf.orientable;
        out["double_cover"] = surf.double_cover;
        out["manifold"] = surf.manifold;
        out["split_vertices"] = surf.split_vertices;
        return out;
      },
      py::arg("mesh"), py::arg("dual"), py::arg("sheet"),
      "The surface of a sheet: dict vertices (k, 3) (one per sheet edge, at its midpoint), faces (f, 4) "
      "(one quad per (hex, axis) slot carrying the sheet, oriented consistently when orientable, else "
      "the orientable double cover: double_cover True, every quad twice), edge (the mesh edge of each "
      "vertex), hex and axis (the slot of each face), copy (0/1 in a double cover), orientable, "
      "double_cover, manifold (False when a vertex had to be split into one per fan), split_vertices.");
  m.def(
      "boundary_surface",
      [](const HexMesh& mesh) {
        const BoundarySurface b = boundary_surface(mesh);
        py::dict out = surface_dict(b.mesh);
        out["vertex"] = property_array(b.mesh, b.vertex);
        out["face"] = property_array(b.mesh, b.face);
        out["hex"] = property_array(b.mesh, b.hex);
        out["manifold"] = b.manifold;
        out["split_vertices"] = b.split_vertices;
        return out;
      },
      py::arg("mesh"),
      "The boundary quads of a mesh, each as seen from its hex (outward normal): dict vertices (k, 3), "
      "faces (f, 4), vertex (the mesh vertex of each surface vertex), face (mesh face id), hex, "
      "manifold, split_vertices.");
  m.def(
      "export_sheets",
      [](const HexMesh& mesh, const DualStructure& d, const std::string& dir, const std::string& format) {
        check_dual_of(mesh, d);
        if (format != "obj" && format != "ply" && format != "off" && format != "vtk")
          throw py::value_error("format must be obj, ply, off or vtk, not '" + format + "'");
        quiet([&] { cli::export_sheets(mesh, d, dir, format); });
      },
      py::arg("mesh"), py::arg("dual"), py::arg("dir"), py::arg("format") = "obj",
      "What `hexdual dual --export-sheets DIR` writes: DIR/sheet_<id>.<format> per sheet (OpenMesh I/O "
      "for obj/ply/off, VTK polydata with sheet_id/hex_id/axis/copy cell data for vtk), "
      "DIR/boundary.<format> and DIR/sheets.vtk (all sheets in one file, cell data sheet_id). A "
      "non-orientable sheet is written as its orientable double cover.");

}

/// The conformity checks: check_conformity, check_cells, check.
void register_checks(py::module_& m) {
  m.def(
      "check_conformity", [](const HexMesh& mesh) { return conformity_dict(check_conformity(mesh), false); },
      py::arg("mesh"),
      "The conformity report of a mesh as a dict, the keys of `hexdual check --json` with complete id "
      "lists: conforming (no face over-shared, no orientation conflict, manifold boundary, no "
      "interface face, no hanging node, no boundary contact), dangling_chords, hanging_nodes, "
      "boundary_contacts (boundary vertices on a boundary face none of their faces faces: the boundary "
      "touches itself), faces_over_shared, nonmanifold_boundary, boundary_euler, inverted, degenerate, "
      "undefined (hex_validity's counts), collapsed_edges (pairs of vertices of one hex at one point), "
      "hexes, vertices, boundary_faces, boundary_components, domain_boundary_euler, "
      "domain_boundary_components, nonmanifold_edges, nonmanifold_vertices, orientation_conflicts, "
      "interface_faces, patterns_2x2, patterns_3x3, coincident_pairs, unmatched_faces, chords, "
      "kernel_refused, and the lists hanging_node_list, boundary_contact_list, dangling_chord_ends / "
      "unmatched_list / over_shared_list / orientation_conflict_list ([hex, local face] each), "
      "nonmanifold_edge_list ([v, w]), nonmanifold_vertex_list, inverted_list, degenerate_list, "
      "undefined_list, collapsed_edge_list ([v0, v1, hex] each: v0 < v1, the lowest hex with both). "
      "Invalid hexes do not make a mesh non-conforming; they are reported next to it (`hexdual check` "
      "exits 1 on an inverted or degenerate hex).");
  m.def(
      "check_cells",
      [](const py::handle& points, const py::handle& cells) {
        const auto p = points_from_allowing_nan(points);
        const auto c = cells_from(cells);
        return conformity_dict(check_cells(p, c), false);
      },
      py::arg("points"), py::arg("cells"),
      "The conformity report (as check_conformity) of raw cells that need not be a valid Mesh: faces "
      "used three or more times and orientation conflicts are counted instead of refused. Raises "
      "hexdual.TopologyError for cells that are not hexes at all (a vertex id out of range, or repeated "
      "within a hex).");
  m.def(
      "check",
      [](const std::string& path) {
        const auto [r, refused] = cli::check_file(path);
        return conformity_dict(r, refused);
      },
      py::arg("path"),
      "What `hexdual check FILE --json` reports (with complete lists): the file is read (a node table "
      "for .txt) and checked; a file the kernel refuses for a face used three times or mirrored "
      "neighbours is read raw and checked as cells, with kernel_refused True.");

}

/// SheetOpResult and the sheet operations.
void register_sheet_ops(py::module_& m) {
  py::class_<SheetOpResult>(m, "SheetOpResult", "What a sheet operation produced (dual/include/hexdual/dual/sheet_ops.hpp).")
      .def_property_readonly("mesh", [](const SheetOpResult& r) -> const HexMesh& { return r.mesh; },
                             py::return_value_policy::reference_internal, "The new mesh (hex and vertex attributes carried).")
      .def_property_readonly("dual", [](const SheetOpResult& r) -> const DualStructure& { return r.dual; },
                             py::return_value_policy::reference_internal,
                             "The new mesh's dual, updated (not rebuilt) when the input's dual was used; equal to compute_dual(mesh).")
      .def_property_readonly("new_hex_of_old", [](py::object self) { return handle_view(self.cast<const SheetOpResult&>().new_hex_of_old, self); },
                             "Old hex -> new hex (2^32-1 when deleted). A diced hex maps to its lower half.")
      .def_property_readonly("origin_of_new", [](py::object self) { return handle_view(self.cast<const SheetOpResult&>().origin_of_new, self); },
                             "New hex -> the old hex it was made from or is.")
      .def_property_readonly("new_vertex_of_old", [](py::object self) { return handle_view(self.cast<const SheetOpResult&>().new_vertex_of_old, self); },
                             "Old vertex -> new vertex (2^32-1 when it disappeared; merged vertices map to the same one).")
      .def_property_readonly("created", [](py::object self) { return handle_view(self.cast<const SheetOpResult&>().created, self); },
                             "New hexes (pillow hexes; upper halves of diced hexes), ascending.")
      .def_property_readonly("new_sheets", [](py::object self) { return handle_view(self.cast<const SheetOpResult&>().new_sheets, self); },
                             "Sheets the operation created (pillow: the inserted sheet(s); dice: the two halves).")
      .def_property_readonly("updated_sheets", [](py::object self) { return handle_view(self.cast<const SheetOpResult&>().updated_sheets, self); },
                             "Sheets the dual update recomputed (the others were carried over); empty when no input dual was given.")
      .def_property_readonly("updated_chords", [](py::object self) { return handle_view(self.cast<const SheetOpResult&>().updated_chords, self); })
      .def_property_readonly("new_sheet_of_old", [](py::object self) { return handle_view(self.cast<const SheetOpResult&>().new_sheet_of_old, self); },
                             "Old sheet -> its sheet in the result (2^32-1 when gone); empty for pillow without a dual.")
      .def_property_readonly("new_chord_of_old", [](py::object self) { return handle_view(self.cast<const SheetOpResult&>().new_chord_of_old, self); });

  m.def(
      "pillow",
      [](const HexMesh& mesh, const py::handle& cells, double shrink, bool domain_boundary, const DualStructure* d) {
        require_finite_points(mesh, "pillow: the mesh");  // new nodes are placed from the old ones
        PillowOptions o;
        o.shrink = shrink;
        o.pillow_domain_boundary = domain_boundary;
        const auto set = hex_set(mesh, cells);
        if (d) {
          check_dual_of(mesh, *d);
          return pillow(mesh, *d, set, o);
        }
        return pillow(mesh, set, o);
      },
      py::arg("mesh"), py::arg("cells"), py::arg("shrink") = 1.0 / 3.0, py::arg("domain_boundary") = false,
      py::arg("dual") = nullptr,
      "Sheet insertion by pillowing the shrink set `cells` (hex ids; duplicates ignored), as `hexdual "
      "pillow`: every face between a set hex and a hex outside the set gets a new hex; the set's "
      "copies of those faces' nodes move inward by `shrink` (in (0, 1)) of the set's thickness there. "
      "Faces on the domain boundary are pillowed only with domain_boundary=True. With `dual` (the "
      "dual of mesh) the result's dual is updated instead of recomputed. One new sheet per connected "
      "component of the pillowed surface. Raises hexdual.SheetOpError (reason empty_set, "
      "hex_out_of_range, nothing_to_pillow, bad_parameter, non_manifold_edge, non_manifold_vertex, "
      "...) for a refused set.");
  m.def(
      "pillow_faces",
      [](const HexMesh& mesh, const py::handle& cells, const py::handle& faces, double shrink, const DualStructure* d) {
        require_finite_points(mesh, "pillow_faces: the mesh");
        PillowOptions o;
        o.shrink = shrink;
        const auto set = hex_set(mesh, cells);
        std::vector<HalfFaceId> hf;
        for (std::uint32_t f : index_list(faces, "faces")) hf.push_back(HalfFaceId(f));
        if (d) {
          check_dual_of(mesh, *d);
          return pillow_faces(mesh, *d, set, hf, o);
        }
        return pillow_faces(mesh, set, hf, o);
      },
      py::arg("mesh"), py::arg("cells"), py::arg("faces"), py::arg("shrink") = 1.0 / 3.0, py::arg("dual") = nullptr,
      "The general pillowing primitive: one new hex on each half-face of `faces` (ids 6*hex + local "
      "face, each of a set hex towards a hex outside the set or the boundary). Refused with "
      "SheetOpError (face_not_on_set_boundary, uncovered_face, non_manifold_edge, non_manifold_vertex, "
      "invalid_result) as the C++ pillow_faces documents.");
  m.def(
      "dice",
      [](const HexMesh& mesh, std::int64_t sheet, const DualStructure* d) {
        if (sheet < 0 || sheet >= static_cast<std::int64_t>(kInvalidIndex)) throw py::index_error("sheet id out of range");
        const SheetId s(static_cast<std::uint32_t>(sheet));
        if (d) {
          check_dual_of(mesh, *d);
          return dice(mesh, *d, s);
        }
        return dice(mesh, s);
      },
      py::arg("mesh"), py::arg("sheet"), py::arg("dual") = nullptr,
      "Dicing: splits every hex of the sheet in two across its sheet axis (each edge of the sheet at "
      "its midpoint); the sheet becomes two parallel sheets (new_sheets). Raises SheetOpError "
      "(sheet_out_of_range, self_intersecting).");
  m.def(
      "extract_sheet",
      [](const HexMesh& mesh, std::int64_t sheet, const DualStructure* d) {
        if (sheet < 0 || sheet >= static_cast<std::int64_t>(kInvalidIndex)) throw py::index_error("sheet id out of range");
        const SheetId s(static_cast<std::uint32_t>(sheet));
        if (d) {
          check_dual_of(mesh, *d);
          return extract_sheet(mesh, *d, s);
        }
        return extract_sheet(mesh, s);
      },
      py::arg("mesh"), py::arg("sheet"), py::arg("dual") = nullptr,
      "Sheet extraction: collapses the layer of hexes of the sheet (each of its edges merged into one "
      "vertex at its midpoint, its hexes deleted). Raises SheetOpError (sheet_out_of_range, "
      "self_intersecting, self_touching, invalid_result).");
  m.def(
      "collapse_chord",
      [](const HexMesh& mesh, std::int64_t chord, int diagonal, const DualStructure* d) {
        if (chord < 0 || chord >= static_cast<std::int64_t>(kInvalidIndex)) throw py::index_error("chord id out of range");
        const ChordId c(static_cast<std::uint32_t>(chord));
        if (d) {
          check_dual_of(mesh, *d);
          return collapse_chord(mesh, *d, c, diagonal);
        }
        return collapse_chord(mesh, c, diagonal);
      },
      py::arg("mesh"), py::arg("chord"), py::arg("diagonal") = 0, py::arg("dual") = nullptr,
      "Chord collapse: in every hex of the chord its two faces are collapsed along a diagonal (0: "
      "corners 0 and 2 of the chord's first entry face, 1: corners 1 and 3) and the chord's hexes "
      "deleted. Raises SheetOpError (chord_out_of_range, chord_self_intersecting, chord_twisted, "
      "self_touching, bad_parameter, invalid_result).");
}

}  // namespace

void register_dual(py::module_& m) {
  py::class_<DualStructure> dual = register_dual_class(m);
  register_dual_queries(dual);
  register_dual_functions(m);
  register_surfaces(m);
  register_checks(m);
  register_sheet_ops(m);
}

}  // namespace hexdual::python
