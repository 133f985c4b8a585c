"""pv.render(mode="coverage"): exact area coverage against shapely's polygon clipping.

The reference never calls planview: box polygons come from numpy corners (the documented formula
[x, y] + R(yaw) [+-w/2, +-l/2]), pixel squares from the documented grid (pixel (r, c) covers
X in [x0 + c sx, x0 + (c + 1) sx], Y in [y1 - (r + 1) sy, y1 - r sy]), and coverage is the area of
their intersection (shapely) divided by the pixel area.
"""

from __future__ import annotations

import math

import numpy as np
import planview as pv
import pytest
import shapely
from _helpers import corners_np

# --- the reference ---------------------------------------------------------------------------


def pixel_squares(size, x_range, y_range):
    """(H, W) shapely boxes of every pixel, in plan coordinates."""
    h, w = size
    (x0, x1), (y0, y1) = x_range, y_range
    sx, sy = (x1 - x0) / w, (y1 - y0) / h
    c = np.arange(w)[None, :]
    r = np.arange(h)[:, None]
    xa, xb = x0 + c * sx, x0 + (c + 1) * sx
    ya, yb = y1 - (r + 1) * sy, y1 - r * sy
    xa, xb, ya, yb = np.broadcast_arrays(xa, xb, ya, yb)
    return shapely.box(xa, ya, xb, yb), sx * sy


def reference_coverage(box, size, x_range, y_range, squares=None):
    """(H, W) float64: the fraction of each pixel's area inside the box (shapely intersection)."""
    if squares is None:
        squares = pixel_squares(size, x_range, y_range)
    cells, area = squares
    poly = shapely.polygons(corners_np(box)[0])
    return shapely.area(shapely.intersection(cells, poly)) / area


# --- random grids and boxes ------------------------------------------------------------------


def random_grid(rng):
    """Size 1..40 a side, pixels 2 cm .. 2 m with aspect up to 3:1, near the origin."""
    h, w = (int(v) for v in rng.integers(1, 41, size=2))
    sx = math.exp(rng.uniform(math.log(0.02), math.log(2.0)))
    sy = sx * math.exp(rng.uniform(math.log(1 / 3), math.log(3)))
    x0, y0 = w * sx * rng.uniform(-1.5, 0.5), h * sy * rng.uniform(-1.5, 0.5)
    return (h, w), (x0, x0 + w * sx), (y0, y0 + h * sy)


def random_box(rng, size, x_range, y_range):
    """All yaws (axis-aligned and nearly so often); sub-pixel boxes, slivers, boxes larger than the
    grid; centres inside, on pixel centres or corners, on the grid's edges, or outside."""
    h, w = size
    (x0, x1), (y0, y1) = x_range, y_range
    sx, sy = (x1 - x0) / w, (y1 - y0) / h
    px, diag = min(sx, sy), math.hypot(x1 - x0, y1 - y0)
    kind = rng.integers(6)
    if kind == 0:
        yaw = math.pi / 2 * rng.integers(-4, 5) + rng.choice([0.0, 1e-3, -1e-7, 1e-12])
    else:
        yaw = rng.uniform(-2 * math.pi, 2 * math.pi)
    size_kind = rng.integers(8)
    if size_kind == 0:  # sub-pixel
        length, width = px * np.exp(rng.uniform(np.log(0.02), 0, size=2))
    elif size_kind == 1:  # larger than the grid
        length, width = diag * np.exp(rng.uniform(np.log(0.8), np.log(4), size=2))
    elif size_kind == 2:  # sliver
        length = diag * math.exp(rng.uniform(math.log(0.3), math.log(2)))
        width = px * math.exp(rng.uniform(math.log(0.01), math.log(3)))
    else:
        length, width = max(x1 - x0, y1 - y0) * np.exp(rng.uniform(np.log(0.02), np.log(0.8), size=2))
    where = rng.integers(5)
    if where == 0:  # on a grid edge
        x, y = (
            (rng.choice([x0, x1]), rng.uniform(y0, y1))
            if rng.integers(2)
            else (rng.uniform(x0, x1), rng.choice([y0, y1]))
        )
    elif where == 1:  # on a pixel centre (half-integer offsets) or a pixel corner
        off = 0.5 * rng.integers(2)
        x = x0 + (rng.integers(w) + off) * sx
        y = y1 - (rng.integers(h) + off) * sy
    else:
        x, y = x0 + rng.uniform(-0.3, 1.3) * (x1 - x0), y0 + rng.uniform(-0.3, 1.3) * (y1 - y0)
    return np.array([[x, y, yaw, length, width]], float)


