"""Boxes and grids: corners against hand-derived values and numpy trigonometry, areas and containment
against shapely, the grid's pixel centres against the documented formula, and pickling."""

from __future__ import annotations

import copy
import math
import pickle

import numpy as np
import planview as pv
import pytest
import shapely
from _helpers import boundary_distance, corners_np, pixel_centres

# --- box_corners -------------------------------------------------------------------------------


def test_box_corners_yaw0_hand_values():
    # x=1, y=2, yaw=0, length=4 (along Y), width=2 (along X); order FR, FL, RL, RR.
    got = pv.box_corners(np.array([[1.0, 2.0, 0.0, 4.0, 2.0]]))
    assert got.shape == (1, 4, 2)
    assert np.array_equal(got[0], [[2.0, 4.0], [0.0, 4.0], [0.0, 0.0], [2.0, 0.0]])


def test_box_corners_rotated_hand_values():
    # yaw = pi/2 turns the heading from +Y to -X: R(pi/2)[a, b] = [-b, a].
    got = pv.box_corners([1.0, 2.0, math.pi / 2, 4.0, 2.0])
    assert got.shape == (4, 2)
    assert np.allclose(got, [[-1.0, 3.0], [-1.0, 1.0], [3.0, 1.0], [3.0, 3.0]], atol=1e-15)
    # yaw = pi: heading -Y, front corners at the bottom, front-right on the left.
    got = pv.box_corners([0.0, 0.0, math.pi, 4.0, 2.0])
    assert np.allclose(got, [[-1.0, -2.0], [1.0, -2.0], [1.0, 2.0], [-1.0, 2.0]], atol=1e-15)
    # yaw = pi/4, a 2 x 2 square at the origin: corners on the axes at distance sqrt 2.
    r = math.sqrt(2.0)
    got = pv.box_corners([0.0, 0.0, math.pi / 4, 2.0, 2.0])
    assert np.allclose(got, [[0.0, r], [-r, 0.0], [0.0, -r], [r, 0.0]], atol=1e-15)


def test_box_corners_random_against_numpy_and_shapely():
    rng = np.random.default_rng(10)
    n = 3000
    boxes = np.column_stack(
        [
            rng.uniform(-50, 50, n),
            rng.uniform(-50, 50, n),
            rng.uniform(-4 * math.pi, 4 * math.pi, n),
            rng.uniform(0.01, 20, n),
            rng.uniform(0.01, 20, n),
        ]
    )
    got = pv.box_corners(boxes)
    assert got.shape == (n, 4, 2)
    assert np.allclose(got, corners_np(boxes), atol=1e-12)
    polys = shapely.polygons(got)
    assert np.all(shapely.is_valid(polys))
    # Area from shapely (shoelace over the returned corners) equals length * width.
    assert np.allclose(shapely.area(polys), boxes[:, 3] * boxes[:, 4], rtol=1e-10)
    # Counter-clockwise seen from above (X right, Y up).
    assert np.all(shapely.is_ccw(shapely.get_exterior_ring(polys)))
    # The front edge (corners 0, 1) lies ahead along the heading (-sin yaw, cos yaw), at length / 2.
    heading = np.column_stack([-np.sin(boxes[:, 2]), np.cos(boxes[:, 2])])
    front_mid = (got[:, 0] + got[:, 1]) / 2 - boxes[:, :2]
    assert np.allclose(front_mid, heading * boxes[:, 3:4] / 2, atol=1e-12)
    # The right edge (corners 0, 3) lies along the width axis (cos yaw, sin yaw), at width / 2.
    across = np.column_stack([np.cos(boxes[:, 2]), np.sin(boxes[:, 2])])
    right_mid = (got[:, 0] + got[:, 3]) / 2 - boxes[:, :2]
    assert np.allclose(right_mid, across * boxes[:, 4:5] / 2, atol=1e-12)


def test_box_corners_keeps_leading_dimensions():
    boxes = np.zeros((2, 3, 5))
    boxes[..., 3:] = 1.0
    assert pv.box_corners(boxes).shape == (2, 3, 4, 2)
    assert pv.box_corners(np.zeros((0, 5))).shape == (0, 4, 2)


# --- box_contains --------------------------------------------------------------------------------


def test_box_contains_random_against_shapely_covers():
    rng = np.random.default_rng(11)
    n, m = 60, 2000
    boxes = np.column_stack(
        [
            rng.uniform(-5, 5, n),
            rng.uniform(-5, 5, n),
            rng.uniform(-math.pi, 3 * math.pi, n),
            rng.uniform(0.1, 8, n),
            rng.uniform(0.1, 8, n),
        ]
    )
    pts = rng.uniform(-10, 10, (m, 2))
    got = pv.box_contains(boxes, pts)
    assert got.shape == (n, m) and got.dtype == bool
    polys = shapely.polygons(corners_np(boxes))
    ref = shapely.intersects_xy(polys[:, None], pts[None, :, 0], pts[None, :, 1])  # covers, for points
    near = np.stack([np.abs(boundary_distance(b, pts[:, 0], pts[:, 1])) < 1e-9 for b in boxes])
    assert near.sum() == 0  # random points are never that close
    assert np.array_equal(got, ref)


