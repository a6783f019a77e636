"""hexdual.refine / plan / parse_region: conforming 2-refinement from Python, against the
thesis's Table 4-1, counts derived hex by hex, the CLI's --json for the same input (a
second path through the library), and the refusals with their messages."""
import os

import numpy as np
import pytest

import hexdual
from conftest import DATA, EXAMPLES, cli, cli_json

NAMES = hexdual.templates.names()
TID = {name: NAMES.index(name) + 1 for name in NAMES}  # cell data 'template': 1 + library index


def comparable(report):
    """A refine report without what differs between two runs of the same input: the
    timings, and the output file (the CLI's path, None from Python)."""
    out = dict(report)
    out.pop("output")
    out["levels"] = [{k: v for k, v in level.items() if k != "seconds"} for level in report["levels"]]
    return out


def test_table_4_1_three_levels_and_the_cli(tmp_path):
    # The thesis's Table 4-1: a 20x12x4 grid refined under its top, three times:
    # 960 -> 4,320 -> 17,760 -> 71,520 hexes.
    g = hexdual.grid_box(20, 12, 4)
    m, r = hexdual.refine(g, "top:1", levels=3)
    assert [it["elements"] for it in r["iterations"]] == [960, 4320, 17760, 71520]
    assert m.n_hexes == 71520 and len(r["levels"]) == 3
    assert all(lv["check"]["conforming"] and lv["check"]["dangling_chords"] == 0 and lv["check"]["inverted"] == 0
               and lv["check"]["boundary_euler"] == 2 for lv in r["levels"])
    assert r["output"] is None
    assert g.n_hexes == 960 and "level" not in g.cell_data  # the mesh given is left as it was
    # The same dict as `hexdual refine --json` for the same grid (--grid makes unit cells too).
    out = tmp_path / "t41.vtu"
    c = cli_json("refine", "--grid", "20x12x4", "--region", "top:1", "--levels", "3", "-o", out)
    assert c["output"] == str(out)
    assert comparable(r) == comparable(c)
    # ... and the same mesh: its cells and cell data as the CLI wrote them.
    back = hexdual.read(str(out))
    np.testing.assert_array_equal(back.cells, m.cells)
    np.testing.assert_allclose(back.points, m.points)
    for name in ("level", "template", "source_cell"):
        np.testing.assert_array_equal(back.cell_data[name], m.cell_data[name])


def test_corner_block_templates_and_cell_data():
    # A 2x2x2 corner block of a 4x4x4 grid, order xyz: 236 hexes (docs/thesis.md, derived hex by hex
    # in tests/refine/test_refine_counts.cpp) from templates a x2, b x18, c x6, e x12, f x8
    # (46 refined hexes; 64 - 46 = 18 unchanged).
    g = hexdual.grid_box(4, 4, 4)
    m, r = hexdual.refine(g, ["box:0-1,0-1,0-1"], order="xyz")
    lv = r["levels"][0]
    counts = {"face-pillow": 2, "edge-pillow": 18, "vertex-pillow": 6, "one-to-six": 12, "one-to-eight": 8}
    assert m.n_hexes == 236 and lv["template_counts"] == counts
    assert lv["zones"][0]["urz"] == "0-1,0-1,0-1" and lv["zones"][0]["order"] == "xyz"
    cd = m.cell_data
    for name in ("level", "source_cell", "template", "scaled_jacobian", "source_ijk"):
        assert len(cd[name]) == 236, name
    level, template, source = cd["level"], cd["template"], cd["source_cell"]
    # Output hexes per template = parents x the template's hexes: a 2x2, b 18x3, c 6x4,
    # e 12x6, f 8x8; the 18 unchanged input cells keep template 0 (two-slabs, d, unused).
    expect = {0: 18, TID["face-pillow"]: 4, TID["edge-pillow"]: 54, TID["vertex-pillow"]: 24,
              TID["one-to-six"]: 72, TID["one-to-eight"]: 64}
    assert {int(t): int(n) for t, n in zip(*np.unique(template, return_counts=True))} == expect
    # level 0 exactly where the hex is an unchanged input cell, 1 elsewhere.
    np.testing.assert_array_equal(level == 0, template == 0)
    assert set(np.unique(level)) == {0, 1}
    # source_cell: every hex lies in its input cell (unit cells: the floor of its centre).
    centre = np.asarray(m.points)[np.asarray(m.cells)].mean(axis=1)
    ijk = np.floor(centre).astype(int)
    np.testing.assert_array_equal(source, ijk[:, 0] + 4 * (ijk[:, 1] + 4 * ijk[:, 2]))
    np.testing.assert_array_equal(cd["source_ijk"], ijk)
    # Each refined input cell's children count is its template's hex count; the 1-to-8
    # cells are the block's 8.
    f = np.unique(source[template == TID["one-to-eight"]], return_counts=True)
    assert sorted(f[0].tolist()) == sorted(i + 4 * (j + 4 * k) for i in (0, 1) for j in (0, 1) for k in (0, 1))
    assert set(f[1].tolist()) == {8}
    # scaled_jacobian is the hexes' own; the lowest is the vertex pillow's 1/sqrt(3).
    np.testing.assert_allclose(cd["scaled_jacobian"], hexdual.scaled_jacobians(m))
    assert abs(cd["scaled_jacobian"].min() - 1 / np.sqrt(3)) < 1e-9
    assert abs(r["iterations"][1]["min"] - 1 / np.sqrt(3)) < 1e-9


