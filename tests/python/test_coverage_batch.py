"""pv.render_batch(mode="coverage"): every frame equals pv.render(mode="coverage") of its own boxes,
and a few frames against shapely's exact polygon clipping (the reference of test_coverage.py)."""

from __future__ import annotations

import math

import numpy as np
import planview as pv
import pytest
from test_coverage import pixel_squares, random_box, reference_coverage

GRID_ARGS = ((40, 56), (-7.0, 7.0), (0.0, 10.0))


def random_batch(rng, n, batch_size, num_classes=3):
    boxes = np.column_stack(
        [
            rng.uniform(-8, 8, n),
            rng.uniform(-1, 11, n),
            rng.uniform(-2 * math.pi, 2 * math.pi, n),
            rng.uniform(0.05, 6, n),
            rng.uniform(0.05, 3, n),
        ]
    )
    return boxes, rng.integers(0, num_classes, n), rng.integers(0, batch_size, n)


def per_frame(boxes, classes, frames, batch_size, grid, num_classes, **kwargs):
    """(B, C, H, W): pv.render of each frame's boxes (input order kept)."""
    return np.stack(
        [
            pv.render(boxes[frames == f], classes[frames == f], grid, num_classes, mode="coverage", **kwargs)
            for f in range(batch_size)
        ]
    )


@pytest.mark.parametrize("dtype", [np.float32, np.float64, np.uint8])
@pytest.mark.parametrize("combine", ["sum", "max"])
@pytest.mark.parametrize("threads", [0, 1, 3])
def test_frames_equal_render(dtype, combine, threads):
    rng = np.random.default_rng([np.dtype(dtype).itemsize, len(combine), threads])
    grid = pv.PlanGrid(*GRID_ARGS)
    for batch_size, n in ((1, 0), (1, 7), (5, 40), (9, 200)):
        boxes, classes, frames = random_batch(rng, n, batch_size)
        got = pv.render_batch(
            boxes,
            classes,
            frames,
            batch_size,
            grid,
            3,
            dtype=dtype,
            threads=threads,
            mode="coverage",
            combine=combine,
        )
        assert got.dtype == dtype and got.shape == (batch_size, 3, *GRID_ARGS[0])
        expected = per_frame(boxes, classes, frames, batch_size, grid, 3, dtype=dtype, combine=combine)
        np.testing.assert_array_equal(got, expected)


@pytest.mark.parametrize("dtype", [np.float32, np.uint8])
def test_frames_beyond_the_set_up_chunk(dtype):
    """Frames of more than 128 boxes (the rest are set up per tile or drawn afterwards)."""
    rng = np.random.default_rng(5)
    grid = pv.PlanGrid(*GRID_ARGS)
    boxes, classes, frames = random_batch(rng, 700, 3)
    got = pv.render_batch(boxes, classes, frames, 3, grid, 3, dtype=dtype, threads=2, mode="coverage")
    np.testing.assert_array_equal(got, per_frame(boxes, classes, frames, 3, grid, 3, dtype=dtype))


def test_frames_match_shapely():
    rng = np.random.default_rng(23)
    size, xr, yr = (20, 26), (-3.0, 4.0), (1.0, 6.5)
    grid = pv.PlanGrid(size=size, x_range=xr, y_range=yr)
    squares = pixel_squares(size, xr, yr)
    batch_size, n = 4, 14
    boxes = np.concatenate([random_box(rng, size, xr, yr) for _ in range(n)])
    classes, frames = rng.integers(0, 2, n), rng.integers(0, batch_size, n)
    refs = np.array([reference_coverage(b[None], size, xr, yr, squares) for b in boxes])
    for combine in ("sum", "max"):
        expected = np.zeros((batch_size, 2, *size))
        for f in range(batch_size):
            for k in range(2):
                mine = refs[(frames == f) & (classes == k)]
                if len(mine):
                    expected[f, k] = (
                        np.minimum(1.0, mine.sum(axis=0)) if combine == "sum" else mine.max(axis=0)
                    )
        got = pv.render_batch(
            boxes, classes, frames, batch_size, grid, 2, dtype=np.float64, mode="coverage", combine=combine
        )
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9)
        got32 = pv.render_batch(boxes, classes, frames, batch_size, grid, 2, mode="coverage", combine=combine)
        assert got32.dtype == np.float32
        np.testing.assert_allclose(got32, expected, rtol=0, atol=1e-5)


