"""Resource limits: a million boxes in one call, outputs too large for memory refused up front."""

from __future__ import annotations

import numpy as np
import planview as pv
import pytest
import shapely
from _helpers import polygons


def test_a_million_boxes_in_one_call():
    rng = np.random.default_rng(99)
    n = 1_000_000
    boxes = np.column_stack(
        [
            rng.uniform(-40, 40, n),
            rng.uniform(-8, 72, n),
            rng.uniform(0, 7, n),
            rng.uniform(0.02, 0.2, n),
            rng.uniform(0.02, 0.2, n),
        ]
    )
    classes = rng.integers(0, 2, n)
    grid = pv.PlanGrid(size=(128, 128))
    img = pv.render(boxes, classes, grid, 2)
    # Independent check on a sample of pixels: a pixel is set iff some box of its class
    # contains its centre (shapely, on the boxes near that pixel only).
    h, w = grid.size
    sx, sy = 64 / w, 64 / h
    for r, c in rng.integers(0, 128, (40, 2)):
        X, Y = -32 + (c + 0.5) * sx, 64 - (r + 0.5) * sy
        near = (np.abs(boxes[:, 0] - X) < 0.2) & (np.abs(boxes[:, 1] - Y) < 0.2)
        for k in range(2):
            sel = boxes[near & (classes == k)]
            inside = bool(shapely.contains_xy(polygons(sel), X, Y).any()) if len(sel) else False
            assert img[k, r, c] == inside


def test_outputs_larger_than_memory_are_refused_before_allocating():
    # the largest channel, 1 m pixels
    grid = pv.PlanGrid(size=(1, pv.max_pixels_per_channel), x_range=(0.0, 2.0**31 - 1), y_range=(0.0, 1.0))
    with pytest.raises(ValueError, match="num_classes, grid"):
        pv.render(np.zeros((0, 5)), np.zeros(0, int), grid, 2**20, dtype=np.float64)
    with pytest.raises(ValueError, match="num_classes, grid"):
        pv.render_batch(np.zeros((0, 5)), np.zeros(0, int), np.zeros(0, int), 2**20, grid, 16)


def test_coverage_of_boxes_far_larger_than_the_grid():
    # Regression (found by fuzz/fuzz_render.cpp): corners 1e144 m away cancelled the area of
    # every pixel to 0. A 1e144 m square over the grid covers each pixel wholly; a box whose
    # left edge is at X = 0.3 m and which extends 1e6 m right and 1e144 m up and down covers
    # the pixels right of 0.3 wholly and the pixel [0.25, 0.375) by (0.375 - 0.3) / 0.125 = 0.6.
    grid = pv.PlanGrid()
    huge = pv.render([[0.0, 32.0, 0.3, 1e144, 1e144]], [0], grid, 1, mode="coverage", dtype=np.float64)
    np.testing.assert_allclose(huge, 1.0, atol=1e-12)
    edge = pv.render([[0.3 + 5e5, 32.0, 0.0, 1e144, 1e6]], [0], grid, 1, mode="coverage", dtype=np.float64)[0]
    column = (0.25 + 32) / 0.125  # 258
    assert column == 258
    np.testing.assert_allclose(edge[:, :258], 0.0, atol=1e-12)
    np.testing.assert_allclose(edge[:, 258], 0.6, atol=1e-9)
    np.testing.assert_allclose(edge[:, 259:], 1.0, atol=1e-12)
