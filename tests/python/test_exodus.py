"""Exodus II with the other tools (issue 23 item 3): VTK's vtkExodusIIReader and meshio
read what hexdual writes, and hexdual reads what meshio, vtkExodusIIWriter and the Exodus
library itself write. The source file with side sets and node sets is written here through
the reference library (libexoIIv2c, by ctypes), not by hexdual; every count below comes from
the 2x2x2 grid's construction: 27 nodes, 8 hexes in two blocks of 4, the bottom (z = 0)
as 4 faces and 9 nodes."""
import ctypes
import ctypes.util

import numpy as np
import pytest

import hexdual
from conftest import cli, cli_json, require

EX_ELEM_BLOCK, EX_NODE_SET, EX_SIDE_SET = 1, 2, 3
EX_CLOBBER, EX_ALL_INT64_API = 0x0008, 0x1E000


def grid():
    """The 2x2x2 grid of cell size 0.5: points (x fastest), hexes in VTK order (0-based)."""
    pts = np.array([[i, j, k] for k in range(3) for j in range(3) for i in range(3)], float) * 0.5
    n = lambda i, j, k: i + 3 * j + 9 * k
    hexes = [[n(a, b, c), n(a + 1, b, c), n(a + 1, b + 1, c), n(a, b + 1, c),
              n(a, b, c + 1), n(a + 1, b, c + 1), n(a + 1, b + 1, c + 1), n(a, b + 1, c + 1)]
             for c in range(2) for b in range(2) for a in range(2)]
    return pts, np.array(hexes)


def exodus_library():
    name = ctypes.util.find_library("exoIIv2c") or "libexoIIv2c.so"
    try:
        return ctypes.CDLL(name)
    except OSError:
        pytest.fail("the Exodus library (libexodusii-dev) is not installed")


def write_with_library(path):
    """The grid as Cubit would write it through the library: blocks 1 "lower" (z < 0.5) and 2 "upper", side
    set 10 "bottom" = side 5 (nodes 1,4,3,2: z-) of the 4 lower hexes, node set 20
    "bottom_nodes" = the 9 nodes at z = 0."""
    ex = exodus_library()
    i64 = ctypes.c_int64
    arr = lambda v, t=i64: (t * len(v))(*v)
    pts, hexes = grid()
    cpu, io = ctypes.c_int(8), ctypes.c_int(8)
    ex.ex_create_int.restype = ctypes.c_int
    exoid = ex.ex_create_int(str(path).encode(), EX_CLOBBER | EX_ALL_INT64_API, ctypes.byref(cpu), ctypes.byref(io), 602)
    assert exoid >= 0
    assert ex.ex_put_init(exoid, b"library", i64(3), i64(27), i64(8), i64(2), i64(1), i64(1)) >= 0
    assert ex.ex_put_coord(exoid, arr(pts[:, 0], ctypes.c_double), arr(pts[:, 1], ctypes.c_double),
                           arr(pts[:, 2], ctypes.c_double)) >= 0
    for b, rows in ((1, hexes[:4]), (2, hexes[4:])):
        assert ex.ex_put_block(exoid, EX_ELEM_BLOCK, i64(b), b"HEX8", i64(4), i64(8), i64(0), i64(0), i64(0)) >= 0
        assert ex.ex_put_conn(exoid, EX_ELEM_BLOCK, i64(b), arr((rows + 1).ravel().tolist()), None, None) >= 0
        assert ex.ex_put_name(exoid, EX_ELEM_BLOCK, i64(b), b"lower" if b == 1 else b"upper") >= 0
    assert ex.ex_put_set_param(exoid, EX_SIDE_SET, i64(10), i64(4), i64(0)) >= 0
    assert ex.ex_put_set(exoid, EX_SIDE_SET, i64(10), arr([1, 2, 3, 4]), arr([5, 5, 5, 5])) >= 0
    assert ex.ex_put_name(exoid, EX_SIDE_SET, i64(10), b"bottom") >= 0
    bottom = [v + 1 for v in range(9)]
    assert ex.ex_put_set_param(exoid, EX_NODE_SET, i64(20), i64(9), i64(0)) >= 0
    assert ex.ex_put_set(exoid, EX_NODE_SET, i64(20), arr(bottom), None) >= 0
    assert ex.ex_put_name(exoid, EX_NODE_SET, i64(20), b"bottom_nodes") >= 0
    assert ex.ex_close(exoid) >= 0


