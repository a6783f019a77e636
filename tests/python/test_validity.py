"""The one validity notion from Python: hex_validity, invalid_hexes, the quality and check
dicts' validity keys (the same as `hexdual quality --json` and `hexdual check --json`), and
the rule of the commands that write meshes. Expected values are derived in the comments;
the scaled Jacobians are recomputed here with NumPy from the definition."""
import math
import os

import numpy as np

import hexdual
from conftest import DATA, cli, cli_json

CUBE = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float)
MIRROR_X = [1, 0, 3, 2, 5, 4, 7, 6]


def four_kinds():
    """Four disjoint unit cubes: 0 a cube (1); 1 corner 4 at corner 0 + (-1/2, -1/2, 5e-10),
    so corner 0's term is 5e-10 / |(-1/2, -1/2, 5e-10)| = 7.07e-10 (flat: degenerate, scored);
    2 corner 1 at corner 0's point (a zero-length edge: Verdict's 1e30, degenerate, left
    out); 3 mirrored (every term -1: inverted)."""
    pts = np.vstack([CUBE + (3.0 * c, 0, 0) for c in range(4)])
    pts[8 + 4] = pts[8] + (-0.5, -0.5, 5e-10)
    pts[16 + 1] = pts[16]
    cells = np.arange(32, dtype=np.uint32).reshape(4, 8)
    cells[3] = cells[3][MIRROR_X]
    return hexdual.Mesh(pts, cells)


def numpy_scaled_jacobian(p):
    """Verdict's definition: the minimum over the 8 corners and the centre of the normalised
    determinant; 1e30 when a vector has zero length (squared length <= 1e-30)."""
    nb = [(1, 3, 4), (2, 0, 5), (3, 1, 6), (0, 2, 7), (7, 5, 0), (4, 6, 1), (5, 7, 2), (6, 4, 3)]
    triples = [(p[a] - p[c], p[b] - p[c], p[d] - p[c]) for c, (a, b, d) in enumerate(nb)]
    x1 = (p[1] - p[0]) + (p[2] - p[3]) + (p[5] - p[4]) + (p[6] - p[7])
    x2 = (p[3] - p[0]) + (p[2] - p[1]) + (p[7] - p[4]) + (p[6] - p[5])
    x3 = (p[4] - p[0]) + (p[5] - p[1]) + (p[6] - p[2]) + (p[7] - p[3])
    triples.append((x1, x2, x3))
    lowest = 2.0
    for a, b, c in triples:
        la, lb, lc = a @ a, b @ b, c @ c
        if min(la, lb, lc) <= 1e-30:
            return 1e30
        lowest = min(lowest, np.linalg.det(np.array([a, b, c])) / math.sqrt(la * lb * lc))
    return lowest


def test_hex_validity_of_values():
    assert hexdual.FLAT_TOLERANCE == 1e-9
    cases = {1.0: "valid", 2e-9: "valid", 1e-9: "degenerate", 5e-10: "degenerate", 0.0: "degenerate",
             -5e-10: "degenerate", -1e-9: "degenerate", -2e-9: "inverted", -1.0: "inverted",
             1e30: "degenerate", math.nan: "undefined"}
    for value, name in cases.items():
        assert hexdual.hex_validity(value) == name, value


def test_quality_and_invalid_hexes_against_numpy(tmp_path):
    m = four_kinds()
    sj = np.array([numpy_scaled_jacobian(m.points[c]) for c in m.cells])
    assert math.isclose(sj[0], 1) and sj[2] == 1e30 and math.isclose(sj[3], -1)
    assert math.isclose(sj[1], 5e-10 / math.sqrt(0.5 + 25e-20), rel_tol=1e-6)
    np.testing.assert_allclose(hexdual.scaled_jacobians(m), sj, rtol=1e-12)
    scored = sj[sj < 1e30]
    q = hexdual.quality_table(m)
    assert (q["elements"], q["scored"], q["left_out"], q["zero_length"], q["undefined"]) == (4, 3, 1, 1, 0)
    assert (q["inverted"], q["degenerate"]) == (1, 2)
    assert math.isclose(q["ave"], scored.mean(), abs_tol=1e-15)
    assert math.isclose(q["std"], scored.std(ddof=1), rel_tol=1e-12)
    assert math.isclose(q["min"], scored.min()) and math.isclose(q["max"], scored.max())
    bad = hexdual.invalid_hexes(m)
    assert bad["inverted"].tolist() == [3] and bad["degenerate"].tolist() == [1, 2] and bad["undefined"].tolist() == []
    assert hexdual.invalid_hexes(sj)["degenerate"].tolist() == [1, 2]
    # The CLI reports the same numbers under the same keys.
    p = str(tmp_path / "four.vtk")
    hexdual.write(m, p)
    ref = cli_json("quality", p)
    for key, value in q.items():
        assert ref[key] == value if isinstance(value, int) else math.isclose(ref[key], value, rel_tol=1e-9, abs_tol=1e-15), key


def test_check_reports_validity_and_collapsed_edges(tmp_path):
    m = four_kinds()
    r = hexdual.check_conformity(m)
    assert r["inverted"] == 1 and r["degenerate"] == 2 and r["undefined"] == 0
    assert r["inverted_list"] == [3] and r["degenerate_list"] == [1, 2]
    # Corners 0 and 1 of hex 2 (vertices 16 and 17) at one point.
    assert r["collapsed_edges"] == 1 and r["collapsed_edge_list"] == [[16, 17, 2]]
    assert r["hanging_nodes"] == 0 and r["boundary_contacts"] == 0
    p = str(tmp_path / "four.vtk")
    hexdual.write(m, p)
    assert hexdual.check(p) == r == cli_json("check", p)
    assert cli("check", p).returncode == 1
    assert cli("check", os.path.join(DATA, "published", "ellipsoid.mesh")).returncode == 0


def test_the_rule_of_the_commands_that_write_meshes(tmp_path):
    p = str(tmp_path / "four.vtk")
    hexdual.write(four_kinds(), p)
    out = tmp_path / "out.vtu"
    r = cli("convert", p, out, check=False)
    assert r.returncode == 1 and not out.exists()
    assert "the result has 2 degenerate and 1 inverted hexes (first: 1 degenerate, 2 degenerate, 3 inverted)" in r.stderr
    r = cli("convert", p, out, "--allow-invalid", check=False)
    assert r.returncode == 3 and out.exists()
    assert hexdual.quality_table(hexdual.read(str(out)))["degenerate"] == 2
