"""Scene specs: everything a data loader needs to turn samples into plan views, in one picklable object.

A :class:`PlanView` holds the grid, the class-to-channel map, the view (direction of travel or north
up), whether the ego's own box gets a channel, the map and history layers, the rendering mode and the
output dtype. Calling it on a sample (a dict with "boxes" and "classes", optionally "values",
"history", "map_polylines" and "map_polygons") renders that sample; :meth:`PlanView.render_batch`
renders a list of samples, in one call to the C++ batch renderer where it can.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, Literal, cast

import numpy as np
import numpy.typing as npt

from ._core import PlanGrid, render, render_batch, render_history, render_polygons, render_polylines
from .views import ego_box, rotate_boxes, world_points_to_ego, world_to_ego

__all__ = ["SPEC_VERSION", "PlanView"]

#: The version written by :meth:`PlanView.to_dict` and the only one :meth:`PlanView.from_dict` reads.
SPEC_VERSION = 1

_VIEWS = ("travel", "north")
_MODES = ("binary", "coverage")
_COMBINES = ("sum", "max", "overwrite")
_DTYPES = ("uint8", "bool", "float32", "float64")
_LAYERS = ("map_polygons", "map_polylines", "history")
_DICT_KEYS = ("version", "grid", "classes", "view", "ego_marker", "mode", "combine", "dtype", *_LAYERS)
_GRID_KEYS = ("size", "x_range", "y_range", "ego_heading")
#: Per layer: its options and their defaults ("channel" is the name of the layer's channel).
_LAYER_OPTIONS: dict[str, dict[str, Any]] = {
    "map_polygons": {"channel": "map"},
    "map_polylines": {"channel": "map", "thickness": 0.3},
    "history": {"channel": "history", "thickness": 0.5, "fade": True},
}

View = Literal["travel", "north"]
Mode = Literal["binary", "coverage"]
Combine = Literal["sum", "max", "overwrite"]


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
    view: "travel" (boxes are in the ego frame, drawn as given) or "north" (boxes are turned about
    the ego by the sample's "ego_heading", counter-clockwise, so that the world's +Y points up: the
    sample is drawn on the grid with ``ego_heading`` set to that heading, plus the grid's own
    ego_heading; see :mod:`planview.views`).
    ego_marker: when True, the ego's own box (:func:`~planview.views.ego_box`, 4.5 m x 1.9 m at the
    origin heading +Y, turned with the view) is drawn in an extra channel K named "ego".
    mode, combine: as in :func:`planview.render` ("binary" or "coverage"; "sum" or "max"; with
    per-box values, binary mode only, "overwrite" or otherwise max).
    dtype: the output element type: float32 (default), float64, uint8 or bool (binary mode only).
    map_polygons, map_polylines, history: the layers, None (off, the default), True (on with the
    defaults) or a dict of options: "channel" (the name of the layer's channel; default "map" for
    both map layers, which then share one channel, and "history"), "thickness" (metres, > 0: default
    0.3 for map_polylines, 0.5 for history) and, for history, "fade" (default True: older poses
    drawn fainter, (i + 1) / T; needs a float dtype in binary mode). Each distinct layer channel
    name adds a channel after the classes and the ego, in the order map_polygons, map_polylines,
    history; a name may not be a class name or "ego".

    Optional sample keys (see :meth:`__call__`): "values" (N,) per-box values, drawn instead of 1
    (:func:`planview.render`'s ``values``, binary mode); "map_polygons" and "map_polylines", lists of
    (M_i, 2) arrays of (X, Y) vertices (:func:`planview.render_polygons`,
    :func:`planview.render_polylines`); "history", (T, 2) or (T, 3) past ego poses, oldest first
    (:func:`planview.render_history`). All are in the ego frame, or in the world frame when the
    sample has "ego_pose", and are turned with the view like the boxes. A layer's key is ignored
    when the spec does not have that layer.

    The spec is picklable (DataLoader workers started by spawn receive it), compares equal by value
    and round-trips through :meth:`to_dict` / :meth:`from_dict` (JSON-compatible). Raises ValueError
    or TypeError naming the argument for bad values.
    """

    __slots__ = (
        "_grid",
        "_classes",
        "_view",
        "_ego_marker",
        "_mode",
        "_combine",
        "_dtype",
        "_num_classes",
        "_layers",
        "_layer_channels",
    )

    def __init__(
        self,
        grid: PlanGrid | None = None,
        classes: Mapping[str, int] | None = None,
        view: View = "travel",
        ego_marker: bool = False,
        mode: Mode = "binary",
        dtype: npt.DTypeLike = np.float32,
        combine: Combine = "sum",
        map_polygons: Mapping[str, Any] | bool | None = None,
        map_polylines: Mapping[str, Any] | bool | None = None,
        history: Mapping[str, Any] | bool | None = None,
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
        if self._combine == "overwrite" and self._mode == "coverage":
            raise ValueError("combine: 'overwrite' is for per-box values, which need mode='binary'")
        self._grid = grid
        self._classes = cmap
        self._ego_marker = bool(ego_marker)
        self._dtype = dt
        self._num_classes = len(used)
        given = {"map_polygons": map_polygons, "map_polylines": map_polylines, "history": history}
        self._layers: dict[str, dict[str, Any]] = {}
        self._layer_channels: dict[str, int] = {}
        for layer in _LAYERS:
            cfg = _layer_config(layer, given[layer])
            if cfg is None:
                continue
            name = cfg["channel"]
            if name in cmap or name == "ego":
                raise ValueError(
                    f"{layer}: channel {name!r} is a class name or 'ego'; give the layer its own name"
                )
            if layer == "history" and cfg["fade"] and self._mode == "binary" and dt.kind not in "f":
                raise ValueError(
                    f"history: fade=True needs a float dtype in binary mode, got {dt.name} (or fade=False)"
                )
            if name not in self._layer_channels:
                self._layer_channels[name] = (
                    self._num_classes + int(self._ego_marker) + len(self._layer_channels)
                )
            self._layers[layer] = cfg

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
    def layers(self) -> dict[str, dict[str, Any]]:
        """The layers that are on, each with its options (copies): {"history": {"channel": ...}, ...}."""
        return {k: dict(v) for k, v in self._layers.items()}

    @property
    def num_channels(self) -> int:
        """C: the class channels, one for the ego when ego_marker is True, one per layer channel."""
        return self._num_classes + int(self._ego_marker) + len(self._layer_channels)

    @property
    def channel_names(self) -> list[str]:
        """A name per channel: the class names of each channel joined by "/", then "ego" if marked,
        then the layer channels' names."""
        names = ["/".join(n for n, c in self._classes.items() if c == k) for k in range(self._num_classes)]
        if self._ego_marker:
            names.append("ego")
        return names + list(self._layer_channels)

    @property
    def shape(self) -> tuple[int, int, int]:
        """(C, H, W) of one rendered sample."""
        h, w = self._grid.size
        return (self.num_channels, h, w)

    # --- serialization --------------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        """A JSON-compatible dict of the spec (plain str, int, float, bool, lists and dicts), with a
        "version" field; :meth:`from_dict` reads it back. The grid's "ego_heading" and the layers
        appear only when set."""
        grid: dict[str, Any] = {
            "size": list(self._grid.size),
            "x_range": list(self._grid.x_range),
            "y_range": list(self._grid.y_range),
        }
        if self._grid.ego_heading != 0:
            grid["ego_heading"] = self._grid.ego_heading
        d: dict[str, Any] = {
            "version": SPEC_VERSION,
            "grid": grid,
            "classes": dict(self._classes),
            "view": self._view,
            "ego_marker": self._ego_marker,
            "mode": self._mode,
            "combine": self._combine,
            "dtype": self._dtype.name,
        }
        for layer, cfg in self._layers.items():
            d[layer] = dict(cfg)
        return d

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
            gargs = {k: tuple(g[k]) for k in _GRID_KEYS if k in g and k != "ego_heading"}
            kwargs["grid"] = PlanGrid(**gargs, ego_heading=g.get("ego_heading", 0.0))
        for key in ("classes", "view", "ego_marker", "mode", "combine", "dtype", *_LAYERS):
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
            f"combine={self._combine!r}" + "".join(f", {k}={v!r}" for k, v in self._layers.items()) + ")"
        )

    # --- rendering ------------------------------------------------------------------------------

    def prepare(
        self, sample: Mapping[str, Any], name: str = "sample"
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
        """The boxes and channels that rendering ``sample`` draws, turned into the frame of the grid
        with heading 0.

        Returns ((M, 5) float64 boxes, (M,) int64 channels), the ego's box last when ego_marker is
        set. Steps: world-frame boxes are taken to the ego frame when the sample has "ego_pose"
        (:func:`~planview.views.world_to_ego`); class names become channels; the ego's box is
        appended; then everything is turned by the view's heading (the grid's ego_heading, plus
        the sample's heading in the north view) with :func:`~planview.views.rotate_boxes`, so that
        ``render(boxes, channels, grid_with_heading_0, ...)`` draws what :meth:`__call__` draws.
        ``name`` prefixes error messages. Raises ValueError or TypeError naming the key for
        malformed samples.
        """
        boxes, channels, heading = self._frame(sample, name)
        if heading != 0:
            boxes = rotate_boxes(boxes, heading)
        return boxes, channels

    def _frame(
        self, sample: Mapping[str, Any], name: str
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], float]:
        """Ego-frame boxes, their channels (the ego's box last when marked) and the view's heading."""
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
        heading = self._grid.ego_heading
        if self._view == "north":
            heading += self._heading(sample, name)
        return boxes, channels, heading

    def __call__(self, sample: Mapping[str, Any], out: npt.NDArray[Any] | None = None) -> npt.NDArray[Any]:
        """Render one sample to a (C, H, W) array of the spec's dtype, or into ``out``.

        sample: a dict with "boxes" ((N, 5) of x, y, yaw, length, width; N may be 0), "classes" (N
        names of the class map or channel indices), optionally "ego_pose" ((x, y, psi): the boxes and
        layers are in the world frame and are taken to the ego frame first), "ego_heading" (psi,
        radians counter-clockwise from the world's +Y, used by the north view; it defaults to the
        pose's psi), "values" ((N,) per-box values, binary mode: each box draws its value instead
        of 1, composited by max, or in input order with combine="overwrite"; the ego's box draws
        1), and the layers' "map_polygons", "map_polylines" and "history" (see the class
        docstring). Other keys are ignored. The sample is drawn on the grid with ``ego_heading``
        set to the view's heading: boxes and layers are turned in C++ before drawing. out: a
        C-contiguous writable (C, H, W) array of the spec's dtype (a torch tensor's .numpy() view
        works), returned. A malformed sample raises before anything is written.
        """
        boxes, channels, heading = self._frame(sample, "sample")
        values = self._values(sample, len(boxes) - int(self._ego_marker), "sample")
        layers = self._layer_inputs(sample, "sample")
        return self._draw(boxes, channels, heading, values, layers, out)

    def _draw(
        self,
        boxes: npt.NDArray[np.float64],
        channels: npt.NDArray[np.int64],
        heading: float,
        values: npt.NDArray[np.float64] | None,
        layers: dict[str, Any],
        out: npt.NDArray[Any] | None,
    ) -> npt.NDArray[Any]:
        grid = self._grid_at(heading)
        mode = cast(Mode, self._mode)
        combine: Combine = cast(Combine, self._combine)
        if values is not None:
            if self._ego_marker:
                values = np.concatenate([values, [1.0]])
            combine = "overwrite" if self._combine == "overwrite" else "max"
        img = render(
            boxes,
            channels,
            grid,
            self.num_channels,
            self._dtype,
            out,
            mode=mode,
            combine=combine,
            values=values,
        )
        c = self.num_channels
        for layer, data in layers.items():
            cfg = self._layers[layer]
            ch = self._layer_channels[cfg["channel"]]
            if layer == "map_polygons":
                render_polygons(data, [ch] * len(data), grid, c, out=img, mode=mode)
            elif layer == "map_polylines":
                render_polylines(data, [ch] * len(data), grid, c, cfg["thickness"], out=img, mode=mode)
            else:
                render_history(data, grid, ch, c, cfg["thickness"], cfg["fade"], out=img, mode=mode)
        return img

    def _grid_at(self, heading: float) -> PlanGrid:
        if heading == self._grid.ego_heading:
            return self._grid
        g = self._grid
        return PlanGrid(g.size, g.x_range, g.y_range, ego_heading=heading)

    def render_batch(
        self, samples: Sequence[Mapping[str, Any]], out: npt.NDArray[Any] | None = None, threads: int = 0
    ) -> npt.NDArray[Any]:
        """Render a list of samples into a (B, C, H, W) array of the spec's dtype, or into ``out``.

        Frame b equals ``self(samples[b])``. In binary mode, when no sample has per-box values or
        layer inputs, all samples go to one :func:`planview.render_batch` call (their boxes, turned
        by :meth:`prepare`, concatenated with a frame index) on ``threads`` threads (0 = all cores)
        with the GIL released; otherwise (coverage mode, which the batch renderer does not offer,
        values or layers) the frames are rendered one by one into ``out``. An empty list gives a
        (0, C, H, W) array. Errors name the sample and the key (``samples[3]['classes']: ...``);
        nothing is written when a sample is malformed.
        """
        if isinstance(samples, Mapping) or not isinstance(samples, Sequence):
            raise TypeError(f"samples: expected a list of sample dicts, got {type(samples).__name__}")
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 0:
            raise ValueError(f"threads: expected an int >= 0, got {threads!r}")
        prepared = []
        for i, s in enumerate(samples):
            name = f"samples[{i}]"
            boxes, channels, heading = self._frame(s, name)
            values = self._values(s, len(boxes) - int(self._ego_marker), name)
            prepared.append((boxes, channels, heading, values, self._layer_inputs(s, name)))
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
        if self._mode == "coverage" or any(p[3] is not None or p[4] for p in prepared):
            if out is None:
                out = np.empty(shape, self._dtype)
            for i, p in enumerate(prepared):
                self._draw(*p, out=out[i])
            return out
        turned = [rotate_boxes(p[0], p[2]) if p[2] != 0 else p[0] for p in prepared]
        counts = [len(t) for t in turned]
        boxes = np.concatenate(turned)
        channels = np.concatenate([p[1] for p in prepared])
        frame_index = np.repeat(np.arange(b, dtype=np.int64), counts)
        return render_batch(
            boxes,
            channels,
            frame_index,
            b,
            self._grid_at(0.0),
            self.num_channels,
            self._dtype,
            out,
            int(threads),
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

    def _values(self, sample: Mapping[str, Any], n: int, name: str) -> npt.NDArray[np.float64] | None:
        if sample.get("values") is None:
            return None
        where = f"{name}['values']"
        if self._mode != "binary":
            raise ValueError(f"{where}: per-box values need mode='binary'")
        try:
            v = np.array(sample["values"], dtype=np.float64)
        except (TypeError, ValueError):
            raise TypeError(f"{where}: expected ({n},) numbers, one per box") from None
        if v.shape != (n,):
            raise ValueError(f"{where}: expected shape ({n},), one per box, got {v.shape}")
        if not np.isfinite(v).all():
            raise ValueError(f"{where}: element {int(np.argmax(~np.isfinite(v)))} is not finite")
        return v

    def _layer_inputs(self, sample: Mapping[str, Any], name: str) -> dict[str, Any]:
        """The sample's layer inputs for the layers the spec has, checked and in the ego frame."""
        pose = sample.get("ego_pose")
        pose_xyz = None if pose is None else self._pose(pose, f"{name}['ego_pose']")
        found: dict[str, Any] = {}
        for layer in self._layers:
            if sample.get(layer) is None:
                continue
            where = f"{name}[{layer!r}]"
            if layer == "history":
                poses = _points(sample[layer], where, allow_yaw=True)
                found[layer] = poses if pose_xyz is None else world_points_to_ego(poses, pose_xyz)
                continue
            items = sample[layer]
            if isinstance(items, np.ndarray) and items.ndim == 3:
                items = list(items)
            if isinstance(items, (str, bytes, Mapping)) or not isinstance(items, (Sequence, np.ndarray)):
                raise TypeError(f"{where}: expected a list of (M, 2) vertex arrays")
            pts = [_points(p, f"{where}[{k}]") for k, p in enumerate(items)]
            if pose_xyz is not None:
                pts = [world_points_to_ego(p, pose_xyz) for p in pts]
            if pts:
                found[layer] = pts
        return found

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


