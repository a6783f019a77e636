#!/usr/bin/env python3
"""Regenerates the README's gallery (tools/gallery/*.png) from the repository's own data
with tools/render.py. Every picture is made here, none by hand:

  dem_grid.png          the bundled Jacksboro fault DEM as a 40x34x10 terrain grid
                        (hexdual grid --dem ... --columns 40x34 --layers 10), coloured by
                        scaled Jacobian, z stretched 5 times
  dem_quality.png       the scaled Jacobian histogram of that grid (hexdual quality --histogram),
                        30 bins over [0.85, 1] where all its hexes lie
  pillowed_block.png    a 6x6x6 box grid whose central 2x2x2 block is pillowed (hexdual pillow):
                        the new sheet, a closed surface around the block, inside the translucent hexes
  pillowed_cut.png      the same mesh cut open at y = 3, coloured by scaled Jacobian
  three_concave_sheet.png  one sheet surface of the thesis's three-concave template (Table D-1,
                        tools/examples/thesis-three-concave-template.txt), the template's hexes
                        with coordinates translucent around it

Usage: PYTHONPATH=build/python python3 tools/gallery.py [OUTDIR]   (default tools/gallery)
Runs itself under xvfb-run when there is no display (as render.py). Prints what each
picture shows, with its numbers."""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import render  # noqa: E402  (tools/render.py)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SIZE = (800, 600)


def main():
    render.ensure_display()
    import hexdual
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "tools", "gallery")
    os.makedirs(out, exist_ok=True)
    examples = os.path.join(ROOT, "tools", "examples")

    # The DEM grid, as the quick start builds it.
    t = hexdual.grid_dem(os.path.join(examples, "jacksboro_fault_dem.asc"), columns=(40, 34), layers=10)
    q = hexdual.quality_table(t.mesh)
    got = render.render_mesh(t.mesh, os.path.join(out, "dem_grid.png"), zscale=5.0, size=SIZE, zoom=1.2,
                             title="Jacksboro fault DEM: 40x34x10 terrain grid (z x5), scaled Jacobian")
    print("dem_grid.png: %d hexes, scaled Jacobian min %.4f ave %.4f" % (got["hexes"], q["min"], q["ave"]))
    # All 13,600 lie in [0.85, 1]: 30 bins there (the CLI's 20 over [-1, 1] put them in two).
    got = render.render_histogram(hexdual.scaled_jacobians(t.mesh), os.path.join(out, "dem_quality.png"), bins=30,
                                  size=SIZE, lo=0.85, hi=1.0, title="Terrain grid: scaled Jacobian of its 13,600 hexes")
    print("dem_quality.png: counts per bin %s" % got["counts"])

    # A pillowed block: the central 2x2x2 block of a 6x6x6 grid.
    g = hexdual.grid_box(6, 6, 6)
    block = [i + 6 * (j + 6 * k) for k in (2, 3) for j in (2, 3) for i in (2, 3)]
    r = hexdual.pillow(g, block, dual=hexdual.compute_dual(g))
    s = int(r.new_sheets[0])
    rec = r.dual.sheet(s)
    got = render.render_mesh(r.mesh, os.path.join(out, "pillowed_block.png"), sheet=s, size=SIZE, zoom=1.2,
                             title="6x6x6 grid, central 2x2x2 block pillowed:\nthe new sheet %d (closed, %d hexes)"
                             % (s, rec["hexes"]))
    print("pillowed_block.png: sheet %d, %d quads drawn, closed %s, euler %d" % (s, got["sheet_quads"], rec["closed"],
                                                                               rec["euler"]))
    got = render.render_mesh(r.mesh, os.path.join(out, "pillowed_cut.png"), cut="y", size=SIZE, zoom=1.0,
                             title="The same mesh cut open at y = 3 (%d of %d hexes):\nscaled Jacobian, the pillow layer"
                             " around the block" % (r.mesh.n_hexes // 2, r.mesh.n_hexes))
    print("pillowed_cut.png: %d of %d hexes shown" % (got["hexes"], r.mesh.n_hexes))

    # A sheet of the thesis's three-concave template: the largest one whose quads all
    # have coordinates.
    table = hexdual.read_node_table(os.path.join(examples, "thesis-three-concave-template.txt"))
    m = table.mesh
    d = hexdual.compute_dual(m)
    best = None
    for i in range(d.n_sheets):
        v = hexdual.sheet_surface(m, d, i)["vertices"]
        if np.all(np.isfinite(v)) and (best is None or len(v) > best[1]):
            best = (i, len(v))
    s = best[0]
    rec = d.sheet(s)
    got = render.render_mesh(m, os.path.join(out, "three_concave_sheet.png"), sheet=s, size=SIZE, zoom=1.1,
                             azimuth=-50.0, elevation=22.0,
                             title="Thesis three-concave template (Table D-1): sheet %d\n(%d hexes, %s, euler %d)"
                             % (s, rec["hexes"], "closed" if rec["closed"] else "open", rec["euler"]))
    print("three_concave_sheet.png: sheet %d of %d, %d quads, %d of %d hexes with coordinates drawn"
          % (s, d.n_sheets, got["sheet_quads"], got["hexes"], m.n_hexes))
    return 0


if __name__ == "__main__":
    sys.exit(main())
