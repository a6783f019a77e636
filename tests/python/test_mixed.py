"""Mixed files and side sets (issue 23 items 1 and 4) against independent writers and
readers: meshio writes hexahedron + quad files in every format (its own code, not ours)
and reads what we write; gmsh meshes a transfinite box with Recombine and physical
surfaces. Truths: a 2x2x2 box's six sides hold 4 quads each, tagged by hand; Gmsh's
transfinite NxNxN box has N*N quads on each side."""
import os

import numpy as np
import pytest

import hexdual
from conftest import cli, cli_json, require, require_gmsh


def box222():
    """Points, hexes (VTK order) and the 24 boundary quads of the 2x2x2 unit-spaced box,
    each quad tagged 1..6 by its side (x-, x+, y-, y+, z-, z+)."""
    n = 2
    vid = lambda x, y, z: x + (n + 1) * (y + (n + 1) * z)
    pts = np.array([[x, y, z] for z in range(n + 1) for y in range(n + 1) for x in range(n + 1)], float)
    hexes = [[vid(x, y, z), vid(x + 1, y, z), vid(x + 1, y + 1, z), vid(x, y + 1, z),
              vid(x, y, z + 1), vid(x + 1, y, z + 1), vid(x + 1, y + 1, z + 1), vid(x, y + 1, z + 1)]
             for z in range(n) for y in range(n) for x in range(n)]
    quads, tags = [], []
    for a in range(n):
        for b in range(n):
            for side, q in enumerate([
                    [vid(0, a, b), vid(0, a, b + 1), vid(0, a + 1, b + 1), vid(0, a + 1, b)],
                    [vid(n, a, b), vid(n, a + 1, b), vid(n, a + 1, b + 1), vid(n, a, b + 1)],
                    [vid(a, 0, b), vid(a + 1, 0, b), vid(a + 1, 0, b + 1), vid(a, 0, b + 1)],
                    [vid(a, n, b), vid(a, n, b + 1), vid(a + 1, n, b + 1), vid(a + 1, n, b)],
                    [vid(a, b, 0), vid(a, b + 1, 0), vid(a + 1, b + 1, 0), vid(a + 1, b, 0)],
                    [vid(a, b, n), vid(a + 1, b, n), vid(a + 1, b + 1, n), vid(a, b + 1, n)]]):
                quads.append(q)
                tags.append(side + 1)
    return pts, np.array(hexes), np.array(quads), np.array(tags)


def check_sides(mesh, ids=range(1, 7)):
    """Each side set holds the 4 faces of its side: the faces' points lie on that plane."""
    sets = {s["id"]: s for s in mesh.side_sets}
    assert sorted(sets) == list(ids)
    pts, cells = mesh.points, mesh.cells
    corners = [[0, 4, 7, 3], [1, 2, 6, 5], [0, 1, 5, 4], [3, 7, 6, 2], [0, 3, 2, 1], [4, 5, 6, 7]]
    for side, sid in enumerate(ids):
        faces = sets[sid]["faces"]
        assert faces.shape == (4, 2)
        axis, value = side // 2, (0.0 if side % 2 == 0 else 2.0)
        for h, f in faces:
            assert all(pts[cells[h][c]][axis] == value for c in corners[f])


@pytest.mark.parametrize("fmt,kw", [("vtu", {}), ("vtk", {"binary": False}), ("vtk", {"binary": True}),
                                    ("msh", {"file_format": "gmsh22", "binary": False}), ("mesh", {})])
def test_meshio_mixed_files_read_with_side_sets(tmp_path, fmt, kw):
    meshio = require("meshio")
    pts, hexes, quads, tags = box222()
    key = "medit:ref" if fmt == "mesh" else "gmsh:physical"
    data = {key: [np.zeros(len(hexes), int) + (7 if fmt != "mesh" else 0), tags]}
    if fmt == "msh":
        data["gmsh:geometrical"] = [np.ones(len(hexes), int), tags]
    path = str(tmp_path / ("m." + fmt))
    meshio.write(path, meshio.Mesh(pts, [("hexahedron", hexes), ("quad", quads)], cell_data=data), **kw)
    m = hexdual.read(path)
    assert m.n_hexes == 8 and m.n_boundary_faces == 24
    check_sides(m)