def aligned_box_on_boundaries(rng, size, x_range, y_range):
    """A yaw-0 (or 90 degree) box whose edges lie exactly on pixel boundaries (whole pixels)."""
    h, w = size
    (x0, x1), (y0, y1) = x_range, y_range
    sx, sy = (x1 - x0) / w, (y1 - y0) / h
    c0, c1 = sorted(rng.choice(np.arange(-2, w + 3), size=2, replace=False))
    r0, r1 = sorted(rng.choice(np.arange(-2, h + 3), size=2, replace=False))
    bw, bl = (c1 - c0) * sx, (r1 - r0) * sy
    x, y = x0 + (c0 + c1) / 2 * sx, y1 - (r0 + r1) / 2 * sy
    if rng.integers(2):
        return np.array([[x, y, 0.0, bl, bw]])
    return np.array([[x, y, math.pi / 2, bw, bl]])  # rotated a quarter turn: length along X


# --- accuracy --------------------------------------------------------------------------------


@pytest.mark.parametrize("dtype, tol", [(np.float32, 1e-5), (np.float64, 1e-9)])
def test_random_boxes_match_shapely(dtype, tol):
    rng = np.random.default_rng(20240 + np.dtype(dtype).itemsize)
    worst, boxes, partial = 0.0, 0, 0
    for _ in range(250):
        size, xr, yr = random_grid(rng)
        grid = pv.PlanGrid(size=size, x_range=xr, y_range=yr)
        squares = pixel_squares(size, xr, yr)
        for _ in range(8):
            box = random_box(rng, size, xr, yr)
            ref = reference_coverage(box, size, xr, yr, squares)
            got = pv.render(box, [0], grid, 1, mode="coverage", dtype=dtype)
            assert got.dtype == dtype and got.shape == (1, *size)
            err = float(np.max(np.abs(got[0].astype(np.float64) - ref)))
            assert err <= tol, f"grid {size} {xr} {yr} box {box.tolist()}: max error {err}"
            worst = max(worst, err)
            boxes += 1
            partial += int(np.count_nonzero((ref > 1e-6) & (ref < 1 - 1e-6)))
    assert boxes == 2000
    assert partial > 20000  # the comparison exercised many partially covered pixels


def test_boxes_on_pixel_boundaries_are_exact():
    rng = np.random.default_rng(7)
    for _ in range(300):
        size, xr, yr = random_grid(rng)
        grid = pv.PlanGrid(size=size, x_range=xr, y_range=yr)
        box = aligned_box_on_boundaries(rng, size, xr, yr)
        ref = reference_coverage(box, size, xr, yr)
        got = pv.render(box, [0], grid, 1, mode="coverage", dtype=np.float64)[0]
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-9)
        # whole pixels in or out: no partial values beyond rounding
        assert np.all((np.abs(got) < 1e-9) | (np.abs(got - 1) < 1e-9))


def test_sum_equals_area_for_boxes_inside_the_grid():
    rng = np.random.default_rng(11)
    grid = pv.PlanGrid(size=(64, 48), x_range=(-3.0, 3.0), y_range=(2.0, 10.0))  # 0.125 m pixels
    sx = sy = 0.125
    for _ in range(400):
        length, width = rng.uniform(0.005, 3.0, size=2)
        margin = math.hypot(length, width) / 2 + 1e-3
        x, y = rng.uniform(-3 + margin, 3 - margin), rng.uniform(2 + margin, 10 - margin)
        box = [[x, y, rng.uniform(0, 2 * math.pi), length, width]]
        img = pv.render(box, [0], grid, 1, mode="coverage", dtype=np.float64)
        expected = length * width / (sx * sy)
        assert abs(img.sum() - expected) <= 1e-9 * max(1.0, expected)
        img32 = pv.render(box, [0], grid, 1, mode="coverage")
        assert img32.dtype == np.float32
        assert abs(img32.astype(np.float64).sum() - expected) <= 1e-5 * max(1.0, expected)


