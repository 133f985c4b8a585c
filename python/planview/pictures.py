"""Pictures of plan views: channels to RGB, PNG files, and a front view beside the plan view."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Union

import numpy as np
import numpy.typing as npt

from ._png import write_png

#: Colours of channels 0, 1, 2 (the paper's figure style): vehicles green, pedestrians blue, the ego red.
DEFAULT_PALETTE = np.array([[40, 200, 60], [60, 110, 255], [230, 40, 40]], np.uint8)
#: The colour of every channel from 3 on by default (map layers): grey.
MAP_GREY = np.array([150, 150, 150], np.uint8)
#: The default background: a dark grey.
BACKGROUND = np.array([24, 24, 24], np.uint8)

#: Colours by channel name, used by :meth:`planview.PlanView.colorize` (a channel shared by several
#: classes, "pedestrian/cyclist", takes its first name's colour).
NAMED_COLOURS: dict[str, tuple[int, int, int]] = {
    "vehicle": (40, 200, 60),
    "pedestrian": (60, 110, 255),
    "cyclist": (255, 170, 30),
    "ego": (230, 40, 40),
    "drivable_area": (70, 72, 82),
    "map": (150, 150, 150),
    "crosswalk": (190, 190, 200),
    "lane_boundary": (235, 215, 80),
    "lane_centerline": (140, 110, 190),
    "history": (255, 110, 210),
}
#: Colours of class channels whose names are not in :data:`NAMED_COLOURS`, in turn.
CLASS_COLOURS = ((40, 200, 60), (60, 110, 255), (255, 170, 30), (0, 200, 200), (200, 60, 200), (160, 120, 60))
#: Colours of layer channels whose names are not in :data:`NAMED_COLOURS`, in turn.
LAYER_COLOURS = ((90, 90, 100), (150, 150, 150), (120, 150, 120), (160, 130, 100), (110, 130, 170))

PathLike = Union[str, "os.PathLike[str]"]


def _palette(palette: npt.ArrayLike | None, channels: int) -> np.ndarray:
    if palette is None:
        rows = [DEFAULT_PALETTE[c] if c < len(DEFAULT_PALETTE) else MAP_GREY for c in range(channels)]
        return np.array(rows, np.float64).reshape(channels, 3)
    pal = np.asarray(palette)
    if pal.ndim != 2 or pal.shape[1] != 3 or pal.shape[0] < channels:
        raise ValueError(f"palette: expected shape (K, 3) with K >= {channels} channels, got {pal.shape}")
    if not np.issubdtype(pal.dtype, np.number) or not ((pal >= 0) & (pal <= 255)).all():
        raise ValueError("palette: colours must be numbers in [0, 255]")
    return pal[:channels].astype(np.float64)


def colorize(
    img: npt.ArrayLike,
    palette: npt.ArrayLike | None = None,
    background: npt.ArrayLike = BACKGROUND,
    order: Sequence[int] | None = None,
) -> np.ndarray:
    """A (C, H, W) plan view as an (H, W, 3) uint8 RGB picture.

    Channel c is painted in palette[c] over the background, channel 0 first, so later channels lie on
    top. Values are coverages: each is clipped to [0, 1] (NaN counts as 0) and blends
    rgb = (1 - a) rgb + a colour, so binary images (uint8 0/1, bool) paint solid colours and
    coverage images blend. The blend runs in float64 and is rounded to the nearest integer once at
    the end (halves to even).

    palette: (K, 3) colours in [0, 255] with K >= C; the default (:data:`DEFAULT_PALETTE`) paints
    channel 0 (vehicles) green, 1 (pedestrians) blue, 2 (the ego) red and every channel from 3 on
    (map layers) in :data:`MAP_GREY`. background: an RGB colour, :data:`BACKGROUND` by default.
    order: the channels to paint, first (bottom) to last (top); default 0, 1, ..., C - 1. Channels
    left out are not painted. :meth:`planview.PlanView.colorize` uses it to paint map layers under
    the objects whatever their channel index.
    Raises ValueError for an image that is not 3-D or not numeric, or a bad palette, background or
    order.
    """
    arr = np.asarray(img)
    if arr.ndim != 3:
        raise ValueError(f"img: expected shape (C, H, W), got {arr.shape}")
    if not (np.issubdtype(arr.dtype, np.number) or arr.dtype == np.bool_):
        raise ValueError(f"img: expected a numeric or bool array, got dtype {arr.dtype}")
    bg = np.asarray(background, np.float64)
    if bg.shape != (3,) or not ((bg >= 0) & (bg <= 255)).all():
        raise ValueError("background: expected an RGB colour of three numbers in [0, 255]")
    pal = _palette(palette, arr.shape[0])
    channels = range(arr.shape[0]) if order is None else _order(order, arr.shape[0])
    rgb = np.empty((arr.shape[1] * arr.shape[2], 3), np.float64)
    rgb[...] = bg
    for c in channels:
        # Only the pixels the channel touches: elsewhere a = 0 leaves rgb exactly as it is.
        plane = arr[c].reshape(-1)
        touched = np.flatnonzero(plane > 0)  # NaN and values <= 0 blend nothing
        if touched.size == 0:
            continue
        a = np.minimum(plane[touched].astype(np.float64), 1.0)[:, None]
        rgb[touched] = (1.0 - a) * rgb[touched] + a * pal[c]
    return np.rint(rgb).astype(np.uint8).reshape(arr.shape[1], arr.shape[2], 3)


def _order(order: Sequence[int], channels: int) -> list[int]:
    if isinstance(order, (str, bytes)):
        raise TypeError("order: expected a sequence of channel indices")
    out = []
    for c in order:
        if isinstance(c, (bool, np.bool_)) or not isinstance(c, (int, np.integer)):
            raise TypeError(f"order: expected channel indices, got {c!r}")
        if not 0 <= c < channels:
            raise ValueError(f"order: channel {c} is outside [0, {channels})")
        out.append(int(c))
    if len(set(out)) != len(out):
        raise ValueError("order: a channel appears twice")
    return out


def save_png(path: PathLike, rgb: npt.ArrayLike) -> None:
    """Write an (H, W, 3) uint8 RGB image to ``path`` as a PNG: with Pillow when it is installed,
    otherwise with planview's own writer. Written to a temporary file beside ``path`` and renamed,
    so a failure leaves no half-written file. Raises ValueError for another shape or dtype."""
    arr = np.asarray(rgb)
    if arr.dtype != np.uint8 or arr.ndim != 3 or arr.shape[2] != 3:
        raise ValueError(f"rgb: expected an (H, W, 3) uint8 array, got {arr.shape} {arr.dtype}")
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")  # the name write_png uses too
    try:
        try:
            from PIL import Image
        except ImportError:
            write_png(path, arr)
        else:
            Image.fromarray(np.ascontiguousarray(arr), "RGB").save(tmp, format="PNG")
            tmp.replace(path)
    finally:
        if tmp.is_file():
            tmp.unlink()


def _resize_nearest(img: np.ndarray, height: int) -> np.ndarray:
    h, w = img.shape[:2]
    width = max(1, round(w * height / h))
    rows = ((2 * np.arange(height) + 1) * h) // (2 * height)  # floor((r + 1/2) h / height), exact
    cols = ((2 * np.arange(width) + 1) * w) // (2 * width)
    return img[rows[:, None], cols[None, :]]


def side_by_side(front_rgb: npt.ArrayLike, plan_rgb: npt.ArrayLike) -> np.ndarray:
    """The front-view image on the left and the plan view on the right, as one (H, W1 + W2, 3) uint8 image.

    H is the front image's height: the plan view is resized to it by nearest neighbour, keeping its
    aspect ratio (width round(W * H / H_plan), at least 1). Output pixel (r, c) of the resized plan
    view takes source pixel (floor((r + 1/2) H_plan / H), floor((c + 1/2) W_plan / W2)), the source
    pixel under the output pixel's centre. Raises ValueError unless both are (H, W, 3) uint8 arrays.
    """
    front, plan = np.asarray(front_rgb), np.asarray(plan_rgb)
    for name, a in (("front_rgb", front), ("plan_rgb", plan)):
        if a.dtype != np.uint8 or a.ndim != 3 or a.shape[2] != 3 or a.shape[0] < 1 or a.shape[1] < 1:
            raise ValueError(f"{name}: expected an (H, W, 3) uint8 array, got {a.shape} {a.dtype}")
    if plan.shape[0] != front.shape[0]:
        plan = _resize_nearest(plan, front.shape[0])
    return np.concatenate([front, plan], axis=1)