def test_box_contains_is_closed_on_exact_boundary_points():
    # yaw 0, dyadic: corners and edge midpoints are exactly on the boundary, and count as inside.
    box = np.array([[1.0, 2.0, 0.0, 4.0, 2.0]])
    on = np.array(
        [[2.0, 4.0], [0.0, 4.0], [0.0, 0.0], [2.0, 0.0], [1.0, 4.0], [0.0, 2.0], [2.0, 1.5], [1.0, 0.0]]
    )
    assert pv.box_contains(box, on).all()
    off = on + np.array([[1, 1], [-1, 1], [-1, -1], [1, -1], [0, 1], [-1, 0], [1, 0], [0, -1]]) * 2.0**-40
    assert not pv.box_contains(box, off).any()
    assert pv.box_contains(box, [[1.0, 2.0]]).all()


# --- PlanGrid --------------------------------------------------------------------------------------


def test_plan_grid_default_is_the_papers():
    g = pv.PlanGrid()
    assert g.size == (512, 512) and g.height == 512 and g.width == 512
    assert g.x_range == (-32.0, 32.0) and g.y_range == (0.0, 64.0)
    assert g.pixel_size == (0.125, 0.125)
    assert g == pv.PlanGrid(size=(512, 512), x_range=(-32, 32), y_range=(0, 64))


def test_plan_grid_custom_non_square_pixels():
    g = pv.PlanGrid(size=(100, 40), x_range=(-10.0, 10.0), y_range=(5.0, 55.0))
    assert g.size == (100, 40) and g.height == 100 and g.width == 40
    assert g.x_range == (-10.0, 10.0) and g.y_range == (5.0, 55.0)
    assert g.pixel_size == (0.5, 0.5)
    g = pv.PlanGrid(size=(64, 32), x_range=(-4.0, 4.0), y_range=(0.0, 8.0))
    assert g.pixel_size == (0.125, 0.25)  # (metres per row, metres per column)


def test_pixel_to_plan_hand_values_default_grid():
    g = pv.PlanGrid()
    rc = np.array([[0, 0], [0, 511], [511, 0], [511, 511], [256, 256], [-0.5, -0.5], [511.5, 511.5]], float)
    expected = [
        [-31.9375, 63.9375],
        [31.9375, 63.9375],
        [-31.9375, 0.0625],
        [31.9375, 0.0625],
        [0.0625, 31.9375],
        [-32.0, 64.0],  # the top-left corner of the grid
        [32.0, 0.0],  # the bottom-right corner
    ]
    assert np.array_equal(g.pixel_to_plan(rc), expected)  # dyadic: exact


def test_plan_to_pixel_hand_values_default_grid():
    g = pv.PlanGrid()
    xy = np.array([[-32.0, 64.0], [0.0, 0.0], [0.0, 32.0], [-31.9375, 63.9375], [31.9375, 0.0625]])
    expected = [[-0.5, -0.5], [511.5, 255.5], [255.5, 255.5], [0.0, 0.0], [511.0, 511.0]]
    assert np.array_equal(g.plan_to_pixel(xy), expected)
    # the ego at the bottom centre: (X, Y) = (0, 0) is the corner between rows 511 / columns 255 and 256
    assert np.array_equal(np.floor(g.plan_to_pixel([0.01, 0.01]) + 0.5), [511, 256])


@pytest.mark.parametrize(
    "size, x_range, y_range",
    [
        ((512, 512), (-32.0, 32.0), (0.0, 64.0)),
        ((37, 91), (-3.3, 17.9), (2.5, 9.75)),
        ((1, 1), (0.0, 1.0), (0.0, 1.0)),
        ((200, 50), (-100.0, 100.0), (-7.0, 3.0)),
        ((3, 1000), (1e3, 1e3 + 1.0), (-1e-3, 1e-3)),
    ],
)
def test_pixel_centres_follow_the_documented_formula(size, x_range, y_range):
    g = pv.PlanGrid(size=size, x_range=x_range, y_range=y_range)
    h, w = size
    cx, cy = pixel_centres(size, x_range, y_range)
    rows, cols = np.meshgrid(np.arange(h, dtype=float), np.arange(w, dtype=float), indexing="ij")
    rc = np.stack([rows, cols], axis=-1)
    xy = g.pixel_to_plan(rc)
    assert xy.shape == (h, w, 2)
    scale = max(abs(v) for v in (*x_range, *y_range)) * 1e-14
    assert np.allclose(xy[..., 0], cx, rtol=0, atol=scale)
    assert np.allclose(xy[..., 1], cy, rtol=0, atol=scale)
    # plan_to_pixel of the centres gives back integers, and the two maps are inverse
    back = g.plan_to_pixel(np.stack([cx, cy], axis=-1))
    assert np.allclose(back, rc, atol=1e-8)
    rng = np.random.default_rng(12)
    pts = np.column_stack([rng.uniform(*x_range, 300), rng.uniform(*y_range, 300)])
    assert np.allclose(g.pixel_to_plan(g.plan_to_pixel(pts)), pts, rtol=0, atol=scale * 10)
    # a point inside pixel (r, c) rounds to (r, c) with floor(rc + 1/2)
    idx = np.floor(g.plan_to_pixel(pts) + 0.5).astype(int)
    (x0, x1), (y0, y1) = x_range, y_range
    exp_c = np.floor((pts[:, 0] - x0) / ((x1 - x0) / w)).astype(int)
    exp_r = np.floor((y1 - pts[:, 1]) / ((y1 - y0) / h)).astype(int)
    assert np.array_equal(idx, np.column_stack([exp_r, exp_c]))
    assert np.array_equal(g.pixel_size, ((y1 - y0) / h, (x1 - x0) / w))


