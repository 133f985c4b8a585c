"""Views: direction-of-travel and north-up plan views, and world-frame inputs.

Boxes are transformed and then drawn, never drawn and then rotated (rotating a raster resamples it
twice and blurs or aliases thin objects).

Conventions (those of the rest of planview):

- A box is a row (x, y, yaw, length, width) in metres and radians; yaw is counter-clockwise seen from
  above, 0 pointing along +Y.
- The **ego frame** (the direction-of-travel view, planview's default) has the ego at the origin
  heading +Y, X to its right.
- A **world frame** is any planar frame with the same handedness: X right (say east), Y up (say north),
  angles counter-clockwise from +Y. The ego pose (x, y, psi) is the ego's position and heading in it,
  psi measured like a box yaw: counter-clockwise from the world's +Y. A navigation compass bearing b
  (clockwise from north) is psi = -b.
- R(a) = [[cos a, -sin a], [sin a, cos a]] is the counter-clockwise rotation by a.

The **north-up view** keeps the ego at the origin but turns the picture so that the world's +Y points
up: ``PlanGrid(..., ego_heading=psi)`` makes every renderer turn its ego-frame inputs by psi (in C++,
once per call, before drawing), the same as drawing ``rotate_boxes(ego_frame_boxes, psi)`` (and
``rotate_points`` for map layers and the history) on a grid with heading 0. With world-frame boxes,
``rotate_boxes(world_to_ego(boxes, (x, y, psi)), psi)`` is the world translated by (-x, -y).

The ego sits at the bottom centre of the default grid (``PlanGrid()``: X in [-32, 32), Y in [0, 64)),
which suits the direction-of-travel view; a north-up view usually wants it at the centre:
``PlanGrid(x_range=(-32, 32), y_range=(-32, 32))``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, SupportsFloat, Union

import numpy as np
import numpy.typing as npt

__all__ = ["ego_box", "rotate_boxes", "rotate_points", "world_points_to_ego", "world_to_ego"]

_TWO_PI = 2.0 * math.pi

#: An ego pose (x, y, psi): metres, metres, radians (counter-clockwise from +Y).
EgoPose = Union[Sequence[SupportsFloat], npt.NDArray[Any]]


def _as_boxes(boxes: npt.ArrayLike, name: str = "boxes") -> npt.NDArray[np.float64]:
    arr = np.array(boxes, dtype=np.float64, copy=True)
    if arr.ndim == 1 and arr.shape[0] == 0:
        arr = arr.reshape(0, 5)
    if arr.ndim != 2 or arr.shape[1] != 5:
        raise ValueError(f"{name}: expected shape (N, 5) of (x, y, yaw, length, width), got {arr.shape}")
    return arr


def _angle(value: SupportsFloat, name: str) -> float:
    try:
        a = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected a number (radians), got {type(value).__name__}") from None
    if not math.isfinite(a):
        raise ValueError(f"{name}: must be finite, got {a}")
    return a


def _wrap(yaw: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Angles wrapped to [0, 2 pi), as pv.wrap_angle does (np.mod can round up to exactly 2 pi)."""
    w = np.mod(yaw, _TWO_PI)
    w[w >= _TWO_PI] = 0.0
    return w


def rotate_boxes(boxes: npt.ArrayLike, heading: SupportsFloat) -> npt.NDArray[np.float64]:
    """Boxes rotated counter-clockwise by ``heading`` (radians) about the origin.

    Each row (x, y, yaw, length, width) becomes (R(heading) (x, y), wrap(yaw + heading), length,
    width), yaws wrapped to [0, 2 pi). For boxes in the ego frame and the ego's heading psi
    (counter-clockwise from the world's +Y, see the module docstring) this gives the north-up view:
    the world's +Y points up in the picture, the ego stays at the origin. Example: a 90 degree turn
    takes (1, 0) to (0, 1) and adds pi/2 to the yaw.

    boxes: (N, 5) array-like (N may be 0). Returns a new (N, 5) float64 array; the input is not
    modified. Raises ValueError for a bad shape or a non-finite heading, TypeError for a heading that
    is not a number.
    """
    out = _as_boxes(boxes)
    a = _angle(heading, "heading")
    c, s = math.cos(a), math.sin(a)
    x, y = out[:, 0].copy(), out[:, 1].copy()
    out[:, 0] = c * x - s * y
    out[:, 1] = s * x + c * y
    out[:, 2] = _wrap(out[:, 2] + a)
    return out


