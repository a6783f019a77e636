#!/usr/bin/env python3
"""A byte-for-byte output corpus of the Python module, the companion of output_corpus.sh.

    PYTHONPATH=build/python python3 tools/dev/python_corpus.py OUTDIR

Runs a list of named cases through `import hexdual` (reads, reports, the dual's records
and arrays, the checks, the sheet operations, quality, templates, refine and plan) and
writes per case OUTDIR/CASE.txt: the result as repr() of plain Python values (dicts in
their key order, ints and floats told apart, NumPy arrays as dtype, shape and values),
or the exception's type and message; files written go to OUTDIR/files. Then
OUTDIR/MANIFEST, the sha256 of every file. Timing fields are left out: the "seconds"
object of every refine report level is replaced by {}. Run from the repository root.
"""
import hashlib
import os
import sys

import numpy as np

import hexdual

ROOT = os.getcwd()
EX = os.path.join(ROOT, "tools", "examples")
DATA = os.path.join(ROOT, "tests", "data")


def plain(x):
    """x as plain values whose repr() is stable and tells types apart."""
    if isinstance(x, np.ndarray):
        return ("ndarray", str(x.dtype), x.shape, plain(x.tolist()))
    if isinstance(x, np.generic):
        return ("numpy", str(x.dtype), x.item())
    if isinstance(x, dict):
        return {k: plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return type(x)(plain(v) for v in x)
    if isinstance(x, hexdual.Mesh):
        return ("Mesh", x.n_hexes, x.n_vertices, plain(x.points), plain(x.cells), plain(x.cell_data),
                plain(x.point_data))
    return x


def strip_seconds(report):
    if isinstance(report, dict):
        for level in report.get("levels", []):
            if "seconds" in level:
                level["seconds"] = {}
    return report


def main(out):
    os.makedirs(os.path.join(out, "files"), exist_ok=True)
    files = os.path.join(out, "files")

    def case(name, fn):
        try:
            text = repr(plain(fn()))
        except Exception as e:  # the refusals are part of the corpus
            text = "raised %s: %s" % (type(e).__name__, e)
        with open(os.path.join(out, name + ".txt"), "w") as f:
            f.write(text + "\n")

    box = hexdual.grid_box(4, 4, 4)
    g6 = hexdual.grid_box(6, 6, 6)
    ell = os.path.join(DATA, "published", "ellipsoid.mesh")
    bone = os.path.join(DATA, "published", "bone_octree.vtk")
    three = os.path.join(EX, "thesis-three-concave-template.txt")
    two = os.path.join(EX, "thesis-two-concave-template.txt")
    dem = os.path.join(EX, "jacksboro_fault_dem.asc")

    case("grid_box", lambda: box)
    case("grid_box_extent", lambda: hexdual.grid_box(3, 2, 2, extent=(3, 2, 1)))
    case("grid_dem", lambda: (lambda t: (t.mesh.n_hexes, t.zmin, t.zmax, t.base, t.depth, plain(t.mesh.points)))(
        hexdual.grid_dem(dem, columns=(20, 17), layers=5)))
    case("read_dem", lambda: (lambda d: (d.ncols, d.nrows, d.xll, d.yll, d.cellsize, plain(d.z)))(hexdual.read_dem(dem)))
    for path in (ell, bone, three, two, os.path.join(DATA, "io", "two_hex.ovm"), os.path.join(DATA, "io", "two_hex_41.msh"),
                 os.path.join(DATA, "io", "face_used_three_times.vtu")):
        n = os.path.basename(path).replace(".", "_")
        case("read_" + n, lambda p=path: hexdual.read(p))
        case("info_" + n, lambda p=path: hexdual.read(p).info())
        case("quality_" + n, lambda p=path: hexdual.quality_table(hexdual.read(p)))
        case("histogram_" + n, lambda p=path: hexdual.quality_histogram(hexdual.read(p), bins=10))
        case("check_" + n, lambda p=path: hexdual.check(p))
        case("dual_report_" + n, lambda p=path: (lambda m: hexdual.compute_dual(m).report(m))(hexdual.read(p)))
        case("invalid_" + n, lambda p=path: hexdual.invalid_hexes(hexdual.read(p)))
    case("read_raw", lambda: hexdual.read_raw(os.path.join(DATA, "io", "face_used_three_times.vtu")))
    case("read_node_table", lambda: (lambda t: (t.mesh.n_hexes, plain(t.complete), t.nodes_without_coordinates,
                                                t.flipped_hexes, t.flipped_globally))(hexdual.read_node_table(three)))
    case("quality_subset", lambda: (lambda t: hexdual.quality_table(t.mesh, subset=t.complete))(hexdual.read_node_table(three)))
    case("format_quality", lambda: hexdual.format_quality_table(hexdual.quality_table(hexdual.read(ell))))
    case("format_histogram", lambda: hexdual.format_histogram(hexdual.quality_histogram(hexdual.read(ell))))
    case("scaled_jacobians", lambda: hexdual.scaled_jacobians(hexdual.read(bone)))

    def dual_records(m):
        d = hexdual.compute_dual(m)
        return {"sheets": d.sheets, "chords": d.chords, "hex_sheets": d.hex_sheets, "hex_chords": d.hex_chords,
                "edge_sheets": d.edge_sheets, "sheet": [d.sheet(s) for s in range(d.n_sheets)],
                "chord": [d.chord(c) for c in range(d.n_chords)],
                "sheet_lists": [(d.sheet_edges(s), d.sheet_faces(s), d.sheet_hexes(s)) for s in range(min(d.n_sheets, 20))],
                "chord_lists": [(d.chord_entries(c), d.chord_hexes(c), d.chord_ends(c)) for c in range(min(d.n_chords, 20))],
                "valences": hexdual.edge_valences(m)}

    case("dual_box", lambda: dual_records(box))
    case("dual_ell", lambda: dual_records(hexdual.read(ell)))
    case("dual_bone", lambda: dual_records(hexdual.read(bone)))
    case("dual_three", lambda: dual_records(hexdual.read(three)))
    case("sheet_surface", lambda: hexdual.sheet_surface(box, hexdual.compute_dual(box), 2))
    case("boundary_surface", lambda: hexdual.boundary_surface(hexdual.read(bone)))
    case("check_conformity", lambda: hexdual.check_conformity(hexdual.read(ell)))

    def op_result(r):
        return {"mesh": r.mesh, "new_hex_of_old": r.new_hex_of_old, "origin_of_new": r.origin_of_new,
                "new_vertex_of_old": r.new_vertex_of_old, "created": r.created, "new_sheets": r.new_sheets,
                "updated_sheets": r.updated_sheets, "updated_chords": r.updated_chords,
                "new_sheet_of_old": r.new_sheet_of_old, "new_chord_of_old": r.new_chord_of_old,
                "new_sheet_records": [r.dual.sheet(int(s)) for s in r.new_sheets]}

    block = [86, 87, 92, 93, 122, 123, 128, 129]
    case("pillow", lambda: op_result(hexdual.pillow(g6, block, dual=hexdual.compute_dual(g6))))
    case("pillow_nodual", lambda: op_result(hexdual.pillow(g6, [0, 1, 6, 7], domain_boundary=True)))
    case("pillow_refused", lambda: hexdual.pillow(g6, list(range(216))))
    case("dice", lambda: op_result(hexdual.dice(box, 3)))
    case("extract", lambda: op_result(hexdual.extract_sheet(box, 5, dual=hexdual.compute_dual(box))))
    case("collapse", lambda: op_result(hexdual.collapse_chord(box, 7, diagonal=1)))

    case("templates_names", lambda: hexdual.templates.names())
    case("templates_list", lambda: hexdual.templates.list())
    case("templates_enumerate", lambda: hexdual.templates.enumerate())
    case("templates_mesh", lambda: hexdual.templates.mesh("one-to-eight"))
    case("templates_check_three", lambda: hexdual.templates.check(three))
    case("templates_check_mesh", lambda: hexdual.templates.check(hexdual.templates.mesh("face-pillow"),
                                                                 pattern="100000000000"))
    hexdual.templates.export("two-slabs", os.path.join(files, "two_slabs.vtu"))
    hexdual.templates.export("two-slabs", os.path.join(files, "two_slabs.tmpl"))

    case("refine_table41", lambda: (lambda r: (r[0], strip_seconds(r[1])))(
        hexdual.refine(hexdual.grid_box(20, 12, 4), "top:1", levels=3)))
    case("refine_box", lambda: (lambda r: (r[0], strip_seconds(r[1])))(
        hexdual.refine(hexdual.grid_box(4, 4, 4), ["box:0-1,0-1,0-1"], order="xyz")))
    case("refine_pillow1", lambda: (lambda r: (r[0].n_hexes, strip_seconds(r[1])))(
        hexdual.refine(hexdual.grid_box(12, 12, 12), "box:4-7,4-7,4-7", method="pillow1", smooth=3)))
    case("refine_dem", lambda: (lambda r: (r[0].n_hexes, strip_seconds(r[1])))(
        hexdual.refine(hexdual.grid_dem(dem, columns=(40, 34), layers=10, depth=7000), "box:19-22,4-7,6-9", levels=2)))
    case("plan", lambda: hexdual.plan(hexdual.grid_box(9, 9, 6), "box:3-4,3-4,0-5"))
    case("parse_region", lambda: (lambda r: (r.kind, r.lo, r.hi, r.layers, r.field, r.text))(
        hexdual.parse_region("box:1-2,0-3,4-4")))
    case("refine_refused", lambda: hexdual.refine(hexdual.grid_box(6, 6, 6), "box:1-1,1-1,1-1", closure=False))

    for fmt in ("vtk", "vtu", "mesh", "msh2", "msh4", "ovm"):
        hexdual.write(box, os.path.join(files, "box_" + fmt + ".out"), format=fmt)
        if fmt != "msh2":  # binary Gmsh is 4.1 only
            hexdual.write(box, os.path.join(files, "box_bin_" + fmt + ".out"), format=fmt, binary=True)
    hexdual.write(hexdual.read(ell), os.path.join(files, "ell.vtu"), binary=True, compress=True)

    with open(os.path.join(out, "MANIFEST"), "w") as mf:
        for dirpath, _, names in sorted(os.walk(out)):
            for n in sorted(names):
                p = os.path.join(dirpath, n)
                if n == "MANIFEST":
                    continue
                with open(p, "rb") as f:
                    mf.write("%s  %s\n" % (hashlib.sha256(f.read()).hexdigest(), os.path.relpath(p, out)))
    print("python corpus written to", out)


if __name__ == "__main__":
    main(sys.argv[1])
