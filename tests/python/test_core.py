"""hexdual's core layer from Python: the Mesh and its NumPy views, file formats, grids,
DEMs, node tables, quality. Expected numbers are derived in the comments or come from the
CLI (a second path through the same library) or from NumPy computing them independently."""
import math
import os

import numpy as np
import pytest

import hexdual
from conftest import DATA, EXAMPLES, cli, cli_json


def unit_cube():
    pts = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float)
    return pts, np.arange(8, dtype=np.uint32).reshape(1, 8)


def test_the_readme_example():
    # An n x n x n grid has 3n sheets (one per lattice plane between cell layers).
    m = hexdual.grid_box(4, 4, 4)
    assert hexdual.compute_dual(m).n_sheets == 12


def test_mesh_from_arrays_counts_and_views():
    pts, cells = unit_cube()
    m = hexdual.Mesh(pts, cells)
    # One hex: 8 vertices, 6 faces (all boundary), 12 edges.
    assert (m.n_vertices, m.n_hexes, m.n_faces, m.n_edges, m.n_boundary_faces) == (8, 1, 6, 12, 6)
    assert len(m) == 1
    assert m.points.dtype == np.float64 and m.points.shape == (8, 3)
    assert m.cells.dtype == np.uint32 and m.cells.shape == (1, 8)
    np.testing.assert_array_equal(m.points, pts)
    np.testing.assert_array_equal(m.cells, cells)
    # Views, not copies: two reads share the kernel's memory.
    assert np.shares_memory(m.points, m.points) and np.shares_memory(m.cells, m.cells)
    assert not m.cells.flags.writeable
    # Points are writable in place (geometry only): the scaled Jacobian sees the edit.
    m.points[6] = (0.5, 0.5, 1.0)
    assert m.points[6, 0] == 0.5
    assert hexdual.scaled_jacobians(m)[0] < 1.0


def test_views_keep_the_mesh_alive():
    pts = hexdual.grid_box(3, 1, 1).points
    # The Mesh is gone from Python; the view holds it.
    assert pts.shape == (16, 3) and pts[-1].tolist() == [3.0, 1.0, 1.0]


def test_cells_of_other_integer_types_are_range_checked():
    pts, cells = unit_cube()
    assert hexdual.Mesh(pts, cells.astype(np.int64)).n_hexes == 1
    bad = cells.astype(np.int64)
    bad[0, 3] = -1
    with pytest.raises(ValueError, match="corner 3: vertex id -1"):
        hexdual.Mesh(pts, bad)
    with pytest.raises(ValueError, match=r"\(m, 8\)"):
        hexdual.Mesh(pts, cells[:, :7])
    with pytest.raises(ValueError, match=r"\(n, 3\)"):
        hexdual.Mesh(pts[:, :2], cells)
    with pytest.raises(TypeError):
        hexdual.Mesh(pts, cells.astype(float))


@pytest.mark.parametrize("edit, kind", [
    (lambda c: c.__setitem__((0, 7), 0), "repeated_node"),
    (lambda c: c.__setitem__((0, 7), 9), "id_out_of_range"),
])
def test_topology_errors_name_the_hex(edit, kind):
    pts, cells = unit_cube()
    cells = cells.copy()
    edit(cells)
    with pytest.raises(hexdual.TopologyError) as e:
        hexdual.Mesh(pts, cells)
    assert e.value.kind == kind and e.value.hex == 0
    assert "hex 0" in str(e.value)
    assert isinstance(e.value, hexdual.Error) and isinstance(e.value, RuntimeError)


def test_mirrored_neighbours_are_refused():
    # Two unit cubes sharing the face x=1; the second listed mirrored (corners 0<->1 ...).
    m = hexdual.grid_box(2, 1, 1)
    cells = m.cells.copy()
    cells[1] = cells[1][[1, 0, 3, 2, 5, 4, 7, 6]]
    with pytest.raises(hexdual.TopologyError) as e:
        hexdual.Mesh(m.points, cells)
    assert e.value.kind == "inconsistent_orientation"


