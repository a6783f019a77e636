#!/usr/bin/env python3
"""Writes the seed corpora of the fuzz targets (tools/fuzz/corpus/TARGET/) from the
repository's own data: the reader fixtures of tests/data, the thesis tables and a crop of
the DEM in tools/examples, and small meshes written by hexdual in every format and
encoding it has (so the fuzzer starts from each code path of each reader).

Usage: PYTHONPATH=build/python python3 tools/fuzz/make_corpus.py   (rerun when a format
gains an encoding; the corpora are committed)."""
import os
import shutil
import sys

import numpy as np

import hexdual

root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
corpus = os.path.join(root, "tools", "fuzz", "corpus")


def target_dir(name):
    d = os.path.join(corpus, name)
    os.makedirs(d, exist_ok=True)
    return d


def copy_fixtures(name, folder, exts):
    for f in sorted(os.listdir(folder)):
        if os.path.splitext(f)[1] in exts:
            shutil.copy(os.path.join(folder, f), os.path.join(target_dir(name), f))


def seed_mesh():
    """A 2x2x1 grid with int (ijk), float (scaled_jacobian) cell data and float point data,
    one corner moved so the coordinates are not all integers."""
    m = hexdual.grid_box(2, 2, 1)
    m.points[4] += (0.25, 0.125, 0.0)
    hexdual.store_scaled_jacobian(m)
    m.set_point_data("height", m.points[:, 2].copy())
    m.set_cell_data("level", np.arange(m.n_hexes, dtype=np.int32))
    return m


def main():
    data = os.path.join(root, "tests", "data")
    copy_fixtures("vtk", os.path.join(data, "io"), {".vtk"})
    copy_fixtures("vtu", os.path.join(data, "io"), {".vtu"})
    copy_fixtures("medit", os.path.join(data, "io"), {".mesh"})
    copy_fixtures("gmsh", os.path.join(data, "io"), {".msh"})
    copy_fixtures("ovm", os.path.join(data, "io"), {".ovm"})
    copy_fixtures("esri", os.path.join(data, "dem"), {".asc"})
    examples = os.path.join(root, "tools", "examples")
    copy_fixtures("node_table", examples, {".txt"})

    m = seed_mesh()
    for version in ("3.0", "4.2", "5.1"):
        for binary in (False, True):
            name = "hexdual_%s_%s.vtk" % (version.replace(".", ""), "binary" if binary else "ascii")
            hexdual.write(m, os.path.join(target_dir("vtk"), name), vtk_version=version, binary=binary)
    hexdual.write(m, os.path.join(target_dir("vtu"), "hexdual_ascii.vtu"))
    for layout in ("inline", "appended_raw", "appended_base64"):
        for compress in (False, True):
            name = "hexdual_%s%s.vtu" % (layout, "_zlib" if compress else "")
            hexdual.write(m, os.path.join(target_dir("vtu"), name), binary=True, compress=compress, vtu_binary=layout)
    hexdual.write(m, os.path.join(target_dir("medit"), "hexdual.mesh"))
    hexdual.write(m, os.path.join(target_dir("gmsh"), "hexdual_22.msh"), format="msh2")
    hexdual.write(m, os.path.join(target_dir("gmsh"), "hexdual_41.msh"), format="msh4")
    hexdual.write(m, os.path.join(target_dir("ovm"), "hexdual.ovm"))

    # The bundled DEM is 555 KB: its header and first 12 rows of 12 values as a seed.
    with open(os.path.join(examples, "jacksboro_fault_dem.asc")) as f:
        lines = f.read().splitlines()
    header = [l for l in lines[:8] if l.split()[0].lower() in
              ("ncols", "nrows", "xllcorner", "yllcorner", "xllcenter", "yllcenter", "cellsize", "nodata_value")]
    rows = lines[len(header):len(header) + 12]
    out = []
    for l in header:
        k = l.split()[0].lower()
        out.append("ncols 12" if k == "ncols" else "nrows 12" if k == "nrows" else l)
    out += [" ".join(r.split()[:12]) for r in rows]
    with open(os.path.join(target_dir("esri"), "jacksboro_crop.asc"), "w") as f:
        f.write("\n".join(out) + "\n")

    # The kernel target's inputs: byte 0 = vertex count - 1, then 8 vertex ids per cell.
    # A 2x2x1 grid's cells as they are (valid), with one cell mirrored (an orientation
    # conflict), and with one cell repeated (a face used three times... or more).
    g = hexdual.grid_box(2, 2, 1)
    cells = g.cells.astype(np.uint8)
    def put(name, cs):
        with open(os.path.join(target_dir("cells"), name), "wb") as f:
            f.write(bytes([g.n_vertices - 1]) + cs.tobytes())
    put("grid_2x2x1", cells)
    mirrored = cells.copy()
    mirrored[1] = mirrored[1][[1, 0, 3, 2, 5, 4, 7, 6]]
    put("grid_2x2x1_mirrored", mirrored)
    put("grid_2x2x1_repeated", np.vstack([cells, cells[:1]]))
    for name in sorted(os.listdir(corpus)):
        print("%-12s %d seeds" % (name, len(os.listdir(os.path.join(corpus, name)))))


if __name__ == "__main__":
    sys.exit(main())
