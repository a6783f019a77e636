#!/usr/bin/env python3
"""hexdual from Python, next to NumPy: build a grid from arrays, find its sheets, insert
a sheet by pillowing, check the result and write it for ParaView.

Run from the repository after tools/setup.sh:
    PYTHONPATH=build/python python3 tools/examples/python_example.py [OUT.vtu]"""
import sys

import numpy as np

import hexdual

# A 3x3x3 block of unit cubes from NumPy arrays: points (n, 3) float64, cells (m, 8)
# vertex ids in VTK corner order.
n = 3
i, j, k = np.meshgrid(np.arange(n + 1), np.arange(n + 1), np.arange(n + 1), indexing="ij")
points = np.column_stack([i.ravel(order="F"), j.ravel(order="F"), k.ravel(order="F")]).astype(float)
vid = lambda a, b, c: a + (n + 1) * (b + (n + 1) * c)  # noqa: E731
cells = np.array([[vid(a, b, c), vid(a + 1, b, c), vid(a + 1, b + 1, c), vid(a, b + 1, c),
                   vid(a, b, c + 1), vid(a + 1, b, c + 1), vid(a + 1, b + 1, c + 1), vid(a, b + 1, c + 1)]
                  for c in range(n) for b in range(n) for a in range(n)], dtype=np.uint32)
mesh = hexdual.Mesh(points, cells)  # raises hexdual.TopologyError naming the hex if invalid
print(mesh, mesh.info()["structured"])

dual = hexdual.compute_dual(mesh)
print("sheets:", dual.n_sheets, "chords:", dual.n_chords)  # 3n = 9 and 3n^2 = 27
print("sheet of each hex's x edges:", dual.hex_sheets[:n, 0])  # one per x layer: 3 different

# Pillow the centre hex (id 13): a closed sheet around it, 6 new hexes.
r = hexdual.pillow(mesh, [13], dual=dual)
new = int(r.new_sheets[0])
print("after pillowing: %d hexes, sheet %d is" % (r.mesh.n_hexes, new), r.dual.sheet(new))
print("conforming:", hexdual.check_conformity(r.mesh)["conforming"])
print(hexdual.format_quality_table(hexdual.quality_table(r.mesh)))

# Its dual surface as arrays (vertices at the midpoints of the sheet's edges, one quad per hex).
surface = hexdual.sheet_surface(r.mesh, r.dual, new)
print("sheet surface:", surface["vertices"].shape, "vertices,", surface["faces"].shape, "quads")

out = sys.argv[1] if len(sys.argv) > 1 else "pillowed.vtu"
hexdual.store_scaled_jacobian(r.mesh)
hexdual.write(r.mesh, out, binary=True, compress=True)  # ParaView's own VTU flavour
print("wrote", out)
