"""Issue 26, "Hostile input": the Python calls that crashed the interpreter, corrupted
its heap or gave wrong results, each with the exception it must raise now (the type and
the argument it names). Expected figures are derived in the comments."""
import os

import numpy as np
import pytest

import hexdual
from conftest import EXAMPLES


def grid():
    return hexdual.grid_box(2, 2, 2)


@pytest.mark.parametrize("values", [np.array(["a"] * 8), np.array([object()] * 8, dtype=object), ["x"] * 8,
                                    np.zeros(8, dtype=complex)])
def test_attributes_of_strings_objects_or_complex_are_type_errors(values):
    m = grid()
    with pytest.raises(TypeError, match="attribute 'a' must be an array of numbers"):
        m.set_cell_data("a", values)
    with pytest.raises(TypeError, match="attribute 'a' must be an array of numbers"):
        hexdual.Mesh(m.points, m.cells, cell_data={"a": values})
    m.set_cell_data("a", np.arange(8))                    # the old value survives a refusal
    with pytest.raises(TypeError):
        m.set_cell_data("a", values)
    assert list(m.cell_data["a"]) == list(range(8))


def test_points_and_cells_of_the_wrong_kind_name_the_argument():
    m = grid()
    with pytest.raises(TypeError, match="points must be an array of numbers"):
        hexdual.Mesh(np.array([["a", "b", "c"]] * 27), m.cells)
    with pytest.raises(TypeError, match="cells must be an array of integers"):
        hexdual.Mesh(m.points, m.cells.astype(float))
    with pytest.raises(TypeError, match="cell_data must be a dict"):
        hexdual.Mesh(m.points, m.cells, cell_data=[1, 2])


def test_views_and_byte_orders_convert_exactly():
    m = grid()
    # A big-endian, strided copy of the points (every other row of a doubled array).
    doubled = np.repeat(m.points, 2, axis=0).astype(">f8")[::2]
    m2 = hexdual.Mesh(doubled, m.cells.astype(">i8"))
    assert np.array_equal(m2.points, m.points) and np.array_equal(m2.cells, m.cells)
    m2.set_cell_data("k", np.arange(8, dtype="<u2")[::-1])
    assert list(m2.cell_data["k"]) == list(range(7, -1, -1))


def test_a_huge_broadcast_array_is_a_memory_error_not_a_crash():
    # 10^10 rows of 3 float64: 240 GB once copied; a zero-stride view costs nothing.
    huge = np.broadcast_to(np.zeros(3), (10**10, 3))
    with pytest.raises(MemoryError, match="points: 10000000000 points, which need about"):
        hexdual.Mesh(huge, np.zeros((0, 8), dtype=np.uint32))
    m = grid()
    with pytest.raises(ValueError):  # rows must match the hexes before anything is sized
        m.set_cell_data("big", np.broadcast_to(np.zeros(1), (10**10,)))


def test_memory_limit_can_be_set_and_refuses_before_allocating():
    before = hexdual.memory_limit()
    try:
        hexdual.set_memory_limit("1M")
        assert hexdual.memory_limit() == 1 << 20
        # 20^3 = 8000 hexes: a few MB for the kernel alone.
        with pytest.raises(hexdual.MemoryLimitError, match="the limit is 1.0 MiB") as e:
            hexdual.grid_box(20, 20, 20)
        assert isinstance(e.value, MemoryError) and isinstance(e.value, hexdual.Error)
        assert e.value.limit == 1 << 20 and e.value.needed > 1 << 20
        with pytest.raises(ValueError):
            hexdual.set_memory_limit("lots")
    finally:
        hexdual.set_memory_limit(None)
    assert hexdual.memory_limit() == before


def test_sampling_a_dem_at_nan_is_an_error_not_a_crash():
    dem = hexdual.read_dem(os.path.join(EXAMPLES, "jacksboro_fault_dem.asc"))
    with pytest.raises(hexdual.Error, match="not a number"):
        dem.sample(float("nan"), 36.5)


def test_a_mesh_of_nan_points_is_refused_not_refined_to_conforming():
    m = grid()
    p = m.points.copy()
    p[13] = np.nan
    with pytest.raises(ValueError, match="point 13 has a non-finite coordinate"):
        hexdual.Mesh(p, m.cells)
    # Points edited in place (a writable view) reach refine, which refuses them.
    m.points[13, 0] = np.inf
    with pytest.raises(hexdual.Error, match="point 13 has a non-finite coordinate"):
        hexdual.refine(m, "top:1")
    with pytest.raises(hexdual.Error, match="point 13 has a non-finite coordinate"):
        hexdual.pillow(m, [0])
    with pytest.raises(hexdual.Error, match="point 13 has a non-finite coordinate"):
        hexdual.write(m, "never.vtu")
    assert not os.path.exists("never.vtu")


def test_a_dual_of_another_mesh_with_as_many_hexes_is_refused_everywhere(tmp_path):
    a = hexdual.grid_box(2, 2, 2)
    b = hexdual.grid_box(8, 1, 1)        # 8 hexes too, another topology
    db = hexdual.compute_dual(b)
    msg = "not the dual of this mesh"
    with pytest.raises(ValueError, match=msg):
        hexdual.pillow(a, [0], dual=db)   # corrupted the heap
    with pytest.raises(ValueError, match=msg):
        hexdual.export_sheets(a, db, str(tmp_path))  # aborted
    with pytest.raises(ValueError, match=msg):
        db.report(a)
    with pytest.raises(ValueError, match=msg):
        hexdual.sheet_surface(a, db, 0)
    with pytest.raises(ValueError, match=msg):
        hexdual.dice(a, 0, dual=db)
    with pytest.raises(ValueError, match=msg):   # silently wrong before
        hexdual.update_dual(db, a, a, np.arange(8), np.arange(27))
    # The same topology built twice is the same mesh to its dual.
    da = hexdual.compute_dual(hexdual.grid_box(2, 2, 2))
    assert hexdual.pillow(a, [0], dual=da).mesh.n_hexes == hexdual.pillow(a, [0]).mesh.n_hexes
