"""Real clients: every file hexdual writes is read by the tool its users open it with -
VTK (legacy and XML readers), meshio (every format of ours it reads), Gmsh (its Python
API and its command line) - with points, cells and cell data equal; and files those tools
write are read by hexdual with the same.

Not covered: OpenVolumeMesh (.ovm) has no reader packaged in Debian; our own reader reads
it in test_core and tests/core."""
import os
import subprocess

import numpy as np
import pytest

import hexdual
from conftest import require, require_gmsh


def sample_mesh():
    """A 3x2x2 grid with moved points, int32 (ijk, 3 components) and float64
    (scaled_jacobian) cell data and float64 point data."""
    m = hexdual.grid_box(3, 2, 2)
    m.points[:] += 0.05 * np.sin(np.arange(m.points.size)).reshape(-1, 3)
    hexdual.store_scaled_jacobian(m)
    m.set_point_data("height", m.points[:, 2] * 2.0)
    return m


def same_as_sample(back, m, cell_data=("ijk", "scaled_jacobian"), point_data=("height",), exact=True):
    """exact=False for files another tool wrote as ASCII: VTK and meshio print about 11
    significant digits, so values agree to 1e-9 there (binary files are bit-exact)."""
    close = np.testing.assert_array_equal if exact else \
        (lambda a, b, err_msg="": np.testing.assert_allclose(a, b, rtol=0, atol=1e-9, err_msg=err_msg))
    close(back.points, m.points)
    np.testing.assert_array_equal(back.cells, m.cells)
    for k in cell_data:
        close(back.cell_data[k], m.cell_data[k], err_msg=k)
    for k in point_data:
        close(back.point_data[k], m.point_data[k], err_msg=k)


# ---------------------------------------------------------------- VTK

VTK_LEGACY = [dict(vtk_version=v, binary=b) for v in ("3.0", "4.2", "5.1") for b in (False, True)]
VTU = [dict()] + [dict(binary=True, vtu_binary=l, compress=c)
                  for l in ("inline", "appended_raw", "appended_base64") for c in (False, True)]


def vtk_grid_arrays(vtk, grid):
    from vtk.util.numpy_support import vtk_to_numpy
    pts = vtk_to_numpy(grid.GetPoints().GetData())
    cells = grid.GetCells()
    conn = vtk_to_numpy(cells.GetConnectivityArray()).reshape(-1, 8)
    types = vtk_to_numpy(grid.GetCellTypesArray())
    cd = grid.GetCellData()
    data = {cd.GetArrayName(i): vtk_to_numpy(cd.GetArray(i)) for i in range(cd.GetNumberOfArrays())}
    pd = grid.GetPointData()
    pdata = {pd.GetArrayName(i): vtk_to_numpy(pd.GetArray(i)) for i in range(pd.GetNumberOfArrays())}
    return pts, conn, types, data, pdata


@pytest.mark.parametrize("kw", VTK_LEGACY, ids=lambda k: "%s-%s" % (k["vtk_version"], "bin" if k["binary"] else "ascii"))
def test_vtk_reads_our_legacy_files(tmp_path, kw):
    vtk = require("vtk")
    m = sample_mesh()
    p = str(tmp_path / "m.vtk")
    hexdual.write(m, p, **kw)
    r = vtk.vtkUnstructuredGridReader()
    r.SetFileName(p)
    r.ReadAllScalarsOn()
    r.ReadAllVectorsOn()
    r.ReadAllFieldsOn()
    r.Update()
    pts, conn, types, data, pdata = vtk_grid_arrays(vtk, r.GetOutput())
    np.testing.assert_array_equal(pts, m.points)
    np.testing.assert_array_equal(conn, m.cells)
    assert np.all(types == 12)  # VTK_HEXAHEDRON
    np.testing.assert_array_equal(data["scaled_jacobian"].ravel(), m.cell_data["scaled_jacobian"])
    np.testing.assert_array_equal(data["ijk"].reshape(-1, 3), m.cell_data["ijk"])
    np.testing.assert_array_equal(pdata["height"].ravel(), m.point_data["height"])


@pytest.mark.parametrize("kw", VTU, ids=lambda k: "-".join("%s" % v for v in k.values()) or "ascii")
def test_vtk_reads_our_vtu_files(tmp_path, kw):
    vtk = require("vtk")
    m = sample_mesh()
    p = str(tmp_path / "m.vtu")
    hexdual.write(m, p, **kw)
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(p)
    r.Update()
    assert r.GetErrorCode() == 0
    pts, conn, types, data, pdata = vtk_grid_arrays(vtk, r.GetOutput())
    np.testing.assert_array_equal(pts, m.points)
    np.testing.assert_array_equal(conn, m.cells)
    assert np.all(types == 12)
    np.testing.assert_array_equal(data["scaled_jacobian"].ravel(), m.cell_data["scaled_jacobian"])
    np.testing.assert_array_equal(data["ijk"].reshape(-1, 3), m.cell_data["ijk"])
    np.testing.assert_array_equal(pdata["height"].ravel(), m.point_data["height"])


