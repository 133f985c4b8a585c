"""pv.render_front_depth (the paper's FVD baseline) against a brute-force numpy reference and hand values."""

from __future__ import annotations

import time

import numpy as np
import planview as pv
import pytest
from _helpers import main_thread_progress


def reference(boxes2d, depths, size, background=0.0):
    """Brute force, written from the documented rule: pixel (r, c) has centre (c + 0.5, r + 0.5); box i
    covers it when u0 <= c + 0.5 < u1 and v0 <= r + 0.5 < v1; the smallest covering depth (as float32)
    wins, pixels of no box get the background. Every pixel against every box, no clipping logic."""
    h, w = size
    img = np.full((h, w), np.float32(background), np.float32)
    boxes2d = np.asarray(boxes2d, float).reshape(-1, 4)
    for r in range(h):
        for c in range(w):
            cu, cv = c + 0.5, r + 0.5
            best = None
            for (u0, v0, u1, v1), d in zip(boxes2d, depths):
                if u0 <= cu < u1 and v0 <= cv < v1:
                    d32 = np.float32(d)
                    best = d32 if best is None or d32 < best else best
            if best is not None:
                img[r, c] = best
    return img


def test_hand_values():
    # 4 x 5 image. Box A (0.5, 1, 2.5, 3) at 5 m: columns whose centre c + .5 is in [0.5, 2.5): 0, 1;
    # rows with r + .5 in [1, 3): 1, 2. Box B (1.2, 0, 10, 1.6) at 2 m: columns 1..4 (1.5 >= 1.2),
    # rows 0, 1 (1.5 < 1.6). They overlap at (1, 1), where B (nearer) wins.
    img = pv.render_front_depth([[0.5, 1, 2.5, 3], [1.2, 0, 10, 1.6]], [5.0, 2.0], size=(4, 5), background=-1)
    expected = np.array(
        [
            [-1, 2, 2, 2, 2],
            [5, 2, 2, 2, 2],
            [5, 5, -1, -1, -1],
            [-1, -1, -1, -1, -1],
        ],
        np.float32,
    )
    assert img.dtype == np.float32 and img.shape == (4, 5)
    np.testing.assert_array_equal(img, expected)


def test_input_order_does_not_matter_nearest_wins():
    boxes = [[0, 0, 4, 4], [1, 1, 3, 3], [2, 0, 4, 2]]
    a = pv.render_front_depth(boxes, [3.0, 1.0, 2.0], size=(4, 4))
    b = pv.render_front_depth(boxes[::-1], [2.0, 1.0, 3.0], size=(4, 4))
    np.testing.assert_array_equal(a, b)
    # by hand: box 1 (depth 1) rows/cols 1..2; box 2 (depth 2) rows 0..1, cols 2..3; box 0 (3) elsewhere
    expected = np.array([[3, 3, 2, 2], [3, 1, 1, 2], [3, 1, 1, 3], [3, 3, 3, 3]], np.float32)
    np.testing.assert_array_equal(a, expected)


def test_empty_and_inverted_boxes_cover_nothing():
    boxes = [[2, 0, 1, 3], [0, 2, 3, 1], [1.5, 0, 1.5, 3], [0, 0.5, 3, 0.5]]
    img = pv.render_front_depth(boxes, [1.0, 1.0, 1.0, 1.0], size=(3, 3), background=7.0)
    assert (img == 7.0).all()
    img = pv.render_front_depth(np.zeros((0, 4)), [], size=(2, 3), background=4.5)
    assert img.shape == (2, 3) and (img == 4.5).all()
    img = pv.render_front_depth([], [], size=(1, 1))
    assert img.tolist() == [[0.0]]


def test_clipping_and_infinite_coordinates():
    img = pv.render_front_depth([[-np.inf, -5, 1.5, np.inf], [2.5, -1e300, 1e300, 0.6]], [1.0, 2.0], (3, 4))
    expected = np.array([[1, 0, 2, 2], [1, 0, 0, 0], [1, 0, 0, 0]], np.float32)
    np.testing.assert_array_equal(img, expected)


def test_half_open_edges_tile_exactly():
    """Boxes sharing an edge through pixel centres: every pixel covered exactly once (by the box whose
    left/top edge it lies on), so with distinct depths each pixel shows its tile's depth."""
    boxes, depths = [], []
    for i, (u0, u1) in enumerate([(0, 2.5), (2.5, 3.5), (3.5, 8)]):
        for j, (v0, v1) in enumerate([(0, 1.5), (1.5, 6)]):
            boxes.append([u0, v0, u1, v1])
            depths.append(10.0 + 3 * j + i)  # nearer tiles never reach into farther ones
    img = pv.render_front_depth(boxes, depths, (4, 6))
    np.testing.assert_array_equal(img, reference(boxes, depths, (4, 6)))
    assert img[0].tolist() == [10, 10, 11, 12, 12, 12] and img[3].tolist() == [13, 13, 14, 15, 15, 15]