def vtk_read(vtk, path):
    """vtkExodusIIReader with every block and set on: {kind: [(id, name, points, cells, z values)]}."""
    r = vtk.vtkExodusIIReader()
    r.SetFileName(str(path))
    r.UpdateInformation()
    kinds = {"blocks": r.ELEM_BLOCK, "side_sets": r.SIDE_SET, "node_sets": r.NODE_SET}
    for t in kinds.values():
        for i in range(r.GetNumberOfObjects(t)):
            r.SetObjectStatus(t, i, 1)
    r.Update()
    out = {k: [] for k in kinds}
    ids = {k: {r.GetObjectName(t, i): r.GetObjectId(t, i) for i in range(r.GetNumberOfObjects(t))} for k, t in kinds.items()}
    it = r.GetOutput().NewIterator()
    it.InitTraversal()
    while not it.IsDoneWithTraversal():
        name = it.GetCurrentMetaData().Get(vtk.vtkCompositeDataSet.NAME())
        d = it.GetCurrentDataObject()
        z = {round(d.GetPoint(p)[2], 12) for p in range(d.GetNumberOfPoints())}
        for k in kinds:
            if name in ids[k]:
                out[k].append((ids[k][name], name, d.GetNumberOfPoints(), d.GetNumberOfCells(), z))
        it.GoToNextItem()
    return out


def test_vtk_reads_what_we_write(tmp_path):
    vtk = require("vtk")
    src, ours = tmp_path / "library.exo", tmp_path / "ours.exo"
    write_with_library(src)
    assert cli("convert", src, ours).returncode == 0
    got = vtk_read(vtk, ours)
    # Two blocks of 4 hexes (18 points each: 2 layers of 9), ids 1 and 2.
    assert sorted((b[0], b[2], b[3]) for b in got["blocks"]) == [(1, 18, 4), (2, 18, 4)]
    # Their names, read from the library's file and written back by ours.
    assert sorted((b[0], b[1]) for b in got["blocks"]) == [(1, "lower"), (2, "upper")]
    # The side set: 4 quads, all at z = 0 (side 5 of the lower hexes is their bottom).
    assert [(s[0], s[1], s[3], s[4]) for s in got["side_sets"]] == [(10, "bottom", 4, {0.0})]
    assert [(s[0], s[1], s[2], s[4]) for s in got["node_sets"]] == [(20, "bottom_nodes", 9, {0.0})]


def test_meshio_reads_what_we_write(tmp_path):
    meshio = require("meshio")
    require("netCDF4")
    src, ours = tmp_path / "library.exo", tmp_path / "ours.exo"
    write_with_library(src)
    assert cli("convert", src, ours).returncode == 0
    m = meshio.read(str(ours))
    pts, hexes = grid()
    assert np.array_equal(m.points, pts)  # exactly, in the file's order
    cells = np.vstack([c.data for c in m.cells if c.type == "hexahedron"])
    assert np.array_equal(cells, hexes)
    assert {k: sorted(v.tolist()) for k, v in m.point_sets.items()} == {"bottom_nodes": list(range(9))}


def test_we_read_what_meshio_writes(tmp_path):
    meshio = require("meshio")
    require("netCDF4")
    pts, hexes = grid()
    p = tmp_path / "meshio.exo"
    meshio.write(str(p), meshio.Mesh(pts, [("hexahedron", hexes)], point_sets={"bottom": np.arange(9)}))
    m = hexdual.read(str(p))
    assert m.n_hexes == 8 and m.n_vertices == 27
    assert np.array_equal(np.asarray(m.points), pts)
    assert np.array_equal(np.asarray(m.cells), hexes)
    # meshio's node set (its id 0) survives our writer: VTK sees it with its 9 nodes.
    vtk = require("vtk")
    ours = tmp_path / "ours.exo"
    assert cli("convert", p, ours).returncode == 0
    assert [(s[1], s[2]) for s in vtk_read(vtk, ours)["node_sets"]] == [("bottom", 9)]


