"""Map layers and the ego history (pv.render_polygons, pv.render_polylines, pv.render_history)
against shapely: point-in-polygon on pixel centres for polygons, the union of square-capped
segment buffers for polylines, and fading values computed by hand."""

from __future__ import annotations

import functools
import time

import numpy as np
import planview as pv
import pytest
import shapely
from _helpers import main_thread_progress, pixel_centres

SIZE, XR, YR = (96, 128), (-8.0, 8.0), (0.0, 12.0)  # 0.125 m pixels
GRID = pv.PlanGrid(size=SIZE, x_range=XR, y_range=YR)
CX, CY = pixel_centres(SIZE, XR, YR)
BAND = 1e-9  # metres: centres this close to a boundary are not compared strictly


def star(n, cx, cy, r_out, r_in, phase=0.0):
    a = phase + np.arange(2 * n) * np.pi / n
    r = np.where(np.arange(2 * n) % 2 == 0, r_out, r_in)
    return np.stack([cx + r * np.cos(a), cy + r * np.sin(a)], axis=1)


SHAPES = {
    "L": np.array([[-5.1, 1.3], [2.2, 1.3], [2.2, 3.9], [-2.7, 3.9], [-2.7, 10.4], [-5.1, 10.4]]),
    "U": np.array(
        [[-6.3, 0.7], [6.1, 0.7], [6.1, 9.6], [3.4, 9.6], [3.4, 3.3], [-3.6, 3.3], [-3.6, 9.6], [-6.3, 9.6]]
    ),
    "star": star(7, 0.3, 6.1, 5.7, 2.1, 0.1),
    "star_clipped": star(5, 6.0, 10.0, 7.5, 3.0, 0.4),  # partly outside the grid
    "triangle": np.array([[-7.0, 0.4], [7.3, 2.9], [-1.2, 11.6]]),
    "tilted_square": np.array([[0.0, 1.0], [5.0, 6.0], [0.0, 11.0], [-5.0, 6.0]]) + [0.013, 0.021],
    "huge": np.array([[-1e6, -1e6], [1e6, -1e6], [1e6, 1e6], [-1e6, 1e6]]),
}