def test_uint8_is_rounded_coverage():
    rng = np.random.default_rng(13)
    compared = 0
    for _ in range(200):
        size, xr, yr = random_grid(rng)
        grid = pv.PlanGrid(size=size, x_range=xr, y_range=yr)
        box = random_box(rng, size, xr, yr)
        scaled = 255 * reference_coverage(box, size, xr, yr)
        got = pv.render(box, [0], grid, 1, mode="coverage", dtype=np.uint8)[0]
        assert got.dtype == np.uint8
        clear = np.abs(scaled - np.floor(scaled) - 0.5) > 1e-6  # round-half ties depend on the last bit
        np.testing.assert_array_equal(got[clear], np.floor(scaled[clear] + 0.5))
        compared += int(clear.sum())
    assert compared > 10000


# --- combining -------------------------------------------------------------------------------

# 1 m pixels over [0, 4) x [0, 4); row 1 is Y in [2, 3]. A covers X [0.5, 2.5] x Y [2, 3]; B covers
# X [1.5, 3.5] x Y [2.75, 3]. By hand, row 1: A = [0.5, 1, 0.5, 0], B = [0, 0.125, 0.25, 0.125].
GRID4 = pv.PlanGrid(size=(4, 4), x_range=(0.0, 4.0), y_range=(0.0, 4.0))
AB = np.array([[1.5, 2.5, 0.0, 1.0, 2.0], [2.5, 2.875, 0.0, 0.25, 2.0]])


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_combine_sum_and_max_by_hand(dtype):
    expected = np.zeros((1, 4, 4))
    expected[0, 1] = [0.5, 1.0, 0.75, 0.125]  # min(1, A + B): column 1 saturates
    got = pv.render(AB, [0, 0], GRID4, 1, mode="coverage", dtype=dtype)
    np.testing.assert_allclose(got, expected, atol=1e-7)
    assert (
        pv.render(AB, [0, 0], GRID4, 1, mode="coverage", combine="sum", dtype=dtype).tolist() == got.tolist()
    )
    expected[0, 1] = [0.5, 1.0, 0.5, 0.125]  # max(A, B)
    np.testing.assert_allclose(
        pv.render(AB, [0, 0], GRID4, 1, mode="coverage", combine="max", dtype=dtype), expected, atol=1e-7
    )
    # different classes never combine
    split = pv.render(AB, [0, 1], GRID4, 2, mode="coverage", combine="max", dtype=dtype)
    np.testing.assert_allclose(split[0, 1], [0.5, 1.0, 0.5, 0.0], atol=1e-7)
    np.testing.assert_allclose(split[1, 1], [0.0, 0.125, 0.25, 0.125], atol=1e-7)


def test_combine_uint8_rounds_after_combining():
    got = pv.render(AB, [0, 0], GRID4, 1, mode="coverage", dtype=np.uint8)
    # round(255 * [0.5, 1, 0.75, 0.125]) = [128 (127.5 rounds up), 255, 191 (191.25), 32 (31.875)]
    assert got[0, 1].tolist() == [128, 255, 191, 32]
    got = pv.render(AB, [0, 0], GRID4, 1, mode="coverage", combine="max", dtype=np.uint8)
    assert got[0, 1].tolist() == [128, 255, 128, 32]


def test_many_overlapping_boxes_saturate_at_one():
    boxes = np.array([[2.0, 2.0, 0.3, 50.0, 50.0], [2.0, 2.0, 1.1, 60.0, 60.0], [2.0, 2.0, 0.0, 10.0, 10.0]])
    for combine in ("sum", "max"):
        img = pv.render(boxes, [0, 0, 0], GRID4, 1, mode="coverage", combine=combine)
        assert (img == 1.0).all()


