"""Every command on the published meshes of tests/data/published (issue 23 item 5), as a
user runs them, against counts made without hexdual (hexcounts.py): entity counts of the
cells, sheet sizes by the definition, the files' own cells and points after a round trip
through every format, and the refusals. (pillow, dice and collapse-chord on them:
tests/dual/test_sheet_ops_*cli.cpp; quality against VTK's Verdict, sheets and chords,
orient: test_orient.py.)"""
import json
import os

import numpy as np
import pytest

import hexdual
from conftest import DATA, cli, cli_json
from hexcounts import entity_counts, sheet_hex_counts

PUBLISHED = os.path.join(DATA, "published")
NAMES = ["bone_octree.vtk", "double_hinge.mesh", "ellipsoid.mesh", "rockerarm.mesh"]
# hexes per file, from tests/data/published/README.md (the files' own element counts)
HEXES = {"bone_octree.vtk": 8619, "double_hinge.mesh": 3770, "ellipsoid.mesh": 6816, "rockerarm.mesh": 10600}


def path(name):
    return os.path.join(PUBLISHED, name)


@pytest.mark.parametrize("name", NAMES)
def test_info_counts_the_cells_entities(name):
    raw = hexdual.read_raw(path(name))
    truth = entity_counts(raw["cells"])
    info = cli_json("info", path(name))
    assert info["hexes"] == HEXES[name] == len(raw["cells"])
    for key in ("vertices", "faces", "edges", "boundary_faces"):
        assert info[key] == truth[key], key
    # 6 half-faces per hex: each interior face twice, each boundary face once
    assert 6 * info["hexes"] == 2 * info["faces"] - info["boundary_faces"]
    lo, hi = raw["points"].min(axis=0), raw["points"].max(axis=0)
    np.testing.assert_allclose(info["bbox"], [lo, hi], rtol=1e-9)
    assert info["structured"] is None
    assert cli("check", path(name)).returncode == 0


@pytest.mark.parametrize("name", ["double_hinge.mesh", "ellipsoid.mesh"])
def test_dual_sheet_sizes_and_extract_sheet(name, tmp_path):
    dual = cli_json("dual", path(name))
    sizes = sorted(s["hexes"] for s in dual["sheet_list"])
    assert sizes == sheet_hex_counts(hexdual.read_raw(path(name))["cells"])
    # Collapsing sheet 1 removes its hexes and that sheet.
    out = str(tmp_path / "extracted.vtu")
    r = cli("extract-sheet", path(name), "--sheet", 1, "-o", out, "--json")
    assert r.returncode == 0, r.stderr
    rep = json.loads(r.stdout)
    sheet = dual["sheet_list"][1]
    assert not sheet["self_intersecting"]
    assert rep["removed_hexes"] == sheet["hexes"]
    assert rep["hexes"] == HEXES[name] - sheet["hexes"]
    assert rep["sheets"] == dual["sheets"] - 1
    assert cli("check", out).returncode == 0


@pytest.mark.parametrize("fmt", ["vtk", "vtu", "msh2", "msh4", "mesh", "ovm"])
def test_convert_round_trip_keeps_cells_and_points(fmt, tmp_path):
    for name in ("bone_octree.vtk", "double_hinge.mesh"):
        raw = hexdual.read_raw(path(name))
        mid = str(tmp_path / ("mid." + {"msh2": "msh", "msh4": "msh"}.get(fmt, fmt)))
        back = str(tmp_path / "back.vtu")
        r = cli("convert", path(name), mid, "--format", fmt)
        assert r.returncode == 0, r.stderr
        assert cli("convert", mid, back).returncode == 0
        again = hexdual.read_raw(back)
        assert np.array_equal(again["cells"], raw["cells"]), (name, fmt)
        np.testing.assert_allclose(again["points"], raw["points"], rtol=0, atol=1e-12 * np.abs(raw["points"]).max())


def test_smooth_keeps_the_topology_and_never_lowers_the_minimum(tmp_path):
    out = str(tmp_path / "smoothed.vtu")
    r = cli("smooth", path("ellipsoid.mesh"), "-o", out, "--iterations", 1, "--json")
    assert r.returncode == 0, r.stderr
    rep = json.loads(r.stdout)
    before = hexdual.scaled_jacobians(hexdual.read(path("ellipsoid.mesh")))
    after = hexdual.scaled_jacobians(hexdual.read(out))
    assert rep["before"]["min"] == pytest.approx(before.min(), abs=1e-9)
    assert after.min() >= before.min() and rep["after"]["min"] == pytest.approx(after.min(), abs=1e-9)
    assert np.array_equal(hexdual.read_raw(out)["cells"], hexdual.read_raw(path("ellipsoid.mesh"))["cells"])


def test_refine_an_unstructured_mesh_or_say_why(tmp_path):
    out = str(tmp_path / "refined.vtu")
    # Issue 24: a box names input-grid cells, which this mesh has not; the refusal says what to use.
    for method in ("2-refinement", "3-refinement"):
        r = cli("refine", path("ellipsoid.mesh"), "--region", "box:0-1,0-1,0-1", "--method", method, "-o", out)
        assert r.returncode == 1 and "'box:0-1,0-1,0-1': box: and top: need a structured grid" in r.stderr
        assert not os.path.exists(out)
    # A ball inside, 2-refinement: the marked hexes (centroids in the ball, counted here) and
    # those closure adds are each split 1 to 8; every other hex keeps one or gets a template.
    mesh = hexdual.read(path("ellipsoid.mesh"))
    cent = mesh.points[mesh.cells].mean(axis=1)
    inside = int((np.linalg.norm(cent, axis=1) <= 0.1).sum())
    r = cli("refine", path("ellipsoid.mesh"), "--region", "ball:0,0,0,0.1", "-o", out, "--json")
    assert r.returncode == 0, r.stderr
    rep = json.loads(r.stdout)
    level = rep["levels"][0]
    assert level["closure"]["marked"] == inside
    assert level["closure"]["refined"] == inside + level["closure"]["added"]
    refined = hexdual.read(out)
    assert refined.n_hexes == rep["iterations"][1]["elements"] > mesh.n_hexes
    assert hexdual.scaled_jacobians(refined).min() > 0