def test_grid_box_numbering_and_ijk():
    m = hexdual.grid_box(3, 2, 1)
    # (nx+1)(ny+1)(nz+1) = 4*3*2 vertices; vertex (i,j,k) = i + 4*(j + 3*k) sits at (i,j,k).
    assert m.n_vertices == 24 and m.n_hexes == 6
    i, j, k = 2, 1, 1
    assert m.points[i + 4 * (j + 3 * k)].tolist() == [2, 1, 1]
    ijk = m.cell_data["ijk"]
    assert ijk.dtype == np.int32 and ijk.shape == (6, 3)
    # hex (i,j,k) = i + 3*(j + 2*k)
    assert ijk[1 + 3 * 1].tolist() == [1, 1, 0]
    # VTK order: corner 1 along +i, 3 along +j, 4 along +k.
    c = m.cells[0]
    p = m.points
    assert (p[c[1]] - p[c[0]]).tolist() == [1, 0, 0]
    assert (p[c[3]] - p[c[0]]).tolist() == [0, 1, 0]
    assert (p[c[4]] - p[c[0]]).tolist() == [0, 0, 1]
    assert m.info() == cli_json("info", write_tmp(m, "grid.vtk"))


def test_grid_box_extent_spacing_origin():
    m = hexdual.grid_box(2, 2, 2, extent=(1, 2, 4), origin=(1, 1, 1))
    assert m.info()["bbox"] == [[1, 1, 1], [2, 3, 5]]
    m = hexdual.grid_box(2, 1, 1, spacing=(0.5, 1, 1))
    assert m.info()["bbox"] == [[0, 0, 0], [1, 1, 1]]
    with pytest.raises(ValueError):
        hexdual.grid_box(2, 2, 2, extent=(1, 1, 1), spacing=(1, 1, 1))
    with pytest.raises(hexdual.Error):
        hexdual.grid_box(0, 2, 2)


_tmp_counter = [0]


def write_tmp(m, name, **kw):
    import tempfile
    d = tempfile.mkdtemp(prefix="hexdual-pytest-")
    _tmp_counter[0] += 1
    p = os.path.join(d, name)
    hexdual.write(m, p, **kw)
    return p


def test_cell_and_point_data():
    m = hexdual.grid_box(2, 1, 1)
    m.set_cell_data("level", [3, 4])
    m.set_cell_data("vec", np.array([[1.5, 2, 3], [4, 5, 6]]))
    m.set_point_data("h", np.arange(12) * 0.5)
    cd = m.cell_data
    assert cd["level"].dtype == np.int32 and cd["level"].tolist() == [3, 4]
    assert cd["vec"].dtype == np.float64 and cd["vec"].shape == (2, 3)
    assert m.point_data["h"][3] == 1.5
    m.remove_cell_data("vec")
    assert "vec" not in m.cell_data
    with pytest.raises(ValueError, match="2 rows"):
        m.set_cell_data("bad", [1, 2, 3])
    with pytest.raises(ValueError, match="int32"):
        m.set_cell_data("big", [2**40, 0])
    # Given at construction
    m2 = hexdual.Mesh(m.points, m.cells, cell_data={"level": [7, 8]}, point_data={"h": np.zeros(12)})
    assert m2.cell_data["level"].tolist() == [7, 8]


WRITE_CASES = [
    ("a.vtk", {}), ("a.vtk", {"binary": True}), ("a.vtk", {"vtk_version": "4.2"}),
    ("a.vtk", {"vtk_version": "5.1", "binary": True}), ("a.vtu", {}),
    ("a.vtu", {"binary": True}), ("a.vtu", {"binary": True, "compress": True}),
    ("a.vtu", {"binary": True, "vtu_binary": "inline"}), ("a.vtu", {"binary": True, "vtu_binary": "appended_base64"}),
    ("a.mesh", {}), ("a.msh", {"format": "msh2"}), ("a.msh", {}), ("a.ovm", {}),
]


@pytest.mark.parametrize("name, kw", WRITE_CASES)
def test_write_read_round_trip(name, kw):
    m = hexdual.grid_box(3, 2, 2)
    m.points[5] += (0.1, 0.2, 0.3)  # non-integer coordinates
    sj = hexdual.store_scaled_jacobian(m)
    p = write_tmp(m, name, **kw)
    back = hexdual.read(p)
    np.testing.assert_array_equal(back.points, m.points)
    np.testing.assert_array_equal(back.cells, m.cells)
    if not name.endswith(".mesh"):  # MEDIT carries only medit_ref
        np.testing.assert_array_equal(back.cell_data["scaled_jacobian"], sj)
        np.testing.assert_array_equal(back.cell_data["ijk"], m.cell_data["ijk"])
    raw = hexdual.read_raw(p)
    np.testing.assert_array_equal(raw["cells"], m.cells)
    assert set(raw["cell_data"]) == set(back.cell_data)