def _as_points(points: npt.ArrayLike, name: str) -> npt.NDArray[np.float64]:
    arr = np.array(points, dtype=np.float64, copy=True)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"{name}: expected shape (M, 2) of (X, Y), got {arr.shape}")
    return arr


def rotate_points(points: npt.ArrayLike, heading: SupportsFloat) -> npt.NDArray[np.float64]:
    """Points (M, 2) of (X, Y) turned counter-clockwise by ``heading`` (radians) about the origin,
    R(heading) (X, Y), as a new (M, 2) float64 array: what a grid with ``ego_heading=heading`` does
    to map layers and the ego history. Raises ValueError for a bad shape or a non-finite heading."""
    out = _as_points(points, "points")
    a = _angle(heading, "heading")
    c, s = math.cos(a), math.sin(a)
    x, y = out[:, 0].copy(), out[:, 1].copy()
    out[:, 0] = c * x - s * y
    out[:, 1] = s * x + c * y
    return out


def world_points_to_ego(points: npt.ArrayLike, ego_pose: EgoPose) -> npt.NDArray[np.float64]:
    """World points (M, 2) in the ego frame of an ego at ``ego_pose`` = (x_e, y_e, psi):
    R(-psi) (X - x_e, Y - y_e), as a new (M, 2) float64 array (the points of :func:`world_to_ego`).
    Raises ValueError for bad shapes or a non-finite pose, TypeError for a pose that is not numbers."""
    out = _as_points(points, "points")
    xe, ye, psi = _pose(ego_pose)
    c, s = math.cos(psi), math.sin(psi)
    dx, dy = out[:, 0] - xe, out[:, 1] - ye
    out[:, 0] = c * dx + s * dy
    out[:, 1] = -s * dx + c * dy
    return out


def _pose(ego_pose: EgoPose) -> tuple[float, float, float]:
    pose = np.asarray(ego_pose, dtype=object).reshape(-1)
    if pose.shape != (3,):
        raise ValueError(f"ego_pose: expected (x, y, psi), got {len(pose)} values")
    xe, ye, psi = (_angle(v, "ego_pose") for v in pose)
    return xe, ye, psi


def world_to_ego(boxes: npt.ArrayLike, ego_pose: EgoPose) -> npt.NDArray[np.float64]:
    """World-frame boxes in the ego frame (the direction-of-travel view) of an ego at ``ego_pose``.

    ego_pose = (x_e, y_e, psi): the ego's world position (metres) and heading (radians,
    counter-clockwise from the world's +Y, like a box yaw). Each row (x, y, yaw, length, width)
    becomes (R(-psi) (x - x_e, y - y_e), wrap(yaw - psi), length, width): translated so the ego is
    at the origin, then rotated so the ego heads +Y. Example: an ego at (10, 5) heading pi/2 (towards
    the world's -X) sees a box at world (7, 5) with yaw pi/2 straight ahead at (0, 3) with yaw 0.

    Returns a new (N, 5) float64 array. Raises ValueError for bad shapes or a non-finite pose,
    TypeError for a pose that is not numbers.
    """
    out = _as_boxes(boxes)
    xe, ye, psi = _pose(ego_pose)
    c, s = math.cos(psi), math.sin(psi)
    dx, dy = out[:, 0] - xe, out[:, 1] - ye
    # R(-psi) = [[c, s], [-s, c]]
    out[:, 0] = c * dx + s * dy
    out[:, 1] = -s * dx + c * dy
    out[:, 2] = _wrap(out[:, 2] - psi)
    return out


def ego_box(length: SupportsFloat = 4.5, width: SupportsFloat = 1.9) -> npt.NDArray[np.float64]:
    """The ego's own box in the ego frame: a (1, 5) float64 array (0, 0, 0, length, width).

    It sits at the origin heading +Y (yaw 0); rotate it with :func:`rotate_boxes` like any other
    ego-frame box for a north-up view. length and width in metres, finite and > 0 (ValueError
    otherwise).
    """
    dims = []
    for name, v in (("length", length), ("width", width)):
        d = _angle(v, name)
        if not d > 0:
            raise ValueError(f"{name}: must be > 0, got {d}")
        dims.append(d)
    return np.array([[0.0, 0.0, 0.0, dims[0], dims[1]]], dtype=np.float64)
