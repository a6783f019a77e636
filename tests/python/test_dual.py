"""The dual layer from Python: sheets and chords of grids (counts from the grid formulas),
sheet surfaces, the conformity checker, and the sheet operations, against hand counts
(derived in the comments) and the CLI's reports."""
import os

import numpy as np
import pytest

import hexdual
from conftest import DATA, cli, cli_json


def grid_file(tmp_path, m, name="m.vtu"):
    p = str(tmp_path / name)
    hexdual.write(m, p)
    return p


def test_grid_sheets_and_chords_follow_the_formulas():
    # An nx x ny x nz grid has nx+ny+nz sheets and nx*ny + ny*nz + nx*nz chords.
    for dims in [(1, 1, 1), (4, 4, 4), (3, 2, 5)]:
        d = hexdual.compute_dual(hexdual.grid_box(*dims))
        nx, ny, nz = dims
        assert (d.n_sheets, d.n_chords) == (nx + ny + nz, nx * ny + ny * nz + nx * nz)


def test_per_hex_ids_follow_the_lattice():
    m = hexdual.grid_box(3, 2, 4)
    d = hexdual.compute_dual(m)
    ijk = m.cell_data["ijk"]
    hs, hc = d.hex_sheets, d.hex_chords
    assert hs.shape == (24, 3) and hs.dtype == np.uint32 and not hs.flags.writeable
    for a, n in enumerate((3, 2, 4)):
        # The sheet of the 4 edges along axis a depends on the a-th index only, n values.
        pairs = set(zip(ijk[:, a].tolist(), hs[:, a].tolist()))
        assert len(pairs) == n and len({s for _, s in pairs}) == n
        # The chord along axis a depends on the two other indices.
        o = [b for b in range(3) if b != a]
        pairs = set(zip(map(tuple, ijk[:, o].tolist()), hc[:, a].tolist()))
        assert len(pairs) == len({c for _, c in pairs}) == len({k for k, _ in pairs})
    # A hex's three sheets are distinct; the edge sheets cover every sheet.
    assert all(len(set(r)) == 3 for r in hs.tolist())
    assert set(d.edge_sheets.tolist()) == set(range(d.n_sheets)) and d.edge_sheets.size == m.n_edges


