"""Independent references shared by planview's Python tests.

Nothing here calls planview: pixel centres come from the documented formula,
box polygons from numpy trigonometry, containment from shapely, and the exact
top-left rule for axis-aligned dyadic boxes from integer arithmetic.
"""

from __future__ import annotations

import math
from fractions import Fraction
from pathlib import Path

import numpy as np
import shapely

REPO = Path(__file__).resolve().parents[2]
KITTI = REPO / "tests" / "data" / "kitti" / "training"

#: Label columns of KITTI's object benchmark (devkit readme).
KITTI_COLUMNS = (
    "type truncated occluded alpha left top right bottom height width length x y z rotation_y".split()
)


def kitti_objects() -> list[dict]:
    """Every labelled object of the six sample frames except DontCare, with its frame id."""
    objects = []
    for path in sorted((KITTI / "label_2").glob("*.txt")):
        for line in path.read_text().splitlines():
            fields = line.split()
            if not fields or fields[0] == "DontCare":
                continue
            obj = {"frame": path.stem, "type": fields[0]}
            obj.update({k: float(v) for k, v in zip(KITTI_COLUMNS[1:], fields[1:])})
            objects.append(obj)
    return objects


def kitti_p2() -> np.ndarray:
    """The 3 x 4 projection matrix P2 (left colour camera) of calib/000005.txt."""
    for line in (KITTI / "calib" / "000005.txt").read_text().splitlines():
        if line.startswith("P2:"):
            return np.array([float(v) for v in line.split()[1:]]).reshape(3, 4)
    raise AssertionError("no P2 in calib/000005.txt")


def pixel_centres(size, x_range, y_range):
    """Plan coordinates (X, Y) of all pixel centres, each (H, W), from the documented formula
    X = x0 + (c + 1/2)(x1 - x0)/W, Y = y1 - (r + 1/2)(y1 - y0)/H."""
    h, w = size
    (x0, x1), (y0, y1) = x_range, y_range
    cols = x0 + (np.arange(w) + 0.5) * (x1 - x0) / w
    rows = y1 - (np.arange(h) + 0.5) * (y1 - y0) / h
    return np.broadcast_to(cols[None, :], (h, w)), np.broadcast_to(rows[:, None], (h, w))


def corners_np(boxes: np.ndarray) -> np.ndarray:
    """(N, 4, 2) corners [x, y] + R(yaw) [+-w/2, +-l/2] in the order FR, FL, RL, RR (paper's formula)."""
    boxes = np.asarray(boxes, float).reshape(-1, 5)
    x, y, yaw, length, width = boxes.T
    c, s = np.cos(yaw), np.sin(yaw)
    a = np.array([1, -1, -1, 1])[None, :] * (width / 2)[:, None]  # across
    b = np.array([1, 1, -1, -1])[None, :] * (length / 2)[:, None]  # along
    cx = x[:, None] + c[:, None] * a - s[:, None] * b
    cy = y[:, None] + s[:, None] * a + c[:, None] * b
    return np.stack([cx, cy], axis=-1)


def polygons(boxes: np.ndarray) -> np.ndarray:
    """Shapely polygons of the boxes (prepared, for fast vectorized predicates)."""
    polys = shapely.polygons(corners_np(boxes))
    shapely.prepare(polys)
    return polys


def boundary_distance(box, px, py):
    """Distance from points (px, py) to the boundary of one box (numpy, box-local coordinates)."""
    x, y, yaw, length, width = box
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = px - x, py - y
    across = np.abs(c * dx + s * dy) - width / 2
    along = np.abs(-s * dx + c * dy) - length / 2
    outside = np.hypot(np.maximum(across, 0), np.maximum(along, 0))
    inside = np.minimum(-across, -along)
    return np.where((across <= 0) & (along <= 0), inside, outside)


# --- the exact top-left rule for axis-aligned (yaw 0) boxes with dyadic coordinates -------------


def _ceil(q: Fraction) -> int:
    return math.ceil(q)


def exact_yaw0_mask(box, size, x_range, y_range) -> np.ndarray:
    """The pixels of an axis-aligned box by the top-left rule, in exact rational arithmetic.

    A pixel belongs to the box when its centre lies strictly inside; a centre exactly on
    an edge belongs to it for the left edge (X = x - w/2) and the top edge (Y = y + l/2,
    larger Y = smaller row), not for the right and bottom edges. In continuous pixel
    coordinates (centre of column c at c, of row r at r) this is
    c in [ceil(left), ceil(right)) and r in [ceil(top), ceil(bottom)).
    """
    h, w = size
    x0, x1 = (Fraction(v) for v in x_range)
    y0, y1 = (Fraction(v) for v in y_range)
    bx, by, _, bl, bw = (Fraction(v) for v in box)
    sx, sy = (x1 - x0) / w, (y1 - y0) / h
    # column coordinate of plan X: (X - x0)/sx - 1/2; row coordinate of plan Y: (y1 - Y)/sy - 1/2
    left = (bx - bw / 2 - x0) / sx - Fraction(1, 2)
    right = (bx + bw / 2 - x0) / sx - Fraction(1, 2)
    top = (y1 - (by + bl / 2)) / sy - Fraction(1, 2)
    bottom = (y1 - (by - bl / 2)) / sy - Fraction(1, 2)
    c0, c1 = max(_ceil(left), 0), min(_ceil(right), w)
    r0, r1 = max(_ceil(top), 0), min(_ceil(bottom), h)
    mask = np.zeros((h, w), np.uint8)
    if c0 < c1 and r0 < r1:
        mask[r0:r1, c0:c1] = 1
    return mask


# --- the GIL: does the main thread run while a call works in another thread? ---------------------


def main_thread_progress(call):
    """Runs call() in a thread while the main thread spins a small Python loop; returns
    (call's result, call's duration in seconds, main-thread iterations in the middle half of the
    call). Holding the GIL for the whole call gives about 0 iterations; releasing it gives many."""
    import threading
    import time

    window = {}

    def work():
        window["t0"] = time.perf_counter()
        window["value"] = call()
        window["t1"] = time.perf_counter()

    stamps = []
    th = threading.Thread(target=work)
    th.start()
    while th.is_alive():
        stamps.append(time.perf_counter())
        sum(range(50))
    th.join()
    t0, t1 = window["t0"], window["t1"]
    lo, hi = t0 + 0.25 * (t1 - t0), t1 - 0.25 * (t1 - t0)
    return window["value"], t1 - t0, sum(lo < s < hi for s in stamps)