@pytest.mark.parametrize("seed", range(6))
def test_random_scenes_against_brute_force(seed):
    rng = np.random.default_rng(seed)
    h, w = int(rng.integers(1, 30)), int(rng.integers(1, 40))
    n = int(rng.integers(0, 25))
    u0 = rng.uniform(-10, w + 5, n)
    v0 = rng.uniform(-10, h + 5, n)
    u1 = u0 + rng.uniform(-3, 20, n)  # some inverted
    v1 = v0 + rng.uniform(-3, 20, n)
    boxes = np.column_stack([u0, v0, u1, v1])
    # pixel-centre coordinates and exact half-integers hit the edge rule
    snap = rng.random((n, 4)) < 0.3
    boxes[snap] = np.round(boxes[snap]) + 0.5
    depths = rng.uniform(0.5, 80, n)
    depths[: n // 3] = np.round(depths[: n // 3])  # ties between equal depths
    bg = float(rng.choice([0.0, 1000.0, np.inf]))
    img = pv.render_front_depth(boxes, depths, size=(h, w), background=bg)
    np.testing.assert_array_equal(img, reference(boxes, depths, (h, w), bg))


@pytest.mark.parametrize(
    "bg", [2.5, 7, np.float32(2.5), np.float64(-1.0), np.int16(3), np.array(4.0), -np.inf]
)
def test_background_accepts_real_numbers(bg):
    img = pv.render_front_depth([[0, 0, 1, 1]], [9.0], (1, 2), background=bg)
    assert img.tolist() == [[9.0, float(bg)]]


def test_out_argument():
    out = np.full((3, 4), 9, np.float32)
    got = pv.render_front_depth([[0, 0, 2, 2]], [4.0], (3, 4), out=out)
    assert got is out
    np.testing.assert_array_equal(out, reference([[0, 0, 2, 2]], [4.0], (3, 4)))


@pytest.mark.parametrize(
    "kwargs, error, words",
    [
        ({"boxes2d": [[0, 0, np.nan, 1]]}, ValueError, "boxes2d: row 0 contains NaN"),
        ({"boxes2d": [[0, 0, 1]]}, ValueError, "boxes2d: expected shape (N, 4)"),
        ({"boxes2d": [["a", 0, 1, 1]]}, TypeError, "boxes2d"),
        ({"boxes2d": None}, TypeError, "boxes2d"),
        ({"depths": [0.0]}, ValueError, "depths: value at 0"),
        ({"depths": [-1.0]}, ValueError, "depths: value at 0"),
        ({"depths": [np.nan]}, ValueError, "depths: value at 0"),
        ({"depths": [np.inf]}, ValueError, "depths: value at 0"),
        ({"depths": [1e300]}, ValueError, "depths: value at 0 overflows float"),
        ({"depths": [1.0, 2.0]}, ValueError, "depths: expected shape (1,)"),
        ({"depths": None}, TypeError, "depths"),
        ({"size": (0, 4)}, ValueError, "size"),
        ({"size": (3, -1)}, ValueError, "size"),
        ({"size": (1 << 16, 1 << 16)}, ValueError, "size: more than"),
        ({"size": (3,)}, TypeError, "size"),
        ({"size": (3.0, 4)}, TypeError, "size"),
        ({"size": (True, 4)}, TypeError, "size"),
        ({"size": "ab"}, TypeError, "size"),
        ({"background": np.nan}, ValueError, "background"),
        ({"background": "far"}, TypeError, "background"),
        ({"background": None}, TypeError, "background"),
        ({"background": True}, TypeError, "background"),
        ({"background": "1.0"}, TypeError, "background"),
        ({"background": 1j}, TypeError, "background"),
        ({"out": np.zeros((3, 4), np.float64)}, TypeError, "out: expected dtype float32"),
        ({"out": np.zeros((3, 4), ">f4")}, TypeError, "out"),
        ({"out": np.zeros((4, 3), np.float32)}, ValueError, "out: expected shape (3, 4)"),
        ({"out": np.zeros((3, 8), np.float32)[:, ::2]}, ValueError, "out: must be C-contiguous"),
        ({"out": [[0.0] * 4] * 3}, TypeError, "out: expected a numpy array"),
    ],
)
def test_bad_inputs_name_the_argument(kwargs, error, words):
    args = {"boxes2d": [[0, 0, 1, 1]], "depths": [1.0], "size": (3, 4), "background": 0.0}
    args.update(kwargs)
    with pytest.raises(error) as e:
        pv.render_front_depth(**args)
    assert str(e.value).startswith(words.split(":")[0])
    assert words in str(e.value)


def test_failed_call_leaves_out_untouched():
    out = np.full((3, 4), 7, np.float32)
    for bad in (
        {"depths": [1.0, -2.0]},
        {"boxes2d": [[0, 0, 1, 1], [0, np.nan, 1, 1]]},
        {"background": np.nan},
    ):
        args = {"boxes2d": [[0, 0, 1, 1], [1, 1, 2, 2]], "depths": [1.0, 2.0], "size": (3, 4), "out": out}
        args.update(bad)
        with pytest.raises(ValueError):
            pv.render_front_depth(**args)
        assert (out == 7).all()
    ro = np.zeros((3, 4), np.float32)
    ro.flags.writeable = False
    with pytest.raises(ValueError, match="out: is read-only"):
        pv.render_front_depth([[0, 0, 1, 1]], [1.0], (3, 4), out=ro)


def test_gil_is_released():
    """As in test_package: main-thread Python iterations during the middle half of a long call."""
    size = (4096, 4096)
    out = np.empty(size, np.float32)
    n = 4
    while True:
        boxes = np.tile([[0, 0, 4096, 4096]], (n, 1)).astype(float)
        t = time.perf_counter()
        pv.render_front_depth(boxes, np.arange(1, n + 1, dtype=float), size, out=out)
        if time.perf_counter() - t >= 0.15 or n >= 1 << 10:
            break
        n *= 2
    depths = np.arange(n, 0, -1, dtype=float)
    _, elapsed, during = main_thread_progress(lambda: pv.render_front_depth(boxes, depths, size, out=out))
    assert (out == 1.0).all()
    print(f"render_front_depth of {n} boxes took {elapsed:.3f} s; main-thread iterations: {during}")
    assert during >= 5