def test_we_read_what_vtk_writes(tmp_path):
    vtk = require("vtk")
    pts, hexes = grid()
    g = vtk.vtkUnstructuredGrid()
    points = vtk.vtkPoints()
    for q in pts:
        points.InsertNextPoint(*q)
    g.SetPoints(points)
    for h in hexes:
        ids = vtk.vtkIdList()
        for v in h:
            ids.InsertNextId(int(v))
        g.InsertNextCell(vtk.VTK_HEXAHEDRON, ids)
    block = vtk.vtkIntArray()
    block.SetName("ElementBlockIds")
    for c in range(8):
        block.InsertNextValue(1 if c < 4 else 2)
    g.GetCellData().AddArray(block)
    p = tmp_path / "vtk.exo"
    w = vtk.vtkExodusIIWriter()
    w.SetFileName(str(p))
    w.SetInputData(g)
    w.WriteAllTimeStepsOff()
    w.Write()
    m = hexdual.read(str(p))
    assert m.n_hexes == 8 and m.n_vertices == 27
    # vtkExodusIIWriter keeps the points and writes block 1's hexes, then block 2's.
    assert sorted(map(tuple, np.asarray(m.points).tolist())) == sorted(map(tuple, pts.tolist()))
    assert sorted(np.asarray(m.cell_data["exodus_block"]).tolist()) == [1] * 4 + [2] * 4


def test_library_file_through_every_format(tmp_path):
    """The library's file read by hexdual and written in every other format and back to
    Exodus: the same points and hexes each way (side and node sets: item 1's readers)."""
    src = tmp_path / "library.exo"
    write_with_library(src)
    ref = hexdual.read(str(src))
    pts, hexes = grid()
    assert np.array_equal(np.asarray(ref.points), pts) and np.array_equal(np.asarray(ref.cells), hexes)
    for ext in ("vtk", "vtu", "mesh", "msh", "ovm"):
        mid, back = tmp_path / ("m." + ext), tmp_path / ("back_" + ext + ".exo")
        assert cli("convert", src, mid).returncode == 0, ext
        assert cli("convert", mid, back).returncode == 0, ext
        m = hexdual.read(str(back))
        assert np.array_equal(np.asarray(m.points), pts), ext
        assert np.array_equal(np.asarray(m.cells), hexes), ext


