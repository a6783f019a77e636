#!/usr/bin/env python3
"""Pictures of hex meshes with VTK's offscreen rendering.

usage: tools/render.py MESH OUT.png [--color scaled_jacobian|level|template|sheet|NAME]
                       [--cut x|y|z [--cut-at V]] [--sheet N] [--zscale S] [--size WxH] [--title TEXT]
       tools/render.py MESH OUT.png --histogram [--bins N] [--size WxH] [--title TEXT]

MESH is any file hexdual reads (.vtk .vtu .mesh .msh .ovm, or a thesis node table .txt).
  --color C    colour the hexes by the cell data C: scaled_jacobian (computed when the file
               does not carry it; the default), level or template (written by refinement),
               sheet (the hexes crossed by sheet --sheet, against the others), or any other
               one-component cell data of the file. A colour bar names the values.
  --cut AXIS   cut the mesh open: keep the hexes whose centre lies below the middle of the
               bounding box along AXIS, so the inside shows; --cut-at V: below V instead.
  --sheet N    draw sheet N's dual surface (its quads through the midpoints of its edges),
               opaque, with the hexes translucent around it.
  --zscale S   stretch z by S for the picture (terrain: its relief is small beside its extent).
  --histogram  instead of the mesh, a bar chart of the scaled Jacobian in --bins bins over
               [-1, 1] (the counts of `hexdual quality --histogram`), or --range LO,HI.
Without a display the script runs itself under xvfb-run (Debian: xvfb, xauth): Debian's VTK
renders through X even offscreen. Needs the hexdual module (PYTHONPATH=build/python) and
python3-vtk9."""
import argparse
import os
import shutil
import sys

import numpy as np


def ensure_display():
    """Re-runs this script under xvfb-run when there is no X display."""
    if os.environ.get("DISPLAY") or os.environ.get("HEXDUAL_RENDER_NO_XVFB"):
        return
    exe = shutil.which("xvfb-run")
    if exe is None:
        sys.exit("render.py: no X display and no xvfb-run (Debian: apt-get install xvfb xauth)")
    os.environ["HEXDUAL_RENDER_NO_XVFB"] = "1"
    os.execv(exe, [exe, "-a", "-s", "-screen 0 1920x1080x24", sys.executable, *sys.argv])


SHEET_COLOUR = (0.20, 0.68, 0.32)


def parse_size(text):
    w, h = text.lower().split("x")
    return int(w), int(h)


def load(path):
    import hexdual
    return hexdual.read(path)


# ---------------------------------------------------------------- VTK pieces

def vtk_grid(mesh, keep=None, zscale=1.0):
    """The mesh (or the hexes `keep`) as a vtkUnstructuredGrid with its one-component cell data."""
    import vtk
    from vtk.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
    pts = np.array(mesh.points, dtype=np.float64)
    pts[:, 2] *= zscale
    cells = np.asarray(mesh.cells)
    if keep is not None:
        cells = cells[keep]
    g = vtk.vtkUnstructuredGrid()
    p = vtk.vtkPoints()
    p.SetData(numpy_to_vtk(pts, deep=True))
    g.SetPoints(p)
    n = len(cells)
    conn = np.hstack([np.full((n, 1), 8, dtype=np.int64), cells.astype(np.int64)]).ravel()
    ca = vtk.vtkCellArray()
    ca.SetCells(n, numpy_to_vtkIdTypeArray(conn, deep=True))
    g.SetCells(12, ca)  # every cell a VTK_HEXAHEDRON
    return g


def add_cell_scalars(grid, name, values):
    from vtk.util.numpy_support import numpy_to_vtk
    a = numpy_to_vtk(np.ascontiguousarray(values, dtype=np.float64), deep=True)
    a.SetName(name)
    grid.GetCellData().AddArray(a)
    grid.GetCellData().SetActiveScalars(name)