@pytest.mark.parametrize("fmt", ["vtu", "vtk", "msh2", "msh4", "mesh"])
def test_meshio_reads_our_side_sets(tmp_path, fmt):
    meshio = require("meshio")
    pts, hexes, quads, tags = box222()
    src = str(tmp_path / "src.mesh")
    meshio.write(src, meshio.Mesh(pts, [("hexahedron", hexes), ("quad", quads)],
                                  cell_data={"medit:ref": [np.zeros(8, int), tags]}))
    m = hexdual.read(src)
    if fmt.startswith("msh"):
        # meshio 5.0 splits Gmsh element views by len() of its (type, array) tuples (2)
        # and wants a physical tag on every entity: give the hexes one, and no views.
        m = hexdual.Mesh(m.points, m.cells, cell_data={"gmsh_physical": np.full(8, 9)})
        back = hexdual.read(src)
        m.side_sets = back.side_sets
    out = str(tmp_path / ("out." + ("msh" if fmt.startswith("msh") else fmt)))
    hexdual.write(m, out, format=fmt)
    r = meshio.read(out)
    quad_block = [i for i, c in enumerate(r.cells) if c.type == "quad"]
    assert len(quad_block) >= 1
    got = sorted((tuple(sorted(q)), int(t)) for i in quad_block for q, t in
                 zip(r.cells[i].data, r.cell_data["medit:ref" if fmt == "mesh" else
                                                  ("side_set" if fmt in ("vtu", "vtk") else "gmsh:physical")][i]))
    want = sorted((tuple(sorted(q)), int(t)) for q, t in zip(quads, tags))
    assert got == want


def test_gmsh_transfinite_box_with_physical_surfaces(tmp_path):
    gmsh_exe = require_gmsh()
    n = 3
    geo = tmp_path / "box.geo"
    geo.write_text(
        'SetFactory("OpenCASCADE");\nBox(1) = {0, 0, 0, 1, 1, 1};\n'
        "Transfinite Curve{:} = %d;\nTransfinite Surface{:};\nRecombine Surface{:};\nTransfinite Volume{1};\n"
        'Physical Surface("bottom", 11) = {5};\nPhysical Surface("sides", 12) = {1, 2, 3, 4};\n'
        'Physical Volume("solid", 1) = {1};\n' % (n + 1))
    for version in ("2.2", "4.1"):
        out = tmp_path / ("box%s.msh" % version)
        import subprocess
        subprocess.run([gmsh_exe, str(geo), "-3", "-format", "msh%s" % version.replace(".", ""), "-o", str(out)],
                       check=True, capture_output=True)
        m = hexdual.read(str(out))
        assert m.n_hexes == n ** 3
        sets = {s["id"]: s for s in m.side_sets}
        assert sorted(sets) == [11, 12]
        assert sets[11]["name"] == "bottom" and len(sets[11]["faces"]) == n * n
        assert sets[12]["name"] == "sides" and len(sets[12]["faces"]) == 4 * n * n
        info = cli_json("info", str(out))
        assert [(s["id"], s["name"], s["faces"]) for s in info["side_sets"]] == [(11, "bottom", 9), (12, "sides", 36)]


def test_cli_tets_refused_and_hexes_only(tmp_path):
    meshio = require("meshio")
    pts, hexes, quads, tags = box222()
    path = str(tmp_path / "tets.vtu")
    meshio.write(path, meshio.Mesh(pts, [("hexahedron", hexes), ("tetra", np.array([[0, 1, 3, 9], [1, 2, 4, 10]])),
                                         ("quad", quads)],
                                   cell_data={"gmsh:physical": [np.zeros(8, int), np.zeros(2, int), tags]}))
    r = cli("info", path)
    assert r.returncode == 1
    assert "2 tetrahedra beside 8 hexahedra: hexdual reads all-hex meshes (--hexes-only keeps the hexes)" in r.stderr
    r = cli("info", path, "--hexes-only", "--json")
    assert r.returncode == 0
    import json
    d = json.loads(r.stdout)
    assert d["hexes"] == 8
    assert any("dropped 2 tetrahedra (--hexes-only)" in n for n in d["notes"])
    assert [s["faces"] for s in d["side_sets"]] == [4] * 6
    with pytest.raises(hexdual.ParseError):
        hexdual.read(path)
    assert hexdual.read(path, hexes_only=True).n_hexes == 8