def compare(img, expected, near):
    """img == expected away from boundaries; the near-boundary pixels are few."""
    far = ~near
    bad = np.argwhere((img != expected) & far)
    assert bad.size == 0, f"{len(bad)} pixels differ, e.g. {bad[:5].tolist()}"
    assert near.sum() <= max(2, img.size // 1000)


def polygon_expected(xy):
    poly = shapely.Polygon(xy)
    assert poly.is_valid
    inside = shapely.contains_xy(poly, CX, CY)
    near = shapely.distance(poly.boundary, shapely.points(CX, CY)) < BAND
    return inside.astype(np.uint8), near


@pytest.mark.parametrize("name", sorted(SHAPES))
@pytest.mark.parametrize("reverse", [False, True])
def test_polygons_match_shapely(name, reverse):
    xy = SHAPES[name][::-1] if reverse else SHAPES[name]
    expected, near = polygon_expected(xy)
    img = pv.render_polygons([xy], [1], GRID, 2)
    assert img.dtype == np.uint8 and img.shape == (2, *SIZE)
    assert not img[0].any()
    compare(img[1], expected, near)
    assert expected.sum() > 50


def test_random_concave_polygons_match_shapely():
    rng = np.random.default_rng(7)
    checked = 0
    for _ in range(40):
        n = int(rng.integers(3, 15))
        a = np.sort(rng.uniform(0, 2 * np.pi, n))
        r = rng.uniform(0.5, 6.0, n)
        c = rng.uniform([-8, 0], [8, 12])
        xy = c + np.stack([r * np.cos(a), r * np.sin(a)], axis=1)
        if not shapely.Polygon(xy).is_valid:  # self-touching: excluded
            continue
        expected, near = polygon_expected(xy)
        img = pv.render_polygons([xy], [0], GRID, 1, dtype=np.float64)
        compare(img[0], expected.astype(np.float64), near)
        checked += 1
    assert checked >= 30


def test_polygon_ties_follow_the_top_left_rule():
    # 1 m pixels over [0, 6) x [0, 6): centres at half metres, row r at Y = 5.5 - r. An L whose
    # every vertex is a pixel centre: left edges (X = 0.5, and X = 1.5 nowhere a left edge) in,
    # right edges (X = 1.5 of the upper arm, X = 4.5) out, top edges (Y = 5.5 of the arm, Y = 3.5
    # of the lower part) in, the bottom edge Y = 0.5 out.
    grid = pv.PlanGrid(size=(6, 6), x_range=(0, 6), y_range=(0, 6))
    l_shape = [[0.5, 0.5], [4.5, 0.5], [4.5, 3.5], [1.5, 3.5], [1.5, 5.5], [0.5, 5.5]]
    expected = np.array(
        [
            [1, 0, 0, 0, 0, 0],
            [1, 0, 0, 0, 0, 0],
            [1, 1, 1, 1, 0, 0],
            [1, 1, 1, 1, 0, 0],
            [1, 1, 1, 1, 0, 0],
            [0, 0, 0, 0, 0, 0],
        ]
    )
    for xy in (l_shape, l_shape[::-1]):
        np.testing.assert_array_equal(pv.render_polygons([xy], [0], grid, 1)[0], expected)
    # Two polygons sharing an edge (X = 2.5) cover each pixel once: they tile their union.
    a = [[0.5, 1.5], [2.5, 1.5], [2.5, 4.5], [0.5, 4.5]]
    b = [[2.5, 1.5], [4.5, 1.5], [4.5, 4.5], [2.5, 4.5]]
    ia = pv.render_polygons([a], [0], grid, 1)
    ib = pv.render_polygons([b], [0], grid, 1)
    union = np.zeros((6, 6), np.uint8)
    union[1:4, 0:4] = 1
    np.testing.assert_array_equal(ia[0] + ib[0], union)


def test_degenerate_polygons_draw_nothing():
    cases = [[], [[1.0, 1.0]], [[0, 0], [4, 4]], [[0, 0], [2, 2], [4, 4]], [[1, 1], [1, 1], [1, 1]]]
    img = pv.render_polygons([np.asarray(c, float) for c in cases], [0] * len(cases), GRID, 1)
    assert not img.any()
    assert not pv.render_polygons([], [], GRID, 3).any()


def test_layers_compose_into_out_by_max():
    out = pv.render([[0.0, 6.0, 0.0, 2.0, 2.0]], [0], GRID, 2, dtype=np.float32)  # a box in channel 0
    box = out[0].copy()
    out[1] = 0.7
    xy = SHAPES["star"]
    expected, near = polygon_expected(xy)
    result = pv.render_polygons([xy], [0], GRID, 2, value=0.5, out=out)
    assert result is out
    # channel 0: max(box, 0.5 inside the star); channel 1 untouched
    want = np.maximum(box, 0.5 * expected)
    compare(out[0], want.astype(np.float32), near)
    assert (out[1] == np.float32(0.7)).all()
    # a lower value never lowers a pixel
    pv.render_polygons([xy], [1], GRID, 2, value=0.2, out=out)
    assert (out[1] == np.float32(0.7)).all()


def test_polygon_values_and_dtypes():
    xy = SHAPES["L"]
    expected, near = polygon_expected(xy)
    for dtype, value, stored in [
        (np.uint8, 3.0, 3),
        (np.uint8, 2.6, 3),
        (np.uint8, 255, 255),
        (bool, 0.5, True),
        (np.float32, 0.25, 0.25),
        (np.float64, -1.0, 0.0),
    ]:
        img = pv.render_polygons([xy], [0], GRID, 1, value=value, dtype=dtype)
        assert img.dtype == np.dtype(dtype)
        compare(img[0], (expected * stored).astype(dtype), near)


# --- polylines ------------------------------------------------------------------------------


def segment_rects(xy, thickness):
    """Square-capped rectangles of the segments, built by shapely (buffer of each segment alone)."""
    xy = np.asarray(xy, float)
    return [
        shapely.buffer(
            shapely.LineString(xy[i : i + 2]), thickness / 2, cap_style="square", join_style="mitre"
        )
        for i in range(len(xy) - 1)
        if not np.array_equal(xy[i], xy[i + 1])
    ]


def polyline_expected(xy, thickness, seg_values=None):
    """The max over the segments whose rectangle contains each centre (of seg_values or 1), and the
    centres within BAND of any rectangle's boundary."""
    pts = shapely.points(CX, CY)
    rects = segment_rects(xy, thickness)
    vals = np.ones(len(rects)) if seg_values is None else seg_values
    expected = np.zeros(SIZE)
    near = np.zeros(SIZE, bool)
    for rect, v in zip(rects, vals):
        inside = shapely.contains_xy(rect, CX, CY)
        expected = np.where(inside, np.maximum(expected, v), expected)
        near |= shapely.distance(rect.boundary, pts) < BAND
    return expected, near


POLYLINES = {
    "zigzag": (np.array([[-7.0, 1.0], [-3.1, 9.7], [0.4, 2.2], [4.9, 10.3], [7.6, 0.9]]), 0.6),
    "lane": (np.array([[-1.75, -2.0], [-1.6, 4.0], [-1.1, 8.0], [-0.2, 14.0]]), 0.15),
    "sharp_turn": (np.array([[-6.0, 2.0], [5.0, 3.0], [-5.5, 4.2]]), 0.9),
    "axis_aligned": (np.array([[-6.0, 1.0], [5.0, 1.0], [5.0, 11.0], [-3.0, 11.0]]), 0.5),
    "repeated_vertex": (np.array([[-2.0, 2.0], [3.0, 7.0], [3.0, 7.0], [6.0, 2.0]]), 0.4),
    "thick_short": (np.array([[0.3, 5.1], [0.5, 5.2]]), 3.0),
}


@pytest.mark.parametrize("name", sorted(POLYLINES))
def test_polylines_match_shapely_square_buffers(name):
    xy, thickness = POLYLINES[name]
    expected, near = polyline_expected(xy, thickness)
    img = pv.render_polylines([xy], [2], GRID, 3, thickness)
    assert img.dtype == np.uint8 and img.shape == (3, *SIZE)
    assert not img[:2].any()
    compare(img[2], expected.astype(np.uint8), near)
    assert expected.sum() > 10


def test_random_polylines_match_shapely():
    rng = np.random.default_rng(11)
    lines, thick, expected_all, near_all = [], [], np.zeros((2, *SIZE)), np.zeros((2, *SIZE), bool)
    for k in range(12):
        xy = rng.uniform([-9, -1], [9, 13], (int(rng.integers(2, 7)), 2))
        t = float(rng.uniform(0.05, 1.2))
        lines.append(xy)
        thick.append(t)
        e, n = polyline_expected(xy, t)
        expected_all[k % 2] = np.maximum(expected_all[k % 2], e)
        near_all[k % 2] |= n
    img = pv.render_polylines(lines, [k % 2 for k in range(12)], GRID, 2, thick)
    for c in range(2):
        compare(img[c], expected_all[c].astype(np.uint8), near_all[c])


def test_polyline_per_vertex_values_take_the_max():
    xy = np.array([[-7.0, 2.0], [0.0, 8.0], [6.5, 1.5], [-5.0, 5.0]])
    v = np.array([0.1, 0.4, 0.3, 0.9])
    seg = np.maximum(v[:-1], v[1:])  # by hand: 0.4, 0.4, 0.9
    np.testing.assert_allclose(seg, [0.4, 0.4, 0.9])
    expected, near = polyline_expected(xy, 0.8, seg)
    img = pv.render_polylines([xy], [0], GRID, 1, 0.8, values=[v])
    assert img.dtype == np.float32  # the default with values
    compare(img[0], expected.astype(np.float32), near)
    assert set(np.unique(img[0][~near])) == {0.0, np.float32(0.4), np.float32(0.9)}


def test_polyline_axis_aligned_ties_are_exact():
    # 1 m pixels, (1, 2) -> (5, 2) -> (5, 6), thickness 1: every rectangle edge on pixel centres.
    # Segment 0: X in [0.5, 5.5], Y in [1.5, 2.5] -> columns 0..4 of row 5 (left/top in, right/bottom
    # out); segment 1: X in [4.5, 5.5], Y in [1.5, 6.5] -> column 4 of rows 1..5.
    grid = pv.PlanGrid(size=(8, 8), x_range=(0, 8), y_range=(0, 8))
    img = pv.render_polylines([[[1, 2], [5, 2], [5, 6]]], [0], grid, 1, 1.0)[0]
    expected = np.zeros((8, 8), np.uint8)
    expected[5, 0:5] = 1
    expected[1:6, 4] = 1
    np.testing.assert_array_equal(img, expected)


def test_single_point_polyline_is_a_square():
    grid = pv.PlanGrid(size=(8, 8), x_range=(0, 8), y_range=(0, 8))
    img = pv.render_polylines([[[3.0, 4.0]], [[6.0, 6.0], [6.0, 6.0]]], [0, 0], grid, 1, 2.0)[0]
    expected = np.zeros((8, 8), np.uint8)
    expected[3:5, 2:4] = 1  # X in [2, 4], Y in [3, 5]
    expected[1:3, 5:7] = 1  # X in [5, 7], Y in [5, 7]
    np.testing.assert_array_equal(img, expected)


# --- the ego history ------------------------------------------------------------------------


def test_history_fades_linearly_with_age():
    poses = np.array([[-6.0, 1.0, 0.3], [-3.0, 4.0, 0.2], [0.5, 5.5, 0.1], [3.0, 9.0, 0.0], [6.5, 10.0, 0.0]])
    t = len(poses)
    # pose i has (i + 1) / T; segment i (poses i, i + 1) the newer pose's value (i + 2) / T
    seg = np.array([2, 3, 4, 5]) / 5
    expected, near = polyline_expected(poses[:, :2], 0.7, seg)
    img = pv.render_history(poses, GRID, 1, 2, 0.7)
    assert img.dtype == np.float32 and img.shape == (2, *SIZE)
    assert not img[0].any()
    compare(img[1], expected.astype(np.float32), near)
    assert np.float32(0.4) in img[1] and np.float32(1.0) in img[1]
    assert img[1].max() == 1.0 and img[1][img[1] > 0].min() == np.float32(0.4)
    # without fading: 1 everywhere along the line; (T, 2) poses work as well
    flat = pv.render_history(poses[:, :2], GRID, 1, 2, 0.7, fade=False)
    compare(flat[1], (expected > 0).astype(np.float32), near)
    assert t == 5


def test_history_hand_values():
    # 1 m pixels; poses on pixel centres going right along Y = 3.5, 0.5 m thick (Y in [3.25, 3.75]):
    # row 4. Segment i covers X in [x_i - 0.25, x_i+1 + 0.25]: columns 1..5 for poses 1.5 .. 5.5.
    grid = pv.PlanGrid(size=(8, 8), x_range=(0, 8), y_range=(0, 8))
    poses = [[1.5, 3.5], [2.5, 3.5], [3.5, 3.5], [4.5, 3.5], [5.5, 3.5]]  # T = 5
    img = pv.render_history(poses, grid, 0, 1, 0.5)[0]
    # column 1: segment 0 only (2/5); column c in 2..4: max of segments c - 2 and c - 1, (c + 1) / 5;
    # column 5: segment 3 only (5/5)
    want = np.zeros((8, 8), np.float32)
    want[4, 1:6] = np.array([2, 3, 4, 5, 5], np.float32) / 5
    np.testing.assert_array_equal(img, want)
    one = pv.render_history([[2.5, 2.5]], grid, 0, 1, 1.0)[0]
    want = np.zeros((8, 8), np.float32)
    want[5, 2] = 1.0  # a single pose: a 1 m square around it, value 1
    np.testing.assert_array_equal(one, want)
    assert not pv.render_history(np.zeros((0, 2)), grid, 0, 1, 1.0).any()


def test_history_into_out_and_uint8_without_fade():
    out = np.zeros((3, *SIZE), np.uint8)
    out[2, 0, 0] = 9
    poses = np.array([[0.0, 0.0], [0.0, 6.0], [2.0, 11.0]])
    assert pv.render_history(poses, GRID, 2, 3, 1.0, fade=False, out=out) is out
    expected, near = polyline_expected(poses, 1.0)
    got = out[2].copy()
    assert got[0, 0] == 9
    got[0, 0] = expected[0, 0]
    compare(got, expected.astype(np.uint8), near)


# --- errors -----------------------------------------------------------------------------------


def test_bad_inputs_raise_naming_the_argument_and_leave_out_untouched():
    out = np.full((2, *SIZE), 7, np.uint8)
    good = SHAPES["triangle"]
    nan_poly = good.copy()
    nan_poly[2, 1] = np.nan
    rp = functools.partial(pv.render_polygons, out=out)
    rl = functools.partial(pv.render_polylines, out=out)
    rh = functools.partial(pv.render_history, out=out)
    cases = [
        (lambda: rp([good, nan_poly], [0, 1], GRID, 2), ValueError, "polygons[1]: vertex 2"),
        (lambda: rp([good, good * [1, np.inf]], [0, 1], GRID, 2), ValueError, "polygons[1]"),
        (lambda: rp([good[:, :1]], [0], GRID, 2), ValueError, "polygons[0]: expected shape"),
        (lambda: rp(good, [0, 0, 0], GRID, 2), ValueError, "polygons[0]: expected shape"),
        (lambda: rp(None, [0], GRID, 2), TypeError, "polygons"),
        (lambda: rp([["a", "b"]], [0], GRID, 2), TypeError, "polygons[0]"),
        (lambda: rp([good], [2], GRID, 2), ValueError, "channels: id 2"),
        (lambda: rp([good], [-1], GRID, 2), ValueError, "channels: id -1"),
        (lambda: rp([good], [0, 1], GRID, 2), ValueError, "channels: expected shape"),
        (lambda: rp([good], [0.0], GRID, 2), TypeError, "channels"),
        (lambda: rp([good], [True], GRID, 2), TypeError, "channels"),
        (lambda: rp([good], [0], "grid", 2), TypeError, "grid"),
        (lambda: rp([good], [0], GRID, 0), ValueError, "num_classes"),
        (lambda: rp([good], [0], GRID, 2.0), TypeError, "num_classes"),
        (lambda: rp([good], [0], GRID, 2, value=np.nan), ValueError, "value"),
        (lambda: rp([good], [0], GRID, 2, value=300), ValueError, "value"),
        (lambda: rp([good], [0], GRID, 2, value=-1), ValueError, "value"),
        (lambda: rp([good], [0], GRID, 2, value="1"), TypeError, "value"),
        (lambda: rp([good], [0], GRID, 2, out=out, dtype=np.float32), TypeError, "out"),
        (lambda: rp([good], [0], GRID, 2, dtype=np.int32), TypeError, "dtype"),
        (lambda: rl([good], [0], GRID, 2, 0.0), ValueError, "thickness"),
        (lambda: rl([good], [0], GRID, 2, np.nan), ValueError, "thickness"),
        (lambda: rl([good], [0], GRID, 2, [1.0, 2.0]), ValueError, "thickness"),
        (lambda: rl([good], [0], GRID, 2, None), TypeError, "thickness"),
        (lambda: rl([good, nan_poly], [0, 0], GRID, 2, 1.0), ValueError, "polylines[1]"),
        (lambda: rl([good], [0], GRID, 2, 1.0, values=[[1, 2]]), ValueError, "values[0]"),
        (lambda: rl([good], [0], GRID, 2, 1.0, values=[]), ValueError, "values"),
        (
            lambda: rl([good], [0], GRID, 2, 1.0, values=[[1, np.nan, 1]]),
            ValueError,
            "values[0][1]",
        ),
        (lambda: rl([good], [0], GRID, 2, 1.0, values=[[1, 256, 1]]), ValueError, "values"),
        (lambda: rh(good, GRID, 2, 2, 1.0, fade=False), ValueError, "channel"),
        (lambda: rh(np.zeros((3, 4)), GRID, 0, 2, 1.0, fade=False), ValueError, "poses"),
        (lambda: rh(nan_poly, GRID, 0, 2, 1.0, fade=False), ValueError, "poses: vertex 2"),
        (lambda: rh(good, GRID, 0, 2, -1.0, fade=False), ValueError, "thickness"),
        (lambda: rh(good, GRID, 0, 2, 1.0), TypeError, "out: fade=True"),
        (lambda: rh(good, GRID, 0, 2, 1.0, fade=None), TypeError, "fade"),
    ]
    for call, error, needle in cases:
        with pytest.raises(error) as info:
            call()
        assert str(info.value).startswith(needle.split(":")[0]), (needle, str(info.value))
        assert needle in str(info.value), (needle, str(info.value))
        assert (out == 7).all(), needle


def test_bad_out_arrays():
    good = SHAPES["triangle"]
    for bad, error in [
        (np.zeros((2, *SIZE), np.int32), TypeError),
        (np.zeros((3, *SIZE), np.uint8), ValueError),
        (np.zeros((2, SIZE[1], SIZE[0]), np.uint8), ValueError),
        (np.zeros((2, SIZE[0], 2 * SIZE[1]), np.uint8)[:, :, ::2], ValueError),
        ([[0]], TypeError),
    ]:
        with pytest.raises(error, match="^out"):
            pv.render_polygons([good], [0], GRID, 2, out=bad)
    ro = np.zeros((2, *SIZE), np.uint8)
    ro.flags.writeable = False
    with pytest.raises(ValueError, match="^out: is read-only"):
        pv.render_polylines([good], [0], GRID, 2, 1.0, out=ro)


def test_exports_and_docstrings():
    for name in ("render_polygons", "render_polylines", "render_history"):
        assert name in pv.__all__
        assert getattr(pv, name).__doc__


# --- coverage mode ----------------------------------------------------------------------------

_SX = (XR[1] - XR[0]) / SIZE[1]
_SY = (YR[1] - YR[0]) / SIZE[0]
PIXELS = shapely.box(CX - _SX / 2, CY - _SY / 2, CX + _SX / 2, CY + _SY / 2)  # (H, W) pixel squares


def area_fraction(shape):
    """Fraction of each pixel's area inside a shapely geometry (shapely's intersection areas)."""
    return shapely.area(shapely.intersection(shape, PIXELS)) / (_SX * _SY)


@pytest.mark.parametrize("name", ["L", "U", "star", "star_clipped", "huge"])
def test_polygon_coverage_matches_shapely_areas(name):
    xy = SHAPES[name]
    want = area_fraction(shapely.Polygon(xy))
    img = pv.render_polygons([xy], [0], GRID, 1, mode="coverage")
    assert img.dtype == np.float32
    np.testing.assert_allclose(img[0], want, rtol=0, atol=1e-6)
    img64 = pv.render_polygons([xy[::-1]], [0], GRID, 1, value=0.5, mode="coverage", dtype=np.float64)
    np.testing.assert_allclose(img64[0], 0.5 * want, rtol=0, atol=1e-9)
    img8 = pv.render_polygons([xy], [0], GRID, 1, mode="coverage", dtype=np.uint8)
    assert np.abs(img8[0].astype(int) - np.round(255 * want)).max() <= 1
    assert 0 < want.sum()


def test_polyline_coverage_is_the_max_of_segment_areas():
    xy, thickness = POLYLINES["zigzag"]
    v = np.array([0.2, 0.4, 0.6, 0.8, 1.0])
    seg = np.maximum(v[:-1], v[1:])
    want = np.zeros(SIZE)
    for rect, s in zip(segment_rects(xy, thickness), seg):
        want = np.maximum(want, s * area_fraction(rect))
    img = pv.render_polylines([xy], [0], GRID, 1, thickness, values=[v], mode="coverage", dtype=np.float64)
    np.testing.assert_allclose(img[0], want, rtol=0, atol=1e-9)


def test_history_coverage_fades():
    poses = np.array([[-6.0, 1.0], [-3.0, 4.0], [0.5, 5.5], [3.0, 9.0]])
    seg = np.array([2, 3, 4]) / 4
    want = np.zeros(SIZE)
    for rect, s in zip(segment_rects(poses, 0.6), seg):
        want = np.maximum(want, s * area_fraction(rect))
    img = pv.render_history(poses, GRID, 0, 1, 0.6, mode="coverage")
    np.testing.assert_allclose(img[0], want, rtol=0, atol=1e-6)
    out = np.zeros((1, *SIZE), np.uint8)  # uint8 is fine with fading in coverage mode
    pv.render_history(poses, GRID, 0, 1, 0.6, mode="coverage", out=out)
    assert np.abs(out[0].astype(int) - np.round(255 * want)).max() <= 1


def test_coverage_mode_errors():
    good = SHAPES["triangle"]
    out = np.full((1, *SIZE), 7, np.uint8)
    with pytest.raises(TypeError, match="^dtype: bool is not supported"):
        pv.render_polygons([good], [0], GRID, 1, mode="coverage", dtype=bool)
    with pytest.raises(TypeError, match="^out: bool is not supported"):
        pv.render_polylines([good], [0], GRID, 1, 1.0, mode="coverage", out=np.zeros((1, *SIZE), bool))
    with pytest.raises(ValueError, match=r"^value: is outside \[0, 1\]"):
        pv.render_polygons([good], [0], GRID, 1, value=2.0, mode="coverage", out=out)
    with pytest.raises(ValueError, match="^mode: expected 'binary' or 'coverage'"):
        pv.render_polygons([good], [0], GRID, 1, mode="exact", out=out)
    with pytest.raises(TypeError, match="^mode"):
        pv.render_history(good, GRID, 0, 1, 1.0, mode=None, out=out)
    assert (out == 7).all()


def test_gil_is_released():
    """Main-thread Python iterations during the middle half of a long render_polygons call."""
    grid = pv.PlanGrid(size=(2048, 2048), x_range=(0, 64), y_range=(0, 64))
    out = np.zeros((1, 2048, 2048), np.float32)
    square = np.array([[-1.0, -1.0], [65.0, -1.0], [65.0, 65.0], [-1.0, 65.0]])
    n = 2
    while True:
        t = time.perf_counter()
        pv.render_polygons([square] * n, [0] * n, grid, 1, out=out, mode="coverage")
        if time.perf_counter() - t >= 0.15 or n >= 1 << 10:
            break
        n *= 2
    _, elapsed, during = main_thread_progress(
        lambda: pv.render_polygons([square] * n, [0] * n, grid, 1, out=out, mode="coverage")
    )
    assert (out == 1.0).all()
    assert during >= 5


def test_polygons_as_one_3d_array():
    squares = np.array(
        [[[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]], [[4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 6.0]]]
    )
    grid = pv.PlanGrid(size=(8, 8), x_range=(0, 8), y_range=(0, 8))
    img = pv.render_polygons(squares, [0, 1], grid, 2)
    want = np.zeros((2, 8, 8), np.uint8)
    want[0, 6:8, 0:2] = 1  # X in [0, 2), Y in (0, 2]: rows 6, 7 (Y 1.5, 0.5)
    want[1, 2:4, 4:6] = 1  # X in [4, 6), Y in (4, 6]: rows 2, 3 (Y 5.5, 4.5)
    np.testing.assert_array_equal(img, want)