def test_plan_equals_the_cli_and_the_refinement():
    g = hexdual.grid_box(4, 4, 4)
    p = hexdual.plan(g, "box:0-1,0-1,0-1", order="xyz")
    assert p == cli_json("refine", "--grid", "4x4x4", "--region", "box:0-1,0-1,0-1", "--order", "xyz", "--plan")
    # 46 refined hexes (the 8 of the block and 38 transition hexes), 236 output hexes.
    assert (p["refined_hexes"], p["output_hexes"], p["sound"], p["problems"]) == (46, 236, True, [])
    fam = p["zones"][0]["families"]
    assert [f["axis"] for f in fam] == ["x", "y", "z"] and [f["rank"] for f in fam] == [1, 2, 3]
    assert [f["pieces"] for f in fam] == [2, 2, 2] and [f["slab_cells"] for f in fam] == [0, 4, 10]
    _, r = hexdual.refine(g, "box:0-1,0-1,0-1", order="xyz")
    assert p["template_counts"] == r["levels"][0]["template_counts"]
    assert p["zones"] == r["levels"][0]["zones"]


def test_nesting_grow_and_shrink():
    # A centred 2x2x2 box of 8x8x8, two levels. grow: level 1 also refines the box grown by
    # one input cell (4x4x4: +56 cells, rule "nesting") so that level 2's transition lies
    # in level 1's cells: 1,888 hexes after level 1 (the design's centred 4^3 of 8^3).
    m, r = hexdual.refine(hexdual.grid_box(8, 8, 8), "box:3-4,3-4,3-4", levels=2)
    c = r["levels"][0]["closure"]
    assert (c["marked"], c["refined"], c["added"]) == (8, 64, 56)
    assert [s["rule"] for s in c["steps"]] == ["nesting"]
    assert r["iterations"][1]["elements"] == 1888
    assert r["levels"][1]["closure"]["marked"] == 64  # the box's 4^3 finest cells at level 2
    # shrink: level 1 refines the 2x2x2 box only, and level 2's box of 4^3 finest cells
    # loses the layers whose transition would leave them: nothing is left.
    with pytest.raises(hexdual.RefineError, match="shrank away"):
        hexdual.refine(hexdual.grid_box(8, 8, 8), "box:3-4,3-4,3-4", levels=2, nesting="shrink")


def test_field_region_equals_the_box_it_marks():
    # field:NAME marks the cells whose cell data is not 0: the corner block's 8 cells give
    # the same refinement as box:0-1,0-1,0-1.
    g = hexdual.grid_box(4, 4, 4)
    ijk = g.cell_data["ijk"]
    g.set_cell_data("rock", np.all(ijk <= 1, axis=1).astype(np.int32))
    m, r = hexdual.refine(g, "field:rock", order="xyz")
    assert m.n_hexes == 236 and r["levels"][0]["closure"]["marked"] == 8
    # the field is carried to the children: 1 exactly in the hexes made inside the block
    assert set(np.unique(m.cell_data["rock"][m.cell_data["template"] == TID["one-to-eight"]])) == {1}


