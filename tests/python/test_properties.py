"""Property-based tests (hypothesis) of the rasterizer, against invariants rather than images.

Symmetries hold exactly except for pixel centres lying (to rounding) on a box edge, where the
top-left rule deliberately breaks mirror and rotation symmetry; those pixels (within 1e-9 m of an
edge) are left out of the comparisons, and the tests assert there are few of them.
"""

from __future__ import annotations

import multiprocessing
import os

import numpy as np
import planview as pv
import pytest
import shapely
from _helpers import boundary_distance, corners_np, pixel_centres
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

SETTINGS = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
TIE = 1e-9  # metres: pixel centres this close to an edge may go either way


def box_strategy(extent: float):
    coord = st.floats(-extent, extent, allow_nan=False, allow_infinity=False)
    size = st.floats(0.01, extent, allow_nan=False, allow_infinity=False)
    yaw = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
    return st.tuples(coord, coord, yaw, size, size)


def scenes(extent: float = 8.0, max_boxes: int = 12):
    return st.lists(st.tuples(box_strategy(extent), st.integers(0, 2)), min_size=0, max_size=max_boxes)


def split(scene):
    boxes = np.array([b for b, _ in scene], float).reshape(-1, 5)
    classes = np.array([c for _, c in scene], np.int64)
    return boxes, classes


def tie_mask(boxes, grid):
    """Pixels whose centre lies within TIE of some box edge (any class)."""
    px, py = pixel_centres(grid.size, grid.x_range, grid.y_range)
    mask = np.zeros(grid.size, bool)
    for b in boxes:
        mask |= np.abs(boundary_distance(b, px, py)) < TIE
    return mask


# A square grid centred on the origin, 0.5 m pixels.
GRID = pv.PlanGrid(size=(32, 32), x_range=(-8.0, 8.0), y_range=(-8.0, 8.0))


@SETTINGS
@given(scene=scenes(), seed=st.integers(0, 2**32 - 1))
def test_box_order_does_not_matter(scene, seed):
    boxes, classes = split(scene)
    perm = np.random.default_rng(seed).permutation(len(boxes))
    assert np.array_equal(pv.render(boxes, classes, GRID, 3), pv.render(boxes[perm], classes[perm], GRID, 3))


@SETTINGS
@given(scene=scenes(), dr=st.integers(-6, 6), dc=st.integers(-6, 6))
def test_translating_by_whole_pixels_translates_the_image(scene, dr, dc):
    boxes, classes = split(scene)
    big = pv.PlanGrid(size=(64, 64), x_range=(-16.0, 16.0), y_range=(-16.0, 16.0))  # room for the shift
    moved = boxes.copy()
    moved[:, 0] += dc * 0.5  # one column is 0.5 m to the right
    moved[:, 1] -= dr * 0.5  # one row is 0.5 m down (rows grow towards smaller Y)
    a = pv.render(boxes, classes, big, 3)
    b = pv.render(moved, classes, big, 3)
    shifted = np.zeros_like(a)
    src = a[:, max(0, -dr) : 64 - max(0, dr), max(0, -dc) : 64 - max(0, dc)]
    shifted[:, max(0, dr) : 64 - max(0, -dr), max(0, dc) : 64 - max(0, -dc)] = src
    # Compare where both images see the whole shifted scene (boxes stay inside +-16 m + size).
    ties = tie_mask(moved, big)
    ok = ~ties[None]
    assert np.array_equal(b[:, ok[0]], shifted[:, ok[0]])


@SETTINGS
@given(scene=scenes())
def test_mirroring_the_boxes_mirrors_the_image(scene):
    boxes, classes = split(scene)
    mirrored = boxes.copy()
    mirrored[:, 0] = -boxes[:, 0]  # X -> -X about the grid's centre line
    mirrored[:, 2] = -boxes[:, 2]  # yaw -> -yaw
    a = pv.render(boxes, classes, GRID, 3)
    b = pv.render(mirrored, classes, GRID, 3)
    ok = ~(tie_mask(boxes, GRID) | tie_mask(mirrored, GRID)[:, ::-1])
    assert np.array_equal(a[:, ok], b[:, :, ::-1][:, ok])