def test_read_fixtures_agree_with_the_cli():
    for f in ("two_hex_42.vtk", "two_hex_51.vtk", "two_hex_ascii.vtu", "two_hex_appended_zlib.vtu",
              "two_hex.mesh", "two_hex_22.msh", "two_hex_41.msh", "two_hex.ovm"):
        p = os.path.join(DATA, "io", f)
        # The CLI's info adds the read's notes (two_hex.mesh's quads and edges); Mesh.info() has none.
        cli_info = {k: v for k, v in cli_json("info", p).items() if k != "notes"}
        assert hexdual.read(p).info() == cli_info, f


def test_read_errors():
    with pytest.raises(hexdual.ParseError) as e:
        hexdual.read("/nonexistent/x.vtk")
    assert e.value.file == "/nonexistent/x.vtk" and e.value.line == 0
    with pytest.raises(hexdual.Error, match="unknown mesh format|extension"):
        hexdual.read("x.stl")
    with pytest.raises(hexdual.Error, match="unknown mesh format"):
        hexdual.read(os.path.join(DATA, "io", "two_hex_42.vtk"), format="stl")
    # A file the kernel refuses: read raises, read_raw gives the cells.
    p = os.path.join(DATA, "io", "face_used_three_times.vtu")
    with pytest.raises(hexdual.TopologyError) as e:
        hexdual.read(p)
    assert e.value.kind == "face_over_shared" and p in str(e.value)
    assert hexdual.read_raw(p)["cells"].shape[0] == 3


def test_truncated_file_names_file_and_line(tmp_path):
    src = open(os.path.join(DATA, "io", "two_hex_42.vtk")).read().splitlines()
    p = tmp_path / "cut.vtk"
    p.write_text("\n".join(src[:12]) + "\n")  # stops inside POINTS
    with pytest.raises(hexdual.ParseError) as e:
        hexdual.read(str(p))
    assert e.value.file == str(p) and e.value.line > 0
    assert str(e.value).startswith("%s:%d: " % (p, e.value.line))
    # The CLI says the same.
    r = cli("info", p)
    assert r.returncode == 1 and str(e.value) in r.stderr


def test_write_errors_leave_no_file(tmp_path):
    m = hexdual.grid_box(1, 1, 1)
    with pytest.raises(hexdual.Error, match="5.1"):
        hexdual.write(m, str(tmp_path / "x.vtk"), vtk_version="9.9")
    with pytest.raises(ValueError, match="vtu_binary"):
        hexdual.write(m, str(tmp_path / "x.vtu"), binary=True, vtu_binary="zip")
    with pytest.raises(hexdual.Error):
        hexdual.write(m, str(tmp_path / "nodir" / "x.vtk"))
    assert os.listdir(tmp_path) == []


def test_node_tables_match_the_readme():
    # docs/thesis.md: the three-concave table has coordinates for 177 of its 200 hexes, and over
    # those Ave 0.1596, Min 0.0000, Max 0.9198; valid ball (24 sheets, 144 chords).
    p = os.path.join(EXAMPLES, "thesis-three-concave-template.txt")
    t = hexdual.read_node_table(p)
    assert t.mesh.n_hexes == 200 and len(t.complete) == 177
    q = hexdual.quality_table(t.mesh, subset=t.complete)
    assert q["elements"] == 177
    assert round(q["ave"], 4) == 0.1596 and round(q["min"], 4) == 0.0 and round(q["max"], 4) == 0.9198
    cq = cli_json("quality", p)
    assert q["elements"] == cq["elements"] and math.isclose(q["ave"], cq["ave"], rel_tol=1e-9)
    # read() of a .txt gives the table's mesh
    assert hexdual.read(p).n_hexes == 200
    d = hexdual.compute_dual(t.mesh)
    assert (d.n_sheets, d.n_chords) == (24, 144)


def test_node_table_errors(tmp_path):
    p = tmp_path / "bad.txt"
    p.write_text("nodes 2\n1 0 0 0\n1 1 1 1\nhexes 0\n")
    with pytest.raises(hexdual.ParseError) as e:
        hexdual.read_node_table(str(p))
    assert e.value.line == 3