def vtk_grid_of(vtk, m):
    """The sample mesh as a vtkUnstructuredGrid built with VTK's own API."""
    from vtk.util.numpy_support import numpy_to_vtk
    g = vtk.vtkUnstructuredGrid()
    pts = vtk.vtkPoints()
    pts.SetData(numpy_to_vtk(m.points.copy(), deep=True))
    g.SetPoints(pts)
    for c in m.cells:
        g.InsertNextCell(12, 8, [int(v) for v in c])
    for name, vals in m.cell_data.items():
        a = numpy_to_vtk(np.ascontiguousarray(vals), deep=True)
        a.SetName(name)
        g.GetCellData().AddArray(a)
    a = numpy_to_vtk(m.point_data["height"].copy(), deep=True)
    a.SetName("height")
    g.GetPointData().AddArray(a)
    return g


VTK_WRITERS = [("legacy", "ascii", 42), ("legacy", "binary", 42), ("legacy", "ascii", 51), ("legacy", "binary", 51),
               ("xml", "ascii", None), ("xml", "binary", None), ("xml", "appended", "raw"),
               ("xml", "appended", "base64"), ("xml", "appended-zlib", "raw"), ("xml", "binary-zlib", None)]


@pytest.mark.parametrize("kind, mode, extra", VTK_WRITERS, ids=lambda x: str(x))
def test_we_read_what_vtk_writes(tmp_path, kind, mode, extra):
    vtk = require("vtk")
    m = sample_mesh()
    g = vtk_grid_of(vtk, m)
    if kind == "legacy":
        p = str(tmp_path / "v.vtk")
        w = vtk.vtkUnstructuredGridWriter()
        w.SetFileVersion(extra)
        w.SetFileTypeToBinary() if mode == "binary" else w.SetFileTypeToASCII()
    else:
        p = str(tmp_path / "v.vtu")
        w = vtk.vtkXMLUnstructuredGridWriter()
        w.SetCompressorTypeToZLib() if "zlib" in mode else w.SetCompressorTypeToNone()
        if mode == "ascii":
            w.SetDataModeToAscii()
        elif mode.startswith("binary"):
            w.SetDataModeToBinary()
        else:
            w.SetDataModeToAppended()
            w.SetEncodeAppendedData(extra == "base64")
    w.SetFileName(p)
    w.SetInputData(g)
    assert w.Write() == 1
    same_as_sample(hexdual.read(p), m, exact=mode != "ascii")


# ---------------------------------------------------------------- meshio

MESHIO_OURS = [("m.vtk", kw) for kw in VTK_LEGACY] + [("m.vtu", kw) for kw in VTU] + \
              [("m.mesh", {}), ("m.msh", dict(format="msh2")), ("m.msh", dict(format="msh4"))]


def meshio_cannot_read_vtk51_binary_cell_scalars(tmp_path):
    """meshio 5.0 (Debian 12) refuses VTK 5.1 binary files with CELL_DATA SCALARS of 3
    components, VTK's own as well as ours: a meshio limitation, shown on VTK's file."""
    vtk = require("vtk")
    meshio = require("meshio")
    g = vtk_grid_of(vtk, sample_mesh())
    g.GetCellData().SetActiveScalars("ijk")  # written as SCALARS ijk int 3, as ours
    g.GetPointData().SetActiveScalars("height")
    w = vtk.vtkUnstructuredGridWriter()
    w.SetFileTypeToBinary()
    w.SetFileName(str(tmp_path / "vtk_own_51.vtk"))
    w.SetInputData(g)
    w.Write()
    try:
        meshio.read(str(tmp_path / "vtk_own_51.vtk"))
        return False
    except BaseException:  # meshio raises ReadError (or exits) on it
        return True


