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


def test_batch_output_sizes_beyond_int64_are_refused_without_overflow():
    # B x C x H x W up to about 2^113 elements: the memory check divides instead of multiplying,
    # so each is refused with the documented message; batch sizes beyond int64 are out of range.
    grid = pv.PlanGrid(size=(1, pv.max_pixels_per_channel), x_range=(0.0, 2.0**31 - 1), y_range=(0.0, 1.0))
    none = np.zeros((0, 5)), np.zeros(0, int), np.zeros(0, int)
    for batch_size in (2**31 - 1, 2**33 + 1, 2**62, 2**63 - 1):
        with pytest.raises(ValueError, match="num_classes, grid: the output"):
            pv.render_batch(*none, batch_size, grid, 2**20)
    with pytest.raises(ValueError, match="batch_size: out of range"):
        pv.render_batch(*none, 2**63, grid, 1)
    with pytest.raises(ValueError, match="num_classes: out of range"):
        pv.render_batch(*none, 1, grid, 2**64 + 1)


def test_out_buffers_of_the_wrong_size_are_refused_untouched():
    grid = pv.PlanGrid(size=(8, 4))
    boxes, classes = [[0.0, 32.0, 0.0, 64.0, 64.0]], [0]
    for shape in [(2, 8, 3), (2, 8, 5), (1, 8, 4), (64,), (1, 2, 8, 4), (2, 4, 8)]:
        out = np.full(shape, 7, np.uint8)
        with pytest.raises(ValueError, match=r"out: expected shape \(2, 8, 4\)"):
            pv.render(boxes, classes, grid, 2, out=out)
        assert (out == 7).all()
    for shape in [(2, 2, 8, 4), (3, 1, 8, 4), (3, 2, 8, 4, 1), (48, 4)]:
        out = np.full(shape, 7, np.uint8)
        with pytest.raises(ValueError, match=r"out: expected shape \(3, 2, 8, 4\)"):
            pv.render_batch(boxes, classes, [2], 3, grid, 2, out=out)
        assert (out == 7).all()


@pytest.mark.parametrize("size", [(1, 1), (1, 6), (7, 1), (1, 512), (512, 1), (3, 1)])
def test_grids_one_pixel_wide_or_high(size):
    # The grid is [-32, 32) x [0, 64); the box X in [-32, 0], Y in [0, 64] is its left half:
    # the pixel centres with X < 0 are in (a centre on X = 0, width 1, lies on the box's right
    # edge: out), and the coverages sum to half the pixel count.
    h, w = size
    grid = pv.PlanGrid(size=size)
    box = [[-16.0, 32.0, 0.0, 64.0, 32.0]]
    binary = pv.render(box, [0], grid, 1)[0]
    centres_x = -32 + (np.arange(w) + 0.5) * 64 / w
    expected = np.broadcast_to(centres_x < 0, (h, w))
    assert np.array_equal(binary.astype(bool), expected)
    cov = pv.render(box, [0], grid, 1, mode="coverage", dtype=np.float64)[0]
    assert cov.sum() == pytest.approx(h * w / 2, rel=1e-12)


def test_grids_of_needle_thin_pixels_are_refused():
    # Regression (fuzz): pixels 6e-309 m wide on a 404 m tall grid put the grid ~7e310 pixel
    # widths tall; coverage then lost every pixel. Such grids (aspect above 1e6) are refused;
    # at an aspect of 1e5 a box far larger than the grid still covers every pixel wholly.
    with pytest.raises(ValueError, match="size: pixels more than 1e6 times longer than wide"):
        pv.PlanGrid(size=(51, 12), x_range=(0.0, 7.2467007546494243e-308), y_range=(59.984375, 464.21875))
    grid = pv.PlanGrid(size=(4, 4), x_range=(0.0, 0.01), y_range=(0.0, 1000.0))
    cov = pv.render([[0.0, 500.0, 0.3, 1e144, 1e144]], [0], grid, 1, mode="coverage", dtype=np.float64)
    np.testing.assert_allclose(cov, 1.0, rtol=1e-12)
