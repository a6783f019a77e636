#!/usr/bin/env python3
"""Regenerates the gallery of docs/gallery.md (tools/gallery/*.png) from the repository's own data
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
  refine_fig3_3.png     2-refinement (hexdual refine) of a 3x3x3 grid's top layer (top:1), the
                        thesis's Figure 3-3 case, cut open at x = 1.5, coloured by template
  refine_fig3_6.png     a corner column of 3x3x3 (box:0-0,0-0,0-2), Figure 3-6, cut at z = 1.5
  refine_fig3_10.png    a 2x2x2 corner block of 4x4x4 (box:0-1,0-1,0-1), Figure 3-10, cut at z = 1
  refine_dem_top_level.png, refine_dem_top_quality.png
                        the quick start's geology grid (40x34x10, 7 km deep) refined under the
                        terrain (top:2), cut open at the middle of y, by level and by scaled
                        Jacobian, z stretched 2 times
  refine_dem_peak_level.png, refine_dem_peak_quality.png
                        the quick start's block around the highest peak (box:19-22,4-7,6-9, two
                        levels), the 12x12 columns around it cut open through the block
  refine_table4_1.png   the thesis's Table 4-1 case, 20x12x4 refined under its top 3 times: a
                        4x4-column corner cut open at y = 1.5, coloured by level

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

    refinement_pictures(hexdual, out, examples)
    return 0


def counts_text(report):
    """'a 2, b 18, ...': the hexes each template is placed in, by the templates' labels."""
    labels = {t["name"]: t["label"] or t["name"] for t in __import__("hexdual").templates.list()["templates"]}
    return ", ".join("%s %d" % (labels[k], v) for k, v in report["levels"][-1]["template_counts"].items())