@pytest.mark.parametrize("name, kw", MESHIO_OURS, ids=lambda x: str(x))
def test_meshio_reads_our_files(tmp_path, name, kw):
    meshio = require("meshio")
    m = sample_mesh()
    p = str(tmp_path / name)
    hexdual.write(m, p, **kw)
    if kw.get("vtk_version") == "5.1" and kw.get("binary") and meshio_cannot_read_vtk51_binary_cell_scalars(tmp_path):
        pytest.xfail("meshio 5.0 cannot read VTK 5.1 binary cell SCALARS (VTK's own file neither)")
    r = meshio.read(p)
    np.testing.assert_array_equal(r.points, m.points)
    assert [b.type for b in r.cells] == ["hexahedron"]
    np.testing.assert_array_equal(r.cells[0].data, m.cells)
    if name.endswith(".mesh"):
        return  # MEDIT carries only references
    for k in ("ijk", "scaled_jacobian"):
        # Gmsh data is real-valued; hexdual names an int32 attribute's view NAME:int32.
        key = k + ":int32" if name.endswith(".msh") and m.cell_data[k].dtype.kind == "i" else k
        got = np.asarray(r.cell_data[key][0])
        np.testing.assert_array_equal(got.reshape(m.cell_data[k].shape), m.cell_data[k], err_msg=k)
    np.testing.assert_array_equal(np.asarray(r.point_data["height"]).ravel(), m.point_data["height"])


# meshio's writers: format name, options, file name. Binary Gmsh 2.2 is refused by
# hexdual (clearly: only binary 4.1 is read), so meshio's binary 2.2 is not in the list.
MESHIO_WRITES = [("vtk42", {"binary": False}, "w.vtk"), ("vtk42", {"binary": True}, "w.vtk"),
                 ("vtk51", {"binary": False}, "w.vtk"), ("vtk51", {"binary": True}, "w.vtk"),
                 ("vtu", {"binary": False}, "w.vtu"), ("vtu", {"binary": True}, "w.vtu"),
                 ("medit", {}, "w.mesh"), ("gmsh22", {"binary": False}, "w.msh"), ("gmsh", {"binary": False}, "w.msh"),
                 ("gmsh", {"binary": True}, "w.msh")]


@pytest.mark.parametrize("fmt, opts, name", MESHIO_WRITES, ids=lambda x: str(x))
def test_we_read_what_meshio_writes(tmp_path, fmt, opts, name):
    meshio = require("meshio")
    m = sample_mesh()
    cd = {} if fmt == "medit" else {k: [v] for k, v in m.cell_data.items()}
    pd = {} if fmt == "medit" else {"height": m.point_data["height"]}
    if fmt.startswith("gmsh"):
        # Gmsh files need the element tags meshio writes from gmsh:physical / gmsh:geometrical.
        cd["gmsh:physical"] = [np.ones(m.n_hexes, dtype=np.int32)]
        cd["gmsh:geometrical"] = [np.ones(m.n_hexes, dtype=np.int32)]
    mm = meshio.Mesh(m.points.copy(), [("hexahedron", m.cells.astype(np.int64))], cell_data=cd, point_data=pd)
    p = str(tmp_path / name)
    meshio.write(p, mm, file_format=fmt, **opts)
    back = hexdual.read(p)
    ascii = not opts.get("binary", False)
    if fmt == "medit":
        same_as_sample(back, m, cell_data=(), point_data=(), exact=False)
    else:
        same_as_sample(back, m, exact=not ascii)


def test_meshio_reads_our_sheet_surfaces(tmp_path):
    meshio = require("meshio")
    vtk = require("vtk")
    m = hexdual.grid_box(3, 3, 3)
    d = hexdual.compute_dual(m)
    # (OFF too is written, but meshio 5.0 reads only triangles from OFF files.)
    for fmt in ("obj", "ply"):
        hexdual.export_sheets(m, d, str(tmp_path / fmt), fmt)
        s = hexdual.sheet_surface(m, d, 0)
        r = meshio.read(str(tmp_path / fmt / ("sheet_0." + fmt)))
        assert r.points.shape == s["vertices"].shape
        np.testing.assert_allclose(r.points, s["vertices"], rtol=1e-6)
        np.testing.assert_array_equal(r.cells[0].data, s["faces"])
    hexdual.export_sheets(m, d, str(tmp_path / "vtk"), "vtk")
    r = vtk.vtkPolyDataReader()
    r.SetFileName(str(tmp_path / "vtk" / "sheets.vtk"))
    r.Update()
    out = r.GetOutput()
    # All 9 sheets of a 3^3 grid: 9 * 16 vertices (one per sheet edge), 9 * 9 quads.
    assert out.GetNumberOfPoints() == 9 * 16 and out.GetNumberOfCells() == 9 * 9
    from vtk.util.numpy_support import vtk_to_numpy
    ids = vtk_to_numpy(out.GetCellData().GetArray("sheet_id"))
    assert np.bincount(ids).tolist() == [9] * 9


# ---------------------------------------------------------------- Gmsh

# Our Gmsh writes: (format, options), ASCII 2.2 and 4.1 and binary 4.1.
GMSH_OURS = [("msh2", {}), ("msh4", {}), ("msh4", {"binary": True})]
# What Gmsh writes, read back by hexdual: (Mesh.MshFileVersion, Mesh.Binary).
GMSH_WRITES = [(2.2, 0), (4.1, 0), (4.1, 1)]