def test_bad_exodus_files_are_one_line_errors(tmp_path):
    text = tmp_path / "text.exo"
    text.write_text("not a mesh\n")
    r = cli("info", text)
    assert r.returncode == 1
    assert r.stderr.strip().endswith("text.exo: not an Exodus II file: it is neither NetCDF nor HDF5 (netCDF-4) by its first bytes")
    src = tmp_path / "library.exo"
    write_with_library(src)
    cut = tmp_path / "cut.exo"
    cut.write_bytes(src.read_bytes()[: src.stat().st_size // 2])
    r = cli("info", cut)
    assert r.returncode == 1 and r.stderr.count("\n") == 1 and "cut.exo:" in r.stderr


def test_block_names_and_sets_in_read_and_read_raw(tmp_path):
    src = tmp_path / "library.exo"
    write_with_library(src)
    m = hexdual.read(str(src))
    assert m.block_names == {1: "lower", 2: "upper"}
    raw = hexdual.read_raw(str(src))
    assert raw["block_names"] == {1: "lower", 2: "upper"}
    # read_raw's sets are read()'s: side 5 of elements 1-4 and nodes 1-9 (1-based in the file).
    assert [(s["id"], s["name"], s["faces"].tolist()) for s in raw["side_sets"]] == \
        [(10, "bottom", [[0, 4], [1, 4], [2, 4], [3, 4]])]
    assert [(s["id"], s["name"], s["vertices"].tolist()) for s in raw["node_sets"]] == \
        [(20, "bottom_nodes", list(range(9)))]
    assert [(s["id"], s["faces"].tolist()) for s in m.side_sets] == [(s["id"], s["faces"].tolist()) for s in raw["side_sets"]]
    assert raw["notes"] == []


def grid_side_quads():
    """The 2x2x2 grid's 4 quads at z = 0 and its 4 at x = 0, each as 4 point ids (0-based)."""
    n = lambda i, j, k: i + 3 * j + 9 * k
    bottom = [[n(a, b, 0), n(a, b + 1, 0), n(a + 1, b + 1, 0), n(a + 1, b, 0)] for b in range(2) for a in range(2)]
    west = [[n(0, a, b), n(0, a, b + 1), n(0, a + 1, b + 1), n(0, a + 1, b)] for b in range(2) for a in range(2)]
    return np.array(bottom), np.array(west)


def test_meshio_hexes_and_quads_become_side_sets(tmp_path):
    """meshio writes each cell block as an element block, ids 0, 1, 2 in order: the quad
    blocks are boundary faces, so they become side sets 1 (z = 0) and 2 (x = 0)."""
    meshio = require("meshio")
    require("netCDF4")
    pts, hexes = grid()
    bottom, west = grid_side_quads()
    p = tmp_path / "mixed.exo"
    meshio.write(str(p), meshio.Mesh(pts, [("hexahedron", hexes), ("quad", bottom), ("quad", west)]))
    m, raw = hexdual.read(str(p)), hexdual.read_raw(str(p))
    assert raw["notes"] == ["8 quads became faces of 2 side sets"]
    points, cells = np.asarray(m.points), np.asarray(m.cells)
    corners = [[0, 4, 7, 3], [1, 2, 6, 5], [0, 1, 5, 4], [3, 7, 6, 2], [0, 3, 2, 1], [4, 5, 6, 7]]
    for sets in (m.side_sets, raw["side_sets"]):
        assert [s["id"] for s in sets] == [1, 2]
        for s, axis in zip(sets, (2, 0)):  # every corner of every face on its plane
            assert len(s["faces"]) == 4
            assert all(points[cells[h][c]][axis] == 0.0 for h, f in s["faces"] for c in corners[f])
    assert set(np.asarray(hexdual.read(str(p)).cell_data["exodus_block"]).tolist()) == {0}
    # Written back by us, as Exodus side sets (our writer writes no quad blocks): the same faces.
    ours = tmp_path / "ours.exo"
    assert cli("convert", p, ours).returncode == 0
    back = hexdual.read(str(ours))
    assert [(s["id"], len(s["faces"])) for s in back.side_sets] == [(1, 4), (2, 4)]


def test_meshio_hexes_and_a_tet_refused_or_dropped(tmp_path):
    meshio = require("meshio")
    require("netCDF4")
    pts, hexes = grid()
    p = tmp_path / "tet.exo"
    meshio.write(str(p), meshio.Mesh(pts, [("hexahedron", hexes), ("tetra", np.array([[0, 1, 3, 9]]))]))
    with pytest.raises(hexdual.ParseError, match="1 tetrahedron beside 8 hexahedra: hexdual reads all-hex meshes"):
        hexdual.read(str(p))
    assert hexdual.read(str(p), hexes_only=True).n_hexes == 8
    assert hexdual.read_raw(str(p), hexes_only=True)["notes"] == ["dropped 1 tetrahedron (--hexes-only)"]
    r = cli("info", p)
    assert r.returncode == 1 and "1 tetrahedron beside 8 hexahedra" in r.stderr
    r = cli("info", p, "--hexes-only")
    assert r.returncode == 0 and "dropped 1 tetrahedron (--hexes-only)" in r.stderr


def test_info_says_meshio_results_are_not_read(tmp_path):
    """meshio writes point data as Exodus nodal variables: info reads the mesh and says
    in a note (stderr, and --json "notes") that the variable is not read."""
    meshio = require("meshio")
    require("netCDF4")
    pts, hexes = grid()
    p = tmp_path / "results.exo"
    meshio.write(str(p), meshio.Mesh(pts, [("hexahedron", hexes)], point_data={"T": pts[:, 2]}))
    r = cli("info", p)
    assert r.returncode == 0
    assert "not read: 1 nodal variable" in r.stderr
    note = "not read: 1 nodal variable over 1 time step (hexdual reads the mesh, not results)"
    assert cli_json("info", p)["notes"] == ["%s: %s" % (p, note)]
    assert hexdual.read_raw(str(p))["notes"] == [note]
