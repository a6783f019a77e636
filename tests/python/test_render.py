"""tools/render.py: the pictures it writes have the asked size and show what was asked
(the PNG is read back with VTK and its pixels counted), and bad requests are refused."""
import os
import subprocess
import sys

import numpy as np
import pytest

import hexdual
from conftest import EXAMPLES, ROOT, require

RENDER = os.path.join(ROOT, "tools", "render.py")


def run(*args):
    env = dict(os.environ)
    return subprocess.run([sys.executable, RENDER, *map(str, args)], capture_output=True, text=True, env=env)


def pixels(path):
    vtk = require("vtk")
    from vtk.util.numpy_support import vtk_to_numpy
    r = vtk.vtkPNGReader()
    r.SetFileName(str(path))
    r.Update()
    img = r.GetOutput()
    w, h, _ = img.GetDimensions()
    a = vtk_to_numpy(img.GetPointData().GetScalars()).reshape(h, w, -1)[:, :, :3]
    return w, h, a


def count_colour(a, rgb, tol=40):
    return int(np.sum(np.all(np.abs(a.astype(int) - np.array(rgb)) < tol, axis=2)))


@pytest.fixture(scope="module")
def pillowed(tmp_path_factory):
    require("vtk")
    d = tmp_path_factory.mktemp("render")
    g = hexdual.grid_box(4, 4, 4)
    r = hexdual.pillow(g, [21, 22, 25, 26, 37, 38, 41, 42])
    p = d / "p.vtu"
    hexdual.write(r.mesh, str(p))
    return d, p, int(r.new_sheets[0])


def test_sheet_picture(pillowed):
    d, p, s = pillowed
    out = d / "sheet.png"
    r = run(p, out, "--sheet", s, "--size", "640x480", "--title", "pillow")
    assert r.returncode == 0, r.stderr
    assert "sheet_quads 24" in r.stdout  # the pillow sheet of a 2x2x2 block: 24 quads
    w, h, a = pixels(out)
    assert (w, h) == (640, 480)
    # The sheet is drawn in its own green, over a white background.
    assert count_colour(a, (51, 173, 82)) > 2000
    assert count_colour(a, (255, 255, 255), tol=3) > 0.3 * w * h


def test_cut_and_colour_by_sheet(pillowed):
    d, p, s = pillowed
    out = d / "cut.png"
    r = run(p, out, "--cut", "z", "--color", "sheet", "--sheet", s)
    assert r.returncode == 0, r.stderr
    # Cut at the middle of z: the hexes with centre z <= 2: half of the 64 + 24.
    assert "hexes 44" in r.stdout
    w, h, a = pixels(out)
    assert (w, h) == (800, 600)
    # categorical colours: grey (not in the sheet) and red-orange (in it)
    assert count_colour(a, (158, 158, 158), tol=25) > 1000 and count_colour(a, (230, 89, 51), tol=45) > 200


def test_refined_mesh_cut_at_a_plane(tmp_path):
    # The corner block of 4x4x4 refined (hexdual.refine), cut at x = 1: every hex of the
    # input cells i = 0 has its centre at x <= 1, every other hex beyond it (the children of
    # a cell lie in it), so the hexes drawn are those whose source cell has i = 0.
    m, _ = hexdual.refine(hexdual.grid_box(4, 4, 4), "box:0-1,0-1,0-1", order="xyz")
    p = tmp_path / "r.vtu"
    hexdual.write(m, str(p))
    expect = int(np.sum(m.cell_data["source_ijk"][:, 0] == 0))
    out = tmp_path / "r.png"
    r = run(p, out, "--color", "level", "--cut", "x", "--cut-at", "1.0")
    assert r.returncode == 0, r.stderr
    assert "hexes %d," % expect in r.stdout
    w, h, a = pixels(out)
    # level 0 grey and level 1 red-orange (render.py's category colours 0 and 1), as lit:
    # by hue, not by value (the faces are shaded by their angle to the light).
    r_, g_, b_ = (a[:, :, i].astype(int) for i in range(3))
    grey = (abs(r_ - g_) < 6) & (abs(g_ - b_) < 6) & (r_ > 60) & (r_ < 200)
    orange = (r_ - g_ > 60) & (g_ > b_)
    # The cut face: 3 of its 16 input cells are unchanged (the grey corner), 13 refined.
    assert grey.sum() > 10000 and orange.sum() > 3 * grey.sum()
    r = run(p, tmp_path / "x.png", "--cut-at", "1.0")
    assert r.returncode != 0 and "--cut-at needs --cut" in r.stderr