def gmsh_api():
    gmsh = require("gmsh")
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    return gmsh


@pytest.mark.parametrize("fmt, kw", GMSH_OURS, ids=lambda x: str(x))
def test_gmsh_reads_our_files(tmp_path, fmt, kw):
    m = sample_mesh()
    p = str(tmp_path / "m.msh")
    hexdual.write(m, p, format=fmt, **kw)
    gmsh = gmsh_api()
    try:
        gmsh.open(p)
        tags, coords, _ = gmsh.model.mesh.getNodes()
        order = np.argsort(tags)
        pts = coords.reshape(-1, 3)[order]
        np.testing.assert_array_equal(pts, m.points)
        types, etags, enodes = gmsh.model.mesh.getElements(3)
        assert list(types) == [5]  # Gmsh type 5: 8-node hexahedron
        cells = enodes[0].reshape(-1, 8)[np.argsort(etags[0])]
        np.testing.assert_array_equal(cells - 1, m.cells.astype(np.int64))
        views = {gmsh.option.getString("View[%d].Name" % gmsh.view.getIndex(v)): v for v in gmsh.view.getTags()}
        for name in ("ijk", "scaled_jacobian"):
            # hexdual names an int32 attribute's view NAME:int32 (Gmsh data is real-valued).
            view = name + ":int32" if m.cell_data[name].dtype.kind == "i" else name
            kind, etag, data, _, nc = gmsh.view.getModelData(views[view], 0)
            assert kind == "ElementData"
            vals = np.array([np.asarray(x) for x in data])[np.argsort(etag)]
            np.testing.assert_array_equal(vals.reshape(m.cell_data[name].shape), m.cell_data[name])
        kind, ntag, data, _, _ = gmsh.view.getModelData(views["height"], 0)
        assert kind == "NodeData"
        np.testing.assert_array_equal(np.array(data).ravel()[np.argsort(ntag)], m.point_data["height"])
    finally:
        gmsh.finalize()
    # The gmsh executable opens it and reports the same numbers of nodes and elements.
    out = subprocess.run([require_gmsh(), p, "-0", "-o", str(tmp_path / "o.msh")], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "Info    : %d nodes" % m.n_vertices in out.stdout and "Info    : %d elements" % m.n_hexes in out.stdout


@pytest.mark.parametrize("version, binary", GMSH_WRITES, ids=lambda x: str(x))
def test_we_read_what_gmsh_writes(tmp_path, version, binary):
    # Gmsh meshes a box itself (transfinite, recombined: 3x2x2 hexes), saves it, and hexdual
    # reads the same nodes and hexes as Gmsh's own API reports.
    gmsh = gmsh_api()
    p = str(tmp_path / "g.msh")
    try:
        gmsh.model.add("box")
        gmsh.model.occ.addBox(0, 0, 0, 3, 2, 2)
        gmsh.model.occ.synchronize()
        for dim, tag in gmsh.model.getEntities(1):
            lo = gmsh.model.getBoundingBox(dim, tag)
            length = max(lo[3] - lo[0], lo[4] - lo[1], lo[5] - lo[2])
            gmsh.model.mesh.setTransfiniteCurve(tag, int(round(length)) + 1)
        for dim, tag in gmsh.model.getEntities(2):
            gmsh.model.mesh.setTransfiniteSurface(tag)
            gmsh.model.mesh.setRecombine(dim, tag)
        for dim, tag in gmsh.model.getEntities(3):
            gmsh.model.mesh.setTransfiniteVolume(tag)
        gmsh.model.mesh.generate(3)
        gmsh.option.setNumber("Mesh.MshFileVersion", version)
        gmsh.option.setNumber("Mesh.Binary", binary)
        gmsh.option.setNumber("Mesh.SaveAll", 0)
        gmsh.write(p)
        ntags, coords, _ = gmsh.model.mesh.getNodes()
        types, etags, enodes = gmsh.model.mesh.getElements(3)
    finally:
        gmsh.finalize()
    assert list(types) == [5] and len(etags[0]) == 12
    m = hexdual.read(p)
    assert m.n_hexes == 12 and m.n_vertices == 4 * 3 * 3
    # hexdual numbers nodes in file order; map Gmsh's tags to those positions.
    pts = coords.reshape(-1, 3)
    by_tag = {int(t): pts[i] for i, t in enumerate(ntags)}
    gm_cells = enodes[0].reshape(-1, 8)
    got = {tuple(np.round(m.points[c], 9).ravel()) for c in m.cells}
    want = {tuple(np.round(np.array([by_tag[int(t)] for t in c]), 9).ravel()) for c in gm_cells}
    assert got == want
    assert m.info()["structured"] == [3, 2, 2]
    assert hexdual.check_conformity(m)["conforming"]