CATEGORY_COLOURS = [(0.62, 0.62, 0.62), (0.90, 0.35, 0.20), (0.20, 0.55, 0.85), (0.30, 0.70, 0.35),
                    (0.95, 0.75, 0.20), (0.60, 0.40, 0.75), (0.20, 0.75, 0.75), (0.85, 0.45, 0.65),
                    (0.55, 0.35, 0.20), (0.10, 0.30, 0.55)]


def category_labels(color, values):
    """Names of the integer values of a categorical colouring: template ids are 0 for an
    unchanged hex, else 1 + the index in the template library (refine.hpp)."""
    if color == "template":
        import hexdual
        names = hexdual.templates.list()["templates"]
        def name(v):
            if v == 0:
                return "0 unchanged"
            t = names[v - 1] if 0 < v <= len(names) else None
            return "%d %s" % (v, (t["label"] + " " if t and t["label"] else "") + (t["name"] if t else "?"))
        return {v: name(v) for v in values}
    if color == "sheet":
        return {0: "other hexes", 1: "in the sheet"}
    return {v: "%s %d" % (color, v) for v in values}


def lookup_table(lo, hi, categorical=False, n=256):
    import vtk
    lut = vtk.vtkLookupTable()
    if categorical:
        # Distinct colours for small integer values (levels, templates, sheet membership),
        # named by a legend (legend_actor).
        k = int(hi - lo) + 1
        lut.SetNumberOfTableValues(k)
        for i in range(k):
            r, g, b = CATEGORY_COLOURS[(int(lo) + i) % len(CATEGORY_COLOURS)]
            lut.SetTableValue(i, r, g, b, 1.0)
        lut.SetTableRange(lo - 0.5, hi + 0.5)
    else:
        # Blue (low) to red (high) through pale yellow: inverted and flat hexes stand out.
        lut.SetNumberOfTableValues(n)
        ctf = vtk.vtkColorTransferFunction()
        ctf.AddRGBPoint(0.0, 0.23, 0.30, 0.75)
        ctf.AddRGBPoint(0.5, 0.95, 0.90, 0.60)
        ctf.AddRGBPoint(1.0, 0.70, 0.02, 0.15)
        for i in range(n):
            r, g, b = ctf.GetColor(i / (n - 1))
            lut.SetTableValue(i, r, g, b, 1.0)
        lut.SetTableRange(lo, hi if hi > lo else lo + 1e-9)
    lut.Build()
    return lut


def scalar_bar(lut, title, categorical):
    import vtk
    bar = vtk.vtkScalarBarActor()
    bar.SetLookupTable(lut)
    bar.SetTitle(title)
    bar.SetNumberOfLabels(int(lut.GetNumberOfTableValues()) if categorical else 5)
    bar.SetLabelFormat("%.0f" if categorical else "%.2f")
    bar.SetWidth(0.55)
    bar.SetHeight(0.55)
    bar.SetPosition(0.15, 0.2)
    bar.UnconstrainedFontSizeOn()
    for prop in (bar.GetTitleTextProperty(), bar.GetLabelTextProperty()):
        prop.SetColor(0.1, 0.1, 0.1)
        prop.ShadowOff()
        prop.ItalicOff()
        prop.SetFontSize(16)
    bar.GetTitleTextProperty().BoldOn()
    return bar


def legend_actor(title, labels):
    """A legend of named categories (value -> text): a coloured square and the name each."""
    import vtk
    square = vtk.vtkPlaneSource()
    square.Update()
    box = vtk.vtkLegendBoxActor()
    box.SetNumberOfEntries(len(labels) + 1)
    box.SetEntry(0, square.GetOutput(), title, [0.1, 0.1, 0.1])
    for i, (v, text) in enumerate(sorted(labels.items()), start=1):
        box.SetEntry(i, square.GetOutput(), text, list(CATEGORY_COLOURS[int(v) % len(CATEGORY_COLOURS)]))
    box.GetPositionCoordinate().SetCoordinateSystemToNormalizedViewport()
    box.GetPositionCoordinate().SetValue(0.02, 0.5 - 0.0275 * (len(labels) + 1))
    box.GetPosition2Coordinate().SetCoordinateSystemToNormalizedViewport()
    # The text scales with the box: its width follows the longest name, so that short names
    # ("level 1") come out as large as long ones ("6 f one-to-eight"), not larger.
    longest = max(len(t) for t in [title, *labels.values()])
    box.GetPosition2Coordinate().SetValue(min(0.96, max(0.45, 0.06 * longest)), 0.055 * (len(labels) + 1))
    box.BorderOff()
    box.UseBackgroundOff()
    prop = box.GetEntryTextProperty()
    prop.SetColor(0.1, 0.1, 0.1)
    prop.SetFontSize(15)
    prop.ShadowOff()
    prop.ItalicOff()
    return box


