"""The ego's front camera: a pinhole (60 degree horizontal field of view) 1.5 m above the road, looking
along the ego's heading, rendering the road (lanes, stop lines, sidewalks) and the objects' 3D boxes
shaded by depth, with numpy. Image frame as in KITTI: x right, y down, z forward (the plan view's Y).
"""

from __future__ import annotations

import math

import numpy as np
import planview as pv

from .scenes import LANE, PEDESTRIAN, ROAD_HALF, SIDEWALK

CAMERA_HEIGHT = 1.5  # m above the road
HFOV_DEG = 60.0
SKY = np.array([0.62, 0.74, 0.90])
ROAD = np.array([0.32, 0.32, 0.34])
MARKING = np.array([0.92, 0.92, 0.85])
SIDEWALK_RGB = np.array([0.62, 0.60, 0.56])
GRASS = np.array([0.30, 0.48, 0.24])
CLASS_RGB = {0: np.array([0.85, 0.20, 0.15]), 1: np.array([0.95, 0.80, 0.10])}  # vehicle, pedestrian
FOG_DISTANCE = 90.0  # m: colours fade toward the sky as exp(-depth / FOG_DISTANCE)


def front_camera(width: int, height: int) -> pv.Camera:
    """The front camera's intrinsics for a width x height image (the paper's is 640 x 352)."""
    return pv.Camera.from_fov(width, HFOV_DEG, height=height)


def _markings(along: np.ndarray, across: np.ndarray) -> np.ndarray:
    """Lane lines of a road whose axis is `along`, `across` the signed offset from its centre: a solid
    centre line and dashed (3 m of 9) lane lines, 0.2 m wide, outside the intersection."""
    outside = np.abs(along) > ROAD_HALF
    centre = np.abs(across) < 0.1
    dashed = (np.abs(np.abs(across) - LANE) < 0.1) & (np.mod(along, 9.0) < 3.0)
    return outside & (centre | dashed)


def _ground_colour(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The ground's colour (..., 3) at canonical-frame points (x, y)."""
    ns, ew = np.abs(x) < ROAD_HALF, np.abs(y) < ROAD_HALF
    road = ns | ew
    walk = ~road & ((np.abs(x) < ROAD_HALF + SIDEWALK) | (np.abs(y) < ROAD_HALF + SIDEWALK))
    lines = (ns & _markings(y, x)) | (ew & _markings(x, y))
    # Stop lines, 0.4 m deep, across the incoming lanes of each approach (right-hand traffic).
    stop = (
        ((np.abs(y + ROAD_HALF + 0.2) < 0.2) & (x > 0) & (x < ROAD_HALF))
        | ((np.abs(y - ROAD_HALF - 0.2) < 0.2) & (x < 0) & (x > -ROAD_HALF))
        | ((np.abs(x + ROAD_HALF + 0.2) < 0.2) & (y < 0) & (y > -ROAD_HALF))
        | ((np.abs(x - ROAD_HALF - 0.2) < 0.2) & (y > 0) & (y < ROAD_HALF))
    )
    out = np.where(road[..., None], ROAD, np.where(walk[..., None], SIDEWALK_RGB, GRASS))
    return np.where((lines | stop)[..., None], MARKING, out)


def _hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (counter-clockwise in x-right, y-up terms) of (n, 2) points, Andrew's monotone chain."""
    pts = sorted(map(tuple, points))

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def render_front(
    boxes: np.ndarray,
    heights: np.ndarray,
    classes: np.ndarray,
    ego_canonical: tuple[float, float, float],
    width: int = 128,
    height: int = 72,
) -> np.ndarray:
    """The front image, (3, height, width) uint8, of ego-frame boxes (N, 5) with heights (N,) and
    classes (N,), the road drawn from the ego's canonical pose (x, y, heading). Boxes are drawn far to
    near (painter's order), each as the convex hull of its projected 3D corners, darker with depth;
    boxes reaching within 0.5 m of the camera plane are left out."""
    cam = front_camera(width, height)
    f, cx, cy = cam.f, cam.cx, cam.cy
    u = np.arange(width) + 0.5
    v = np.arange(height) + 0.5
    img = np.broadcast_to(SKY, (height, width, 3)).copy()
    rows = v > cy + 0.5
    if rows.any():
        depth = CAMERA_HEIGHT * f / (v[rows] - cy)  # where each row's rays meet the road
        X = (u[None, :] - cx) * depth[:, None] / f
        Y = np.broadcast_to(depth[:, None], X.shape)
        ex, ey, psi = ego_canonical
        c, s = math.cos(psi), math.sin(psi)
        gx, gy = ex + c * X - s * Y, ey + s * X + c * Y
        fog = np.exp(-Y / FOG_DISTANCE)[..., None]
        img[rows] = fog * _ground_colour(gx, gy) + (1 - fog) * SKY

    boxes = np.asarray(boxes, float).reshape(-1, 5)
    order = np.argsort(-boxes[:, 1]) if len(boxes) else []
    corners = pv.box_corners(boxes) if len(boxes) else np.zeros((0, 4, 2))
    cols, rws = np.meshgrid(u, v)
    for i in order:
        ground = corners[i]  # (4, 2): X, Y
        if ground[:, 1].min() < 0.5:
            continue
        top = CAMERA_HEIGHT - heights[i]
        pts = []
        for yc in (CAMERA_HEIGHT, top):
            pts.append(np.stack([f * ground[:, 0] / ground[:, 1] + cx, f * yc / ground[:, 1] + cy], 1))
        pts = np.concatenate(pts)
        lo = np.maximum(np.floor(pts.min(0)).astype(int), 0)
        hi = np.minimum(np.ceil(pts.max(0)).astype(int), [width, height])
        if (hi <= lo).any():
            continue
        hull = _hull(pts)
        su, sv = cols[lo[1] : hi[1], lo[0] : hi[0]], rws[lo[1] : hi[1], lo[0] : hi[0]]
        inside = np.ones(su.shape, bool)
        for k in range(len(hull)):
            a, b = hull[k], hull[(k + 1) % len(hull)]
            inside &= (b[0] - a[0]) * (sv - a[1]) - (b[1] - a[1]) * (su - a[0]) >= 0
        d = float(boxes[i, 1])
        shade = CLASS_RGB[int(classes[i] == PEDESTRIAN)] * (0.35 + 0.65 * math.exp(-d / 40.0))
        region = img[lo[1] : hi[1], lo[0] : hi[0]]
        region[inside] = shade
    return np.ascontiguousarray((np.clip(img, 0, 1) * 255 + 0.5).astype(np.uint8).transpose(2, 0, 1))