def test_dem_and_terrain_grid(tmp_path):
    p = os.path.join(EXAMPLES, "jacksboro_fault_dem.asc")
    dem = hexdual.read_dem(p)
    # The header: 403 columns, 344 rows; geographic (degrees).
    assert (dem.ncols, dem.nrows) == (403, 344) and dem.geographic
    assert dem.z.shape == (344, 403)
    # z row 0 is the file's last row.
    last = open(p).read().split("\n")
    rows = [l for l in last if l.strip() and l.split()[0][0] in "-0123456789"]
    assert dem.z[0, :5].tolist() == [float(v) for v in rows[-1].split()[:5]]
    t = hexdual.grid_dem(dem, columns=(40, 34), layers=10)
    assert t.mesh.n_hexes == 40 * 34 * 10 and t.mesh.n_vertices == 41 * 35 * 11
    assert t.geographic and t.mesh.info()["structured"] == [40, 34, 10]
    out = str(tmp_path / "dem.vtu")  # not a fixed /tmp name: two test runs at once would share it
    ref = cli_json("grid", "--dem", p, "--columns", "40x34", "--layers", "10", "-o", out)
    assert ref["hexes"] == t.mesh.n_hexes and math.isclose(ref["zmin"], t.zmin) and math.isclose(ref["base"], t.base)
    np.testing.assert_array_equal(hexdual.read(out).points, t.mesh.points)
    assert hexdual.grid_dem(p, columns=(4, 4), layers=2).mesh.n_hexes == 32
    with pytest.raises(hexdual.Error):
        hexdual.grid_dem(dem, columns=(0, 4), layers=2)
    with pytest.raises(hexdual.ParseError) as e:
        hexdual.read_dem(os.path.join(DATA, "dem", "short_row.asc"))
    assert e.value.line > 0


def test_scaled_jacobian_by_hand():
    pts, _ = unit_cube()
    assert hexdual.scaled_jacobian(pts) == 1.0
    # Move corner 6 (1,1,1) to (1,1,0.5): at corner 6 the edges to 5 (0,-1,0.5),
    # 7 (-1,0,0.5), 2 (0,0,-0.5); Verdict's corner determinant is the minimum ...
    # Independent check: compute Verdict's nine determinants here.
    p = pts.copy()
    p[6] = (1, 1, 0.5)
    corners = [(0, 1, 3, 4), (1, 2, 0, 5), (2, 3, 1, 6), (3, 0, 2, 7),
               (4, 7, 5, 0), (5, 4, 6, 1), (6, 5, 7, 2), (7, 6, 4, 3)]
    vals = []
    for c, a, b, d in corners:
        u, v, w = p[a] - p[c], p[b] - p[c], p[d] - p[c]
        vals.append(np.dot(u, np.cross(v, w)) / (np.linalg.norm(u) * np.linalg.norm(v) * np.linalg.norm(w)))
    x1 = (p[1] - p[0]) + (p[2] - p[3]) + (p[5] - p[4]) + (p[6] - p[7])
    x2 = (p[3] - p[0]) + (p[2] - p[1]) + (p[7] - p[4]) + (p[6] - p[5])
    x3 = (p[4] - p[0]) + (p[5] - p[1]) + (p[6] - p[2]) + (p[7] - p[3])
    vals.append(np.dot(x1, np.cross(x2, x3)) / (np.linalg.norm(x1) * np.linalg.norm(x2) * np.linalg.norm(x3)))
    assert math.isclose(hexdual.scaled_jacobian(p), min(vals), rel_tol=1e-12)
    p[0] = p[1]  # a zero-length edge: Verdict's 1e30
    assert hexdual.scaled_jacobian(p) == 1e30
    p[0] = (math.nan, 0, 0)
    assert math.isnan(hexdual.scaled_jacobian(p))
    with pytest.raises(ValueError):
        hexdual.scaled_jacobian(pts[:7])


def test_quality_table_and_histogram_against_numpy():
    t = hexdual.grid_dem(os.path.join(EXAMPLES, "jacksboro_fault_dem.asc"), columns=(20, 17), layers=5)
    sj = hexdual.scaled_jacobians(t.mesh)
    assert sj.shape == (t.mesh.n_hexes,)
    q = hexdual.quality_table(t.mesh)
    assert q["elements"] == 1700
    assert math.isclose(q["ave"], sj.mean(), rel_tol=1e-12)
    assert math.isclose(q["std"], sj.std(ddof=1), rel_tol=1e-9)
    assert q["min"] == sj.min() and q["max"] == sj.max() and q["inverted"] == int((sj < 0).sum())
    assert hexdual.quality_table(sj) == q
    h = hexdual.quality_histogram(t.mesh, bins=10)
    counts, _ = np.histogram(sj, bins=10, range=(-1, 1))
    np.testing.assert_array_equal(h["counts"], counts)
    assert h["below"] == 0 and h["above"] == 0
    assert hexdual.format_quality_table(q).splitlines()[0].startswith("# Elements")
    p = write_tmp(t.mesh, "dem.vtu")
    ref = cli_json("quality", p, "--histogram", "--bins", "10")
    assert ref["histogram"]["counts"] == h["counts"].tolist()
    assert hexdual.format_histogram(h) in cli("quality", p, "--histogram", "--bins", "10").stdout
    with pytest.raises(ValueError):
        hexdual.quality_histogram(sj, bins=0)
    with pytest.raises(ValueError):
        hexdual.quality_table(t.mesh, subset=[10**6])