def test_dem_grid_as_the_quick_start(tmp_path):
    # The quick start (docs/guide/quickstart.md): the 40x34x10 geology grid (depth 7 km), its two cell layers under
    # the terrain refined: 13,600 -> 42,160 hexes; from the TerrainGrid, and from its file
    # with the CLI's report.
    t = hexdual.grid_dem(os.path.join(EXAMPLES, "jacksboro_fault_dem.asc"), columns=(40, 34), layers=10, depth=7000)
    m, r = hexdual.refine(t, "top:2")
    assert [it["elements"] for it in r["iterations"]] == [13600, 42160]
    assert r["levels"][0]["check"]["inverted"] == 0
    path = tmp_path / "geology.vtu"
    hexdual.write(t.mesh, str(path))
    m2, r2 = hexdual.refine(path, "top:2")  # a path (os.PathLike) works too
    assert comparable(r2) == comparable(cli_json("refine", path, "--region", "top:2", "-o", tmp_path / "o.vtu"))
    assert m2.n_hexes == 42160
    # Nodes follow the terrain: the refined mesh's top is the grid's top surface.
    assert np.asarray(m.points)[:, 2].max() == pytest.approx(np.asarray(t.mesh.points)[:, 2].max())


def test_parse_region():
    b = hexdual.parse_region("box:0-1,2-3,4-4")
    assert (b.kind, b.lo, b.hi, b.layers, b.field, str(b)) == ("box", (0, 2, 4), (1, 3, 4), None, None, "box:0-1,2-3,4-4")
    t = hexdual.parse_region("top:2")
    assert (t.kind, t.layers, t.lo) == ("top", 2, None)
    assert hexdual.parse_region("field:rock").field == "rock"
    # a parsed spec is accepted where a SPEC string is: 2 x 2 x 1 cells of a 6x6x6 grid
    _, r = hexdual.refine(hexdual.grid_box(6, 6, 6), [b, "box:0-0,0-0,0-0"])
    assert r["levels"][0]["closure"]["marked"] == 4 + 1


@pytest.mark.parametrize("spec,message", [
    ("box:0-1,0-1", "a box needs exactly three ranges"),
    ("cube:1", "unknown kind 'cube'"),
    ("top:0", "region 'top:0'"),
    ("box:1-0,0-1,0-1", "region 'box:1-0,0-1,0-1'"),
    ("field:", "region 'field:'"),
])
def test_malformed_spec_raises_with_the_message(spec, message):
    with pytest.raises(hexdual.Error, match=message) as e:
        hexdual.parse_region(spec)
    assert not isinstance(e.value, hexdual.RefineError)
    with pytest.raises(hexdual.Error, match=message):
        hexdual.refine(hexdual.grid_box(4, 4, 4), spec)
    # The CLI says the same, exit 1.
    c = cli("refine", "--grid", "4x4x4", "--region", spec, "--plan")
    assert c.returncode == 1 and message in c.stderr


def test_refusals_raise_with_the_message(tmp_path):
    g = hexdual.grid_box(4, 4, 4)
    with pytest.raises(hexdual.Error, match="outside the grid's cells 0-3"):
        hexdual.refine(g, "box:0-4,0-1,0-1")
    with pytest.raises(hexdual.Error, match="no hex attribute 'rock'"):
        hexdual.refine(g, "field:rock")
    with pytest.raises(hexdual.Error, match="only 4 cell layers"):
        hexdual.plan(g, "top:9")
    with pytest.raises(hexdual.Error, match="order 'xxy'"):
        hexdual.refine(g, "top:1", order="xxy")
    # A mesh that is not a structured grid: one hex of a grid pillowed.
    p = hexdual.pillow(hexdual.grid_box(3, 3, 3), [13]).mesh
    with pytest.raises(hexdual.Error, match="box: and top: need a structured grid"):
        hexdual.refine(p, "box:0-1,0-1,0-1")
    f = tmp_path / "pillowed.vtk"
    hexdual.write(p, str(f))
    with pytest.raises(hexdual.Error, match="box:0-1,0-1,0-1.*box: and top: need a structured grid"):
        hexdual.plan(str(f), "box:0-1,0-1,0-1")
    # closure=False: a box of one cell layer along x inside the domain has a lone sheet
    # with no partner (rule "pairing"); closure would grow it to 2 layers.
    g6 = hexdual.grid_box(6, 6, 6)
    with pytest.raises(hexdual.RefineError, match="closure rule 'pairing'.*2-2,2-3,2-3"):
        hexdual.refine(g6, "box:2-2,2-3,2-3", closure=False)
    with pytest.raises(hexdual.RefineError, match="closure rule 'pairing'"):
        hexdual.plan(g6, "box:2-2,2-3,2-3", closure=False)
    # ... which closure grows by one layer: the 2x2x2 box.
    _, r = hexdual.refine(g6, "box:2-2,2-3,2-3")
    c = r["levels"][0]["closure"]
    assert (c["marked"], c["refined"], [s["rule"] for s in c["steps"]]) == (4, 8, ["pairing"])
    assert issubclass(hexdual.RefineError, hexdual.Error) and "dual/ checks" in hexdual.RefineError.__doc__