def test_raster_from_plan_matrix():
    g = pv.PlanGrid(size=(64, 32), x_range=(-4.0, 4.0), y_range=(0.0, 8.0))  # 0.25 m columns, 0.125 m rows
    m = g.raster_from_plan
    assert m.shape == (3, 3)
    # by hand: col = (X - x0)/sx - 1/2 = 4 X + 15.5; row = (y1 - Y)/sy - 1/2 = -8 Y + 63.5
    assert np.array_equal(m, [[4.0, 0.0, 15.5], [0.0, -8.0, 63.5], [0.0, 0.0, 1.0]])
    inv = g.plan_from_raster
    assert np.allclose(m @ inv, np.eye(3), atol=1e-15)
    rng = np.random.default_rng(13)
    for grid in (g, pv.PlanGrid(), pv.PlanGrid(size=(37, 91), x_range=(-3.3, 17.9), y_range=(2.5, 9.75))):
        pts = np.column_stack([rng.uniform(-40, 40, 200), rng.uniform(-10, 70, 200)])
        hom = np.column_stack([pts, np.ones(200)])
        img = hom @ grid.raster_from_plan.T
        assert np.allclose(img[:, 2], 1.0)
        rc = grid.plan_to_pixel(pts)
        # (col, row) order, OpenCV's
        assert np.allclose(img[:, 0], rc[:, 1], atol=1e-9) and np.allclose(img[:, 1], rc[:, 0], atol=1e-9)
        back = img @ grid.plan_from_raster.T
        assert np.allclose(back[:, :2], pts, atol=1e-9)


def test_plan_to_pixel_keeps_leading_dimensions():
    g = pv.PlanGrid()
    assert g.plan_to_pixel(np.zeros((3, 4, 2))).shape == (3, 4, 2)
    assert g.pixel_to_plan(np.zeros((2,))).shape == (2,)


# --- pickling --------------------------------------------------------------------------------------


def test_pickle_and_copy_plan_grid():
    for g in (pv.PlanGrid(), pv.PlanGrid(size=(37, 91), x_range=(-3.3, 17.9), y_range=(2.5, 9.75))):
        for proto in range(2, pickle.HIGHEST_PROTOCOL + 1):
            h = pickle.loads(pickle.dumps(g, protocol=proto))
            assert h == g
            assert (h.size, h.x_range, h.y_range) == (g.size, g.x_range, g.y_range)
        assert copy.deepcopy(g) == g
        assert repr(g).startswith("PlanGrid(")


def test_pickle_and_copy_camera():
    cam = pv.Camera(721.5377, 609.5593, 172.854)
    for proto in range(2, pickle.HIGHEST_PROTOCOL + 1):
        c = pickle.loads(pickle.dumps(cam, protocol=proto))
        assert c == cam and (c.f, c.cx, c.cy) == (cam.f, cam.cx, cam.cy)
    assert copy.deepcopy(cam) == cam


def test_equality_and_hash():
    a, b = pv.PlanGrid(), pv.PlanGrid(size=(512, 512), x_range=(-32.0, 32.0), y_range=(0.0, 64.0))
    assert a == b and hash(a) == hash(b)
    assert a != pv.PlanGrid(size=(512, 511)) and a != pv.PlanGrid(y_range=(0.0, 63.0))
    assert not (a == "PlanGrid()") and a != None  # noqa: E711  (comparisons with other types are False)
    assert {a: 1}[b] == 1
    c1, c2 = pv.Camera(721.5377, 609.5593, 172.854), pv.Camera(721.5377, 609.5593, 172.854)
    assert c1 == c2 and hash(c1) == hash(c2) and len({c1, c2}) == 1
    assert c1 != pv.Camera(721.5377, 609.5593, 172.0) and c1 != (721.5377, 609.5593, 172.854)