def test_sheet_and_chord_records_4x4x4():
    m = hexdual.grid_box(4, 4, 4)
    d = hexdual.compute_dual(m)
    s = d.sheets
    # A grid sheet crossing the x edges of one layer: 5*5 edges, 4*4 hexes, faces normal
    # to y and z in the layer: 2 * 5 * 4 = 40; its surface is a disc: 25 - 40 + 16 = 1.
    assert np.all(s["n_edges"] == 25) and np.all(s["n_hexes"] == 16) and np.all(s["n_faces"] == 40)
    assert np.all(s["open"]) and not np.any(s["self_intersecting"]) and np.all(s["euler"] == 1)
    assert np.all(s["boundary_loops"] == 1) and np.all(s["genus"] == 0)
    # The sheet_list record of `hexdual dual --json` (id first), and the module's older keys
    # quads, links and crosscaps (docs/guide/python.md).
    assert d.sheet(0) == {"id": 0, "edges": 25, "faces": 40, "hexes": 16, "quads": 16, "links": 40, "closed": False,
                          "self_intersecting": False, "self_touching": False, "orientable": True, "manifold": True,
                          "euler": 1, "boundary_loops": 1, "genus": 0, "crosscaps": 0}
    c = d.chords
    assert np.all(c["length"] == 4) and not np.any(c["closed"])
    # Each chord lies in the two sheets of its hexes' other axes.
    for i in range(d.n_chords):
        hexes = d.chord_hexes(i)
        assert len(hexes) == 4
        e = d.chord_entries(i)
        assert np.array_equal(e // 6, hexes)
        a = e[0] % 6 // 2  # local faces 2a, 2a+1 are normal to axis a
        assert np.all(d.hex_chords[hexes, a] == i)
        others = sorted(int(d.hex_sheets[hexes[0], b]) for b in range(3) if b != a)
        assert [c["sheet0"][i], c["sheet1"][i]] == others
        ends = d.chord_ends(i)
        assert ends[0] == e[0] and m.neighbours()[ends[1] // 6, ends[1] % 6] == -1
    assert len(d.sheet_edges(3)) == 25 and len(d.sheet_faces(3)) == 40 and len(d.sheet_hexes(3)) == 16
    assert np.all(np.diff(d.sheet_hexes(3).astype(np.int64)) > 0)


def test_dual_report_equals_the_cli(tmp_path):
    m = hexdual.grid_box(3, 2, 2)
    r = hexdual.pillow(m, [0])
    p = grid_file(tmp_path, r.mesh)
    rep = r.dual.report(r.mesh)
    assert rep == cli_json("dual", p)
    assert rep["sheets"] == r.dual.n_sheets
    # One record per sheet and chord (tools/cli/reports.cpp): Dual.sheet(s) is the CLI's
    # sheet_list entry plus the module's older quads, links and crosscaps; Dual.chord(c)
    # is the chord_list entry.
    for s in range(r.dual.n_sheets):
        rec = r.dual.sheet(s)
        assert rec["quads"] == r.dual.sheets["n_quads"][s] and rec["links"] == r.dual.sheets["n_links"][s]
        cli_keys = {k: v for k, v in rec.items() if k not in ("quads", "links") and (k != "crosscaps" or not rec["orientable"])}
        assert cli_keys == rep["sheet_list"][s]
    for c in range(r.dual.n_chords):
        assert r.dual.chord(c) == rep["chord_list"][c]
    with pytest.raises(ValueError, match="not the dual of this mesh"):
        r.dual.report(m)


def test_edge_valences_4x4x4():
    # 300 edges: the 12 box edges in 4 segments have valence 1 (48 singular boundary
    # edges); face-interior boundary edges 6 * (40 - 16) = 144 have valence 2; the
    # 3 * 4 * 3 * 3 = 108 interior edges valence 4.
    v = hexdual.edge_valences(hexdual.grid_box(4, 4, 4))
    assert v["valence"].size == 300 and int(v["boundary"].sum()) == 192
    assert v["boundary_histogram"][1] == 48 and v["boundary_histogram"][2] == 144
    assert v["interior_histogram"][4] == 108 and len(v["singular"]) == 48


def test_sheet_and_boundary_surfaces():
    m = hexdual.grid_box(4, 4, 4)
    d = hexdual.compute_dual(m)
    s = hexdual.sheet_surface(m, d, 0)
    assert s["vertices"].shape == (25, 3) and s["faces"].shape == (16, 4)
    assert s["orientable"] and not s["double_cover"] and s["manifold"]
    # Vertices at the midpoints of the sheet's edges: sheet 0 is the plane x = 0.5.
    assert np.allclose(s["vertices"][:, 0], 0.5)
    assert sorted(s["hex"].tolist()) == sorted(d.sheet_hexes(0).tolist())
    assert sorted(s["edge"].tolist()) == sorted(d.sheet_edges(0).tolist())
    b = hexdual.boundary_surface(m)
    # 6 * 16 boundary quads; 5^3 - 3^3 = 98 boundary vertices.
    assert b["faces"].shape == (96, 4) and b["vertices"].shape == (98, 3)
    np.testing.assert_array_equal(b["vertices"], m.points[b["vertex"]])
    with pytest.raises(IndexError):
        hexdual.sheet_surface(m, d, 12)


def test_export_sheets_writes_what_the_cli_writes(tmp_path):
    m = hexdual.grid_box(2, 2, 1)
    d = hexdual.compute_dual(m)
    hexdual.export_sheets(m, d, str(tmp_path / "py"), "vtk")
    cli("dual", grid_file(tmp_path, m), "--export-sheets", tmp_path / "cli", "--sheet-format", "vtk")
    names = sorted(os.listdir(tmp_path / "py"))
    assert names == sorted(os.listdir(tmp_path / "cli"))
    assert len(names) == d.n_sheets + 2
    for n in names:
        assert (tmp_path / "py" / n).read_bytes() == (tmp_path / "cli" / n).read_bytes()
    with pytest.raises(ValueError):
        hexdual.export_sheets(m, d, str(tmp_path / "x"), "stl")


def refined_grid():
    """A 4x4x4 unit grid whose hex (1,1,1) is split 1-to-8 without splitting its
    neighbours: the 8 corners are the coarse vertices, the 19 other lattice points of
    the 3x3x3 half lattice are new."""
    g = hexdual.grid_box(4, 4, 4)
    pts = list(map(tuple, g.points.tolist()))
    index = {p: i for i, p in enumerate(pts)}
    def vid(p):
        if p not in index:
            index[p] = len(pts)
            pts.append(p)
        return index[p]
    cells = [c for h, c in enumerate(g.cells.tolist()) if h != 1 + 4 * (1 + 4 * 1)]
    for k in range(2):
        for j in range(2):
            for i in range(2):
                x, y, z = 1 + i / 2, 1 + j / 2, 1 + k / 2
                h = 0.5
                cells.append([vid(q) for q in [(x, y, z), (x + h, y, z), (x + h, y + h, z), (x, y + h, z),
                                               (x, y, z + h), (x + h, y, z + h), (x + h, y + h, z + h), (x, y + h, z + h)]])
    return np.array(pts), np.array(cells)


def test_conformity_of_a_hanging_refinement(tmp_path):
    # docs/guide/meshes-and-formats.md: 18 hanging nodes (12 edge midpoints + 6 face centres) and 18 dangling
    # chords (12 fine chords through the split hex + 6 coarse chords cut by it).
    pts, cells = refined_grid()
    m = hexdual.Mesh(pts, cells)
    r = hexdual.check_conformity(m)
    assert not r["conforming"] and r["hanging_nodes"] == 18 and r["dangling_chords"] == 18
    assert r["patterns_2x2"] == 6 and len(r["hanging_node_list"]) == 18
    assert hexdual.check_cells(pts, cells) == r
    p = grid_file(tmp_path, m)
    assert hexdual.check(p) == r == cli_json("check", p)
    assert hexdual.check_conformity(hexdual.grid_box(3, 3, 3))["conforming"]


def test_check_of_a_file_the_kernel_refuses():
    p = os.path.join(DATA, "io", "face_used_three_times.vtu")
    r = hexdual.check(p)
    assert r["kernel_refused"] and r["faces_over_shared"] == 1 and not r["conforming"]
    assert r == cli_json("check", p)
    raw = hexdual.read_raw(p)
    assert hexdual.check_cells(raw["points"], raw["cells"])["faces_over_shared"] == 1
    with pytest.raises(hexdual.TopologyError):
        hexdual.check_cells(raw["points"], np.minimum(raw["cells"] * 0 + 99, 99))


def centre_block(n=4):
    """Hex ids of the central 2x2x2 block of an n^3 grid."""
    return [i + n * (j + n * k) for k in (1, 2) for j in (1, 2) for i in (1, 2)]


def test_pillow_inserts_a_closed_sheet(tmp_path):
    m = hexdual.grid_box(4, 4, 4)
    d = hexdual.compute_dual(m)
    r = hexdual.pillow(m, centre_block(), dual=d)
    # The 2x2x2 block has 6 * 4 = 24 faces towards the rest: 24 new hexes, one new
    # sheet, closed (the block does not touch the boundary), a sphere (euler 2) through
    # exactly the 24 new hexes.
    assert r.mesh.n_hexes == 88 and len(r.created) == 24 and r.dual.n_sheets == 13
    assert len(r.new_sheets) == 1
    s = r.dual.sheet(int(r.new_sheets[0]))
    assert s["closed"] and s["euler"] == 2 and s["hexes"] == 24
    assert r.dual == hexdual.compute_dual(r.mesh)
    assert np.array_equal(np.sort(r.created), np.arange(64, 88))
    assert np.all(r.new_hex_of_old == np.arange(64)) and r.origin_of_new.size == 88
    assert 0 < len(r.updated_sheets) < r.dual.n_sheets
    assert hexdual.check_conformity(r.mesh)["conforming"]
    # The CLI's pillow agrees.
    out = str(tmp_path / "p.vtu")
    ref = cli_json("pillow", grid_file(tmp_path, m), "--cells", ",".join(map(str, centre_block())), "-o", out)
    assert ref == {"hexes": 88, "added_hexes": 24, "sheets": 13, "new_sheets": r.new_sheets.tolist(),
                   "updated_sheets": len(r.updated_sheets)}
    np.testing.assert_array_equal(hexdual.read(out).points, r.mesh.points)
    # Without the input dual: the same mesh, the dual computed whole.
    r2 = hexdual.pillow(m, centre_block())
    np.testing.assert_array_equal(r2.mesh.cells, r.mesh.cells)
    assert len(r2.updated_sheets) == 0 and r2.dual == r.dual
    # update_dual from Python gives the same dual.
    u, us, uc = hexdual.update_dual(d, m, r.mesh, r.new_hex_of_old, r.new_vertex_of_old)
    assert u == r.dual and us.tolist() == r.updated_sheets.tolist()


def test_dice_extract_collapse_counts():
    m = hexdual.grid_box(4, 4, 4)
    d = hexdual.compute_dual(m)
    # Dicing a grid sheet splits its 16 hexes: +16 hexes, +1 sheet, two new sheets.
    r = hexdual.dice(m, 0, dual=d)
    assert (r.mesh.n_hexes, r.dual.n_sheets, len(r.new_sheets)) == (80, 13, 2)
    assert r.dual == hexdual.compute_dual(r.mesh)
    # Extracting it removes its 16 hexes and the sheet.
    r = hexdual.extract_sheet(m, 0)
    assert (r.mesh.n_hexes, r.dual.n_sheets) == (48, 11)
    assert r.new_sheet_of_old[0] == 2**32 - 1
    # An interior chord (length 4) collapses: 60 hexes, chords - 1, sheets unchanged.
    interior = [c for c in range(d.n_chords)
                if all(m.cell_data["ijk"][h][b] in (1, 2) for h in d.chord_hexes(c) for b in range(3)
                       if b != d.chord_entries(c)[0] % 6 // 2)]
    assert len(interior) == 3 * 4  # 2x2 interior columns per axis
    r = hexdual.collapse_chord(m, interior[0], diagonal=1, dual=d)
    assert (r.mesh.n_hexes, r.dual.n_chords, r.dual.n_sheets) == (60, 47, 12)
    assert r.dual == hexdual.compute_dual(r.mesh)


@pytest.mark.parametrize("op, reason", [
    (lambda m: hexdual.pillow(m, []), "empty_set"),
    (lambda m: hexdual.pillow(m, [999]), "hex_out_of_range"),
    (lambda m: hexdual.pillow(m, list(range(64))), "nothing_to_pillow"),
    (lambda m: hexdual.pillow(m, [0], shrink=1.5), "bad_parameter"),
    # hexes (1,1,1) and (2,2,1) share only an edge; (1,1,1) and (2,2,2) only a vertex
    (lambda m: hexdual.pillow(m, [21, 26]), "non_manifold_edge"),
    (lambda m: hexdual.pillow(m, [21, 42]), "non_manifold_vertex"),
    (lambda m: hexdual.dice(m, 12), "sheet_out_of_range"),
    (lambda m: hexdual.extract_sheet(m, 40), "sheet_out_of_range"),
    (lambda m: hexdual.collapse_chord(m, 48), "chord_out_of_range"),
    (lambda m: hexdual.collapse_chord(m, 0, diagonal=2), "bad_parameter"),
    (lambda m: hexdual.pillow_faces(m, [0], [6 * 1]), "face_not_on_set_boundary"),
])
def test_refused_operations(op, reason):
    m = hexdual.grid_box(4, 4, 4)
    with pytest.raises(hexdual.SheetOpError) as e:
        op(m)
    assert e.value.reason == reason, str(e.value)
    assert str(e.value)


def test_dual_argument_errors():
    m = hexdual.grid_box(2, 2, 2)
    d = hexdual.compute_dual(m)
    for f in (d.sheet, d.sheet_edges, d.sheet_faces, d.sheet_hexes):
        with pytest.raises(IndexError):
            f(6)
    for f in (d.chord, d.chord_entries, d.chord_hexes, d.chord_ends):
        with pytest.raises(IndexError):
            f(-1)
    with pytest.raises(ValueError):
        hexdual.pillow(hexdual.grid_box(3, 3, 3), [0], dual=d)
    with pytest.raises(hexdual.Error):
        hexdual.update_dual(d, m, m, [0], [0])
    assert not hexdual.compute_dual(m, classify=False).classified


def test_pillow_faces_builds_a_face_pillow_template():
    # One hex, its x+ face (local face 1) pillowed: 2 hexes, thesis template a.
    m = hexdual.grid_box(1, 1, 1)
    r = hexdual.pillow_faces(m, [0], [1], shrink=0.5)
    assert r.mesh.n_hexes == 2
    assert hexdual.templates.check(r.mesh)["equivalent_to"] == "face-pillow"


def test_result_chord_maps():
    # Collapsing chord c removes it: its image is 2^32-1; the other 47 chords map onto the
    # 47 of the result, each once.
    m = hexdual.grid_box(4, 4, 4)
    d = hexdual.compute_dual(m)
    c = int(d.hex_chords[21, 0])  # the chord along x through hex (1,1,1): interior column
    r = hexdual.collapse_chord(m, c, dual=d)
    inv = 2**32 - 1
    assert r.new_chord_of_old[c] == inv
    rest = np.delete(r.new_chord_of_old, c)
    assert sorted(rest.tolist()) == list(range(47))
    assert len(r.updated_chords) > 0 and np.all(np.diff(r.updated_chords.astype(np.int64)) > 0)
    assert isinstance(r, hexdual.SheetOpResult) and isinstance(r.dual, hexdual.Dual)