def test_argument_errors():
    g = hexdual.grid_box(2, 2, 2)
    with pytest.raises(ValueError, match="levels must be at least 1"):
        hexdual.refine(g, "top:1", levels=0)
    with pytest.raises(ValueError, match="at most 12"):
        hexdual.refine(g, "top:1", levels=13)
    with pytest.raises(ValueError, match="nesting must be 'grow' or 'shrink'"):
        hexdual.refine(g, "top:1", nesting="deep")
    with pytest.raises(TypeError, match="SPEC strings or RegionSpec"):
        hexdual.refine(g, [1])
    with pytest.raises(TypeError, match="hexdual.Mesh"):
        hexdual.refine(42, "top:1")
    with pytest.raises(hexdual.Error, match="no region given"):
        hexdual.refine(g, [])


def test_progress_callback():
    seen = []
    hexdual.refine(hexdual.grid_box(3, 3, 3), "top:1", levels=2, progress=lambda phase, f: seen.append((phase, f)))
    fractions = [f for _, f in seen]
    assert fractions == sorted(fractions) and fractions[0] == 0.0 and seen[-1] == ("done", 1.0)
    assert any(p.startswith("level 2:") for p, _ in seen)

    def stop(phase, f):
        raise KeyError("stopped at " + phase)
    # The callback's exception stops the refinement and reaches the caller as it is.
    with pytest.raises(KeyError, match="stopped at level 1: planning"):
        hexdual.refine(hexdual.grid_box(3, 3, 3), "top:1", progress=stop)


def test_baseline_methods_on_the_same_box(tmp_path):
    # A 4x4x4 corner block of a 12^3 grid (cells 4-7): the side-by-side counts of docs/guide/refinement.md#pillowing.
    # 3-refinement by hand: 64 x 27 + 6 faces x 16 x 13 + 12 edges x 4 x 5 + 8 corners kept
    # + (1728 - 64 - 96 - 48 - 8) = 1728 + 1248 + 240 + 8 + 1512 = 4,736; its worst hex is
    # the face-13 template's 4/13 (thesis Figure 3-1: 0.3077).
    g = hexdual.grid_box(12, 12, 12)
    m, r = hexdual.refine(g, "box:4-7,4-7,4-7", method="3-refinement")
    assert r["method"] == "3-refinement" and m.n_hexes == 4736
    assert r["iterations"][1]["min"] == pytest.approx(4 / 13)
    assert r["levels"][0]["zones"] == [{"urz": "4-7,4-7,4-7"}]
    m2, r2 = hexdual.refine(g, "box:4-7,4-7,4-7")
    assert r2["method"] == "2-refinement" and r2["iterations"][1]["min"] == pytest.approx(3 ** -0.5)
    for method in ("pillow1", "pillow2"):
        mp, rp = hexdual.refine(g, "box:4-7,4-7,4-7", method=method)
        assert rp["method"] == method and rp["levels"][0]["check"]["conforming"]
        assert rp["levels"][0]["check"]["inverted"] == 0
        # the same count as the CLI
        c = cli_json("refine", "--grid", "12x12x12", "--region", "box:4-7,4-7,4-7", "--method", method,
                     "-o", tmp_path / (method + ".vtu"))
        assert c["iterations"][1]["elements"] == mp.n_hexes
    with pytest.raises(hexdual.Error, match="method 'octree'"):
        hexdual.refine(g, "box:4-7,4-7,4-7", method="octree")
    with pytest.raises(hexdual.Error, match="one level"):
        hexdual.refine(g, "box:4-7,4-7,4-7", method="pillow1", levels=2)


