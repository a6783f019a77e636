"""hexdual.templates: the library, the Appendix A enumeration, export and the hand-built
template checker, against the thesis's numbers (docs/thesis.md) and the CLI's reports."""
import os

import numpy as np
import pytest

import hexdual
from conftest import EXAMPLES, cli_json

T = hexdual.templates

# docs/thesis.md's table: the six 2-refinement templates on the unit cube (hexes, min SJ).
THESIS = {"face-pillow": (2, 1.0), "edge-pillow": (3, 0.7071), "vertex-pillow": (4, 0.5774),
          "two-slabs": (4, 1.0), "one-to-six": (6, 0.7071), "one-to-eight": (8, 1.0)}


def test_list_matches_the_thesis_and_the_cli():
    lst = T.list()
    assert lst == cli_json("templates", "list")
    by = {t["name"]: t for t in lst["templates"]}
    assert T.names() == [t["name"] for t in lst["templates"]]
    for name, (hexes, mn) in THESIS.items():
        assert by[name]["hexes"] == hexes and round(by[name]["min"], 4) == mn
        assert by[name]["family"] == "2-refinement"
    # the 3-refinement face transition: 4/13
    assert round(by["face-13"]["min"], 4) == 0.3077


def test_enumeration_numbers():
    e = T.enumerate()
    assert e == cli_json("templates", "enumerate")
    assert (e["masks"], e["valid_face_masks"], e["valid_face_classes"], e["odd_parity"], e["acceptable"], e["filled"]) \
        == (4096, 128, 14, 3, 10, 6)
    # The orbits partition the 128 valid masks; the odd classes are the odd quad counts.
    assert sum(c["orbit"] for c in e["classes"]) == 128
    assert sum(c["parity"] == "odd" for c in e["classes"]) == 3
    assert all((c["boundary_quads"] % 2 == 1) == (c["parity"] == "odd") for c in e["classes"])
    assert sorted(c["template"] for c in e["classes"] if c["filled"] and c["acceptable"]) == sorted(THESIS)


def test_mesh_and_export(tmp_path):
    for name, (hexes, mn) in THESIS.items():
        m = T.mesh(name)
        assert m.n_hexes == hexes
        assert round(float(m.cell_data["scaled_jacobian"].min()), 4) == mn
        assert m.info()["bbox"] == [[0, 0, 0], [1, 1, 1]]
    T.export("edge-pillow", str(tmp_path / "b.vtu"))
    back = hexdual.read(str(tmp_path / "b.vtu"))
    np.testing.assert_array_equal(back.cells, T.mesh("edge-pillow").cells)
    T.export("edge-pillow", str(tmp_path / "b.tmpl"))
    text = (tmp_path / "b.tmpl").read_text()
    assert text.startswith("hexdual-template 1") and "name edge-pillow" in text
    T.export("edge-pillow", str(tmp_path / "b.x"), format="msh2")
    assert hexdual.read(str(tmp_path / "b.x"), format="msh2").n_hexes == 3
    with pytest.raises(hexdual.Error, match="no template named 'g'.*face-pillow"):
        T.mesh("g")


def test_check_library_templates_and_thesis_tables(tmp_path):
    for name in THESIS:
        r = T.check(T.mesh(name))
        assert r["valid"] and r["equivalent_to"] == name, (name, r["reasons"])
    # Under a symmetry: the template exported, its pattern stated.
    p = str(tmp_path / "c.vtk")
    T.export("vertex-pillow", p)
    r = T.check(p)
    assert r == cli_json("check-template", p)
    assert T.check(p, pattern=r["pattern"])["valid"]
    bad = "".join("1" if ch == "0" else "0" for ch in r["pattern"])
    assert not T.check(p, pattern=bad)["valid"]
    # docs/thesis.md: the thesis tables are topologically sound but lack positions.
    q = os.path.join(EXAMPLES, "thesis-two-concave-template.txt")
    r = T.check(q)
    assert not r["valid"] and not r["geometry_checked"] and r["missing_positions"] == 42
    assert any("positions missing" in s for s in r["reasons"])
    assert r["conformity"]["boundary_euler"] == 2


def test_check_argument_errors(tmp_path):
    m = T.mesh("face-pillow")
    with pytest.raises(ValueError, match="12-bit"):
        T.check(m, block=(2, 1, 1), pattern="111100000000")
    with pytest.raises(hexdual.Error):
        T.check(m, pattern="q@0,0,0")
    with pytest.raises(ValueError):
        T.check(m, cell=(0, 1, 1))
    with pytest.raises(hexdual.Error):
        T.check(m, block=(0, 1, 1))
    with pytest.raises(hexdual.ParseError):
        T.check(str(tmp_path / "missing.vtk"))
