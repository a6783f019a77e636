// hexdual's core layer for Python: the hex mesh kernel (hexdual.Mesh), file formats, box
// and terrain grids, and the scaled Jacobian quality.
#include <algorithm>
#include <optional>

#include "hexdual/core/budget.hpp"
#include "hexdual/core/dem.hpp"
#include "hexdual/core/error.hpp"
#include "hexdual/core/grid.hpp"
#include "hexdual/core/io.hpp"
#include "hexdual/core/memory.hpp"
#include "hexdual/core/node_table.hpp"
#include "hexdual/core/orient.hpp"
#include "hexdual/core/quality.hpp"
#include "hexdual_py.hpp"
#include "reports.hpp"

namespace hexdual::python {
namespace {

constexpr const char* kMeshDoc =
    "A hex mesh: points, 8-node cells in VTK corner order, and the half-face topology built on them "
    "(C++ hexdual::HexMesh, core/include/hexdual/core/hex_mesh.hpp).\n\n"
    "Mesh(points, cells, cell_data=None, point_data=None)\n"
    "  points: (n, 3) numbers; cells: (m, 8) vertex ids (uint32 is taken as it is, other integer\n"
    "  types are range-checked); cell_data / point_data: dicts name -> (m,) or (m, k) arrays\n"
    "  (integer arrays are stored as int32, others as float64).\n"
    "The topology is built in O(n). Refused with hexdual.TopologyError naming the hex: a vertex id\n"
    "out of range, a vertex repeated within a hex, a face used by more than two hexes, two hexes\n"
    "seeing a shared face with the same orientation. Inverted hexes are accepted (quality reports\n"
    "them). Points and cells are copied once into the kernel; .points and .cells are views of it.";

/// Side sets as Python sees them: [{id, name, faces: (k, 2) int64 of (hex, local face)}].
py::list side_set_list(const std::vector<SideSet>& sets) {
  py::list out;
  for (const SideSet& s : sets) {
    std::vector<std::int64_t> faces;
    faces.reserve(2 * s.faces.size());
    for (const HalfFaceId hf : s.faces) faces.push_back(hex_of(hf).idx()), faces.push_back(local_face_of(hf));
    py::dict d;
    d["id"] = s.id;
    d["name"] = s.name;
    d["faces"] = take(std::move(faces), 2);
    out.append(d);
  }
  return out;
}

/// Node sets as Python sees them: [{id, name, vertices: uint32 array}].
py::list node_set_list(const std::vector<NodeSet>& sets) {
  py::list out;
  for (const NodeSet& s : sets) {
    std::vector<std::uint32_t> v;
    v.reserve(s.vertices.size());
    for (const VertexId x : s.vertices) v.push_back(x.value);
    py::dict d;
    d["id"] = s.id;
    d["name"] = s.name;
    d["vertices"] = take(std::move(v));
    out.append(d);
  }
  return out;
}

/// Block names as Python sees them: {id: name}.
py::dict block_name_dict(const std::vector<BlockName>& names) {
  py::dict out;
  for (const BlockName& b : names) out[py::int_(b.id)] = b.name;
  return out;
}

MeshFormat format_arg(const std::optional<std::string>& name) {
  return name ? format_from_name(*name) : MeshFormat::Auto;
}

VtuBinary vtu_binary_arg(const std::string& s) {
  if (s == "appended_raw" || s == "appended-raw") return VtuBinary::AppendedRaw;
  if (s == "appended_base64" || s == "appended-base64") return VtuBinary::AppendedBase64;
  if (s == "inline") return VtuBinary::Inline;
  throw py::value_error("vtu_binary must be 'appended_raw', 'appended_base64' or 'inline', not '" + s + "'");
}

HexMesh make_mesh(const py::handle& points, const py::handle& cells, const py::object& cell_data,
                  const py::object& point_data) {
  HexMesh mesh(points_from(points), cells_from(cells));
  if (!cell_data.is_none())
    for (auto [k, v] : arg_cast<py::dict>(cell_data, "cell_data", "a dict of name -> array"))
      mesh.hex_attributes().insert(attribute_from(arg_cast<std::string>(k, "a cell_data name", "a str"), v, mesh.n_hexes()));
  if (!point_data.is_none())
    for (auto [k, v] : arg_cast<py::dict>(point_data, "point_data", "a dict of name -> array"))
      mesh.vertex_attributes().insert(attribute_from(arg_cast<std::string>(k, "a point_data name", "a str"), v, mesh.n_vertices()));
  return mesh;
}

/// quality_table()'s dict: the record `hexdual quality --json` begins with, at full precision.
py::object quality_dict(const QualityTable& t) {
  return record(DictWriter::Numbers::Exact, [&](cli::RecordWriter& w) {
    w.begin_object();
    cli::quality_fields(w, t);
    w.end_object();
  });
}

QualityTable table_from_dict(const py::dict& d) {
  QualityTable t;
  t.elements = arg_cast<std::size_t>(d["elements"], "the table's \"elements\"", "an int");
  t.ave = arg_cast<double>(d["ave"], "the table's \"ave\"", "a number");
  t.std = arg_cast<double>(d["std"], "the table's \"std\"", "a number");
  t.min = arg_cast<double>(d["min"], "the table's \"min\"", "a number");
  t.max = arg_cast<double>(d["max"], "the table's \"max\"", "a number");
  return t;
}

/// Values from a Mesh (its scaled Jacobians) or from a 1-D array of numbers.
std::vector<double> values_of(const py::object& x) {
  if (py::isinstance<HexMesh>(x)) return scaled_jacobians(x.cast<const HexMesh&>());
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(
      py::module_::import("numpy").attr("asarray")(x));
  if (!a || a.ndim() != 1) throw py::value_error("expected a Mesh or a 1-D array of values");
  return {a.data(), a.data() + a.size()};
}

/// quality_histogram()'s dict: `quality --json --histogram`'s "histogram", counts a NumPy array.
py::object histogram_dict(const QualityHistogram& h) {
  return record(DictWriter::Numbers::Exact, [&](cli::RecordWriter& w) { cli::histogram_record(w, h); });
}

/// The Mesh class.
void register_mesh(py::module_& m) {
  py::class_<HexMesh> mesh(m, "Mesh", kMeshDoc);
  mesh.def(py::init(&make_mesh), py::arg("points"), py::arg("cells"), py::arg("cell_data") = py::none(),
           py::arg("point_data") = py::none());
  mesh.def_property_readonly(
      "points", [](py::object self) {
        auto& me = self.cast<HexMesh&>();
        return view(&me.points_mutable().data()->x, me.n_vertices(), 3, self, true);
      },
      "(n, 3) float64 view of the vertex positions (no copy; writable: positions may be edited "
      "freely, the topology is not affected).");
  mesh.def_property_readonly(
      "cells", [](py::object self) {
        const auto& me = self.cast<const HexMesh&>();
        return view(me.cells().data()->data(), me.n_hexes(), 8, self);
      },
      "(m, 8) uint32 read-only view of the cells' vertex ids, VTK corner order (no copy).");
  mesh.def_property_readonly("n_vertices", &HexMesh::n_vertices);
  mesh.def_property_readonly("n_hexes", &HexMesh::n_hexes);
  mesh.def_property_readonly("n_faces", &HexMesh::n_faces, "Distinct faces (a shared face once).");
  mesh.def_property_readonly("n_edges", &HexMesh::n_edges);
  mesh.def_property_readonly("n_boundary_faces", &HexMesh::n_boundary_faces);
  mesh.def("__len__", &HexMesh::n_hexes);
  mesh.def("__repr__", [](const HexMesh& me) {
    return "<hexdual.Mesh: " + std::to_string(me.n_hexes()) + " hexes, " + std::to_string(me.n_vertices()) + " vertices>";
  });
  mesh.def_property_readonly(
      "cell_data", [](const HexMesh& me) { return attribute_dict(me.hex_attributes().all()); },
      "The hex attributes (cell data) as a dict name -> array ((m,) or (m, k); copies). Grids carry "
      "'ijk' (3 int32 per hex).");
  mesh.def_property_readonly(
      "point_data", [](const HexMesh& me) { return attribute_dict(me.vertex_attributes().all()); },
      "The vertex attributes (point data) as a dict name -> array (copies).");
  mesh.def(
      "set_cell_data",
      [](HexMesh& me, const std::string& name, const py::handle& values) {
        Attribute a = attribute_from(name, values, me.n_hexes());  // a refused array leaves the old one
        me.hex_attributes().remove(name);
        me.hex_attributes().insert(std::move(a));
      },
      py::arg("name"), py::arg("values"),
      "Adds or replaces the hex attribute `name`: one row per hex, integers stored as int32, other "
      "numbers as float64. Written as cell data by write().");
  mesh.def_property(
      "side_sets",
      [](const HexMesh& me) { return side_set_list(me.side_sets()); },
      [](HexMesh& me, const py::list& sets) {
        std::vector<SideSet> out;
        for (const py::handle& h : sets) {
          const py::dict d = py::reinterpret_borrow<py::dict>(h);
          SideSet s;
          s.id = d["id"].cast<std::int32_t>();
          if (d.contains("name")) s.name = d["name"].cast<std::string>();
          const auto faces = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(d["faces"]);
          if (!faces || (faces.size() && (faces.ndim() != 2 || faces.shape(1) != 2)))
            throw py::value_error("side set " + std::to_string(s.id) + ": faces must be a (k, 2) array of (hex, local face)");
          for (py::ssize_t i = 0; i < (faces.size() ? faces.shape(0) : 0); ++i) {
            const std::int64_t hx = faces.at(i, 0), f = faces.at(i, 1);
            if (hx < 0 || static_cast<std::uint64_t>(hx) >= me.n_hexes() || f < 0 || f > 5)
              throw py::value_error("side set " + std::to_string(s.id) + ": (" + std::to_string(hx) + ", " +
                                    std::to_string(f) + ") is not a face of the mesh's " + std::to_string(me.n_hexes()) +
                                    " hexes (local faces 0-5)");
            s.faces.push_back(half_face(HexId(static_cast<std::uint32_t>(hx)), static_cast<int>(f)));
          }
          out.push_back(std::move(s));
        }
        normalise(out);
        me.side_sets() = std::move(out);
      },
      "The side sets: a list of dicts {id, name, faces}, faces a (k, 2) int64 array of (hex, local "
      "face) pairs (local faces 0 x-, 1 x+, 2 y-, 3 y+, 4 z-, 5 z+). Read from the quads of mixed "
      "files (VTK/VTU cell-data id, Gmsh physical tag and $PhysicalNames, MEDIT reference) and "
      "written back as quads; assign a list of such dicts to replace them.");
  mesh.def_property_readonly(
      "node_sets",
      [](const HexMesh& me) { return node_set_list(me.node_sets()); },
      "The node sets: a list of dicts {id, name, vertices (uint32 array)} (Exodus node sets).");
  mesh.def_property_readonly(
      "block_names", [](const HexMesh& me) { return block_name_dict(me.block_names()); },
      "The names of the Exodus II element blocks, {block id: name}, for the ids of the int32 cell "
      "data 'exodus_block' (written back to Exodus files; other formats drop them).");
  mesh.def(
      "set_point_data",
      [](HexMesh& me, const std::string& name, const py::handle& values) {
        Attribute a = attribute_from(name, values, me.n_vertices());
        me.vertex_attributes().remove(name);
        me.vertex_attributes().insert(std::move(a));
      },
      py::arg("name"), py::arg("values"), "Adds or replaces the vertex attribute `name` (see set_cell_data).");
  mesh.def(
      "remove_cell_data", [](HexMesh& me, const std::string& name) { me.hex_attributes().remove(name); },
      py::arg("name"));
  mesh.def(
      "remove_point_data", [](HexMesh& me, const std::string& name) { me.vertex_attributes().remove(name); },
      py::arg("name"));
  mesh.def(
      "info", [](const HexMesh& me) { return report([&](cli::RecordWriter& w) { cli::info_record(w, me, std::nullopt); }); },
      "What `hexdual info --json` reports: hexes, vertices, faces, edges, boundary_faces, bbox "
      "([[min], [max]] or None) and structured ([nx, ny, nz] when the mesh is one structured block "
      "(box topology), else None).");
  mesh.def(
      "neighbours",
      [](const HexMesh& me) {
        std::vector<std::int64_t> out(6 * me.n_hexes());
        for (const HexId h : me.hexes())
          for (int f = 0; f < 6; ++f) {
            const HexId n = me.neighbour(h, f);
            out[6 * h.idx() + static_cast<std::uint32_t>(f)] = n.is_valid() ? static_cast<std::int64_t>(n.idx()) : -1;
          }
        return take(std::move(out), 6);
      },
      "(m, 6) int64: the hex across each local face (hex_tables.hpp face order x-, x+, y-, y+, z-, "
      "z+), -1 on the boundary.");
  mesh.def(
      "copy", [](const HexMesh& me) { return HexMesh(me); }, "A deep copy (topology, points, attributes).");

}

/// Files: read (node tables too), read_raw, write, NodeTable, read_node_table.
void register_files(py::module_& m) {
  m.def("read", [](const std::string& path, std::optional<std::string> format, bool orient, bool hexes_only) {
        const bool saved = default_read_options().hexes_only;
        default_read_options().hexes_only = hexes_only;
        try {
          HexMesh mesh = orient && !(format_arg(format) == MeshFormat::Auto && is_node_table_path(path))
                             ? read_mesh_oriented(path, format_arg(format))
                             : read_any_mesh(path, format_arg(format)).mesh;
          default_read_options().hexes_only = saved;
          return mesh;
        } catch (...) {
          default_read_options().hexes_only = saved;
          throw;
        }
      },
        py::arg("path"), py::arg("format") = py::none(), py::arg("orient") = false, py::arg("hexes_only") = false,
        "Reads a mesh: VTK legacy (.vtk, 3.0/4.2/5.1, ASCII or binary), VTU (.vtu: ASCII, base64, "
        "appended raw/base64, zlib), MEDIT (.mesh), Gmsh (.msh 2.2 and 4.1 ASCII), OpenVolumeMesh "
        "(.ovm ASCII), Exodus II (.exo .e .ex2 .g .gen), or a thesis node table (.txt). The format comes "
        "from the extension unless `format` names it (vtk, vtu, mesh, msh2, msh4, msh, ovm, exodus). Cell and point data come back as "
        "the mesh's cell_data / point_data; the quads of mixed files as its side_sets. Points, lines "
        "and triangles are skipped; other 3-D cells (tetrahedra, prisms, pyramids) are refused unless "
        "hexes_only=True, which drops them.\n"
        "orient=True mirrors the cells the file stores inside out first (as orient() does; `hexdual "
        "... --orient`).\n"
        "Raises hexdual.ParseError naming the file and line, or hexdual.TopologyError (prefixed with "
        "the file name) when the cells are not a valid hex mesh.");
  m.def(
      "orient",
      [](const std::string& path, std::optional<std::string> format) {
        OrientResult r;
        HexMesh mesh = read_mesh_oriented(path, format_arg(format), &r);
        const py::object d = report([&](cli::RecordWriter& w) {
          cli::orient_record(w, path, r, std::nullopt, r.components.size());
        });
        return py::make_tuple(std::move(mesh), d);
      },
      py::arg("path"), py::arg("format") = py::none(),
      "Reads a mesh file whose cells may be stored mirrored and orients them (core/orient.hpp, "
      "`hexdual orient`): consistent across shared faces per connected component, each component "
      "outward (positive signed volume). Returns (mesh, report), report the keys of `hexdual orient "
      "--json` (input, cells, flipped, components, component_list: [{first_cell, cells, flipped, turned, "
      "volume}] whole, output None). Raises hexdual.TopologyError "
      "naming a cell for a non-orientable arrangement, a face of three cells or a repeated vertex.");
  m.def(
      "read_raw",
      [](const std::string& path, std::optional<std::string> format, bool hexes_only) {
        ReadOptions o = default_read_options();
        o.format = format_arg(format);
        o.hexes_only = hexes_only;
        RawMesh r = read_raw_mesh(path, o);
        py::dict d;
        d["points"] = take(std::vector<double>(&r.points.data()->x, &r.points.data()->x + 3 * r.points.size()), 3);
        std::vector<std::uint32_t> c(8 * r.cells.size());
        for (std::size_t i = 0; i < r.cells.size(); ++i) std::copy(r.cells[i].begin(), r.cells[i].end(), c.begin() + 8 * i);
        d["cells"] = take(std::move(c), 8);
        d["point_data"] = attribute_dict(r.point_data);
        d["cell_data"] = attribute_dict(r.cell_data);
        normalise(r.side_sets);  // as the mesh holds them (read() builds through assemble)
        normalise(r.node_sets);
        d["side_sets"] = side_set_list(r.side_sets);
        d["node_sets"] = node_set_list(r.node_sets);
        std::sort(r.block_names.begin(), r.block_names.end(), [](const BlockName& a, const BlockName& b) { return a.id < b.id; });
        d["block_names"] = block_name_dict(r.block_names);
        py::list notes;
        for (const std::string& n : r.notes) notes.append(n);
        d["notes"] = notes;
        return d;
      },
      py::arg("path"), py::arg("format") = py::none(), py::arg("hexes_only") = false,
      "What a file holds, parsed but not built into a mesh: a dict with points (n, 3), cells (m, 8) "
      "uint32 (VTK order), point_data, cell_data, side_sets and node_sets (as Mesh.side_sets and "
      "Mesh.node_sets: the quads of mixed files, Exodus sets), block_names (as Mesh.block_names) and "
      "notes (what the read skipped or turned into side sets, one string each). hexes_only as in "
      "read(). For files the kernel refuses (a face used three times, mirrored neighbours): "
      "check_cells() reports on them. Raises hexdual.ParseError like read().");
  m.def(
      "write",
      [](const HexMesh& me, const std::string& path, std::optional<std::string> format, bool binary, bool compress,
         const std::string& vtk_version, const std::string& vtu_binary) {
        WriteOptions o;
        o.format = format_arg(format);
        o.binary = binary;
        o.compress = compress;
        o.vtk_version = vtk_version;
        o.vtu_binary = vtu_binary_arg(vtu_binary);
        write_mesh(me, path, o);
      },
      py::arg("mesh"), py::arg("path"), py::arg("format") = py::none(), py::arg("binary") = false,
      py::arg("compress") = false, py::arg("vtk_version") = "3.0", py::arg("vtu_binary") = "appended_raw",
      "Writes a mesh with its cell and point data. Format from the extension (.vtk .vtu .mesh .msh .ovm "
      ".exo; .msh is Gmsh 4.1) unless `format` names it (vtk, vtu, mesh, msh2, msh4, ovm, exodus).\n"
      "binary: binary payload where the format has one (VTK legacy binary, VTU base64/appended); "
      "compress: VTU zlib-compressed blocks (as ParaView writes); vtk_version: '3.0', '4.2' or '5.1'; "
      "vtu_binary: 'appended_raw' (ParaView's default), 'appended_base64' or 'inline'.\n"
      "What each format carries: VTK and VTU every attribute; OVM attributes of 1-4 components; Gmsh "
      "attributes of 1, 3 or 9 components (read back as float64); MEDIT only the int32 'medit_ref'.\n"
      "The file is written to a temporary file and renamed, so an error never leaves a half-written file.");

  py::class_<NodeTable>(m, "NodeTable", "A thesis node/hex table (core/include/hexdual/core/node_table.hpp).")
      .def_property_readonly("mesh", [](const NodeTable& t) -> const HexMesh& { return t.mesh; },
                             py::return_value_policy::reference_internal,
                             "The mesh: vertex i = node id i+1, hex j = hex id j+1 (nan where a node has no coordinates).")
      .def_property_readonly("complete", [](const NodeTable& t) { return ids(t.complete); },
                             "Hexes whose 8 nodes all have coordinates.")
      .def_readonly("nodes_without_coordinates", &NodeTable::nodes_without_coordinates)
      .def_readonly("flipped_hexes", &NodeTable::flipped_hexes, "Hexes mirrored to agree with their neighbours.")
      .def_readonly("flipped_globally", &NodeTable::flipped_globally, "Every hex mirrored for positive volumes.");
  m.def("read_node_table", &read_node_table, py::arg("path"),
        "Reads a thesis node table ('nodes N' then 'id x y z' lines, a coordinate may be nan; 'hexes M' "
        "then 'id n1 ... n8', 1-based). Hexes whose orientation disagrees with their neighbours are "
        "mirrored, and the whole mesh if most have negative volume. Raises hexdual.ParseError "
        "'FILE:LINE: ...' for malformed lines, missing, repeated or out-of-range ids, wrong counts, and "
        "orientations that cannot be made consistent.");

}

/// Grids: grid_box, assign_structured_ijk, Dem, read_dem, TerrainGrid, grid_dem.
void register_grids(py::module_& m) {
  m.def(
      "grid_box",
      [](int nx, int ny, int nz, std::optional<std::array<double, 3>> extent,
         std::optional<std::array<double, 3>> spacing, std::array<double, 3> origin) {
        if (extent && spacing) throw py::value_error("extent and spacing exclude each other");
        const GridDims dims{nx, ny, nz};
        const Vec3 o{origin[0], origin[1], origin[2]};
        if (spacing) return box_grid_spacing(dims, {(*spacing)[0], (*spacing)[1], (*spacing)[2]}, o);
        if (extent) return box_grid(dims, {(*extent)[0], (*extent)[1], (*extent)[2]}, o);
        return box_grid_spacing(dims, {1, 1, 1}, o);
      },
      py::arg("nx"), py::arg("ny"), py::arg("nz"), py::kw_only(), py::arg("extent") = py::none(),
      py::arg("spacing") = py::none(), py::arg("origin") = std::array<double, 3>{0, 0, 0},
      "An axis-aligned box grid of nx x ny x nz hexes over [origin, origin + extent] (default: unit "
      "cells, as `hexdual grid --box`), or with the cell size `spacing`. Vertex (i,j,k) is "
      "i + (nx+1)*(j + (ny+1)*k), hex (i,j,k) is i + nx*(j + ny*k); corner 1 along +i, 3 along +j, 4 "
      "along +k (positive volumes). Carries the cell data 'ijk'. Raises hexdual.Error for non-positive "
      "dims or more entities than 32-bit ids hold.");
  m.def(
      "assign_structured_ijk",
      [](HexMesh& me) -> py::object {
        const auto d = assign_structured_ijk(me);
        if (!d) return py::none();
        return py::make_tuple((*d)[0], (*d)[1], (*d)[2]);
      },
      py::arg("mesh"),
      "If the mesh is one structured block (isomorphic to a box grid), stores its 'ijk' cell data "
      "(replacing any) and returns (nx, ny, nz); else None. Dims are matched to the coordinate axes "
      "where the geometry allows.");

  py::class_<EsriGrid>(m, "Dem", "An ESRI ASCII grid (core/include/hexdual/core/dem.hpp).")
      .def_readonly("path", &EsriGrid::path)
      .def_readonly("ncols", &EsriGrid::ncols)
      .def_readonly("nrows", &EsriGrid::nrows)
      .def_readonly("xll", &EsriGrid::xll, "Lower-left corner of the lower-left cell (xllcenter converted).")
      .def_readonly("yll", &EsriGrid::yll)
      .def_readonly("cellsize", &EsriGrid::cellsize)
      .def_readonly("nodata", &EsriGrid::nodata)
      .def_readonly("nodata_filled", &EsriGrid::nodata_filled, "NODATA cells filled from their neighbours.")
      .def_readonly("geographic", &EsriGrid::geographic, "Degrees (a .prj with GEOGCS, or header ranges).")
      .def_readonly("geographic_reason", &EsriGrid::geographic_reason)
      .def_property_readonly(
          "z",
          [](py::object self) {
            const auto& g = self.cast<const EsriGrid&>();
            return view(g.z.data(), static_cast<std::size_t>(g.nrows), static_cast<std::size_t>(g.ncols), self);
          },
          "(nrows, ncols) float64 view of the elevations, row 0 the southernmost (the file's last row).")
      .def("sample", &EsriGrid::sample, py::arg("x"), py::arg("y"),
           "Bilinear interpolation of the cell-centre values at (x, y), clamped to the outer cell centres.");
  m.def("read_dem", &read_esri_ascii, py::arg("path"),
        "Reads an ESRI ASCII grid (.asc). NODATA cells are filled from their nearest valid neighbours. "
        "Raises hexdual.ParseError naming the file and line for a missing, repeated, unknown or "
        "malformed header key, a non-number, a short row, too many values or rows, too few rows, or "
        "when every cell is NODATA.");

  py::class_<TerrainGrid>(m, "TerrainGrid", "A terrain-conforming hex grid on a DEM (hexdual grid --dem).")
      .def_property_readonly("mesh", [](const TerrainGrid& t) -> const HexMesh& { return t.mesh; },
                             py::return_value_policy::reference_internal, "The structured mesh (cell data 'ijk', k = 0 at the base).")
      .def_readonly("geographic", &TerrainGrid::geographic)
      .def_readonly("metres_per_degree_x", &TerrainGrid::metres_per_degree_x)
      .def_readonly("metres_per_degree_y", &TerrainGrid::metres_per_degree_y)
      .def_readonly("centre_latitude", &TerrainGrid::centre_latitude)
      .def_readonly("zmin", &TerrainGrid::zmin)
      .def_readonly("zmax", &TerrainGrid::zmax)
      .def_readonly("base", &TerrainGrid::base)
      .def_readonly("depth", &TerrainGrid::depth)
      .def_readonly("extent_x", &TerrainGrid::extent_x)
      .def_readonly("extent_y", &TerrainGrid::extent_y);
  m.def(
      "grid_dem",
      [](const py::object& dem, std::array<int, 2> columns, int layers, std::optional<double> depth) {
        TerrainOptions o;
        o.columns_x = columns[0];
        o.columns_y = columns[1];
        o.layers = layers;
        o.depth = depth;
        if (py::isinstance<EsriGrid>(dem)) return terrain_grid(dem.cast<const EsriGrid&>(), o);
        return terrain_grid(read_esri_ascii(dem.cast<std::string>()), o);
      },
      py::arg("dem"), py::arg("columns"), py::arg("layers"), py::arg("depth") = py::none(),
      "A terrain-conforming grid (hexdual grid --dem): `dem` a Dem or the path of an .asc file, "
      "resampled (bilinear on cell centres) to columns = (cx, cy) columns over its full extent, `layers` "
      "hexes per column from the surface down to a flat base at min elevation - depth (default: the "
      "relief, max - min). Geographic DEMs are converted to metres (local equirectangular projection "
      "at the centre latitude, WGS84). Returns a TerrainGrid; raises hexdual.Error on bad options.");

}

/// Quality: the scaled Jacobian, the quality table and histogram, validity.
void register_quality(py::module_& m) {
  m.def(
      "scaled_jacobian",
      [](const py::handle& corners) {
        const std::vector<Vec3> p = points_from_allowing_nan(corners);
        if (p.size() != 8) throw py::value_error("scaled_jacobian expects the 8 corners of one hex, (8, 3)");
        HexPoints hp;
        std::copy(p.begin(), p.end(), hp.begin());
        return scaled_jacobian(hp);
      },
      py::arg("corners"),
      "The scaled Jacobian of one hex (corners (8, 3), VTK order) exactly as Verdict defines it: the "
      "minimum over the centre and the 8 corners of a.(b x c) / (|a||b||c|). 1 for a cube, 0 for a flat "
      "corner, negative when inverted; 1e30 if any of the 27 vectors has zero length (as Verdict); NaN "
      "if a coordinate is not finite.");
  m.def(
      "scaled_jacobians", [](const HexMesh& me) { return take(scaled_jacobians(me)); }, py::arg("mesh"),
      "(m,) float64: the scaled Jacobian of every hex, by hex id (see scaled_jacobian).");
  m.def(
      "store_scaled_jacobian", [](HexMesh& me) { (void)store_scaled_jacobian(me); return attribute_array(*me.hex_attributes().find(keys::scaled_jacobian)); },
      py::arg("mesh"), "Adds (or overwrites) the cell data 'scaled_jacobian' and returns the values.");
  m.def(
      "quality_table",
      [](const py::object& x, const py::object& subset) {
        if (!subset.is_none()) {
          if (!py::isinstance<HexMesh>(x)) throw py::type_error("subset needs a Mesh");
          const auto& me = x.cast<const HexMesh&>();
          std::vector<HexId> s;
          for (std::uint32_t h : index_list(subset, "subset")) {
            if (h >= me.n_hexes()) throw py::value_error("subset: hex " + std::to_string(h) + " out of range");
            s.push_back(HexId(h));
          }
          return quality_dict(quality_table(me, s));
        }
        return quality_dict(quality_table(values_of(x)));
      },
      py::arg("mesh_or_values"), py::arg("subset") = py::none(),
      "The thesis's quality table over a Mesh's scaled Jacobians (or given values, one per hex; or a "
      "subset of a mesh's hexes): dict elements (values that are numbers, 1e30 included), scored (the "
      "hexes in ave/std/min/max: elements minus the zero-length ones), ave, std (sample, n-1; 0 for "
      "fewer than 2), min, max, inverted and degenerate (hex_validity's counts; degenerate: flat within "
      "FLAT_TOLERANCE or zero-length), zero_length (Verdict's 1e30, not scored), undefined (NaN values), "
      "left_out (zero_length + undefined: the hexes not in the statistics). `hexdual quality --json` "
      "prints the same numbers.");
  m.attr("FLAT_TOLERANCE") = kFlatTolerance;
  m.def(
      "hex_validity", [](double value) { return std::string(validity_name(hex_validity(value))); }, py::arg("scaled_jacobian"),
      "The validity of a hex from its scaled Jacobian, core's one notion (core/quality.hpp): 'inverted' "
      "(below -FLAT_TOLERANCE: some corner's or the centre's Jacobian is negative), 'degenerate' "
      "(within FLAT_TOLERANCE = 1e-9 of 0: a flat corner; or 1e30: a zero-length edge or axis), "
      "'undefined' (NaN: a coordinate not finite) or 'valid'. Every command that writes a mesh treats "
      "all but 'valid' as invalid.");
  m.def(
      "invalid_hexes",
      [](const py::object& x) {
        const std::vector<double> v = values_of(x);
        std::vector<std::int64_t> inverted, degenerate, undefined;
        for (std::size_t h = 0; h < v.size(); ++h) {
          const auto id = static_cast<std::int64_t>(h);
          switch (hex_validity(v[h])) {
            case HexValidity::Valid: break;
            case HexValidity::Inverted: inverted.push_back(id); break;
            case HexValidity::Degenerate: degenerate.push_back(id); break;
            case HexValidity::Undefined: undefined.push_back(id); break;
          }
        }
        py::dict d;
        d["inverted"] = take(std::move(inverted));
        d["degenerate"] = take(std::move(degenerate));
        d["undefined"] = take(std::move(undefined));
        return d;
      },
      py::arg("mesh_or_values"),
      "The hexes that are not valid (hex_validity) of a Mesh (its scaled Jacobians) or of given values, "
      "by kind: dict inverted, degenerate, undefined, each an int64 array of hex ids, ascending.");
  m.def(
      "quality_histogram",
      [](const py::object& x, int bins, double lo, double hi) {
        if (bins < 1) throw py::value_error("bins must be at least 1");
        return histogram_dict(quality_histogram(values_of(x), bins, lo, hi));
      },
      py::arg("mesh_or_values"), py::arg("bins") = 20, py::arg("lo") = -1.0, py::arg("hi") = 1.0,
      "Counts of values in `bins` equal bins over [lo, hi] (a value equal to hi falls in the last bin; "
      "values outside go to below/above): dict lo, hi, counts (int64 array), below, above. The numbers "
      "of `hexdual quality --histogram`.");
  m.def(
      "format_quality_table", [](const py::dict& t) { return format_quality_table(table_from_dict(t)); },
      py::arg("table"),
      "The table in the thesis's columns (header line and value line: '# Elements  Ave  Std Dev  Min  "
      "Max'), from a quality_table() dict.");
  m.def(
      "format_histogram",
      [](const py::dict& h) {
        QualityHistogram q;
        q.lo = arg_cast<double>(h["lo"], "the histogram's \"lo\"", "a number");
        q.hi = arg_cast<double>(h["hi"], "the histogram's \"hi\"", "a number");
        q.counts = arg_cast<std::vector<std::size_t>>(h["counts"], "the histogram's \"counts\"", "a list of ints");
        q.below = arg_cast<std::size_t>(h["below"], "the histogram's \"below\"", "an int");
        q.above = arg_cast<std::size_t>(h["above"], "the histogram's \"above\"", "an int");
        return format_histogram(q);
      },
      py::arg("histogram"), "One line per bin ('[-1.00, -0.90)  count  bar'), from a quality_histogram() dict.");

}

/// Memory: the big arrays' retention and the memory budget; FORMATS.
void register_memory(py::module_& m) {
  m.def(
      "memory",
      []() {
        const BigArrayMemory b = big_array_memory();
        py::dict d;
        d["in_use"] = b.in_use;
        d["peak"] = b.peak;
        d["retained"] = b.retained;
        d["cap"] = b.cap;
        d["floor"] = b.floor;
        d["limit"] = memory_retention_limit();
        d["follows_peak"] = memory_retention_follows_peak();
        return d;
      },
      "hexdual's big arrays (2 MiB and more; core/memory.hpp), in bytes: dict in_use, peak (the most in "
      "use at once since the rule was set), retained (released blocks kept for reuse), cap and floor (the "
      "default rule keeps at most min(cap, max(floor, peak))), limit (the most that may be kept now), "
      "follows_peak (the default rule).");
  m.def("set_memory_retention_limit", &set_memory_retention_limit, py::arg("bytes"),
        "Fixes the most bytes of released big arrays kept for reuse, in place of the default rule (kept "
        "blocks follow the peak in use). 0 gives every kept block back to the system at once.");
  m.def(
      "set_memory_limit",
      [](const py::object& limit) {
        if (limit.is_none()) return set_memory_limit(0);
        if (py::isinstance<py::str>(limit)) {
          const std::string text = limit.cast<std::string>();
          const auto v = parse_memory_size(text);
          if (!v) throw py::value_error("set_memory_limit: " + quote(text) + " is not a size (such as '6G', '512M' or bytes)");
          return set_memory_limit(*v);
        }
        const auto bytes = arg_cast<std::int64_t>(limit, "limit", "a number of bytes, a size such as '6G', or None");
        if (bytes < 1) throw py::value_error("set_memory_limit: the limit must be at least 1 byte (None: the default)");
        set_memory_limit(static_cast<std::uint64_t>(bytes));
      },
      py::arg("limit"),
      "The memory budget (hexdual/core/budget.hpp): readers, grids and refinements estimate what a "
      "request needs before allocating and raise hexdual.MemoryLimitError (a MemoryError) past this "
      "limit. Bytes, or a size such as '6G' or '512M'; None returns to the default (HEXDUAL_MAX_MEMORY, "
      "else 3/4 of physical memory).");
  m.def("memory_limit", [] { return memory_limit(); }, "The memory budget's limit in bytes (see set_memory_limit).");
  m.def("retain_memory_up_to_peak", &retain_memory_up_to_peak, py::arg("floor") = kDefaultRetentionFloor,
        "Back to the default rule, with the peak restarted at what is in use now: released blocks are "
        "kept up to the most in use at once, or `floor` bytes (default 2 GiB) if that is more, and never "
        "more than max(2 GiB, a quarter of physical memory).");

  m.def("release_retained_memory", &release_retained_memory,
        "Gives every kept block back to the system now and keeps the rule (blocks released afterwards "
        "are kept as before): before building arrays that the kept blocks would not fit.");

  m.attr("FORMATS") = py::make_tuple("vtk", "vtu", "mesh", "msh2", "msh4", "ovm", "exodus");
}

}  // namespace

void register_core(py::module_& m) {
  register_mesh(m);
  register_files(m);
  register_grids(m);
  register_quality(m);
  register_memory(m);
}

}  // namespace hexdual::python