def _points(value: object, where: str, allow_yaw: bool = False) -> npt.NDArray[np.float64]:
    """An (M, 2) float64 array of finite (X, Y); (M, 3) poses lose their yaw when allow_yaw."""
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"{where}: expected an (M, 2) array of numbers") from None
    if allow_yaw and arr.ndim == 2 and arr.shape[1] == 3:
        arr = np.ascontiguousarray(arr[:, :2])
    if arr.ndim != 2 or arr.shape[1] != 2:
        shape = "(T, 2) or (T, 3)" if allow_yaw else "(M, 2)"
        raise ValueError(f"{where}: expected shape {shape}, got {arr.shape}")
    if allow_yaw and len(arr) == 0:
        raise ValueError(f"{where}: expected at least one pose")
    if not np.isfinite(arr).all():
        raise ValueError(f"{where}: vertex {int(np.argmax(~np.isfinite(arr).all(axis=1)))} is not finite")
    return arr


def _layer_config(layer: str, cfg: object) -> dict[str, Any] | None:
    """The options of a layer (defaults filled in), or None when it is off."""
    if cfg is None or cfg is False:
        return None
    if cfg is True:
        cfg = {}
    if not isinstance(cfg, Mapping):
        raise TypeError(f"{layer}: expected None, True or a dict of options, got {type(cfg).__name__}")
    options = dict(_LAYER_OPTIONS[layer])
    unknown = [k for k in cfg if k not in options]
    if unknown:
        raise ValueError(f"{layer}: unknown option(s) {unknown}; expected some of {list(options)}")
    options.update(cfg)
    if not isinstance(options["channel"], str) or not options["channel"]:
        raise TypeError(f"{layer}: 'channel' must be a non-empty str, got {options['channel']!r}")
    if "thickness" in options:
        t = options["thickness"]
        if isinstance(t, bool) or not isinstance(t, (int, float, np.integer, np.floating)):
            raise TypeError(f"{layer}: 'thickness' must be a number (metres), got {t!r}")
        if not (math.isfinite(float(t)) and float(t) > 0):
            raise ValueError(f"{layer}: 'thickness' must be finite and > 0, got {t!r}")
        options["thickness"] = float(t)
    if "fade" in options:
        if not isinstance(options["fade"], (bool, np.bool_)):
            raise TypeError(f"{layer}: 'fade' must be a bool, got {options['fade']!r}")
        options["fade"] = bool(options["fade"])
    return options


def _from_dict(d: Mapping[str, Any]) -> PlanView:
    """Unpickling: :meth:`PlanView.from_dict`."""
    return PlanView.from_dict(d)