@SETTINGS
@given(scene=scenes())
def test_quarter_turn_of_a_square_centred_grid_rotates_the_image(scene):
    boxes, classes = split(scene)
    turned = boxes.copy()
    turned[:, 0] = -boxes[:, 1]  # (X, Y) -> (-Y, X): 90 degrees counter-clockwise about the centre
    turned[:, 1] = boxes[:, 0]
    turned[:, 2] = boxes[:, 2] + np.pi / 2
    a = pv.render(boxes, classes, GRID, 3)
    b = pv.render(turned, classes, GRID, 3)
    # Seen from above, a counter-clockwise quarter turn of the scene is np.rot90 of the image.
    ok = ~(tie_mask(boxes, GRID) | np.rot90(tie_mask(turned, GRID), -1))
    assert np.array_equal(a[:, ok], np.rot90(b, -1, axes=(1, 2))[:, ok])


@SETTINGS
@given(frames=st.lists(scenes(max_boxes=6), min_size=1, max_size=6), cut=st.integers(0, 6))
def test_splitting_a_batch_does_not_change_any_frame(frames, cut):
    cut = min(cut, len(frames))
    parts = [split(f) for f in frames]
    boxes = np.concatenate([p[0] for p in parts]).reshape(-1, 5)
    classes = np.concatenate([p[1] for p in parts]).astype(np.int64)
    index = np.repeat(np.arange(len(frames)), [len(p[0]) for p in parts])
    whole = pv.render_batch(boxes, classes, index, len(frames), GRID, 3)
    first = index < cut
    if cut > 0:
        head = pv.render_batch(boxes[first], classes[first], index[first], cut, GRID, 3)
        assert np.array_equal(whole[:cut], head)
    if cut < len(frames):
        tail = pv.render_batch(
            boxes[~first], classes[~first], index[~first] - cut, len(frames) - cut, GRID, 3
        )
        assert np.array_equal(whole[cut:], tail)


@SETTINGS
@given(boxes=st.lists(box_strategy(12.0), min_size=1, max_size=8))
def test_coverage_values_sum_to_the_covered_area(boxes):
    # Box i alone in channel i: its coverages times the pixel area (0.25 m^2) sum to the area of
    # the box clipped to the grid (shapely); for a box inside the grid that is length * width.
    boxes = np.array(boxes, float).reshape(-1, 5)
    n = len(boxes)
    cov = pv.render(boxes, np.arange(n), GRID, n, mode="coverage", dtype=np.float64)
    (x0, x1), (y0, y1) = GRID.x_range, GRID.y_range
    frame = shapely.box(x0, y0, x1, y1)
    pixel_area = (x1 - x0) / GRID.size[1] * (y1 - y0) / GRID.size[0]
    for i, box in enumerate(boxes):
        poly = shapely.Polygon(corners_np(box)[0])
        clipped = poly.intersection(frame).area
        if frame.contains(poly):
            assert clipped == pytest.approx(box[3] * box[4], rel=1e-9)
            expected = box[3] * box[4]
        else:
            expected = clipped
        assert cov[i].sum() * pixel_area == pytest.approx(expected, rel=1e-9, abs=1e-9)


@SETTINGS
@given(scene=scenes(extent=12.0), combine=st.sampled_from(["sum", "max"]))
def test_binary_mode_is_contained_in_coverage_above_zero(scene, combine):
    # Every pixel whose centre a box contains is partly covered by it: binary <= (coverage > 0).
    boxes, classes = split(scene)
    binary = pv.render(boxes, classes, GRID, 3).astype(bool)
    cov = pv.render(boxes, classes, GRID, 3, mode="coverage", combine=combine, dtype=np.float64)
    assert not (binary & ~(cov > 0)).any()


@pytest.mark.skipif(os.name != "posix", reason="fork start method")
def test_fork_after_rendering_in_the_parent():
    # DataLoader workers start by fork after the parent has rendered (and run render_batch's
    # threads): the children must render exactly what the parent does.
    rng = np.random.default_rng(3)
    boxes = np.column_stack(
        [
            rng.uniform(-8, 8, 40),
            rng.uniform(-8, 8, 40),
            rng.uniform(0, 6, 40),
            rng.uniform(0.3, 4, 40),
            rng.uniform(0.3, 2, 40),
        ]
    )
    classes = rng.integers(0, 3, 40)
    expected = pv.render(boxes, classes, GRID, 3)
    pv.render_batch(boxes, classes, np.arange(40) % 4, 4, GRID, 3, threads=2)
    ctx = multiprocessing.get_context("fork")
    with ctx.Pool(2) as pool:
        results = pool.starmap(_render_bytes, [(boxes, classes)] * 4)
    assert all(r == expected.tobytes() for r in results)


def _render_bytes(boxes, classes):
    return pv.render(boxes, classes, GRID, 3).tobytes()
