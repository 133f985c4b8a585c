"""nuScenes input: plan-view boxes from the devkit's ``Box`` objects or from plain arrays.

:func:`boxes_from_devkit` reads nuScenes devkit boxes (``nuscenes.utils.data_classes.Box``, duck-typed:
the devkit is not a dependency) and :func:`boxes_from_arrays` the same numbers given as arrays, in the
ego frame or the LIDAR_TOP frame; both return planview's rows (x, y, yaw, length, width).

**nuScenes' conventions** (devkit ``nuscenes/utils/data_classes.py``, class ``Box``):

- ``center`` is the centre of the box (x, y, z) and ``wlh`` its size (width, length, height), in metres.
- ``orientation`` is a unit quaternion (w, x, y, z) whose rotation matrix R turns the box's own axes into
  the frame's. The box's own x axis is its length axis and points to its front: ``Box.corners()`` puts
  the corners at x = +-length/2, y = +-width/2, z = +-height/2 (x forward, y left, z up), the first four
  at x = +length/2 "facing forward". The heading h of a box is therefore the direction of its turned x
  axis seen from above, counter-clockwise from the frame's +x: ``h = atan2(R[1, 0], R[0, 0])`` (the
  devkit's ``quaternion_yaw``, pyquaternion's ``yaw_pitch_roll[0]``, planview's
  :func:`planview.heading_from_quaternion`).
- The **ego frame** (vehicle frame): origin at the middle of the rear axle, x forward, y left, z up.
- The **LIDAR_TOP frame**: x right, y forward, z up. Its calibration in the ego frame is a turn of about
  -90 degrees about z, so its +x is the ego's -y (right) and its +y the ego's +x (forward).

**Derivation.** planview's plan frame has X right and Y forward. A row (X, Y, yaw, length, width) has
the corners [X, Y] + R(yaw) [+-width/2, +-length/2], R(a) = [[cos a, -sin a], [sin a, cos a]], so its
front (the +length/2 side) points along

    f(yaw) = R(yaw) (0, 1) = (-sin yaw, cos yaw).

A frame's points map to plan points by a 2 x 2 matrix M, (X, Y) = M (x, y). A box at heading h has its
front along d(h) = (cos h, sin h) in the frame, along M d(h) in the plan, and its plan yaw is the angle
whose f is M d(h).

Ego frame: right is -y and forward is +x, so X = -y and Y = x:

    M_ego = [[0, -1],   = R(pi/2)        M_ego d(h) = (-sin h, cos h) = f(h)
             [1,  0]]
    so  yaw = wrap(h).

Turning the frame a quarter turn turns its reference axis (+x, forward) onto planview's (+Y, forward),
so the angle does not change (:func:`planview.ego_points_from_forward` is this point map).

LIDAR_TOP frame: right is +x and forward is +y, so X = x and Y = y:

    M_lidar = [[1, 0],  = I              M_lidar d(h) = (cos h, sin h) = f(h - pi/2)
               [0, 1]]
    so  yaw = wrap(h - pi/2) = yaw_from_heading(h).

Sizes: length = wlh[1], along the front in both conventions, and width = wlh[0], across it. Both M are
rotations (determinant +1), so a box's right side stays on its right: the devkit's bottom corners
(``Box.bottom_corners()``: front-right, front-left, rear-left, rear-right) land on
:func:`planview.box_corners` of the row in that same order. Yaws are wrapped to [0, 2 pi); z and the
height are dropped.

Checks: a car 10 m ahead heading forward is ego (x, y, h) = (10, 0, 0) or lidar (0, 10, pi/2), and the
row (0, 10, 0, length, width); heading left it is ego h = pi/2 or lidar h = pi, yaw pi/2, front
f = (-1, 0); a box 3 m to the left is ego y = 3 or lidar x = -3, and X = -3.

Limits:

- A plan view keeps only the heading. For a box that is not level in its frame (the LIDAR_TOP frame is
  about a degree off level; ego-frame boxes inherit the pitch and roll of the ego pose) the heading is
  that of the length axis projected on the ground, as the devkit's ``quaternion_yaw`` measures it.
- ``frame="lidar"`` puts the plan origin at the lidar (on nuScenes' cars about 0.94 m ahead of the rear
  axle), with its axes right and forward to within the calibration (about 0.1 degree of yaw);
  ``frame="ego"`` puts it at the middle of the rear axle.
- Camera-frame boxes (x right, y down, z forward) are not supported; move them to the ego frame with the
  devkit first. Boxes in the global (map) frame, x east and y north, map like the LIDAR_TOP frame:
  ``frame="lidar"`` turns them into planview world-frame rows for :func:`planview.world_to_ego`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from . import _core
from .headings import ego_points_from_forward, heading_from_quaternion, yaw_from_heading

__all__ = ["FRAMES", "boxes_from_arrays", "boxes_from_devkit"]

#: The frames :func:`boxes_from_devkit` and :func:`boxes_from_arrays` accept.
FRAMES = ("ego", "lidar")

Frame = Literal["ego", "lidar"]

# A length axis this close to vertical (the sine of its angle from vertical) has no meaningful heading.
_VERTICAL = 1e-9
# How far R^T R may stray from the identity for a rotation matrix read from a box.
_ORTHONORMAL_TOLERANCE = 1e-6


def _check_frame(frame: object) -> str:
    if not isinstance(frame, str):
        raise TypeError(f"frame: expected one of {FRAMES}, got {type(frame).__name__}")
    if frame not in FRAMES:
        raise ValueError(f"frame: expected one of {FRAMES}, got {frame!r}")
    return frame


def _real_array(value: Any, name: str) -> npt.NDArray[np.float64]:
    """``value`` as a float64 array of finite real numbers (integers and floats only)."""
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError) as e:  # ragged nested sequences
        raise ValueError(f"{name}: expected an array of numbers ({e})") from None
    if arr.dtype.kind not in "iuf":
        raise TypeError(f"{name}: expected real numbers, got {arr.dtype} ({type(value).__name__})")
    arr = arr.astype(np.float64)
    if not np.isfinite(arr).all():
        bad = np.argwhere(~np.isfinite(arr))[0]
        where = f" (at index {tuple(int(i) for i in bad)})" if arr.ndim else ""
        raise ValueError(f"{name}: must be finite{where}")
    return arr


def _rows(value: Any, name: str, columns: str) -> npt.NDArray[np.float64]:
    """An (N, 2) or (N, 3) array; an empty sequence is N = 0."""
    arr = _real_array(value, name)
    if arr.ndim == 1 and arr.shape[0] == 0:
        arr = arr.reshape(0, 2)
    if arr.ndim != 2 or arr.shape[1] not in (2, 3):
        raise ValueError(f"{name}: expected shape (N, 3) or (N, 2) of ({columns}), got {arr.shape}")
    return arr


def _check_sizes(wlh: npt.NDArray[np.float64], name: str) -> None:
    bad = np.flatnonzero((wlh <= 0).any(axis=-1))
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"{name}: sizes must be > 0, row {i} is {wlh[i].tolist()} (width, length[, height])")


def _check_not_vertical(cos_part: float, sin_part: float, name: str) -> None:
    """Reject a length axis that points straight up or down: seen from above it has no direction."""
    if math.hypot(cos_part, sin_part) < _VERTICAL:
        raise ValueError(f"{name}: the box's length axis is vertical, so it has no heading")


def _heading_from_wxyz(value: Any, name: str) -> float:
    q = _real_array(value, name)
    if q.shape != (4,):
        raise ValueError(f"{name}: expected a quaternion (w, x, y, z) of shape (4,), got {q.shape}")
    norm = float(np.linalg.norm(q))
    if norm == 0.0:
        raise ValueError(f"{name}: the zero quaternion is not a rotation")
    q = q / norm  # pyquaternion normalises before it rotates; the heading formula assumes a unit q
    w, x, y, z = q
    _check_not_vertical(1.0 - 2.0 * (y * y + z * z), 2.0 * (w * z + x * y), name)
    return float(heading_from_quaternion(q))


def _heading_from_matrix(value: Any, name: str) -> float:
    m = _real_array(value, name)
    if m.shape != (3, 3):
        raise ValueError(f"{name}: expected a rotation matrix of shape (3, 3), got {m.shape}")
    if not np.allclose(m.T @ m, np.eye(3), rtol=0.0, atol=_ORTHONORMAL_TOLERANCE) or np.linalg.det(m) < 0:
        raise ValueError(f"{name}: not a rotation matrix (orthonormal, determinant +1)")
    _check_not_vertical(m[0, 0], m[1, 0], name)
    # The devkit's quaternion_yaw: the direction of the box's turned x (length) axis seen from above.
    return math.atan2(m[1, 0], m[0, 0])


def _heading_of(orientation: Any, name: str) -> float:
    """The heading (counter-clockwise from the frame's +x) of a box orientation in any accepted form."""
    for attr in ("elements", "q"):
        elements = getattr(orientation, attr, None)
        if elements is not None:
            return _heading_from_wxyz(elements, f"{name}.{attr}")
    matrix = getattr(orientation, "rotation_matrix", None)
    if matrix is not None:
        return _heading_from_matrix(matrix, f"{name}.rotation_matrix")
    if isinstance(orientation, (str, bytes)) or not isinstance(orientation, Iterable):
        raise TypeError(
            f"{name}: expected a quaternion (.elements or .q, or w, x, y, z) or a .rotation_matrix, "
            f"got {type(orientation).__name__}"
        )
    arr = _real_array(orientation, name)
    if arr.shape == (3, 3):
        return _heading_from_matrix(arr, name)
    return _heading_from_wxyz(arr, name)


def _plan_rows(
    center_xy: npt.NDArray[np.float64],
    wlh: npt.NDArray[np.float64],
    heading: npt.NDArray[np.float64],
    frame: str,
) -> npt.NDArray[np.float64]:
    if frame == "ego":
        xy = ego_points_from_forward(center_xy)
        yaw = np.asarray(_core.wrap_angle(heading), dtype=np.float64)
    else:
        xy = center_xy
        yaw = np.asarray(yaw_from_heading(heading), dtype=np.float64)
    out = np.empty((center_xy.shape[0], 5), dtype=np.float64)
    out[:, 0:2] = xy
    out[:, 2] = yaw
    out[:, 3] = wlh[:, 1]
    out[:, 4] = wlh[:, 0]
    out += 0.0  # turns the -0.0 of X = -y and of wrap_angle(-0.0) into 0.0
    return out


def boxes_from_arrays(
    center: npt.ArrayLike,
    wlh: npt.ArrayLike,
    yaw: npt.ArrayLike,
    frame: Frame = "ego",
) -> npt.NDArray[np.float64]:
    """Plan-view boxes (N, 5) of (x, y, yaw, length, width) from nuScenes-style arrays.

    center: (N, 3) x, y, z or (N, 2) x, y, metres, in ``frame``.
    wlh: (N, 3) width, length, height or (N, 2) width, length, metres, all > 0 (nuScenes' order: width
    first).
    yaw: (N,) the heading about +z, radians counter-clockwise from the frame's +x, the devkit's
    ``box.orientation.yaw_pitch_roll[0]`` (not planview's yaw).
    frame: ``"ego"`` (x forward, y left, z up) or ``"lidar"`` (LIDAR_TOP: x right, y forward, z up).

    Ego: row = (-y, x, wrap(yaw), length, width); lidar: row = (x, y, yaw_from_heading(yaw), length, width);
    yaws in [0, 2 pi). See the module docstring for the derivation. Example: a car 10 m ahead heading
    forward, ego center (10, 0, 0.8) and yaw 0, gives (0, 10, 0, length, width).

    Raises TypeError for values that are not real numbers or a frame that is not a string, ValueError
    (naming the argument) for other shapes, N that differ, non-finite values, sizes not > 0 or an unknown
    frame.
    """
    frame = _check_frame(frame)
    center_arr = _rows(center, "center", "x, y, z")
    wlh_arr = _rows(wlh, "wlh", "width, length, height")
    yaw_arr = _real_array(yaw, "yaw")
    if yaw_arr.ndim != 1:
        raise ValueError(f"yaw: expected shape (N,), got {yaw_arr.shape}")
    n = center_arr.shape[0]
    if wlh_arr.shape[0] != n:
        raise ValueError(f"wlh: {wlh_arr.shape[0]} rows, but center has {n}")
    if yaw_arr.shape[0] != n:
        raise ValueError(f"yaw: {yaw_arr.shape[0]} values, but center has {n} rows")
    _check_sizes(wlh_arr, "wlh")
    return _plan_rows(center_arr[:, :2], wlh_arr[:, :2], yaw_arr, frame)


def boxes_from_devkit(boxes: Iterable[Any], frame: Frame = "ego") -> npt.NDArray[np.float64]:
    """Plan-view boxes (N, 5) of (x, y, yaw, length, width) from nuScenes devkit ``Box`` objects.

    boxes: an iterable of objects with ``center`` ((3,) x, y, z), ``wlh`` ((3,) width, length, height,
    all > 0) and ``orientation``, the box's rotation: a ``pyquaternion.Quaternion`` or anything with
    ``.elements`` or ``.q`` (w, x, y, z), or with a ``.rotation_matrix`` (3, 3), or a plain (4,) sequence
    w, x, y, z (or a plain (3, 3) rotation matrix). Quaternions need not be normalised. An empty
    iterable gives shape (0, 5).
    frame: the frame the boxes are in: ``"ego"`` (x forward, y left, z up; for example the global boxes
    of ``nusc.get_boxes`` moved by the inverse of the sample's ego pose) or ``"lidar"`` (LIDAR_TOP:
    x right, y forward, z up; the boxes ``nusc.get_sample_data(lidar_token)`` returns).

    The heading is the direction of the box's length axis seen from above, as the devkit's
    ``quaternion_yaw`` measures it; the rows are then those of :func:`boxes_from_arrays`. Example: an
    ego-frame box at (10, 0, 0.8) with wlh (1.9, 4.5, 1.6) and the identity orientation gives
    (0, 10, 0, 4.5, 1.9).

    Raises TypeError when ``boxes`` is not an iterable of such objects (a single Box included) or a value
    is not made of real numbers, ValueError naming ``boxes[i]`` and the attribute for a wrong shape, a
    non-finite value, a size not > 0, a zero quaternion, a matrix that is not a rotation or a vertical
    length axis; TypeError/ValueError for a bad ``frame``.
    """
    frame = _check_frame(frame)
    if hasattr(boxes, "center") and hasattr(boxes, "orientation"):
        raise TypeError("boxes: expected an iterable of Box objects, got a single Box (pass [box])")
    if isinstance(boxes, (str, bytes)) or not isinstance(boxes, Iterable):
        raise TypeError(f"boxes: expected an iterable of Box objects, got {type(boxes).__name__}")
    centers, sizes, headings = [], [], []
    for i, box in enumerate(boxes):
        name = f"boxes[{i}]"
        try:
            center, wlh, orientation = box.center, box.wlh, box.orientation
        except AttributeError:
            raise TypeError(
                f"{name}: expected a nuScenes Box (center, wlh, orientation), got {type(box).__name__}"
            ) from None
        center_arr = _real_array(center, f"{name}.center")
        if center_arr.shape not in ((3,), (2,)):
            raise ValueError(f"{name}.center: expected shape (3,) of (x, y, z), got {center_arr.shape}")
        wlh_arr = _real_array(wlh, f"{name}.wlh")
        if wlh_arr.shape not in ((3,), (2,)):
            raise ValueError(
                f"{name}.wlh: expected shape (3,) of (width, length, height), got {wlh_arr.shape}"
            )
        if (wlh_arr <= 0).any():
            raise ValueError(f"{name}.wlh: sizes must be > 0, got {wlh_arr.tolist()}")
        centers.append(center_arr[:2])
        sizes.append(wlh_arr[:2])
        headings.append(_heading_of(orientation, f"{name}.orientation"))
    if not centers:
        return np.zeros((0, 5), dtype=np.float64)
    return _plan_rows(np.array(centers), np.array(sizes), np.array(headings), frame)