def test_assign_structured_ijk():
    m = hexdual.grid_box(3, 2, 1)
    m.remove_cell_data("ijk")
    assert hexdual.assign_structured_ijk(m) == (3, 2, 1)
    assert m.cell_data["ijk"][5].tolist() == [2, 1, 0]
    t = hexdual.read_node_table(os.path.join(EXAMPLES, "thesis-two-concave-template.txt"))
    assert hexdual.assign_structured_ijk(t.mesh) is None


def test_neighbours_and_copy():
    m = hexdual.grid_box(2, 1, 1)
    n = m.neighbours()
    # hex 0's x+ face (local face 1) touches hex 1; its x- face is boundary.
    assert n[0, 1] == 1 and n[0, 0] == -1 and n[1, 0] == 0
    c = m.copy()
    c.points[0] = (9, 9, 9)
    assert m.points[0].tolist() == [0, 0, 0]


def test_help_says_what_the_header_says():
    # The contracts of the C++ headers, in the docstrings.
    assert "Verdict" in hexdual.scaled_jacobian.__doc__
    assert "temporary file" in hexdual.write.__doc__
    assert "TopologyError" in hexdual.Mesh.__doc__
    assert "FILE:LINE" in hexdual.ParseError.__doc__
    for name in ("read", "read_raw", "write", "grid_box", "grid_dem", "read_dem", "read_node_table",
                 "scaled_jacobians", "quality_table", "quality_histogram", "compute_dual", "check_conformity",
                 "pillow", "dice", "extract_sheet", "collapse_chord", "sheet_surface", "boundary_surface"):
        assert len(getattr(hexdual, name).__doc__) > 80, name


def test_the_python_example_runs(tmp_path):
    # tools/examples/python_example.py: a 3x3x3 grid (9 sheets, 27 chords), its centre hex
    # pillowed (6 new hexes, a closed sheet of 8 edges, 6 hexes: a sphere, euler 2).
    import subprocess
    import sys
    from conftest import ROOT
    out = tmp_path / "p.vtu"
    r = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "examples", "python_example.py"), str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "sheets: 9 chords: 27" in r.stdout and "after pillowing: 33 hexes" in r.stdout
    assert "'euler': 2" in r.stdout and "conforming: True" in r.stdout
    assert hexdual.read(str(out)).n_hexes == 33


def test_dem_fields_and_sampling():
    # tiny.asc: 3 x 2 cells of 10 m, rows north to south "1 2 3" / "4 5 16", so the cell
    # centres (5,5), (15,5), (25,5) hold 4, 5, 16 and (5,15), (15,15), (25,15) hold 1, 2, 3.
    g = hexdual.read_dem(os.path.join(DATA, "dem", "tiny.asc"))
    assert (g.ncols, g.nrows, g.cellsize, g.xll, g.yll, g.nodata) == (3, 2, 10.0, 0.0, 0.0, -9999.0)
    assert g.z.tolist() == [[4, 5, 16], [1, 2, 3]] and not g.geographic and g.geographic_reason == ""
    assert g.sample(15, 5) == 5.0
    assert g.sample(10, 10) == (4 + 5 + 1 + 2) / 4  # bilinear between four centres
    assert g.sample(-100, 5) == 4.0                  # clamped to the outer centres
    # nodata.asc: "10 X 30 / X X X / 70 X 90": 5 cells filled, the centre the mean 50.
    n = hexdual.read_dem(os.path.join(DATA, "dem", "nodata.asc"))
    assert n.nodata_filled == 5 and n.z[1, 1] == 50.0
    j = hexdual.read_dem(os.path.join(EXAMPLES, "jacksboro_fault_dem.asc"))
    assert (j.xll, j.yll, j.cellsize) == (-84.41375, 36.44625, 0.0008333333)
    assert j.geographic and j.geographic_reason == "header ranges"