def test_refine_smooth_matches_the_cli(tmp_path):
    # Pillowing with one transition layer starts at 0.3464 on this box; smoothing raises
    # the minimum (never lowers it), the result is checked again, and the numbers are the
    # CLI's for the same input.
    g = hexdual.grid_box(12, 12, 12)
    m, r = hexdual.refine(g, "box:4-7,4-7,4-7", method="pillow1", smooth=4, freeze_unrefined=True)
    assert r["smooth"]["before"]["min"] == pytest.approx(r["iterations"][1]["min"])
    assert r["smooth"]["after"]["min"] > r["smooth"]["before"]["min"] + 0.1
    assert r["smoothed_check"] == {"conforming": True, "dangling_chords": 0, "boundary_euler": 2, "inverted": 0,
                                   "degenerate": 0}
    sj = hexdual.scaled_jacobians(m)
    np.testing.assert_allclose(m.cell_data["scaled_jacobian"], sj, atol=1e-12)
    assert sj.min() == pytest.approx(r["smooth"]["after"]["min"])
    c = cli_json("refine", "--grid", "12x12x12", "--region", "box:4-7,4-7,4-7", "--method", "pillow1", "--smooth",
                 "--iterations", "4", "--freeze-unrefined", "-o", tmp_path / "s.vtu")
    assert c["smooth"]["after"] == r["smooth"]["after"]


def test_concave_l_kept_and_the_cli(tmp_path):
    # The L of tests/refine/test_concave_refine.cpp (counts derived there): 8,496 hexes
    # with 12 two-concave blocks; concave=False grows it to its bounding box.
    g = hexdual.grid_box(12, 12, 12)
    regions = ["box:2-9,0-11,2-5", "box:6-9,0-11,6-9"]
    m, r = hexdual.refine(g, regions)
    assert m.n_hexes == 8496
    zone = r["levels"][0]["zones"][0]
    assert zone["parts"] == ["2-9,0-11,2-5", "6-9,0-11,6-9"]
    assert zone["concave_axis"] == "y" and zone["concave_edges"] == 1
    assert r["levels"][0]["template_counts"]["two-concave"] == 12
    c = cli_json("refine", "--grid", "12x12x12", "--region", regions[0], "--region", regions[1], "-o", tmp_path / "l.vtu")
    assert comparable(r) == comparable(c)
    boxed, rb = hexdual.refine(g, regions, concave=False)
    assert "parts" not in rb["levels"][0]["zones"][0] and boxed.n_hexes > m.n_hexes
    p = hexdual.plan(g, regions)
    assert p["output_hexes"] == 8496 and p["sound"]
    assert hexdual.plan(g, regions, concave=False)["output_hexes"] == boxed.n_hexes


def test_table_e1_three_concave_notch():
    # Table E-1 (i): the 6^3 box minus its far 4^3 octant in an 8^3 grid, refined with the
    # thesis's three-concave template: 2,320 elements with the family order xyz (the
    # thesis's count; tests/refine/test_concave_refine.cpp), smoothed min above 0.45.
    g = hexdual.grid_box(8, 8, 8)
    regions = ["box:0-5,0-5,0-1", "box:0-1,0-5,2-5", "box:2-5,0-1,2-5"]
    m, r = hexdual.refine(g, regions, order="xyz", smooth=10)
    assert m.n_hexes == 2320
    zone = r["levels"][0]["zones"][0]
    assert zone["concave_axis"] is None and zone["concave_edges"] == 3
    assert r["levels"][0]["template_counts"]["three-concave"] == 1
    assert r["smooth"]["after"]["min"] >= 0.45


def test_table_e1_valid_as_built_without_unused_vertices():
    # The same notch without smooth: the template's forced-flat hexes are smoothed in the
    # mesh as refinement builds it (concave_smoothing), so the result is valid, at least
    # 0.2, and no vertex is left unused (the 13 lattice nodes inside the tripod dropped).
    g = hexdual.grid_box(8, 8, 8)
    m, r = hexdual.refine(g, ["box:0-5,0-5,0-1", "box:0-1,0-5,2-5", "box:2-5,0-1,2-5"], order="xyz")
    zs = r["levels"][0]["concave_smoothing"]
    assert len(zs) == 1 and zs[0]["block_hexes"] == 200 and zs[0]["min_before"] == 0 and zs[0]["invalid"] == 0
    sj = hexdual.scaled_jacobians(m)
    assert sj.min() >= 0.2
    assert r["levels"][0]["check"]["inverted"] == 0 and r["levels"][0]["check"]["degenerate"] == 0
    assert r["iterations"][1]["degenerate"] == 0
    assert np.unique(m.cells).size == m.n_vertices


