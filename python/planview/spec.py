"""Scene specs: everything a data loader needs to turn samples into plan views, in one picklable object.

A :class:`PlanView` holds the grid, the class-to-channel map, the view (direction of travel or north
up), whether the ego's own box gets a channel, the rendering mode and the output dtype. Calling it on a
sample (a dict with "boxes" and "classes") renders that sample; :meth:`PlanView.render_batch` renders a
list of samples in one call to the C++ batch renderer.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, Literal, cast

import numpy as np
import numpy.typing as npt

from ._core import PlanGrid, render, render_batch
from .views import ego_box, rotate_boxes, world_to_ego

__all__ = ["SPEC_VERSION", "PlanView"]

#: The version written by :meth:`PlanView.to_dict` and the only one :meth:`PlanView.from_dict` reads.
SPEC_VERSION = 1

_VIEWS = ("travel", "north")
_MODES = ("binary", "coverage")
_COMBINES = ("sum", "max")
_DTYPES = ("uint8", "bool", "float32", "float64")
_DICT_KEYS = ("version", "grid", "classes", "view", "ego_marker", "mode", "combine", "dtype")
_GRID_KEYS = ("size", "x_range", "y_range")

View = Literal["travel", "north"]
Mode = Literal["binary", "coverage"]
Combine = Literal["sum", "max"]


def _default_classes() -> dict[str, int]:
    return {"vehicle": 0, "pedestrian": 1}


def _choice(value: object, name: str, choices: Sequence[str]) -> str:
    if not isinstance(value, str) or value not in choices:
        options = " or ".join(repr(c) for c in choices)
        raise ValueError(f"{name}: expected {options}, got {value!r}")
    return value


class PlanView:
    """A scene spec: how samples become (C, H, W) plan views.

    grid: the :class:`~planview.PlanGrid` (default the paper's 512 x 512 px over X in [-32, 32),
    Y in [0, 64): the ego at the bottom centre; ``PlanGrid(x_range=(-32, 32), y_range=(-32, 32))``
    puts it at the centre, which suits the north-up view).
    classes: class name -> channel; the channels must be exactly 0, 1, ..., K - 1 (several names may
    share a channel, e.g. {"car": 0, "truck": 0, "pedestrian": 1}). A sample's classes may be these
    names or the channel indices themselves.
    view: "travel" (boxes are in the ego frame, drawn as given) or "north" (boxes are rotated about
    the ego by the sample's "ego_heading", counter-clockwise, so that the world's +Y points up; see
    :mod:`planview.views`).
    ego_marker: when True, the ego's own box (:func:`~planview.views.ego_box`, 4.5 m x 1.9 m at the
    origin heading +Y, turned with the view) is drawn in an extra channel K named "ego".
    mode, combine: as in :func:`planview.render` ("binary" or "coverage"; "sum" or "max").
    dtype: the output element type: float32 (default), float64, uint8 or bool (binary mode only).

    The spec is picklable (DataLoader workers started by spawn receive it), compares equal by value
    and round-trips through :meth:`to_dict` / :meth:`from_dict` (JSON-compatible). Raises ValueError
    or TypeError naming the argument for bad values.
    """

    __slots__ = ("_grid", "_classes", "_view", "_ego_marker", "_mode", "_combine", "_dtype", "_num_classes")

    def __init__(
        self,
        grid: PlanGrid | None = None,
        classes: Mapping[str, int] | None = None,
        view: View = "travel",
        ego_marker: bool = False,
        mode: Mode = "binary",
        dtype: npt.DTypeLike = np.float32,
        combine: Combine = "sum",
    ) -> None:
        """See the class docstring."""
        if grid is None:
            grid = PlanGrid()
        if not isinstance(grid, PlanGrid):
            raise TypeError(f"grid: expected a planview.PlanGrid, got {type(grid).__name__}")
        if classes is None:
            classes = _default_classes()
        if not isinstance(classes, Mapping):
            raise TypeError(
                f"classes: expected a mapping of class name to channel, got {type(classes).__name__}"
            )
        cmap: dict[str, int] = {}
        for name, channel in classes.items():
            if not isinstance(name, str):
                raise TypeError(f"classes: names must be str, got {name!r}")
            if isinstance(channel, (bool, np.bool_)) or not isinstance(channel, (int, np.integer)):
                raise TypeError(f"classes: channel of {name!r} must be an int, got {channel!r}")
            cmap[name] = int(channel)
        if not cmap:
            raise ValueError("classes: expected at least one class")
        used = sorted(set(cmap.values()))
        if used != list(range(len(used))):
            raise ValueError(f"classes: channels must be exactly 0, 1, ..., K - 1, got {used}")
        if not isinstance(ego_marker, (bool, np.bool_)):
            raise TypeError(f"ego_marker: expected a bool, got {ego_marker!r}")
        self._view = _choice(view, "view", _VIEWS)
        self._mode = _choice(mode, "mode", _MODES)
        self._combine = _choice(combine, "combine", _COMBINES)
        try:
            dt = np.dtype(dtype)
        except TypeError:
            raise TypeError(f"dtype: not a numpy dtype: {dtype!r}") from None
        if dt.name not in _DTYPES:
            raise ValueError(f"dtype: expected one of {', '.join(_DTYPES)}, got {dt.name}")
        if dt == np.bool_ and self._mode == "coverage":
            raise ValueError(
                "dtype: bool cannot hold coverages (mode='coverage'); use float32, float64 or uint8"
            )
        self._grid = grid
        self._classes = cmap
        self._ego_marker = bool(ego_marker)
        self._dtype = dt
        self._num_classes = len(used)

    # --- properties -----------------------------------------------------------------------------

    @property
    def grid(self) -> PlanGrid:
        """The grid."""
        return self._grid

    @property
    def classes(self) -> dict[str, int]:
        """The class-to-channel map (a copy)."""
        return dict(self._classes)

    @property
    def view(self) -> str:
        """The view: "travel" or "north"."""
        return self._view

    @property
    def ego_marker(self) -> bool:
        """Whether the ego's box is drawn, in the last channel."""
        return self._ego_marker

    @property
    def mode(self) -> str:
        """The mode: "binary" or "coverage"."""
        return self._mode

    @property
    def combine(self) -> str:
        """The combine, "sum" or "max" (how boxes of one channel combine in coverage mode)."""
        return self._combine

    @property
    def dtype(self) -> np.dtype[Any]:
        """The output dtype."""
        return self._dtype

    @property
    def num_channels(self) -> int:
        """C: the number of class channels, plus one for the ego when ego_marker is True."""
        return self._num_classes + int(self._ego_marker)

    @property
    def channel_names(self) -> list[str]:
        """A name per channel: the class names of each channel joined by "/", then "ego" if marked."""
        names = ["/".join(n for n, c in self._classes.items() if c == k) for k in range(self._num_classes)]
        return names + ["ego"] if self._ego_marker else names

    @property
    def shape(self) -> tuple[int, int, int]:
        """(C, H, W) of one rendered sample."""
        h, w = self._grid.size
        return (self.num_channels, h, w)

    # --- serialization --------------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        """A JSON-compatible dict of the spec (plain str, int, float, bool, lists and dicts), with a
        "version" field; :meth:`from_dict` reads it back."""
        return {
            "version": SPEC_VERSION,
            "grid": {
                "size": list(self._grid.size),
                "x_range": list(self._grid.x_range),
                "y_range": list(self._grid.y_range),
            },
            "classes": dict(self._classes),
            "view": self._view,
            "ego_marker": self._ego_marker,
            "mode": self._mode,
            "combine": self._combine,
            "dtype": self._dtype.name,
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> PlanView:
        """The spec described by ``d`` (as written by :meth:`to_dict`).

        "version" is required and must be :data:`SPEC_VERSION`; the other keys are optional and take
        the constructor's defaults. Raises ValueError for unknown keys (at the top level or in
        "grid"), a missing or unsupported version, and bad values (TypeError for wrong types).
        """
        if not isinstance(d, Mapping):
            raise TypeError(f"d: expected a dict, got {type(d).__name__}")
        unknown = [k for k in d if k not in _DICT_KEYS]
        if unknown:
            raise ValueError(f"d: unknown key(s) {unknown}; expected some of {list(_DICT_KEYS)}")
        if "version" not in d:
            raise ValueError("d: missing 'version'")
        version = d["version"]
        if isinstance(version, bool) or version != SPEC_VERSION:
            raise ValueError(
                f"version: unsupported spec version {version!r} (this planview reads {SPEC_VERSION})"
            )
        kwargs: dict[str, Any] = {}
        if "grid" in d:
            g = d["grid"]
            if not isinstance(g, Mapping):
                raise TypeError(f"grid: expected a dict with {list(_GRID_KEYS)}, got {type(g).__name__}")
            unknown = [k for k in g if k not in _GRID_KEYS]
            if unknown:
                raise ValueError(f"grid: unknown key(s) {unknown}; expected some of {list(_GRID_KEYS)}")
            gargs = {k: tuple(g[k]) for k in _GRID_KEYS if k in g}
            kwargs["grid"] = PlanGrid(**gargs)
        for key in ("classes", "view", "ego_marker", "mode", "combine", "dtype"):
            if key in d:
                kwargs[key] = d[key]
        return cls(**kwargs)

    def __reduce__(self) -> tuple[Any, tuple[dict[str, Any]]]:
        """Pickles as its :meth:`to_dict`."""
        return (_from_dict, (self.to_dict(),))

    def __eq__(self, other: object) -> bool:
        """Specs are equal when their :meth:`to_dict` are."""
        if not isinstance(other, PlanView):
            return NotImplemented
        return self.to_dict() == other.to_dict()

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        """The constructor call that makes this spec."""
        return (
            f"PlanView(grid={self._grid!r}, classes={self._classes!r}, view={self._view!r}, "
            f"ego_marker={self._ego_marker!r}, mode={self._mode!r}, dtype=np.{self._dtype.name}, "
            f"combine={self._combine!r})"
        )

    # --- rendering ------------------------------------------------------------------------------

    def prepare(
        self, sample: Mapping[str, Any], name: str = "sample"
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
        """The boxes, in the view's frame, and their channels that rendering ``sample`` draws.

        Returns ((M, 5) float64 boxes, (M,) int64 channels), the ego's box last when ego_marker is
        set. Steps: world-frame boxes are taken to the ego frame when the sample has "ego_pose"
        (:func:`~planview.views.world_to_ego`); class names become channels; the ego's box is
        appended; in the north view everything is rotated by the heading
        (:func:`~planview.views.rotate_boxes`). ``name`` prefixes error messages. Raises ValueError
        or TypeError naming the key for malformed samples.
        """
        if not isinstance(sample, Mapping):
            raise TypeError(
                f"{name}: expected a dict with 'boxes' and 'classes', got {type(sample).__name__}"
            )
        for key in ("boxes", "classes"):
            if key not in sample:
                raise ValueError(f"{name}: missing key {key!r}")
        where = f"{name}['boxes']"
        try:
            boxes = np.array(sample["boxes"], dtype=np.float64)
        except (TypeError, ValueError):
            raise TypeError(f"{where}: expected an (N, 5) array of numbers") from None
        if boxes.ndim == 1 and boxes.shape[0] == 0:
            boxes = boxes.reshape(0, 5)
        if boxes.ndim != 2 or boxes.shape[1] != 5:
            raise ValueError(
                f"{where}: expected shape (N, 5) of (x, y, yaw, length, width), got {boxes.shape}"
            )
        bad = ~np.isfinite(boxes).all(axis=1)
        if bad.any():
            raise ValueError(f"{where}: row {int(np.argmax(bad))} is not finite")
        bad = ~((boxes[:, 3] > 0) & (boxes[:, 4] > 0))
        if bad.any():
            raise ValueError(f"{where}: row {int(np.argmax(bad))}: length and width must be > 0")
        channels = self._channels(sample["classes"], len(boxes), f"{name}['classes']")

        pose = sample.get("ego_pose")
        if pose is not None:
            pose_xyz = self._pose(pose, f"{name}['ego_pose']")
            boxes = world_to_ego(boxes, pose_xyz)
        if self._ego_marker:
            boxes = np.concatenate([boxes, ego_box()])
            channels = np.concatenate([channels, np.array([self._num_classes], np.int64)])
        if self._view == "north":
            boxes = rotate_boxes(boxes, self._heading(sample, name))
        return boxes, channels

    def __call__(self, sample: Mapping[str, Any], out: npt.NDArray[Any] | None = None) -> npt.NDArray[Any]:
        """Render one sample to a (C, H, W) array of the spec's dtype, or into ``out``.

        sample: a dict with "boxes" ((N, 5) of x, y, yaw, length, width; N may be 0), "classes" (N
        names of the class map or channel indices), optionally "ego_pose" ((x, y, psi): the boxes are
        in the world frame and are taken to the ego frame first) and "ego_heading" (psi, radians
        counter-clockwise from the world's +Y, used by the north view; it defaults to the pose's psi).
        Other keys are ignored. out: a C-contiguous writable (C, H, W) array of the spec's dtype (a
        torch tensor's .numpy() view works), returned.
        """
        boxes, channels = self.prepare(sample)
        return render(
            boxes,
            channels,
            self._grid,
            self.num_channels,
            self._dtype,
            out,
            mode=cast(Mode, self._mode),
            combine=cast(Combine, self._combine),
        )

    def render_batch(
        self, samples: Sequence[Mapping[str, Any]], out: npt.NDArray[Any] | None = None, threads: int = 0
    ) -> npt.NDArray[Any]:
        """Render a list of samples into a (B, C, H, W) array of the spec's dtype, or into ``out``.

        Frame b equals ``self(samples[b])``. All samples go to one :func:`planview.render_batch`
        call (their boxes concatenated, with a frame index, in the spec's mode and combine), on
        ``threads`` threads (0 = all cores) with the GIL released. An empty list gives
        a (0, C, H, W) array. Errors name the sample and the key (``samples[3]['classes']: ...``);
        nothing is written when a sample is malformed.
        """
        if isinstance(samples, Mapping) or not isinstance(samples, Sequence):
            raise TypeError(f"samples: expected a list of sample dicts, got {type(samples).__name__}")
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 0:
            raise ValueError(f"threads: expected an int >= 0, got {threads!r}")
        prepared = [self.prepare(s, f"samples[{i}]") for i, s in enumerate(samples)]
        b = len(prepared)
        shape = (b, *self.shape)
        if out is not None:
            if not isinstance(out, np.ndarray):
                raise TypeError(f"out: expected a numpy array, got {type(out).__name__}")
            if out.shape != shape:
                raise ValueError(f"out: expected shape {shape}, got {out.shape}")
            if out.dtype != self._dtype:
                raise TypeError(f"out: expected dtype {self._dtype.name}, got {out.dtype.name}")
        if b == 0:
            return out if out is not None else np.zeros(shape, self._dtype)
        counts = [len(p[0]) for p in prepared]
        boxes = np.concatenate([p[0] for p in prepared])
        channels = np.concatenate([p[1] for p in prepared])
        frame_index = np.repeat(np.arange(b, dtype=np.int64), counts)
        return render_batch(
            boxes,
            channels,
            frame_index,
            b,
            self._grid,
            self.num_channels,
            self._dtype,
            out,
            int(threads),
            mode=cast(Mode, self._mode),
            combine=cast(Combine, self._combine),
        )

    # --- helpers --------------------------------------------------------------------------------

    def _channels(self, classes: object, n: int, where: str) -> npt.NDArray[np.int64]:
        if isinstance(classes, (str, bytes)):
            raise TypeError(
                f"{where}: expected a sequence of {n} class names or channel indices, got a string"
            )
        items: list[Any]
        if isinstance(classes, np.ndarray):
            if classes.ndim != 1 or classes.shape[0] != n:
                raise ValueError(f"{where}: expected {n} classes (one per box), got shape {classes.shape}")
            if np.issubdtype(classes.dtype, np.integer):
                return self._check_channels(classes.astype(np.int64), where)
            items = classes.tolist()
        else:
            try:
                items = list(cast(Sequence[Any], classes))
            except TypeError:
                raise TypeError(
                    f"{where}: expected a sequence of {n} class names or channel indices"
                ) from None
            if len(items) != n:
                raise ValueError(f"{where}: expected {n} classes (one per box), got {len(items)}")
        values: list[int] = []
        for i, c in enumerate(items):
            if isinstance(c, str):
                if c not in self._classes:
                    raise ValueError(f"{where}: unknown class {c!r} at {i}; known: {sorted(self._classes)}")
                values.append(self._classes[c])
            elif isinstance(c, (int, np.integer)) and not isinstance(c, (bool, np.bool_)):
                values.append(int(c))
            else:
                raise TypeError(f"{where}: element {i} is {c!r}, expected a class name or a channel index")
        return self._check_channels(np.array(values, np.int64).reshape(n), where)

    def _check_channels(self, channels: npt.NDArray[np.int64], where: str) -> npt.NDArray[np.int64]:
        bad = (channels < 0) | (channels >= self._num_classes)
        if bad.any():
            i = int(np.argmax(bad))
            raise ValueError(
                f"{where}: channel {int(channels[i])} at {i} is outside [0, {self._num_classes})"
            )
        return channels

    @staticmethod
    def _pose(pose: object, where: str) -> tuple[float, float, float]:
        try:
            arr = np.array(pose, dtype=np.float64)
        except (TypeError, ValueError):
            raise TypeError(f"{where}: expected (x, y, psi) numbers") from None
        if arr.shape != (3,):
            raise ValueError(f"{where}: expected (x, y, psi), got shape {arr.shape}")
        if not np.isfinite(arr).all():
            raise ValueError(f"{where}: must be finite")
        return (float(arr[0]), float(arr[1]), float(arr[2]))

    @staticmethod
    def _heading(sample: Mapping[str, Any], name: str) -> float:
        heading: float | None = None
        if sample.get("ego_heading") is not None:
            where = f"{name}['ego_heading']"
            value = sample["ego_heading"]
            try:
                arr = np.asarray(value, dtype=np.float64)
            except (TypeError, ValueError):
                raise TypeError(f"{where}: expected a number (radians), got {value!r}") from None
            if arr.size != 1:
                raise ValueError(f"{where}: expected one number (radians), got shape {arr.shape}")
            heading = float(arr.reshape(()))
            if not math.isfinite(heading):
                raise ValueError(f"{where}: must be finite")
        pose = sample.get("ego_pose")
        if pose is not None:
            psi = PlanView._pose(pose, f"{name}['ego_pose']")[2]
            if heading is None:
                return psi
            diff = math.remainder(heading - psi, 2 * math.pi)
            if abs(diff) > 1e-9:
                raise ValueError(
                    f"{name}['ego_heading']: {heading} disagrees with ego_pose's heading {psi} "
                    "(give one, or the same angle)"
                )
        if heading is None:
            raise ValueError(f"{name}: view='north' needs 'ego_heading' (or 'ego_pose') in every sample")
        return heading


def _from_dict(d: Mapping[str, Any]) -> PlanView:
    """Unpickling: :meth:`PlanView.from_dict`."""
    return PlanView.from_dict(d)