def test_default_dtype_out_and_binary_unchanged():
    rng = np.random.default_rng(3)
    grid = pv.PlanGrid(*GRID_ARGS)
    boxes, classes, frames = random_batch(rng, 30, 4)
    out = np.full((4, 3, *GRID_ARGS[0]), 7, np.uint8)
    res = pv.render_batch(boxes, classes, frames, 4, grid, 3, out=out, mode="coverage", combine="max")
    assert res is out
    np.testing.assert_array_equal(
        out, per_frame(boxes, classes, frames, 4, grid, 3, dtype=np.uint8, combine="max")
    )
    binary = pv.render_batch(boxes, classes, frames, 4, grid, 3)
    assert binary.dtype == np.uint8
    for kwargs in ({"mode": "binary"}, {"mode": "binary", "combine": "sum"}):
        np.testing.assert_array_equal(pv.render_batch(boxes, classes, frames, 4, grid, 3, **kwargs), binary)


@pytest.mark.parametrize(
    ("kwargs", "exc", "name"),
    [
        ({"mode": "fuzzy"}, ValueError, "mode"),
        ({"mode": 1}, TypeError, "mode"),
        ({"mode": "coverage", "combine": "overwrite"}, ValueError, "combine"),
        ({"mode": "coverage", "combine": "mean"}, ValueError, "combine"),
        ({"mode": "coverage", "dtype": bool}, TypeError, "dtype"),
    ],
)
def test_bad_options(kwargs, exc, name):
    grid = pv.PlanGrid(*GRID_ARGS)
    with pytest.raises(exc, match=name):
        pv.render_batch(np.zeros((1, 5)) + [0, 5, 0, 1, 1], [0], [0], 1, grid, 1, **kwargs)


def test_bad_inputs_leave_out_untouched():
    grid = pv.PlanGrid(*GRID_ARGS)
    boxes = np.array([[0.0, 5.0, 0.0, 2.0, 1.0], [0.0, 5.0, 0.0, np.nan, 1.0]])
    out = np.full((2, 1, *GRID_ARGS[0]), 0.25, np.float32)
    with pytest.raises(ValueError, match="boxes"):
        pv.render_batch(boxes, [0, 0], [0, 1], 2, grid, 1, out=out, mode="coverage")
    with pytest.raises(ValueError, match="frame_index"):
        pv.render_batch(boxes[:1], [0], [2], 2, grid, 1, out=out, mode="coverage")
    assert (out == 0.25).all()
    with pytest.raises(TypeError, match="out"):
        pv.render_batch(
            boxes[:1], [0], [0], 2, grid, 1, out=np.zeros((2, 1, *GRID_ARGS[0]), bool), mode="coverage"
        )


def test_ego_heading_turns_every_frame_like_render():
    rng = np.random.default_rng(9)
    grid = pv.PlanGrid(*GRID_ARGS, ego_heading=0.7)
    boxes, classes, frames = random_batch(rng, 60, 4)
    got = pv.render_batch(boxes, classes, frames, 4, grid, 3, mode="coverage", dtype=np.float64)
    np.testing.assert_array_equal(got, per_frame(boxes, classes, frames, 4, grid, 3, dtype=np.float64))
    plain = pv.render_batch(boxes, classes, frames, 4, pv.PlanGrid(*GRID_ARGS), 3, mode="coverage")
    assert not np.array_equal(got.astype(np.float32), plain)
