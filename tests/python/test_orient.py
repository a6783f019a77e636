"""Orientation (hexdual.orient, read(orient=True)) on files that store cells mirrored, and
tools/corpus.py on the published meshes, checked against counts made here independently:
the number of cells this test mirrors, a pure-Python sheet and chord count (union-find
over hex edges and faces), the boundary's Euler characteristic, VTK's Verdict."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import hexdual
from conftest import DATA, ROOT, cli, cli_path, require
from hexcounts import boundary_euler, python_sheets_chords

PUBLISHED = os.path.join(DATA, "published")
# hexes per file, from the README of tests/data/published (the files' own counts)
PUBLISHED_HEXES = {"bone_octree.vtk": 8619, "double_hinge.mesh": 3770, "ellipsoid.mesh": 6816,
                   "rockerarm.mesh": 10600}

def write_raw_vtk(path, points, cells):
    """VTK legacy ASCII by hand: hexdual.write takes only meshes the kernel builds."""
    with open(path, "w") as f:
        f.write("# vtk DataFile Version 3.0\nraw\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS %d double\n" % len(points))
        np.savetxt(f, points, fmt="%.17g")
        f.write("CELLS %d %d\n" % (len(cells), 9 * len(cells)))
        np.savetxt(f, np.hstack([np.full((len(cells), 1), 8), cells]), fmt="%d")
        f.write("CELL_TYPES %d\n" % len(cells))
        f.write("12\n" * len(cells))


def mirrored_copy(name, tmp_path, seed=4004):
    raw = hexdual.read_raw(os.path.join(PUBLISHED, name))
    cells = raw["cells"].astype(np.int64)
    pick = np.random.default_rng(seed).random(len(cells)) < 0.75  # about 3,003 in 4,004
    cells[pick] = cells[pick][:, [4, 5, 6, 7, 0, 1, 2, 3]]
    path = str(tmp_path / ("mirrored_" + name.split(".")[0] + ".vtk"))
    write_raw_vtk(path, raw["points"], cells)
    return path, int(pick.sum())


def test_orient_repairs_a_mirrored_published_mesh(tmp_path):
    path, mirrored = mirrored_copy("ellipsoid.mesh", tmp_path)
    with pytest.raises(hexdual.TopologyError):
        hexdual.read(path)
    mesh, rep = hexdual.orient(path)
    assert rep["flipped"] == mirrored and rep["cells"] == 6816
    assert rep["components"] == 1 and rep["component_list"][0]["flipped"] == mirrored
    # the record of `hexdual orient --json`, but for the output
    out = str(tmp_path / "fixed.vtu")
    assert dict(rep, output=out) == json.loads(cli("orient", path, "-o", out, "--json").stdout)
    original = hexdual.read(os.path.join(PUBLISHED, "ellipsoid.mesh"))
    np.testing.assert_allclose(np.sort(hexdual.scaled_jacobians(mesh)), np.sort(hexdual.scaled_jacobians(original)),
                               rtol=0, atol=1e-12)
    # read(orient=True) is the same mesh; check() agrees it is valid.
    again = hexdual.read(path, orient=True)
    assert np.array_equal(again.cells, mesh.cells)
    report = hexdual.check_conformity(mesh)
    assert report["conforming"] and report["inverted"] == 0 and report["degenerate"] == 0


def test_orient_refuses_a_twisted_ring(tmp_path):
    ring = 5
    t = np.linspace(0, 2 * np.pi, ring, endpoint=False)
    sec = [(2, 0), (3, 0), (3, 1), (2, 1)]
    pts = np.array([[r * np.cos(a), r * np.sin(a), z] for a in t for r, z in sec])
    cells = []
    for i in range(ring):
        a, b = 4 * i, 4 * ((i + 1) % ring)
        top = [b, b + 1, b + 2, b + 3] if i < ring - 1 else [b + 1, b, b + 3, b + 2]
        cells.append([a, a + 1, a + 2, a + 3] + top)
    path = str(tmp_path / "twisted.vtk")
    write_raw_vtk(path, pts, np.array(cells))
    with pytest.raises(hexdual.TopologyError, match="cannot be oriented consistently"):
        hexdual.orient(path)


def medit_quad_refs(path):
    """The number of distinct references of a MEDIT file's boundary quads (Quadrilaterals or
    Quads), read from the text itself: the side sets hexdual should make; 0 for other files."""
    if not path.endswith(".mesh"):
        return 0
    words = open(path).read().split()
    refs = set()
    for i, w in enumerate(words):
        if w in ("Quadrilaterals", "Quads"):
            n = int(words[i + 1])
            refs.update(words[i + 2 + 5 * k + 4] for k in range(n))
    return len(refs)


def test_corpus_rows_of_the_published_meshes():
    vtk = require("vtk")
    r = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "corpus.py"), PUBLISHED, "--json",
                        "--hexdual", cli_path()], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rows = {row["file"]: row for row in json.loads(r.stdout)["rows"]}
    assert set(rows) == set(PUBLISHED_HEXES)
    from vtk.util.numpy_support import vtk_to_numpy
    for name, n in PUBLISHED_HEXES.items():
        row = rows[name]
        assert row["hexes"] == n, name
        assert row["conforming"] and row["inverted"] == 0 and row["degenerate"] == 0, name
        assert row["side_sets"] == medit_quad_refs(os.path.join(PUBLISHED, name)) and row["flipped"] == 0, name
        # Verdict (VTK) on the same cells: min and mean scaled Jacobian
        raw = hexdual.read_raw(os.path.join(PUBLISHED, name))
        grid = vtk.vtkUnstructuredGrid()
        p = vtk.vtkPoints()
        p.SetDataTypeToDouble()  # (float32 by default)
        for x in raw["points"]:
            p.InsertNextPoint(*x)
        grid.SetPoints(p)
        for c in raw["cells"]:
            grid.InsertNextCell(vtk.VTK_HEXAHEDRON, 8, [int(v) for v in c])
        q = vtk.vtkMeshQuality()
        q.SetInputData(grid)
        q.SetHexQualityMeasureToScaledJacobian()
        q.Update()
        sj = vtk_to_numpy(q.GetOutput().GetCellData().GetArray("Quality"))
        assert row["min_sj"] == pytest.approx(sj.min(), abs=1e-9), name
        assert row["avg_sj"] == pytest.approx(sj.mean(), abs=1e-9), name
    # Sheets and chords by the definition, on the two smaller meshes (cheap in Python).
    # The boundary's Euler characteristic by V - E + F: 2 - 2 * genus of the shape (the
    # ellipsoid a ball; the double hinge a plate pierced by its two hinge holes, genus 2).
    for name, euler in (("double_hinge.mesh", -2), ("ellipsoid.mesh", 2)):
        cells = hexdual.read_raw(os.path.join(PUBLISHED, name))["cells"]
        sheets, chords = python_sheets_chords(cells)
        assert (rows[name]["sheets"], rows[name]["chords"]) == (sheets, chords), name
        assert boundary_euler(cells) == euler, name
        assert hexdual.check(os.path.join(PUBLISHED, name))["boundary_euler"] == euler, name


def test_corpus_orient_reads_a_mirrored_folder(tmp_path):
    path, mirrored = mirrored_copy("double_hinge.mesh", tmp_path)
    base = [sys.executable, os.path.join(ROOT, "tools", "corpus.py"), str(tmp_path), "--json", "--hexdual", cli_path()]
    r = subprocess.run(base, capture_output=True, text=True)
    assert r.returncode == 1
    (row,) = json.loads(r.stdout)["rows"]
    assert "mirrored" in row["error"]
    r = subprocess.run(base + ["--orient"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    (row,) = json.loads(r.stdout)["rows"]
    assert row["flipped"] == mirrored and row["hexes"] == 3770 and row["conforming"]
    text = subprocess.run(base[:-3] + ["--orient", "--hexdual", cli_path()], capture_output=True, text=True).stdout
    assert text.splitlines()[0].split()[:3] == ["file", "hexes", "min"]
    assert "mirrored_double_hinge.vtk  3770" in text