def refinement_pictures(hexdual, out, examples):
    """hexdual refine's results (the thesis's Figures 3-3, 3-6, 3-10, Table 4-1, and the
    quick start's refined geology grid), cut open so that the transition inside shows."""
    def hexes(report):
        return " -> ".join("{:,}".format(it["elements"]) for it in report["iterations"])

    # Figure 3-3: one-directional, the top layer of 3x3x3.
    m, r = hexdual.refine(hexdual.grid_box(3, 3, 3), "top:1")
    got = render.render_mesh(m, os.path.join(out, "refine_fig3_3.png"), color="template", cut="x", cut_at=1.5,
                             size=SIZE, zoom=0.9,
                             title="Figure 3-3: 3x3x3 grid, top layer refined (top:1)\n%s hexes, cut open at x = 1.5"
                             % hexes(r))
    print("refine_fig3_3.png: %s hexes, templates %s; %d hexes drawn" % (hexes(r), counts_text(r), got["hexes"]))

    # Figure 3-6: two-directional, a column at a vertical edge of 3x3x3.
    m, r = hexdual.refine(hexdual.grid_box(3, 3, 3), "box:0-0,0-0,0-2")
    z = r["levels"][0]["zones"][0]
    got = render.render_mesh(m, os.path.join(out, "refine_fig3_6.png"), color="template", cut="z", cut_at=1.5,
                             size=SIZE, zoom=0.8,
                             title="Figure 3-6: 3x3x3 grid, corner column (box:0-0,0-0,0-2)\n%s hexes (order %s), "
                             "cut open at z = 1.5" % (hexes(r), z["order"]))
    print("refine_fig3_6.png: %s hexes, order %s, templates %s; %d hexes drawn"
          % (hexes(r), z["order"], counts_text(r), got["hexes"]))

    # Figure 3-10: three-directional, a 2x2x2 block at a corner of 4x4x4 (order xyz: the
    # design's 236 hexes, tests/refine/test_refine_counts.cpp).
    m, r = hexdual.refine(hexdual.grid_box(4, 4, 4), "box:0-1,0-1,0-1", order="xyz")
    got = render.render_mesh(m, os.path.join(out, "refine_fig3_10.png"), color="template", cut="z", cut_at=1.0,
                             size=SIZE, zoom=0.9,
                             title="Figure 3-10: 4x4x4 grid, 2x2x2 corner block (box:0-1,0-1,0-1)\n%s hexes "
                             "(order xyz), cut open at z = 1 through the block" % hexes(r))
    print("refine_fig3_10.png: %s hexes, templates %s; %d hexes drawn" % (hexes(r), counts_text(r), got["hexes"]))

    # The quick start's geology grid: 40x34 columns, 10 layers down to 7 km under the lowest
    # point; its relief (840 m) is small beside its 30 km, so z is stretched twice.
    t = hexdual.grid_dem(os.path.join(examples, "jacksboro_fault_dem.asc"), columns=(40, 34), layers=10, depth=7000)
    m, r = hexdual.refine(t, "top:2")
    q = r["iterations"][-1]
    for color, name in (("level", "refine_dem_top_level.png"), ("scaled_jacobian", "refine_dem_top_quality.png")):
        got = render.render_mesh(m, os.path.join(out, name), color=color, cut="y", zscale=2.0, size=SIZE, zoom=0.95,
                                 title="Geology grid (40x34x10, 7 km deep; z x2), top:2 refined\n%s hexes, min "
                                 "scaled Jacobian %.4f; cut open at the middle of y" % (hexes(r), q["min"]))
    print("refine_dem_top: %s hexes, min %.4f ave %.4f, templates %s; %d hexes drawn"
          % (hexes(r), q["min"], q["ave"], counts_text(r), got["hexes"]))

    # The block of 4x4x4 cells around the highest peak (column 21,6), two levels: the 12x12
    # columns around it, cut through the middle of cell row j = 5.
    m, r = hexdual.refine(t, "box:19-22,4-7,6-9", levels=2)
    q = r["iterations"][-1]
    ijk = m.cell_data["source_ijk"]
    window = (ijk[:, 0] >= 15) & (ijk[:, 0] <= 26) & (ijk[:, 1] <= 11)
    grid_ijk = t.mesh.cell_data["ijk"]
    y5 = float(np.asarray(t.mesh.points)[np.asarray(t.mesh.cells)[grid_ijk[:, 1] == 5]][:, :, 1].mean())
    for color, name in (("level", "refine_dem_peak_level.png"), ("scaled_jacobian", "refine_dem_peak_quality.png")):
        got = render.render_mesh(m, os.path.join(out, name), color=color, cut="y", cut_at=y5, select=window,
                                 zscale=2.0, size=SIZE, zoom=0.9,
                                 title="Geology grid, block at the peak (box:19-22,4-7,6-9), 2 levels\n%s hexes, min "
                                 "scaled Jacobian %.4f; columns 15-26 x 0-11, z x2" % (hexes(r), q["min"]))
    print("refine_dem_peak: %s hexes, min %.4f ave %.4f; %d hexes drawn" % (hexes(r), q["min"], q["ave"], got["hexes"]))

    # Table 4-1: 20x12x4 refined under its top three times; a 4x4-column corner of it.
    m, r = hexdual.refine(hexdual.grid_box(20, 12, 4), "top:1", levels=3)
    ijk = m.cell_data["source_ijk"]
    corner = (ijk[:, 0] < 4) & (ijk[:, 1] < 4)
    got = render.render_mesh(m, os.path.join(out, "refine_table4_1.png"), color="level", cut="y", cut_at=1.5,
                             select=corner, size=SIZE, zoom=0.95,
                             title="Table 4-1: 20x12x4 grid, top:1 refined 3 times\n%s hexes; a 4x4-column corner, "
                             "cut open at y = 1.5" % hexes(r))
    print("refine_table4_1.png: %s hexes, min per iteration %s; %d hexes drawn"
          % (hexes(r), " ".join("%.4f" % it["min"] for it in r["iterations"]), got["hexes"]))


if __name__ == "__main__":
    sys.exit(main())