def test_random_overlaps_match_the_combined_reference():
    rng = np.random.default_rng(17)
    size, xr, yr = (24, 30), (-3.0, 4.5), (1.0, 7.0)
    grid = pv.PlanGrid(size=size, x_range=xr, y_range=yr)
    squares = pixel_squares(size, xr, yr)
    for _ in range(20):
        n = int(rng.integers(2, 12))
        boxes = np.concatenate([random_box(rng, size, xr, yr) for _ in range(n)])
        classes = rng.integers(0, 2, size=n)
        refs = np.array([reference_coverage(b[None], size, xr, yr, squares) for b in boxes])
        for combine in ("sum", "max"):
            expected = np.zeros((2, *size))
            for k in range(2):
                mine = refs[classes == k]
                if len(mine):
                    expected[k] = np.minimum(1.0, mine.sum(axis=0)) if combine == "sum" else mine.max(axis=0)
            got = pv.render(boxes, classes, grid, 2, mode="coverage", combine=combine, dtype=np.float64)
            np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9)


# --- relation to binary mode -----------------------------------------------------------------


def test_binary_pixels_are_covered():
    rng = np.random.default_rng(19)
    set_pixels = 0
    for _ in range(300):
        size, xr, yr = random_grid(rng)
        grid = pv.PlanGrid(size=size, x_range=xr, y_range=yr)
        n = int(rng.integers(1, 5))
        boxes = np.concatenate([random_box(rng, size, xr, yr) for _ in range(n)])
        classes = rng.integers(0, 2, size=n)
        binary = pv.render(boxes, classes, grid, 2)
        cov = pv.render(boxes, classes, grid, 2, mode="coverage", dtype=np.float64)
        assert ((cov >= 0) & (cov <= 1)).all()
        assert (cov[binary == 1] > 0).all()
        set_pixels += int(binary.sum())
    assert set_pixels > 5000


def test_binary_mode_is_unchanged_by_the_new_keywords():
    rng = np.random.default_rng(23)
    grid = pv.PlanGrid(size=(40, 50), x_range=(-5.0, 5.0), y_range=(0.0, 8.0))
    boxes = np.c_[
        rng.uniform(-5, 5, 30), rng.uniform(0, 8, 30), rng.uniform(0, 7, 30), rng.uniform(0.2, 3, (30, 2))
    ]
    classes = rng.integers(0, 3, size=30)
    base = pv.render(boxes, classes, grid, 3)
    assert base.dtype == np.uint8
    for kw in (
        {"mode": "binary"},
        {"mode": "binary", "combine": "sum"},
        {"mode": "binary", "combine": "max"},
    ):
        got = pv.render(boxes, classes, grid, 3, **kw)
        assert got.dtype == np.uint8
        np.testing.assert_array_equal(got, base)
    np.testing.assert_array_equal(
        pv.render(boxes, classes, grid, 3, dtype=bool, mode="binary"), base.astype(bool)
    )


def test_coverage_default_dtype_and_out():
    grid = pv.PlanGrid(size=(8, 8), x_range=(0.0, 8.0), y_range=(0.0, 8.0))
    box = [[4.0, 4.0, 0.4, 3.0, 2.0]]
    ref = reference_coverage(np.array(box), (8, 8), (0.0, 8.0), (0.0, 8.0))
    img = pv.render(box, [1], grid, 2, mode="coverage")
    assert img.dtype == np.float32 and img.shape == (2, 8, 8)
    np.testing.assert_allclose(img[1], ref, atol=1e-6)
    assert not img[0].any()
    for dtype in (np.float32, np.float64, np.uint8):
        out = np.full((2, 8, 8), 7, dtype)
        assert pv.render(box, [1], grid, 2, out=out, mode="coverage") is out
        assert not out[0].any()
        expected = np.floor(255 * ref + 0.5) if dtype == np.uint8 else ref
        np.testing.assert_allclose(out[1], expected, atol=1e-6)
    # keywords in any order, positional dtype and out
    out = np.zeros((2, 8, 8), np.float64)
    pv.render(box, [1], grid, 2, np.float64, out, "coverage", "max")
    np.testing.assert_allclose(out[1], ref, atol=1e-12)


