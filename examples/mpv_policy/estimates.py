"""Monocular 3D estimates of the objects the front camera sees, with controllable noise, turned into
plan-view boxes the paper's way: image column u and depth d give the position
(Camera.plan_position), the local yaw and u give the yaw (compose_yaw).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import planview as pv
from planview import metrics

MAX_DEPTH = 60.0  # m: objects farther away (or nearer than MIN_DEPTH) are not detected
MIN_DEPTH = 1.0


@dataclass(frozen=True)
class Noise:
    """Estimation noise. depth: std of the log-depth error (multiplicative), plus depth_per_m * depth of
    relative std growing with range; yaw: std of the local-yaw error, radians; size: std of the
    log error of each of length, width, height; miss: probability of missing an object at 0 m, growing
    linearly to miss + miss_per_m * MAX_DEPTH at the far limit. scale(k) multiplies them all by k."""

    depth: float = 0.0
    depth_per_m: float = 0.0
    yaw: float = 0.0
    size: float = 0.0
    miss: float = 0.0
    miss_per_m: float = 0.0

    def scale(self, k: float) -> Noise:
        """These errors times k (miss probabilities clipped to 1 when used)."""
        return Noise(*(k * getattr(self, n) for n in self.__dataclass_fields__))


#: The default "noisy" setting: roughly what the paper's estimator gets (Table I: OS near 0.9,
#: depth within 10-15%), with one object in ten missed near the camera and one in three far away.
NOISY = Noise(depth=0.08, depth_per_m=0.002, yaw=0.35, size=0.10, miss=0.08, miss_per_m=0.004)
EXACT = Noise()


@dataclass
class Estimates:
    """A frame's estimated plan-view boxes (M, 5) and classes (M,), and, for scoring, the detected
    objects' indices into the frame's ground truth with their estimated depth, yaw and (l, w, h)."""

    boxes: np.ndarray
    classes: np.ndarray
    detected: np.ndarray
    depth: np.ndarray
    yaw: np.ndarray
    lwh: np.ndarray


def estimate(
    boxes: np.ndarray,
    heights: np.ndarray,
    classes: np.ndarray,
    camera: pv.Camera,
    width: int,
    noise: Noise,
    rng: np.random.Generator,
) -> Estimates:
    """Detect the ground-truth ego-frame boxes (N, 5) whose centre projects into an image `width`
    pixels wide at a depth in [MIN_DEPTH, MAX_DEPTH], perturb depth, local yaw and size by `noise`
    (drawn from rng), drop missed ones, and place them with plan_position and compose_yaw. With
    zero noise the boxes are the ground truth's (to rounding)."""
    boxes = np.asarray(boxes, float).reshape(-1, 5)
    n = len(boxes)
    depth = boxes[:, 1]
    # Draw every random number for every object, so a frame's draws do not depend on visibility.
    z = rng.standard_normal((n, 5))
    miss_u = rng.random(n)
    if n == 0:
        empty = np.zeros((0, 5))
        return Estimates(
            empty, np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0), np.zeros(0), np.zeros((0, 3))
        )
    in_range = (depth >= MIN_DEPTH) & (depth <= MAX_DEPTH)
    u = np.full(n, -1.0)
    u[in_range] = camera.image_column(boxes[in_range, 0], depth[in_range])
    seen = in_range & (u >= 0) & (u < width)
    p_miss = np.clip(noise.miss + noise.miss_per_m * np.clip(depth, 0, None), 0.0, 1.0)
    kept = np.flatnonzero(seen & (miss_u >= p_miss))
    x_px = u[kept] - camera.cx
    local = pv.local_yaw(boxes[kept, 2], x_px, camera.f)  # what a monocular estimator predicts
    sigma_d = noise.depth + noise.depth_per_m * depth[kept]
    d_hat = depth[kept] * np.exp(sigma_d * z[kept, 0])
    local_hat = local + noise.yaw * z[kept, 1]
    lwh = np.stack([boxes[kept, 3], boxes[kept, 4], np.asarray(heights, float)[kept]], 1)
    lwh_hat = lwh * np.exp(noise.size * z[kept, 2:5])
    X, Y = camera.plan_position(u[kept], d_hat)
    yaw_hat = np.asarray(pv.compose_yaw(local_hat, x_px, camera.f), float).reshape(-1)
    out = np.stack(
        [np.asarray(X).reshape(-1), np.asarray(Y).reshape(-1), yaw_hat, lwh_hat[:, 0], lwh_hat[:, 1]], 1
    )
    return Estimates(out, np.asarray(classes)[kept].astype(np.int64), kept, d_hat, yaw_hat, lwh_hat)


def score(frames, estimates: list[Estimates]) -> dict[str, float]:
    """planview.metrics of the estimates against the frames' ground truth, over all detected objects:
    depth_errors (abs_rel, rmse, a1, ...), orientation_score "os", dimension_score "dim", and
    "detected", the fraction of all ground-truth objects (seen by the camera or not) detected."""
    gt_d, gt_yaw, gt_lwh, d, yaw, lwh = [], [], [], [], [], []
    total = 0
    for f, e in zip(frames, estimates):
        total += len(f.boxes)
        gt_d.append(f.boxes[e.detected, 1])
        gt_yaw.append(f.boxes[e.detected, 2])
        gt_lwh.append(np.stack([f.boxes[e.detected, 3], f.boxes[e.detected, 4], f.heights[e.detected]], 1))
        d.append(e.depth)
        yaw.append(e.yaw)
        lwh.append(e.lwh)
    out = dict(metrics.depth_errors(np.concatenate(d), np.concatenate(gt_d)))
    out["os"] = float(metrics.orientation_score(np.concatenate(yaw), np.concatenate(gt_yaw)))
    out["dim"] = float(metrics.dimension_score(np.concatenate(lwh), np.concatenate(gt_lwh)))
    out["detected"] = sum(len(e.detected) for e in estimates) / max(total, 1)
    return out