def test_terrain_grid_fields_agree_with_the_cli(tmp_path):
    p = os.path.join(EXAMPLES, "jacksboro_fault_dem.asc")
    t = hexdual.grid_dem(p, columns=(8, 6), layers=3, depth=100.0)
    ref = cli_json("grid", "--dem", p, "--columns", "8x6", "--layers", "3", "--depth", "100", "-o", tmp_path / "t.vtu")
    assert math.isclose(t.centre_latitude, ref["centre_latitude"], abs_tol=1e-9)
    assert [t.metres_per_degree_x, t.metres_per_degree_y] == pytest.approx(ref["metres_per_degree"], rel=1e-9)
    assert (t.zmin, t.zmax, t.depth) == (ref["zmin"], ref["zmax"], 100.0) and t.base == ref["zmin"] - 100.0
    # The extent is the DEM's in degrees times the metres per degree.
    d = hexdual.read_dem(p)
    assert t.extent_x == pytest.approx(d.ncols * d.cellsize * t.metres_per_degree_x, rel=1e-12)
    assert t.extent_y == pytest.approx(d.nrows * d.cellsize * t.metres_per_degree_y, rel=1e-12)
    assert t.mesh.info()["bbox"][1][:2] == pytest.approx([t.extent_x, t.extent_y], rel=1e-9)


def test_formats_tuple_names_every_writable_format(tmp_path):
    m = hexdual.grid_box(2, 1, 1)
    for f in hexdual.FORMATS:
        p = str(tmp_path / ("m." + f))
        hexdual.write(m, p, format=f)
        assert hexdual.read(p, format=f).n_hexes == 2, f


def test_node_table_fields():
    # README / tools/examples/README.md: 31 of the three-concave table's 369 nodes and 42 of
    # the two-concave's 54 have no coordinates; the printed node order is already consistent
    # (node_table.hpp), so nothing is flipped.
    t = hexdual.read_node_table(os.path.join(EXAMPLES, "thesis-three-concave-template.txt"))
    assert t.mesh.n_vertices == 369 and t.nodes_without_coordinates == 31
    assert t.flipped_hexes == 0 and not t.flipped_globally
    t = hexdual.read_node_table(os.path.join(EXAMPLES, "thesis-two-concave-template.txt"))
    assert (t.mesh.n_vertices, t.nodes_without_coordinates, len(t.complete)) == (54, 42, 0)


def test_remove_point_data():
    m = hexdual.grid_box(1, 1, 1)
    m.set_point_data("h", np.zeros(8))
    m.remove_point_data("h")
    assert m.point_data == {}


def test_memory_retention_follows_the_peak_and_can_be_given_back():
    # A 120^3 grid's kernel arrays are big arrays (2 MiB and more): its cells alone are
    # 1,728,000 hexes x 8 corners x 4 bytes = 55.3 MB.
    hexdual.set_memory_retention_limit(0)
    assert hexdual.memory()["retained"] == 0
    hexdual.retain_memory_up_to_peak()
    start = hexdual.memory()
    assert start["follows_peak"] and start["peak"] == start["in_use"]
    m = hexdual.grid_box(120, 120, 120)
    held = hexdual.memory()
    assert held["in_use"] > start["in_use"] + 55_000_000
    assert held["peak"] >= held["in_use"]
    del m
    after = hexdual.memory()
    # Released, kept: in use back where it was, what was freed kept (the floor, 2 GiB,
    # holds it all), within the rule's bound.
    assert after["in_use"] == start["in_use"]
    assert after["retained"] >= held["in_use"] - start["in_use"]
    assert after["retained"] <= after["limit"] == min(after["cap"], max(after["floor"], after["peak"]))
    # release_retained_memory: the kept blocks back, the rule (and its limit) unchanged.
    limit = after["limit"]
    hexdual.release_retained_memory()
    released = hexdual.memory()
    assert released["retained"] == 0 and released["follows_peak"] and released["limit"] == limit
    m = hexdual.grid_box(120, 120, 120)
    del m
    assert hexdual.memory()["retained"] >= held["in_use"] - start["in_use"]  # kept again
    hexdual.set_memory_retention_limit(0)
    assert hexdual.memory()["retained"] == 0 and not hexdual.memory()["follows_peak"]
    hexdual.retain_memory_up_to_peak()
    assert hexdual.memory()["follows_peak"]
