"""KITTI input: label_2 and calib files, and plan-view boxes from them.

``read_labels`` parses a label_2 file of KITTI's object benchmark into a structured
numpy array (one record per object, DontCare dropped), ``read_calib`` a calib file
(the matrices, and a :class:`planview.Camera` from P2), and ``to_boxes`` turns the
labels into plan-view boxes (x, y, yaw, length, width) with class ids, either from the
3D labels or along the paper's monocular path (2D box centre column, depth, local yaw).

Frames: KITTI's camera frame has x right, y down, z forward; the plan view has X right,
Y forward, so an object at camera (x, y, z) sits at plan (X, Y) = (x, z). Yaws go
through :func:`planview.yaw_from_kitti` (``rotation_y`` to the plan yaw, ``alpha`` to
the local yaw).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Union

import numpy as np

from . import _core

#: The label columns of KITTI's object benchmark (devkit readme), in file order; a 16th
#: column, ``score``, is present in detection results.
LABEL_COLUMNS = (
    "type",
    "truncated",
    "occluded",
    "alpha",
    "left",
    "top",
    "right",
    "bottom",
    "height",
    "width",
    "length",
    "x",
    "y",
    "z",
    "rotation_y",
)

#: The record type of :func:`read_labels`. Fields:
#:
#: * ``type`` (str): object class, e.g. ``"Car"``, ``"Pedestrian"``, ``"Cyclist"``;
#: * ``truncated`` (float): 0 (fully visible) to 1 (leaving the image);
#: * ``occluded`` (int): 0 visible, 1 partly occluded, 2 largely occluded, 3 unknown;
#: * ``alpha`` (float): observation angle in [-pi, pi], radians;
#: * ``left``, ``top``, ``right``, ``bottom`` (float): the 2D box in image 2, pixels;
#: * ``height``, ``width``, ``length`` (float): 3D box size, metres;
#: * ``x``, ``y``, ``z`` (float): 3D box bottom centre in the (rectified) camera frame, metres;
#: * ``rotation_y`` (float): yaw about the camera's y axis in [-pi, pi], radians;
#: * ``score`` (float): the 16th column of detection files, NaN when the file has 15;
#: * ``line`` (int): the 1-based line of the file the record came from.
LABEL_DTYPE = np.dtype(
    [("type", "U32"), ("truncated", "f8"), ("occluded", "i8")]
    + [(name, "f8") for name in LABEL_COLUMNS[3:]]
    + [("score", "f8"), ("line", "i8")]
)

#: The default class map: KITTI type -> class id (channel). Vehicles are 0, pedestrians 1.
#: Cyclists are dropped by default (neither a vehicle's nor a pedestrian's footprint);
#: map them with e.g. ``class_map={**DEFAULT_CLASS_MAP, "Cyclist": 1}``. Types missing
#: from the map (Cyclist, Tram, Misc, ...) are dropped.
DEFAULT_CLASS_MAP: Mapping[str, int] = {
    "Car": 0,
    "Van": 0,
    "Truck": 0,
    "Pedestrian": 1,
    "Person_sitting": 1,
}

#: The paper's range: objects more than MAX_DEPTH metres ahead or MAX_LATERAL metres to
#: either side are dropped by ``to_boxes(range_filter=True)``.
MAX_DEPTH = 64.0
MAX_LATERAL = 32.0

PathLike = Union[str, Path]


def _number(text: str, path: PathLike, lineno: int, column: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"{path}:{lineno}: column '{column}' is not a number: {text!r}") from None
    if not math.isfinite(value):
        raise ValueError(f"{path}:{lineno}: column '{column}' is not finite: {text!r}")
    return value


def read_labels(path: PathLike) -> np.ndarray:
    """Read a KITTI label_2 file into a structured array of dtype :data:`LABEL_DTYPE`.

    Every non-blank line holds 15 columns (ground truth) or 16 (detections: the 16th is
    the score; ``score`` is NaN for 15-column lines). DontCare lines are dropped; the
    ``line`` field keeps each record's line number. Fields are read as
    ``labels["x"]``, ``labels["type"]``, ... (see :data:`LABEL_DTYPE`).

    Raises OSError when the file cannot be read and ValueError, whose message starts with
    ``"<path>:<line>: "``, for a line with another column count, a number column that is
    not a finite number, or an ``occluded`` value that is not an integer.
    """
    try:
        text = Path(path).read_text()
    except UnicodeDecodeError as e:
        raise ValueError(f"{path}:1: not a text file ({e.reason})") from None
    records = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        fields = line.split()
        if not fields:
            continue
        if len(fields) not in (15, 16):
            raise ValueError(f"{path}:{lineno}: expected 15 or 16 columns, got {len(fields)}")
        names = LABEL_COLUMNS + ("score",)
        values = [_number(t, path, lineno, names[k]) for k, t in enumerate(fields[1:], start=1)]
        if fields[0] == "DontCare":
            continue
        if values[1] != int(values[1]):
            raise ValueError(f"{path}:{lineno}: column 'occluded' is not an integer: {fields[2]!r}")
        score = values[14] if len(values) == 15 else math.nan
        records.append((fields[0], values[0], int(values[1]), *values[2:14], score, lineno))
    return np.array(records, dtype=LABEL_DTYPE)


@dataclass(frozen=True)
class KittiCalib:
    """A KITTI calib file.

    matrices: every entry of the file by name (``"P0"`` ... ``"P3"``, ``"R0_rect"``,
    ``"Tr_velo_to_cam"``, ``"Tr_imu_to_velo"``); 12 numbers become a (3, 4) array, 9 a
    (3, 3) array, other counts stay flat.
    camera: a :class:`planview.Camera` from P2 (the left colour camera, image_2):
    f = P2[0, 0], cx = P2[0, 2], cy = P2[1, 2].
    baseline: P2's translation as an offset in metres, ``P2[0, 3] / f`` (about 0.06 m in
    KITTI): camera 2's optical centre lies that far to the left (-x) of camera 0's, the
    frame of the labels' locations. ``to_boxes`` does not apply it: plan positions from
    the 3D labels stay in camera 0's frame, and those of the monocular path (image-2 pixel
    columns) are in camera 2's frame, a ~6 cm lateral difference (below half a pixel of
    the paper's 0.125 m grid). Subtract ``baseline`` from X to move camera-0 positions to
    camera 2 if that matters.
    """

    matrices: dict[str, np.ndarray] = field(repr=False)
    camera: _core.Camera
    baseline: float


def read_calib(path: PathLike) -> KittiCalib:
    """Read a KITTI calib file (lines ``NAME: v1 v2 ...``) into a :class:`KittiCalib`.

    Raises OSError when the file cannot be read and ValueError starting with
    ``"<path>:<line>: "`` for a line without ``NAME:``, a value that is not a finite
    number, a P2 that is not 12 numbers, or P2[0, 0] <= 0; ValueError naming the file
    when it has no P2.
    """
    try:
        text = Path(path).read_text()
    except UnicodeDecodeError as e:
        raise ValueError(f"{path}:1: not a text file ({e.reason})") from None
    matrices: dict[str, np.ndarray] = {}
    p2_line = 0
    for lineno, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        name, sep, rest = line.partition(":")
        name = name.strip()
        if not sep or not name or " " in name:
            raise ValueError(f"{path}:{lineno}: expected 'NAME: numbers', got {line.strip()[:40]!r}")
        values = np.array([_number(t, path, lineno, name) for t in rest.split()])
        if values.size == 12:
            values = values.reshape(3, 4)
        elif values.size == 9:
            values = values.reshape(3, 3)
        if name == "P2":
            if values.shape != (3, 4):
                raise ValueError(f"{path}:{lineno}: P2 must hold 12 numbers, got {values.size}")
            if not values[0, 0] > 0:
                raise ValueError(f"{path}:{lineno}: P2[0, 0] (the focal length) must be > 0")
            p2_line = lineno
        matrices[name] = values
    if not p2_line:
        raise ValueError(f"{path}: no P2 line")
    p2 = matrices["P2"]
    f = float(p2[0, 0])
    camera = _core.Camera(f, float(p2[0, 2]), float(p2[1, 2]))
    return KittiCalib(matrices=matrices, camera=camera, baseline=float(p2[0, 3]) / f)


def to_boxes(
    labels: np.ndarray,
    camera: _core.Camera | KittiCalib | None = None,
    method: str = "3d",
    class_map: Mapping[str, int] | None = None,
    range_filter: bool = True,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Plan-view boxes and class ids from labels read by :func:`read_labels`.

    method "3d" (the default) uses the 3D labels: x = location x, y = location z,
    yaw = yaw_from_kitti(rotation_y), length and width from the label.
    method "monocular" is the paper's path, via :func:`planview.boxes_from_detections`:
    image column u = (left + right) / 2 (the 2D box centre), depth = z, local yaw =
    yaw_from_kitti(alpha), so x = z (u - cx) / f, y = z and yaw = compose_yaw(local yaw,
    u - cx, f); it needs ``camera`` (a Camera or a KittiCalib). See :class:`KittiCalib`
    for P2's 6 cm translation, applied by neither method.

    class_map maps KITTI types to class ids (default :data:`DEFAULT_CLASS_MAP`); other
    types are dropped. range_filter drops objects with depth z > 64 m or |x| > 32 m (x the
    plan X of the chosen method; the paper's range) and objects with z <= 0 (behind the
    camera).

    Returns (boxes, classes, kept): boxes (N, 5) float64, classes (N,) int32, and kept
    (N,) int64, the indices into ``labels`` of the objects kept, in label order.
    Raises ValueError for an unknown method, a missing camera, or a kept object whose
    length, width or depth (monocular) is not > 0 (naming its line).
    """
    if method not in ("3d", "monocular"):
        raise ValueError(f"method: expected '3d' or 'monocular', got {method!r}")
    labels = np.asarray(labels)
    if labels.dtype != LABEL_DTYPE:
        raise TypeError("labels: expected the structured array returned by read_labels")
    labels = labels.reshape(-1)
    if isinstance(camera, KittiCalib):
        camera = camera.camera
    if method == "monocular" and camera is None:
        raise ValueError("camera: the monocular method needs a Camera (or the frame's KittiCalib)")
    class_map = DEFAULT_CLASS_MAP if class_map is None else class_map
    mapped = np.array([t in class_map for t in labels["type"]], bool)
    idx = np.flatnonzero(mapped).astype(np.int64)
    sel = labels[idx]
    for r in sel:
        if not (r["length"] > 0 and r["width"] > 0):
            raise ValueError(
                f"labels: object of line {r['line']} ({r['type']}) has a length or width not > 0"
            )
    if method == "3d":
        boxes = np.stack(
            [sel["x"], sel["z"], _core.yaw_from_kitti(sel["rotation_y"]), sel["length"], sel["width"]], axis=1
        ).reshape(-1, 5)
    else:
        assert camera is not None
        if range_filter:
            ahead = sel["z"] > 0
            idx, sel = idx[ahead], sel[ahead]
        for r in sel:
            if not r["z"] > 0:
                raise ValueError(f"labels: object of line {r['line']} ({r['type']}): depth z not > 0")
        u = (sel["left"] + sel["right"]) / 2
        boxes = _core.boxes_from_detections(
            camera, u, sel["z"], _core.yaw_from_kitti(sel["alpha"]), sel["length"], sel["width"]
        ).reshape(-1, 5)
    if range_filter:
        keep = (boxes[:, 1] > 0) & (boxes[:, 1] <= MAX_DEPTH) & (np.abs(boxes[:, 0]) <= MAX_LATERAL)
        idx, sel, boxes = idx[keep], sel[keep], boxes[keep]
    classes = np.array([class_map[t] for t in sel["type"]], np.int32)
    return np.ascontiguousarray(boxes, np.float64), classes, idx