def test_invalid_result_raises_unless_allow_invalid(tmp_path):
    # An 8 x 2 x 2 grid of unit cells whose last cell layer is squashed flat (the x = 8
    # face moved onto x = 7): 4 hexes of zero thickness that no refinement of the 2^3 block
    # at x = 0-1 touches. The result keeps them: RefineError naming them, unless
    # allow_invalid, which returns them counted (as `hexdual refine --allow-invalid`, exit 3).
    g = hexdual.grid_box(8, 2, 2, extent=(8, 2, 2))
    p = g.points
    p[p[:, 0] == 8, 0] = 7
    with pytest.raises(hexdual.RefineError, match="4 degenerate hexes"):
        hexdual.refine(g, "box:0-1,0-1,0-1")
    m, r = hexdual.refine(g, "box:0-1,0-1,0-1", allow_invalid=True)
    assert r["levels"][0]["check"]["degenerate"] == 4 and r["iterations"][1]["degenerate"] == 4
    sj = hexdual.scaled_jacobians(m)
    assert (sj >= 1e29).sum() == 4
    path = tmp_path / "flat.vtk"
    hexdual.write(g, str(path))
    c = cli("refine", path, "--region", "box:0-1,0-1,0-1", "--allow-invalid", "-o", tmp_path / "o.vtu", check=False)
    assert c.returncode == 3 and "4 degenerate hexes" in c.stderr
    assert hexdual.read(str(tmp_path / "o.vtu")).n_hexes == m.n_hexes


@pytest.mark.parametrize("method", ["3-refinement", "pillow1", "pillow2"])
def test_baselines_follow_the_validity_rule(method):
    # The grid of the test above: every baseline's transition stays in x <= 3, so the 4
    # flat hexes of the last layer are the result's, the baseline's own hexes valid.
    g = hexdual.grid_box(8, 2, 2, extent=(8, 2, 2))
    p = g.points
    p[p[:, 0] == 8, 0] = 7
    with pytest.raises(hexdual.RefineError, match="4 degenerate hexes"):
        hexdual.refine(g, "box:0-1,0-1,0-1", method=method)
    m, r = hexdual.refine(g, "box:0-1,0-1,0-1", method=method, allow_invalid=True)
    assert r["levels"][0]["check"]["degenerate"] == 4 and r["levels"][0]["closure"]["steps"] == []
    sj = hexdual.scaled_jacobians(m)
    assert (sj >= 1e29).sum() == 4 and ((sj > 1e-9) & (sj <= 1)).sum() == m.n_hexes - 4


def test_three_refinement_of_a_published_mesh_equals_the_cli(tmp_path):
    # Issue 24: a mesh that is not a grid, refined by 3-refinement (node marking). Hex 0
    # and hex 100 of double_hinge.mesh: the counts add up template by template (27, 13
    # and 5 children; every other input hex copied), and the CLI's --json is the same.
    path = os.path.join(DATA, "published", "double_hinge.mesh")
    m, r = hexdual.refine(path, ["cells:0,100"], method="3-refinement")
    lv = r["levels"][0]
    uses = lv["template_counts"]
    children = {"full-27": 27, "face-13": 13, "edge-5": 5}
    assert set(uses) <= set(children) and uses.get("full-27", 0) >= 2
    assert m.n_hexes == 3770 - sum(uses.values()) + sum(children[t] * n for t, n in uses.items())
    assert lv["closure"]["marked"] == 2
    out = str(tmp_path / "out.vtu")
    c = cli_json("refine", path, "--region", "cells:0,100", "--method", "3-refinement", "-o", out)
    assert c["levels"][0]["template_counts"] == uses and c["iterations"] == r["iterations"]
    assert hexdual.plan(path, "cells:0,100", method="3-refinement")["template_counts"] == uses
    # The source cells: hex 0's 27 children name it.
    assert int(np.count_nonzero(m.cell_data["source_cell"] == 0)) == 27
    # Without the method: 2-refinement, which closure lets pair here (hex 0 is at a valence-3
    # edge: one hex joins); without closure it is refused, naming the method that works.
    m2, r2 = hexdual.refine(path, "cells:0")
    assert r2["levels"][0]["closure"]["refined"] == 1 + r2["levels"][0]["closure"]["added"]
    assert m2.n_hexes == r2["iterations"][1]["elements"] > 3770
    with pytest.raises(hexdual.RefineError, match="--method 3-refinement"):
        hexdual.refine(path, "cells:0", closure=False)
    assert hexdual.parse_region("ball:0,0,0,1").kind == "ball"
    assert hexdual.parse_region("aabb:0,0,0,1,1,1").kind == "aabb"
    assert hexdual.parse_region("cells:1,2").kind == "cells"
