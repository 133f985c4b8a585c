"""Per-box values in binary mode: pv.render(..., values=v, combine="max" | "overwrite").

The reference is independent: for every pixel centre, the boxes containing it come from shapely,
and the expected value is the largest of theirs (max) or that of the last one in input order
(overwrite). Pixel centres within 1e-9 m of an edge are ambiguous in floating point and left out.
"""

from __future__ import annotations

import numpy as np
import planview as pv
import pytest
import shapely
from _helpers import boundary_distance, pixel_centres, polygons


def reference(boxes, classes, values, grid, num_classes, combine):
    px, py = pixel_centres(grid.size, grid.x_range, grid.y_range)
    expected = np.zeros((num_classes, *grid.size))
    ties = np.zeros(grid.size, bool)
    for box, cls, value, poly in zip(boxes, classes, values, polygons(boxes)):
        inside = shapely.contains_xy(poly, px, py)
        ties |= np.abs(boundary_distance(box, px, py)) < 1e-9
        if combine == "max":
            expected[cls][inside] = np.maximum(expected[cls][inside], value)
        else:
            expected[cls][inside] = value
    return expected, ties


def test_hand_worked_overlap():
    # Two 4 m squares on a 1 m grid, overlapping in columns 3 and 4 (centres 3.5 and 4.5).
    grid = pv.PlanGrid(size=(8, 8), x_range=(0, 8), y_range=(0, 8))
    boxes = np.array([[3.0, 4.0, 0.0, 4.0, 4.0], [5.0, 4.0, 0.0, 4.0, 4.0]])
    rows = slice(2, 6)  # Y in [2, 6]: centres 5.5 .. 2.5 (the top edge Y = 6 is not a centre)
    for values, combine, left, overlap, right in [
        ([7, 5], "max", 7, 7, 5),
        ([2, 5], "max", 2, 5, 5),
        ([7, 5], "overwrite", 7, 5, 5),
        ([5, 7], "overwrite", 5, 7, 7),
    ]:
        img = pv.render(boxes, [0, 0], grid, 1, values=values, combine=combine)[0]
        want = np.zeros((8, 8), np.uint8)
        want[rows, 1:3] = left
        want[rows, 3:5] = overlap
        want[rows, 5:7] = right
        assert np.array_equal(img, want), (values, combine)


@pytest.mark.parametrize("combine", ["max", "overwrite"])
@pytest.mark.parametrize("dtype", [np.float32, np.float64, np.uint8])
def test_random_scenes_against_shapely(combine, dtype):
    rng = np.random.default_rng(17 if combine == "max" else 18)
    for _ in range(40):
        h, w = (int(v) for v in rng.integers(4, 60, 2))
        grid = pv.PlanGrid(size=(h, w), x_range=(-10, 10), y_range=(0, 20))
        n = int(rng.integers(1, 25))
        boxes = np.column_stack(
            [
                rng.uniform(-12, 12, n),
                rng.uniform(-2, 22, n),
                rng.uniform(0, 7, n),
                rng.uniform(0.2, 8, n),
                rng.uniform(0.2, 4, n),
            ]
        )
        classes = rng.integers(0, 2, n)
        if dtype == np.uint8:
            values = rng.integers(1, 256, n).astype(float)
        else:
            values = rng.uniform(-3, 50, n)
        img = pv.render(boxes, classes, grid, 2, dtype=dtype, values=values, combine=combine)
        expected, ties = reference(boxes, classes, values.astype(dtype), grid, 2, combine)
        assert ties.sum() <= 2
        assert img.dtype == dtype
        np.testing.assert_array_equal(img[:, ~ties], expected[:, ~ties].astype(dtype))


def test_values_cover_exactly_the_binary_pixels():
    rng = np.random.default_rng(5)
    grid = pv.PlanGrid(size=(64, 64))
    boxes = np.column_stack(
        [
            rng.uniform(-32, 32, 80),
            rng.uniform(0, 64, 80),
            rng.uniform(0, 7, 80),
            np.full(80, 4.5),
            np.full(80, 1.9),
        ]
    )
    classes = rng.integers(0, 3, 80)
    binary = pv.render(boxes, classes, grid, 3)
    valued = pv.render(boxes, classes, grid, 3, dtype=np.float64, values=rng.uniform(1, 9, 80))
    assert np.array_equal(binary > 0, valued > 0)


@pytest.mark.parametrize(
    "kwargs, exc, name",
    [
        ({"values": [1.0]}, ValueError, "values"),  # wrong length
        ({"values": [[1.0, 2.0]]}, ValueError, "values"),  # wrong shape
        ({"values": [1.0, np.nan]}, ValueError, "values"),
        ({"values": [1.0, np.inf]}, ValueError, "values"),
        ({"values": ["a", "b"]}, TypeError, "values"),
        ({"values": [1.0, 256.0]}, ValueError, "values"),  # does not fit uint8
        ({"values": [1.0, 2.5]}, ValueError, "values"),  # not an integer for uint8
        ({"values": [1.0, -1.0]}, ValueError, "values"),
        ({"values": [1.0, 2.0], "combine": "sum"}, ValueError, "combine"),
        ({"values": [1.0, 2.0], "combine": "min"}, ValueError, "combine"),
        ({"values": [1.0, 2.0], "combine": 3}, TypeError, "combine"),
        ({"values": [1.0, 2.0], "mode": "coverage", "dtype": np.float32}, ValueError, "values"),
        ({"mode": "coverage", "combine": "overwrite", "dtype": np.float32}, ValueError, "combine"),
    ],
)
def test_bad_values_leave_out_untouched(kwargs, exc, name):
    grid = pv.PlanGrid(size=(16, 16))
    boxes = np.array([[0.0, 32.0, 0.0, 4.5, 1.9], [5.0, 20.0, 1.0, 4.5, 1.9]])
    dtype = kwargs.pop("dtype", np.uint8)
    out = np.full((2, 16, 16), 7, dtype)
    with pytest.raises(exc) as info:
        pv.render(boxes, [0, 1], grid, 2, out=out, **kwargs)
    assert str(info.value).startswith(name)
    assert (out == 7).all()


def test_bool_values_are_zero_or_one():
    grid = pv.PlanGrid(size=(16, 16))
    boxes = np.array([[0.0, 32.0, 0.0, 40.0, 40.0], [0.0, 32.0, 0.0, 4.0, 4.0]])
    img = pv.render(boxes, [0, 0], grid, 1, dtype=bool, values=[1, 0], combine="overwrite")[0]
    # 4 m pixels, centres X = -30 + 4c, Y = 62 - 4r. The 40 m box spans X, Y in [-20, 20] x [12, 52]:
    # columns 3..12 and rows 3..12, 100 pixels. The 4 m box, X in [-2, 2], Y in [30, 34], holds one
    # centre, (r, c) = (7, 7) at (-2, 34): on its left and top edges, which the top-left rule takes
    # (the centres on its right edge X = 2 and bottom edge Y = 30 are not). Overwriting it with 0
    # leaves 99.
    assert img.sum() == 99 and not img[7, 7] and img[7, 8] and img[8, 7]
    with pytest.raises(ValueError, match="values"):
        pv.render(boxes, [0, 0], grid, 1, dtype=bool, values=[1, 2])