def test_histogram_picture(tmp_path):
    out = tmp_path / "h.png"
    # The three-concave table: 177 of its 200 hexes have coordinates (docs/thesis.md), 129 of
    # them flat (scaled Jacobian 0: the bin [0, 0.2)).
    r = run(os.path.join(EXAMPLES, "thesis-three-concave-template.txt"), out, "--histogram", "--bins", "10")
    assert r.returncode == 0, r.stderr
    assert "undefined 23" in r.stdout
    counts = eval(r.stdout.split("counts ")[1].split("]")[0] + "]")
    assert sum(counts) == 177 and counts[5] >= 129
    w, h, a = pixels(out)
    assert (w, h) == (800, 600)
    assert count_colour(a, (60, 76, 190)) > 500  # the bars


def test_refused_requests(pillowed, tmp_path):
    d, p, s = pillowed
    r = run(p, tmp_path / "x.png", "--color", "nonesuch")
    assert r.returncode != 0 and "no such cell data" in r.stderr and "ijk" in r.stderr
    r = run(p, tmp_path / "x.png", "--sheet", 999)
    assert r.returncode != 0 and "sheets" in r.stderr
    r = run(p, tmp_path / "x.png", "--color", "sheet")
    assert r.returncode != 0 and "--sheet" in r.stderr
    r = run(tmp_path / "missing.vtu", tmp_path / "x.png")
    assert r.returncode != 0 and "missing.vtu" in r.stderr
    r = run(p, tmp_path / "x.jpg")
    assert r.returncode != 0 and ".png" in r.stderr
    assert not any(f.endswith(".png") for f in os.listdir(tmp_path))


def test_gallery_script_makes_every_picture(tmp_path):
    # tools/gallery.py regenerates the pictures of docs/gallery.md: thirteen 800x600 PNGs,
    # and its printed numbers are the ones their captions give.
    require("vtk")
    r = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "gallery.py"), str(tmp_path)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    names = sorted(os.listdir(tmp_path))
    assert names == sorted(os.listdir(os.path.join(ROOT, "tools", "gallery")))
    assert len(names) == 13
    for n in names:
        w, h, a = pixels(tmp_path / n)
        assert (w, h) == (800, 600), n
        assert len(np.unique(a.reshape(-1, 3), axis=0)) > 50, n  # not a blank picture
    assert "scaled Jacobian min 0.8640 ave 0.9916" in r.stdout
    assert "pillowed_block.png: sheet 18, 24 quads drawn, closed True, euler 2" in r.stdout
    assert "three_concave_sheet.png: sheet 6 of 24, 22 quads, 177 of 200 hexes" in r.stdout
    # The refinement pictures. Figure 3-3: 9 columns, each a 1-to-8 (f) over a 1-to-6 (e)
    # over an edge pillow (b): 9 x (8 + 6 + 3) = 153.
    assert "refine_fig3_3.png: 27 -> 153 hexes, templates b 9, e 9, f 9;" in r.stdout
    # Figure 3-6 and 3-10: docs/thesis.md's comparison table (99 with z first; 236, order xyz).
    assert "refine_fig3_6.png: 27 -> 99 hexes, order zxy," in r.stdout
    assert "refine_fig3_10.png: 64 -> 236 hexes, templates a 2, b 18, c 6, e 12, f 8;" in r.stdout
    # The quick start's numbers (docs/guide/quickstart.md) and the thesis's Table 4-1.
    assert "refine_dem_top: 13,600 -> 42,160 hexes" in r.stdout
    assert "refine_dem_peak: 13,600 -> 16,168 -> 22,296 hexes" in r.stdout
    assert "refine_table4_1.png: 960 -> 4,320 -> 17,760 -> 71,520 hexes" in r.stdout
