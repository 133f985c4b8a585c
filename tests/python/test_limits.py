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
    grid = pv.PlanGrid(size=(1, pv.max_pixels_per_channel))  # the largest channel
    with pytest.raises(ValueError, match="num_classes, grid"):
        pv.render(np.zeros((0, 5)), np.zeros(0, int), grid, 2**20, dtype=np.float64)
    with pytest.raises(ValueError, match="num_classes, grid"):
        pv.render_batch(np.zeros((0, 5)), np.zeros(0, int), np.zeros(0, int), 2**20, grid, 16)