def title_actor(text, size):
    import vtk
    t = vtk.vtkTextActor()
    t.SetInput(text)
    prop = t.GetTextProperty()
    prop.SetFontSize(max(14, size[1] // 32))
    prop.SetColor(0.1, 0.1, 0.1)
    prop.BoldOn()
    t.SetDisplayPosition(12, size[1] - 12 - max(14, size[1] // 32) * (text.count("\n") + 1) - 6)
    return t


def surface_actor(grid, lut=None, opacity=1.0, colour=None, edges=True):
    import vtk
    surf = vtk.vtkDataSetSurfaceFilter()
    surf.SetInputData(grid)
    mapper = vtk.vtkPolyDataMapper()
    mapper.SetInputConnection(surf.GetOutputPort())
    if lut is not None:
        mapper.SetLookupTable(lut)
        mapper.SetScalarModeToUseCellData()
        mapper.UseLookupTableScalarRangeOn()
        mapper.ScalarVisibilityOn()
    else:
        mapper.ScalarVisibilityOff()
    actor = vtk.vtkActor()
    actor.SetMapper(mapper)
    prop = actor.GetProperty()
    if colour is not None:
        prop.SetColor(*colour)
    prop.SetOpacity(opacity)
    if edges:
        prop.EdgeVisibilityOn()
        prop.SetEdgeColor(0.15, 0.15, 0.15)
        prop.SetLineWidth(1.0)
    return actor


def sheet_actor(mesh, sheet, zscale):
    """Sheet `sheet`'s surface, its quads with non-finite corners dropped (node tables)."""
    import vtk
    from vtk.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
    import hexdual
    d = hexdual.compute_dual(mesh)
    if not 0 <= sheet < d.n_sheets:
        sys.exit("render.py: --sheet %d: the mesh has %d sheets" % (sheet, d.n_sheets))
    s = hexdual.sheet_surface(mesh, d, sheet)
    v = np.array(s["vertices"], dtype=np.float64)
    v[:, 2] *= zscale
    faces = s["faces"][np.all(np.isfinite(v[s["faces"]]).reshape(len(s["faces"]), -1), axis=1)]
    pd = vtk.vtkPolyData()
    p = vtk.vtkPoints()
    p.SetData(numpy_to_vtk(np.nan_to_num(v), deep=True))
    pd.SetPoints(p)
    polys = vtk.vtkCellArray()
    conn = np.hstack([np.full((len(faces), 1), 4, dtype=np.int64), faces.astype(np.int64)]).ravel()
    polys.SetCells(len(faces), numpy_to_vtkIdTypeArray(conn, deep=True))
    pd.SetPolys(polys)
    mapper = vtk.vtkPolyDataMapper()
    mapper.SetInputData(pd)
    mapper.ScalarVisibilityOff()
    actor = vtk.vtkActor()
    actor.SetMapper(mapper)
    prop = actor.GetProperty()
    prop.SetColor(*SHEET_COLOUR)  # green: not a colour of the scaled Jacobian's map
    prop.EdgeVisibilityOn()
    prop.SetEdgeColor(0.05, 0.30, 0.10)
    prop.SetLineWidth(1.5)
    prop.SetAmbient(0.25)
    return actor, d, len(faces), len(s["faces"])


def new_renderer(size, offscreen=True):
    import vtk
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1 if offscreen else 0)
    win.SetSize(*size)
    win.SetMultiSamples(8)
    ren = vtk.vtkRenderer()
    ren.SetBackground(1, 1, 1)
    win.AddRenderer(ren)
    return win, ren


def save_png(win, out):
    import vtk
    win.Render()
    w2i = vtk.vtkWindowToImageFilter()
    w2i.SetInput(win)
    w2i.ReadFrontBufferOff()
    w2i.Update()
    writer = vtk.vtkPNGWriter()
    writer.SetCompressionLevel(9)  # the committed pictures: smallest files, same pixels
    writer.SetFileName(out)
    writer.SetInputConnection(w2i.GetOutputPort())
    writer.Write()


def place_camera(ren, azimuth=-35.0, elevation=28.0, zoom=1.15):
    cam = ren.GetActiveCamera()
    cam.SetPosition(0, -1, 0)
    cam.SetFocalPoint(0, 0, 0)
    cam.SetViewUp(0, 0, 1)
    ren.ResetCamera()
    cam.Azimuth(azimuth)
    cam.Elevation(elevation)
    cam.OrthogonalizeViewUp()
    ren.ResetCamera()
    cam.Zoom(zoom)


# ---------------------------------------------------------------- the two kinds of picture

def render_mesh(mesh, out, color="scaled_jacobian", cut=None, sheet=None, zscale=1.0, size=(800, 600),
                title=None, azimuth=-35.0, elevation=28.0, zoom=1.15, cut_at=None, select=None):
    """Writes a picture of `mesh` (a hexdual.Mesh) to `out`; returns what it drew.
    cut_at: where the cut lies along the cut axis (the mesh's coordinate, before zscale);
    default the middle of the selected hex centres' range. select: the hexes to draw (ids
    or a boolean mask; default all), before the cut; the camera frames what is drawn."""
    import vtk
    import hexdual
    n = mesh.n_hexes
    keep = np.arange(n)
    if select is not None:
        sel = np.asarray(select)
        keep = np.nonzero(sel)[0] if sel.dtype == bool else np.unique(sel.astype(np.int64))
    if cut:
        axis = "xyz".index(cut)
        centres = np.full(n, np.nan)
        centres[keep] = np.asarray(mesh.points)[np.asarray(mesh.cells)[keep]].mean(axis=1)[:, axis]
        finite = np.isfinite(centres)
        lo, hi = np.nanmin(centres), np.nanmax(centres)
        at = (lo + hi) / 2 if cut_at is None else cut_at
        keep = np.nonzero(finite & (centres <= at + 1e-12 * max(1.0, abs(hi))))[0]
    # Hexes with a corner without coordinates (node tables) cannot be drawn.
    corners_ok = np.all(np.isfinite(np.asarray(mesh.points)[np.asarray(mesh.cells)[keep]]).reshape(len(keep), -1), axis=1)
    keep = keep[corners_ok]

    categorical = color in ("level", "template", "sheet")
    if color == "scaled_jacobian":
        values = mesh.cell_data.get("scaled_jacobian")
        values = hexdual.scaled_jacobians(mesh) if values is None else np.asarray(values).ravel()
        # The colour range runs from the lowest value (down to a multiple of 0.05) to 1, so
        # that a mesh of good hexes still shows its spread; 0 is included when any hex is
        # flat or inverted.
        low = float(np.nanmin(values[keep])) if len(keep) else 0.0
        lo = min(np.floor(low * 20) / 20, 0.0 if low <= 0 else 1.0)
        bar_title, hi = "scaled\nJacobian", 1.0
        lo = min(lo, 0.95)
    elif color == "sheet":
        if sheet is None:
            sys.exit("render.py: --color sheet needs --sheet N")
        d = hexdual.compute_dual(mesh)
        if not 0 <= sheet < d.n_sheets:
            sys.exit("render.py: --sheet %d: the mesh has %d sheets" % (sheet, d.n_sheets))
        values = np.zeros(n)
        values[d.sheet_hexes(sheet)] = 1
        bar_title, lo, hi = "in sheet %d" % sheet, 0, 1
    else:
        data = mesh.cell_data
        if color not in data:
            sys.exit("render.py: --color %s: the mesh has no such cell data (it has: %s)"
                     % (color, ", ".join(sorted(data)) or "none"))
        values = np.asarray(data[color], dtype=np.float64)
        if values.ndim != 1:
            sys.exit("render.py: --color %s: cell data with %d components; one is needed" % (color, values.shape[1]))
        bar_title, lo, hi = color, float(np.min(values[keep])), float(np.max(values[keep]))
        if categorical and hi - lo > 7:
            categorical = False

    grid = vtk_grid(mesh, keep, zscale)
    add_cell_scalars(grid, color, values[keep])
    labels = category_labels(color, sorted(set(int(v) for v in values[keep]))) if categorical else None
    lut = lookup_table(lo, hi, categorical)
    win, ren = new_renderer(size)
    drawn = {"hexes": int(len(keep)), "color": color, "range": (lo, hi)}
    if sheet is not None and color != "sheet":
        actor, d, faces, all_faces = sheet_actor(mesh, sheet, zscale)
        ren.AddActor(actor)
        ren.AddActor(surface_actor(grid, lut, opacity=0.18, edges=True))
        drawn.update(sheet=sheet, sheet_quads=faces, sheet_quads_total=all_faces)
    else:
        ren.AddActor(surface_actor(grid, lut))
    # The colour bar gets the right strip of the window, so the mesh never covers it.
    split = 0.72 if labels else 0.86  # named categories need room for their names
    ren.SetViewport(0.0, 0.0, split, 1.0)
    side = vtk.vtkRenderer()
    side.SetBackground(1, 1, 1)
    side.SetViewport(split, 0.0, 1.0, 1.0)
    side.AddActor2D(legend_actor(bar_title, labels) if labels else scalar_bar(lut, bar_title, categorical))
    win.AddRenderer(side)
    if title:
        # Over the whole window (a second layer), so a long title is not cut at the mesh's viewport.
        over = vtk.vtkRenderer()
        over.SetLayer(1)
        over.InteractiveOff()
        win.SetNumberOfLayers(2)
        over.AddActor2D(title_actor(title, size))
        win.AddRenderer(over)
    if cut:
        # Look at the cut face: from the + side of the cut axis (the default view is from -y).
        azimuth += {"x": 90.0, "y": 180.0, "z": 0.0}[cut]
        if cut == "z":
            elevation = max(elevation, 55.0)
    place_camera(ren, azimuth, elevation, zoom)
    save_png(win, out)
    return drawn


def nice_step(x):
    """The smallest of 1, 2, 5 times a power of ten that is >= x."""
    p = 10.0 ** np.floor(np.log10(x))
    for m in (1, 2, 5, 10):
        if m * p >= x:
            return m * p
    return 10 * p


def render_histogram(values, out, bins=20, size=(800, 600), title=None, lo=-1.0, hi=1.0):
    """A bar chart of the scaled Jacobian values in `bins` bins over [lo, hi] (values
    outside are counted in the caption)."""
    import vtk
    import hexdual
    h = hexdual.quality_histogram(values, bins=bins, lo=lo, hi=hi)
    counts = np.asarray(h["counts"], dtype=np.float64)
    table = vtk.vtkTable()
    x = vtk.vtkFloatArray()
    x.SetName("scaled Jacobian (bin centre)")
    y = vtk.vtkFloatArray()
    y.SetName("hexes")
    table.AddColumn(x)
    table.AddColumn(y)
    table.SetNumberOfRows(bins)
    width = (h["hi"] - h["lo"]) / bins
    for i in range(bins):
        table.SetValue(i, 0, h["lo"] + (i + 0.5) * width)
        table.SetValue(i, 1, counts[i])
    view = vtk.vtkContextView()
    view.GetRenderer().SetBackground(1, 1, 1)
    win = view.GetRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(*size)
    chart = vtk.vtkChartXY()
    chart.SetAutoSize(True)
    chart.SetBorders(90, 60, 30, 50)  # room for the axis labels and titles (left, bottom, right, top)
    view.GetScene().AddItem(chart)
    bar = chart.AddPlot(vtk.vtkChart.BAR)
    bar.SetInputData(table, 0, 1)
    bar.SetColor(60, 76, 190, 255)
    chart.SetBarWidthFraction(0.9)
    bottom, left = chart.GetAxis(vtk.vtkAxis.BOTTOM), chart.GetAxis(vtk.vtkAxis.LEFT)
    outside = ""
    if h["below"] or h["above"]:
        outside = "; %d below, %d above" % (h["below"], h["above"])
    undefined = int(np.sum(np.isnan(np.asarray(values, dtype=np.float64))))
    if undefined:
        outside += "; %d without coordinates" % undefined
    bottom.SetTitle("scaled Jacobian (%d bins over [%g, %g]%s)" % (bins, lo, hi, outside))
    left.SetTitle("hexes")
    bottom.SetBehavior(vtk.vtkAxis.FIXED)
    bottom.SetRange(lo, hi)
    left.SetBehavior(vtk.vtkAxis.FIXED)
    left.SetRange(0.0, max(1.0, counts.max() * 1.08))
    for axis in (bottom, left):
        axis.GetTitleProperties().SetFontSize(18)
        axis.GetLabelProperties().SetFontSize(14)
    # VTK 9.1 cuts the first digit of the left labels off (it sizes the margin for the
    # default font): custom ticks whose labels carry a leading space.
    step = nice_step(max(1.0, counts.max()) / 6)
    ticks = np.arange(0.0, counts.max() * 1.08 + step, step)
    positions = vtk.vtkDoubleArray()
    labels = vtk.vtkStringArray()
    for v in ticks:
        positions.InsertNextValue(v)
        labels.InsertNextValue("  %d" % v)
    left.SetCustomTickPositions(positions, labels)
    if title:
        chart.SetTitle(title)
        chart.GetTitleProperties().SetFontSize(20)
        chart.GetTitleProperties().BoldOn()
    win.Render()
    save_png(win, out)
    return {"bins": bins, "counts": counts.astype(int).tolist(), "below": h["below"], "above": h["above"],
            "undefined": undefined}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__.split("\n", 4)[-1])
    ap.add_argument("mesh")
    ap.add_argument("out")
    ap.add_argument("--color", default="scaled_jacobian")
    ap.add_argument("--cut", choices=["x", "y", "z"])
    ap.add_argument("--cut-at", type=float, help="where the cut lies along its axis (default: the middle)")
    ap.add_argument("--sheet", type=int)
    ap.add_argument("--zscale", type=float, default=1.0)
    ap.add_argument("--size", type=parse_size, default=(800, 600))
    ap.add_argument("--title")
    ap.add_argument("--histogram", action="store_true")
    ap.add_argument("--bins", type=int, default=20)
    ap.add_argument("--range", type=lambda t: tuple(float(x) for x in t.split(",")), default=(-1.0, 1.0),
                    help="histogram range LO,HI (default -1,1)")
    a = ap.parse_args(argv)
    if not a.out.lower().endswith(".png"):
        ap.error("OUT must be a .png file")
    ensure_display()
    import hexdual
    try:
        mesh = load(a.mesh)
    except hexdual.Error as e:
        sys.exit("render.py: %s" % e)
    if a.histogram:
        got = render_histogram(hexdual.scaled_jacobians(mesh), a.out, a.bins, a.size, a.title, *a.range)
    else:
        if a.cut_at is not None and not a.cut:
            ap.error("--cut-at needs --cut")
        got = render_mesh(mesh, a.out, a.color, a.cut, a.sheet, a.zscale, a.size, a.title, cut_at=a.cut_at)
    print("render.py: wrote %s (%s)" % (a.out, ", ".join("%s %s" % kv for kv in got.items())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