def test_python_side_sets_assign_and_write(tmp_path):
    pts, hexes, quads, tags = box222()
    m = hexdual.Mesh(pts, hexes)
    m.side_sets = [{"id": 4, "name": "wall", "faces": np.array([[0, 0], [2, 0]])}]
    path = str(tmp_path / "w.msh")
    hexdual.write(m, path)
    back = hexdual.read(path)
    assert back.side_sets[0]["id"] == 4 and back.side_sets[0]["name"] == "wall"
    assert back.side_sets[0]["faces"].tolist() == [[0, 0], [2, 0]]
    with pytest.raises(ValueError):
        m.side_sets = [{"id": 1, "faces": np.array([[8, 0]])}]


def test_cli_cells_from_file_and_field(tmp_path):
    pts, hexes, quads, tags = box222()
    m = hexdual.Mesh(pts, hexes, cell_data={"pick": np.array([1, 2, 0, 0, 0, 0, 0, 0])})
    src = str(tmp_path / "g.vtu")
    hexdual.write(m, src)
    ids = tmp_path / "ids.txt"
    ids.write_text("# the two hexes\n0\n\n1  # its x+ neighbour\n")
    by_list = cli_json("pillow", src, "--cells", "0,1", "-o", str(tmp_path / "a.vtu"))
    by_file = cli_json("pillow", src, "--cells", "@" + str(ids), "-o", str(tmp_path / "b.vtu"))
    by_field = cli_json("pillow", src, "--cells", "field:pick", "-o", str(tmp_path / "c.vtu"))
    assert by_list == by_file == by_field
    one = cli_json("pillow", src, "--cells", "field:pick=2", "-o", str(tmp_path / "d.vtu"))
    assert one == cli_json("pillow", src, "--cells", "1", "-o", str(tmp_path / "e.vtu"))
    assert one != by_list
    ids.write_text("1\nx2\n")
    r = cli("pillow", src, "--cells", "@" + str(ids), "-o", str(tmp_path / "f.vtu"))
    assert r.returncode == 1 and str(ids) + ":2:" in r.stderr
    r = cli("pillow", src, "--cells", "field:nope", "-o", str(tmp_path / "f.vtu"))
    assert r.returncode == 1 and "no hex attribute 'nope'" in r.stderr
    r = cli("pillow", src, "--cells", "3,99", "-o", str(tmp_path / "f.vtu"))
    assert r.returncode == 1 and "hex 99 is out of range" in r.stderr


def test_gmsh_physical_points_become_node_sets(tmp_path):
    """gmsh itself writes a physical group of two geometry points: in 2.2 as type-15
    elements with the group's tag, in 4.1 as point entities with it. Truth: the points'
    coordinates in the .geo."""
    gmsh_exe = require_gmsh()
    geo = tmp_path / "box.geo"
    geo.write_text(
        'SetFactory("OpenCASCADE");\nBox(1) = {0, 0, 0, 1, 1, 1};\n'
        "Transfinite Curve{:} = 3;\nTransfinite Surface{:};\nRecombine Surface{:};\nTransfinite Volume{1};\n"
        'Physical Point("ends", 4) = {1, 2};\nPhysical Volume("solid", 1) = {1};\n')
    import subprocess
    # The box's points 1 and 2 (OpenCASCADE numbering): read back from gmsh's own 2.2 file.
    for version in ("2.2", "4.1"):
        out = tmp_path / ("pts%s.msh" % version)
        subprocess.run([gmsh_exe, str(geo), "-3", "-format", "msh%s" % version.replace(".", ""), "-o", str(out)],
                       check=True, capture_output=True)
        m = hexdual.read(str(out))
        assert m.n_hexes == 8
        assert [(s["id"], s["name"], len(s["vertices"])) for s in m.node_sets] == [(4, "ends", 2)]
        pts = np.asarray(m.points)[m.node_sets[0]["vertices"]]
        # Two corners of the unit box, on one of its edges: coordinates in {0, 1}, 1 apart.
        assert set(pts.ravel().tolist()) <= {0.0, 1.0}
        assert np.linalg.norm(pts[0] - pts[1]) == 1.0
        if version == "2.2":
            want = sorted(map(tuple, pts.tolist()))
        else:
            assert sorted(map(tuple, pts.tolist())) == want
        # Through our writers and back (2.2, 4.1, Exodus), the same nodes.
        for fmt, ext in (("msh2", "msh"), ("msh4", "msh"), ("exodus", "exo")):
            back = tmp_path / ("back_%s_%s.%s" % (version, fmt, ext))
            hexdual.write(m, str(back), format=fmt)
            r = hexdual.read(str(back))
            assert [(s["id"], s["name"], s["vertices"].tolist()) for s in r.node_sets] == \
                [(4, "ends", m.node_sets[0]["vertices"].tolist())]
