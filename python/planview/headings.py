"""Headings measured from +x, as most driving datasets give them, and planview's yaw.

Argoverse 2, nuScenes, Waymo, ROS and most maps measure a heading ``h`` counter-clockwise from
the frame's +x axis. planview measures a yaw counter-clockwise from +Y (see :mod:`planview.views`):
the same rotation sense, a quarter turn apart. So, in any frame whose axes keep the usual handedness
(x east or forward, y north or left):

    yaw = wrap(h - pi / 2)        (yaw_from_heading, in [0, 2 pi))
    h   = yaw + pi / 2            (heading_from_yaw, in [-pi, pi))

Positions need no change when the plan-view X, Y axes are the dataset's x, y axes (a world or city
frame seen from above). Frames whose x points forward, like a vehicle frame, have the ego heading
+x, so their points are turned a quarter turn to put it on +Y (:func:`ego_points_from_forward`);
turning the frame turns the reference axis with it, so there a heading from +x (forward) *is* the
yaw from +Y (forward), up to wrapping: no quarter turn on the angles.

Every function takes a scalar or an array and returns the same shape (a float for a scalar).
"""

from __future__ import annotations

import math
from typing import Any, Union, overload

import numpy as np
import numpy.typing as npt

__all__ = [
    "ego_points_from_forward",
    "ego_pose_from_heading",
    "heading_from_quaternion",
    "heading_from_yaw",
    "yaw_from_heading",
]

_TWO_PI = 2.0 * math.pi
_HALF_PI = 0.5 * math.pi

Angles = Union[float, npt.NDArray[np.float64]]


def _finite(value: npt.ArrayLike, name: str) -> npt.NDArray[np.float64]:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected numbers (radians)") from None
    if not np.isfinite(arr).all():
        raise ValueError(f"{name}: must be finite")
    return arr


def _wrap_0_2pi(a: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    w = np.mod(a, _TWO_PI)
    return np.where(w >= _TWO_PI, 0.0, w)


def _wrap_pm_pi(a: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    w = np.mod(a + math.pi, _TWO_PI)
    w = np.where(w >= _TWO_PI, 0.0, w)
    return w - math.pi


def _out(arr: npt.NDArray[np.float64]) -> Angles:
    return float(arr) if arr.ndim == 0 else arr


@overload
def yaw_from_heading(heading: float) -> float: ...
@overload
def yaw_from_heading(heading: npt.ArrayLike) -> Angles: ...
def yaw_from_heading(heading: npt.ArrayLike) -> Angles:
    """planview's yaw (counter-clockwise from +Y, in [0, 2 pi)) of a heading measured
    counter-clockwise from +x: ``wrap(heading - pi / 2)``.

    Example: a car heading east (heading 0) has yaw 3 pi / 2; one heading north (pi / 2) has yaw 0.
    """
    return _out(_wrap_0_2pi(_finite(heading, "heading") - _HALF_PI))


@overload
def heading_from_yaw(yaw: float) -> float: ...
@overload
def heading_from_yaw(yaw: npt.ArrayLike) -> Angles: ...
def heading_from_yaw(yaw: npt.ArrayLike) -> Angles:
    """The inverse of :func:`yaw_from_heading`: the heading counter-clockwise from +x,
    ``wrap(yaw + pi / 2)`` in [-pi, pi)."""
    return _out(_wrap_pm_pi(_finite(yaw, "yaw") + _HALF_PI))


def heading_from_quaternion(q_wxyz: npt.ArrayLike) -> Angles:
    """The heading about +z (counter-clockwise from +x, in [-pi, pi]) of rotations given as unit
    quaternions (w, x, y, z): ``atan2(2 (w z + x y), 1 - 2 (y^2 + z^2))``.

    q_wxyz: (4,) or (N, 4), the scalar part first (Argoverse 2's qw, qx, qy, qz; nuScenes'
    ``Quaternion.elements``). Returns a float for (4,), an (N,) array for (N, 4). It is the yaw
    of the ZYX Euler angles, the one angle a plan view keeps.
    """
    try:
        q = np.asarray(q_wxyz, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError("q_wxyz: expected (4,) or (N, 4) numbers") from None
    if q.shape[-1:] != (4,) or q.ndim > 2:
        raise ValueError(f"q_wxyz: expected shape (4,) or (N, 4) of (w, x, y, z), got {q.shape}")
    if not np.isfinite(q).all():
        raise ValueError("q_wxyz: must be finite")
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return _out(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))


def ego_pose_from_heading(x: float, y: float, heading: float) -> npt.NDArray[np.float64]:
    """The ``"ego_pose"`` of a sample, (x, y, yaw_from_heading(heading)), from a position in a world
    frame seen from above (x east, y north, say) and a heading counter-clockwise from +x."""
    pose = _finite([x, y, heading], "x, y, heading")
    return np.array([pose[0], pose[1], yaw_from_heading(float(pose[2]))])


def ego_points_from_forward(xy: npt.ArrayLike) -> npt.NDArray[Any]:
    """Points of a vehicle frame with x forward and y left (ISO 8855, Argoverse 2's egovehicle,
    nuScenes' ego) in planview's ego frame (X right, Y forward): (X, Y) = (-y, x).

    xy: (..., 2). A heading in that frame (counter-clockwise from forward) is already planview's yaw
    (counter-clockwise from forward), up to wrapping: do not pass it to :func:`yaw_from_heading`.
    """
    arr = np.asarray(xy, dtype=np.float64)
    if arr.shape[-1:] != (2,):
        raise ValueError(f"xy: expected shape (..., 2), got {arr.shape}")
    return np.stack([-arr[..., 1], arr[..., 0]], axis=-1)