# --- bad inputs ------------------------------------------------------------------------------

SENTINEL = 7


@pytest.mark.parametrize(
    "kwargs, exc, name",
    [
        ({"mode": "aa"}, ValueError, "mode"),
        ({"mode": "Coverage"}, ValueError, "mode"),
        ({"mode": 1}, TypeError, "mode"),
        ({"mode": None}, TypeError, "mode"),
        ({"mode": "coverage", "combine": "min"}, ValueError, "combine"),
        ({"mode": "coverage", "combine": b"sum"}, TypeError, "combine"),
        ({"mode": "binary", "combine": "or"}, ValueError, "combine"),
    ],
)
def test_bad_mode_and_combine(kwargs, exc, name):
    out = np.full((1, 4, 4), SENTINEL, np.float32)
    with pytest.raises(exc, match=name):
        pv.render(AB, [0, 0], GRID4, 1, out=out, **kwargs)
    assert (out == SENTINEL).all()


def test_coverage_rejects_bool_output():
    with pytest.raises(TypeError, match="dtype"):
        pv.render(AB, [0, 0], GRID4, 1, mode="coverage", dtype=bool)
    out = np.zeros((1, 4, 4), bool)
    with pytest.raises(TypeError, match="out"):
        pv.render(AB, [0, 0], GRID4, 1, mode="coverage", out=out)
    assert not out.any()


@pytest.mark.parametrize(
    "boxes, classes, num_classes, name",
    [
        ([[1.0, 1.0, 0.0, np.nan, 1.0]], [0], 1, "boxes"),
        ([[1.0, 1.0, np.inf, 1.0, 1.0]], [0], 1, "boxes"),
        ([[1.0, 1.0, 0.0, 0.0, 1.0]], [0], 1, "boxes"),
        ([[1.0, 1.0, 0.0, 1.0, -1.0]], [0], 1, "boxes"),
        ([[1.0, 1.0, 0.0, 1.0]], [0], 1, "boxes"),
        ([[1.0, 1.0, 0.0, 1.0, 1.0]], [1], 1, "classes"),
        ([[1.0, 1.0, 0.0, 1.0, 1.0]], [-1], 1, "classes"),
        ([[1.0, 1.0, 0.0, 1.0, 1.0]], [0, 0], 1, "classes"),
    ],
)
@pytest.mark.parametrize("dtype", [np.float32, np.float64, np.uint8])
def test_bad_inputs_leave_out_untouched(boxes, classes, num_classes, name, dtype):
    out = np.full((num_classes, 4, 4), SENTINEL, dtype)
    with pytest.raises(ValueError, match=name):
        pv.render(boxes, classes, GRID4, num_classes, out=out, mode="coverage")
    assert (out == SENTINEL).all()


def test_bad_out_in_coverage_mode():
    good = [[1.0, 1.0, 0.0, 1.0, 1.0]]
    with pytest.raises(ValueError, match="out"):
        pv.render(good, [0], GRID4, 1, out=np.zeros((1, 4, 5), np.float32), mode="coverage")
    with pytest.raises(TypeError, match="out"):
        pv.render(good, [0], GRID4, 1, out=np.zeros((1, 4, 4), np.int32), mode="coverage")
    with pytest.raises(TypeError, match="out"):
        pv.render(good, [0], GRID4, 1, out=np.zeros((1, 4, 4), np.float32), dtype=np.float64, mode="coverage")
    with pytest.raises(TypeError, match="render"):
        pv.render(good, [0], GRID4, 1, mode="coverage", shading="flat")
    with pytest.raises(TypeError, match="mode"):
        pv.render(good, [0], GRID4, 1, None, None, "coverage", mode="coverage")
