"""Scene specs: everything a data loader needs to turn samples into plan views, in one picklable object.

A :class:`PlanView` holds the grid, the class-to-channel map, the view (direction of travel or north
up), whether the ego's own box gets a channel, the named map and history layers (:class:`Layer`), the
rendering mode and the output dtype. Calling it on a sample (a dict with "boxes" and "classes",
optionally "values", "ego_pose" and one key per layer) renders that sample;
:meth:`PlanView.render_batch` renders a list of samples, in one call to the C++ batch renderer where
it can.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any, Literal, Union, cast

import numpy as np
import numpy.typing as npt

from ._core import PlanGrid, render, render_batch, render_history, render_polygons, render_polylines
from .views import ego_box, rotate_boxes, world_to_ego

__all__ = ["SPEC_VERSION", "Layer", "PlanView"]

#: The version written by :meth:`PlanView.to_dict`. :meth:`PlanView.from_dict` also reads version 1
#: (whose layers were the keys "map_polygons", "map_polylines" and "history").
SPEC_VERSION = 2
_READABLE_VERSIONS = (1, 2)

_VIEWS = ("travel", "north")
_MODES = ("binary", "coverage")
_COMBINES = ("sum", "max", "overwrite")
_DTYPES = ("uint8", "bool", "float32", "float64")
_LEGACY_LAYERS = ("map_polygons", "map_polylines", "history")
_DICT_KEYS = ("version", "grid", "classes", "view", "ego_marker", "mode", "combine", "dtype", "layers")
_DICT_KEYS_V1 = (
    "version",
    "grid",
    "classes",
    "view",
    "ego_marker",
    "mode",
    "combine",
    "dtype",
    *_LEGACY_LAYERS,
)
_GRID_KEYS = ("size", "x_range", "y_range", "ego_heading")
_LAYER_KINDS = ("polygons", "polylines", "history")
#: Per legacy keyword: the layer's kind and its options' defaults ("channel" is the name of its channel).
_LEGACY_OPTIONS: dict[str, dict[str, Any]] = {
    "map_polygons": {"kind": "polygons", "channel": "map"},
    "map_polylines": {"kind": "polylines", "channel": "map", "thickness": 0.3},
    "history": {"kind": "history", "channel": "history", "thickness": 0.5, "fade": True},
}
#: Default thickness (metres) per layer kind.
_DEFAULT_THICKNESS = {"polylines": 0.3, "history": 0.5}
#: Vertices farther than this from the origin (metres) are refused before anything is drawn.
_MAX_COORDINATE = 1e15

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


class Layer:
    """One named map or history layer of a :class:`PlanView`.

    name: the sample key the layer reads (e.g. "drivable_area"); unique within a spec.
    kind: "polygons" (filled areas, :func:`planview.render_polygons`), "polylines" (lines of
    ``thickness`` metres, :func:`planview.render_polylines`) or "history" (the ego's past poses as one
    polyline, :func:`planview.render_history`).
    channel: the name of the layer's channel; default the layer's name. Layers that give the same
    channel name share one channel. It may not be a class name or "ego".
    thickness: metres, > 0, for polylines (default 0.3) and history (default 0.5); None otherwise.
    fade: history only (default True): older poses drawn fainter, (i + 1) / T; needs a float dtype
    in binary mode.

    A layer's sample value is, for polygons and polylines, a list of (M_i, 2) vertex arrays, an
    (P, M, 2) array, or the ragged form ``{"vertices": (M, 2), "offsets": (P + 1,)}`` (shape i is
    ``vertices[offsets[i]:offsets[i + 1]]``; drawn in one C++ call without per-shape Python work);
    for history, (T, 2) or (T, 3) poses, oldest first.
    """

    __slots__ = ("_name", "_kind", "_channel", "_thickness", "_fade")

    def __init__(
        self,
        name: str,
        kind: str,
        channel: str | None = None,
        thickness: float | None = None,
        fade: bool | None = None,
    ) -> None:
        """Checks the options and fills in the defaults (see the class docstring)."""
        if not isinstance(name, str) or not name:
            raise TypeError(f"layer name: expected a non-empty str, got {name!r}")
        where = f"layer {name!r}"
        self._name = name
        self._kind = _choice(kind, f"{where}: kind", _LAYER_KINDS)
        self._channel = name if channel is None else channel
        if not isinstance(self._channel, str) or not self._channel:
            raise TypeError(f"{where}: 'channel' must be a non-empty str, got {self._channel!r}")
        self._thickness = _layer_thickness(kind, thickness, where)
        self._fade = _layer_fade(kind, fade, where)

    @property
    def name(self) -> str:
        """The sample key the layer reads."""
        return self._name

    @property
    def kind(self) -> str:
        """ "polygons", "polylines" or "history"."""
        return self._kind

    @property
    def channel(self) -> str:
        """The name of the layer's channel."""
        return self._channel

    @property
    def thickness(self) -> float | None:
        """Line width in metres (polylines and history), None for polygons."""
        return self._thickness

    @property
    def fade(self) -> bool | None:
        """Whether older history poses are drawn fainter (history), None for other kinds."""
        return self._fade

    def __eq__(self, other: object) -> bool:
        """Layers are equal when their :meth:`options` are."""
        if not isinstance(other, Layer):
            return NotImplemented
        return self.options() == other.options()

    def __hash__(self) -> int:
        """Hash of the options."""
        return hash(tuple(self.options().items()))

    def __repr__(self) -> str:
        """The constructor call that makes this layer."""
        return "Layer(" + ", ".join(f"{k}={v!r}" for k, v in self.options().items()) + ")"

    def options(self) -> dict[str, Any]:
        """The layer as a JSON-compatible dict (the keys that apply to its kind)."""
        d: dict[str, Any] = {"name": self.name, "kind": self.kind, "channel": self.channel}
        if self.thickness is not None:
            d["thickness"] = self.thickness
        if self.fade is not None:
            d["fade"] = self.fade
        return d

    @classmethod
    def from_options(cls, options: Layer | Mapping[str, Any]) -> Layer:
        """A layer from a :class:`Layer` or a dict as written by :meth:`options`."""
        if isinstance(options, Layer):
            return options
        if not isinstance(options, Mapping):
            raise TypeError(f"layers: expected Layer objects or dicts, got {type(options).__name__}")
        known = ("name", "kind", "channel", "thickness", "fade")
        unknown = [k for k in options if k not in known]
        if unknown:
            raise ValueError(f"layers: unknown option(s) {unknown}; expected some of {list(known)}")
        for key in ("name", "kind"):
            if key not in options:
                raise ValueError(f"layers: a layer needs {key!r}, got {dict(options)!r}")
        return cls(**options)


LayerLike = Union[Layer, Mapping[str, Any]]


def _layer_thickness(kind: str, thickness: object, where: str) -> float | None:
    if kind == "polygons":
        if thickness is not None:
            raise ValueError(f"{where}: 'thickness' is for polylines and history, not polygons")
        return None
    t = _DEFAULT_THICKNESS[kind] if thickness is None else thickness
    if isinstance(t, bool) or not isinstance(t, (int, float, np.integer, np.floating)):
        raise TypeError(f"{where}: 'thickness' must be a number (metres), got {t!r}")
    if not (math.isfinite(float(t)) and float(t) > 0):
        raise ValueError(f"{where}: 'thickness' must be finite and > 0, got {t!r}")
    return float(t)


def _layer_fade(kind: str, fade: object, where: str) -> bool | None:
    if kind != "history":
        if fade is not None:
            raise ValueError(f"{where}: 'fade' is for history layers only")
        return None
    fade = True if fade is None else fade
    if not isinstance(fade, (bool, np.bool_)):
        raise TypeError(f"{where}: 'fade' must be a bool, got {fade!r}")
    return bool(fade)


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
    layers: the named map and history layers, a sequence of :class:`Layer` (or dicts of its options),
    drawn in order after the boxes. Each distinct channel name adds a channel after the classes and
    the ego, in the order the layers first name it; a sample gives a layer's input under the layer's
    name (see :class:`Layer` for the accepted forms). Example: ``layers=[Layer("drivable_area",
    "polygons"), Layer("lane_boundary", "polylines", thickness=0.2)]``.
    map_polygons, map_polylines, history: shorthands kept from the first spec format, None (off, the
    default), True or a dict of options ("channel", "thickness", "fade"): layers named
    "map_polygons" (kind polygons, channel "map"), "map_polylines" (polylines, channel "map",
    thickness 0.3) and "history" (history, channel "history", thickness 0.5, fade True), placed
    before ``layers`` in that order.

    Optional sample keys (see :meth:`__call__`): "values" (N,) per-box values, drawn instead of 1
    (:func:`planview.render`'s ``values``, binary mode), and one key per layer. Boxes and layers are
    in the ego frame, or in the world frame when the sample has "ego_pose" (taken to the ego frame in
    C++, inside the render calls), and are turned with the view. A layer's key is ignored when the
    sample lacks it or gives None; keys of layers the spec does not have are ignored.

    Calling the spec zeroes the output (or ``out``) and then draws; in coverage mode polygon and
    polyline layers combine like boxes (``combine``: "sum", saturating at 1, so map tiles that share
    an edge leave no seam, or "max").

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
        "_channel_of_layer",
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
        layers: Iterable[LayerLike] | None = None,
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
        all_layers = [lay for key in _LEGACY_LAYERS if (lay := _legacy_layer(key, given[key])) is not None]
        if layers is not None:
            if isinstance(layers, (str, bytes, Mapping)) or not isinstance(layers, Iterable):
                raise TypeError(f"layers: expected a list of Layer objects, got {type(layers).__name__}")
            all_layers += [Layer.from_options(lay) for lay in layers]
        self._layers: dict[str, Layer] = {}
        self._layer_channels: dict[str, int] = {}
        self._channel_of_layer: dict[str, int] = {}
        for lay in all_layers:
            self._add_layer(lay, cmap)

    def _add_layer(self, lay: Layer, cmap: Mapping[str, int]) -> None:
        where = lay.name if lay.name in _LEGACY_LAYERS else f"layer {lay.name!r}"
        if lay.name in self._layers:
            raise ValueError(f"layers: two layers are named {lay.name!r}")
        if lay.name in ("boxes", "classes", "values", "ego_pose", "ego_heading"):
            raise ValueError(f"{where}: {lay.name!r} is a sample key of its own; give the layer another name")
        name = cast(str, lay.channel)
        if name in cmap or name == "ego":
            raise ValueError(
                f"{where}: channel {name!r} is a class name or 'ego'; give the layer its own name"
            )
        if lay.kind == "history" and lay.fade and self._mode == "binary" and self._dtype.kind != "f":
            raise ValueError(
                f"{where}: fade=True needs a float dtype in binary mode, "
                f"got {self._dtype.name} (or fade=False)"
            )
        if name not in self._layer_channels:
            self._layer_channels[name] = self._num_classes + int(self._ego_marker) + len(self._layer_channels)
        self._layers[lay.name] = lay
        self._channel_of_layer[lay.name] = self._layer_channels[name]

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
    def layers(self) -> dict[str, Layer]:
        """The layers, by name, in drawing order: {"drivable_area": Layer(...), ...}."""
        return dict(self._layers)

    @property
    def layer_channels(self) -> dict[str, int]:
        """Each layer's channel index, by layer name."""
        return dict(self._channel_of_layer)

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

    def colorize(self, img: npt.ArrayLike, background: npt.ArrayLike | None = None) -> npt.NDArray[np.uint8]:
        """A rendered (C, H, W) sample as an (H, W, 3) uint8 RGB picture, painted by channel name.

        Layer channels are painted first, in their order, then the classes, then the ego, so map
        layers lie under the objects whatever their channel index. Each channel takes its colour
        from :data:`planview.pictures.NAMED_COLOURS` by name ("vehicle", "pedestrian", "cyclist",
        "ego", "drivable_area", "crosswalk", "lane_boundary", "lane_centerline", "history", "map"),
        or else the next of ``CLASS_COLOURS`` / ``LAYER_COLOURS``; blending as in
        :func:`planview.colorize`. background: an RGB colour (default :data:`planview.pictures.BACKGROUND`).
        """
        from . import pictures

        arr = np.asarray(img)
        if arr.ndim != 3 or arr.shape[0] != self.num_channels:
            raise ValueError(f"img: expected shape ({self.num_channels}, H, W), got {arr.shape}")
        names = self.channel_names
        first_layer = self._num_classes + int(self._ego_marker)
        palette, spare = [], {"class": 0, "layer": 0}
        for k, name in enumerate(names):
            kind = "layer" if k >= first_layer else "class"
            colour = pictures.NAMED_COLOURS.get(name.split("/")[0])
            if colour is None:
                cycle = pictures.LAYER_COLOURS if kind == "layer" else pictures.CLASS_COLOURS
                colour = cycle[spare[kind] % len(cycle)]
                spare[kind] += 1
            palette.append(colour)
        order = list(range(first_layer, len(names))) + list(range(first_layer))
        bg = pictures.BACKGROUND if background is None else background
        return pictures.colorize(arr, np.array(palette, np.uint8), bg, order=order)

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
        if self._layers:
            d["layers"] = [lay.options() for lay in self._layers.values()]
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> PlanView:
        """The spec described by ``d`` (as written by :meth:`to_dict`).

        "version" is required: :data:`SPEC_VERSION`, or 1 (the first format, whose layers were the
        keys "map_polygons", "map_polylines" and "history"); the other keys are optional and take the
        constructor's defaults. Raises ValueError for unknown keys (at the top level or in "grid"), a
        missing or unsupported version, and bad values (TypeError for wrong types).
        """
        if not isinstance(d, Mapping):
            raise TypeError(f"d: expected a dict, got {type(d).__name__}")
        if "version" not in d:
            raise ValueError("d: missing 'version'")
        version = d["version"]
        if isinstance(version, bool) or version not in _READABLE_VERSIONS:
            readable = " and ".join(str(v) for v in _READABLE_VERSIONS)
            raise ValueError(
                f"version: unsupported spec version {version!r} (this planview reads {readable})"
            )
        keys = _DICT_KEYS_V1 if version == 1 else _DICT_KEYS
        unknown = [k for k in d if k not in keys]
        if unknown:
            raise ValueError(f"d: unknown key(s) {unknown}; expected some of {list(keys)}")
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
        for key in keys[2:]:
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
            f"combine={self._combine!r}"
            + (f", layers={list(self._layers.values())!r}" if self._layers else "")
            + ")"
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
        frame = self._frame(sample, name)
        boxes = frame.ego_frame_boxes()
        if frame.heading != 0:
            boxes = rotate_boxes(boxes, frame.heading)
        return boxes, frame.channels

    def _frame(self, sample: Mapping[str, Any], name: str) -> _Frame:
        """The sample's boxes (in its own frame, the ego's box appended when marked), their channels,
        its ego pose and the view's heading; no layers, no values."""
        if not isinstance(sample, Mapping):
            raise TypeError(
                f"{name}: expected a dict with 'boxes' and 'classes', got {type(sample).__name__}"
            )
        for key in ("boxes", "classes"):
            if key not in sample:
                raise ValueError(f"{name}: missing key {key!r}")
        boxes = _boxes(sample["boxes"], f"{name}['boxes']")
        channels = self._channels(sample["classes"], len(boxes), f"{name}['classes']")
        pose = sample.get("ego_pose")
        pose_xyz = None if pose is None else self._pose(pose, f"{name}['ego_pose']")
        if self._ego_marker:
            marker = _EGO_BOX if pose_xyz is None else _world_ego_box(pose_xyz)
            boxes = np.concatenate([boxes, marker])
            channels = np.append(channels, self._num_classes)
        heading = self._grid.ego_heading
        if self._view == "north":
            heading += self._heading(sample, name)
        return _Frame(boxes, channels, pose_xyz, heading)

    def __call__(self, sample: Mapping[str, Any], out: npt.NDArray[Any] | None = None) -> npt.NDArray[Any]:
        """Render one sample to a (C, H, W) array of the spec's dtype, or into ``out``.

        sample: a dict with "boxes" ((N, 5) of x, y, yaw, length, width; N may be 0), "classes" (N
        names of the class map or channel indices), optionally "ego_pose" ((x, y, psi): the boxes and
        layers are in the world frame and are taken to the ego frame, in C++, by the render calls),
        "ego_heading" (psi, radians counter-clockwise from the world's +Y, used by the north view;
        it defaults to the pose's psi), "values" ((N,) per-box values, binary mode: each box draws
        its value instead of 1, composited by max, or in input order with combine="overwrite"; the
        ego's box draws 1), and one key per layer (see :class:`Layer`). Other keys are ignored. The
        sample is drawn on the grid with ``ego_heading`` set to the view's heading: boxes and
        layers are turned in C++ before drawing. out: a C-contiguous writable (C, H, W) array of the
        spec's dtype (a torch tensor's .numpy() view works), returned. The output is zeroed, then
        drawn: one :func:`planview.render` call for the boxes and one call per layer. A malformed
        sample raises before anything is written.
        """
        frame = self._frame(sample, "sample")
        values = self._values(sample, len(frame.boxes) - int(self._ego_marker), "sample")
        layers = self._layer_inputs(sample, "sample")
        return self._draw(frame, values, layers, out)

    def _draw(
        self,
        frame: _Frame,
        values: npt.NDArray[np.float64] | None,
        layers: dict[str, tuple[Any, ...]],
        out: npt.NDArray[Any] | None,
    ) -> npt.NDArray[Any]:
        grid = self._grid_at(frame.heading)
        mode = cast(Mode, self._mode)
        combine: Combine = cast(Combine, self._combine)
        if values is not None:
            if self._ego_marker:
                values = np.concatenate([values, [1.0]])
            combine = "overwrite" if self._combine == "overwrite" else "max"
        pose = frame.pose
        img = render(
            frame.boxes,
            frame.channels,
            grid,
            self.num_channels,
            self._dtype,
            out,
            mode=mode,
            combine=combine,
            values=values,
            ego_pose=pose,
        )
        c = self.num_channels
        layer_combine = "max" if self._combine == "overwrite" else self._combine
        for layer_name, data in layers.items():
            lay = self._layers[layer_name]
            ch = self._channel_of_layer[layer_name]
            if lay.kind == "polygons":
                vertices, offsets = data
                render_polygons(
                    vertices,
                    ch,
                    grid,
                    c,
                    out=img,
                    mode=mode,
                    combine=layer_combine,
                    offsets=offsets,
                    ego_pose=pose,
                )
            elif lay.kind == "polylines":
                vertices, offsets = data
                render_polylines(
                    vertices,
                    ch,
                    grid,
                    c,
                    lay.thickness,
                    out=img,
                    mode=mode,
                    combine=layer_combine,
                    offsets=offsets,
                    ego_pose=pose,
                )
            else:
                (poses,) = data
                render_history(poses, grid, ch, c, lay.thickness, lay.fade, out=img, mode=mode, ego_pose=pose)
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
        values or layers) the frames are rendered one by one into ``out``, each with a handful of
        C++ calls (one for the boxes, one per layer). An empty list gives a (0, C, H, W) array.
        Errors name the sample and the key (``samples[3]['classes']: ...``); nothing is written
        when a sample is malformed.
        """
        if isinstance(samples, Mapping) or not isinstance(samples, Sequence):
            raise TypeError(f"samples: expected a list of sample dicts, got {type(samples).__name__}")
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 0:
            raise ValueError(f"threads: expected an int >= 0, got {threads!r}")
        prepared = []
        for i, s in enumerate(samples):
            name = f"samples[{i}]"
            frame = self._frame(s, name)
            values = self._values(s, len(frame.boxes) - int(self._ego_marker), name)
            prepared.append((frame, values, self._layer_inputs(s, name)))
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
        if self._mode == "coverage" or any(p[1] is not None or p[2] for p in prepared):
            if out is None:
                out = np.empty(shape, self._dtype)
            for i, p in enumerate(prepared):
                self._draw(*p, out=out[i])
            return out
        turned = []
        for frame, _, _ in prepared:
            boxes = frame.ego_frame_boxes()
            turned.append(rotate_boxes(boxes, frame.heading) if frame.heading != 0 else boxes)
        counts = [len(t) for t in turned]
        boxes = np.concatenate(turned)
        channels = np.concatenate([p[0].channels for p in prepared])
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
        if isinstance(classes, list) and len(classes) == n:
            try:  # the common case, a list of known names: one dict lookup each
                return np.array([self._classes[c] for c in classes], np.int64).reshape(n)
            except (KeyError, TypeError):
                pass  # ints, unknown names, other objects: checked one by one below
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

    def _layer_inputs(self, sample: Mapping[str, Any], name: str) -> dict[str, tuple[Any, ...]]:
        """The sample's inputs of the spec's layers, checked: (vertices, offsets) for polygons and
        polylines, (poses,) for history; in the sample's frame (the pose is applied in C++)."""
        found: dict[str, tuple[Any, ...]] = {}
        for layer_name, lay in self._layers.items():
            value = sample.get(layer_name)
            if value is None:
                continue
            where = f"{name}[{layer_name!r}]"
            if lay.kind == "history":
                found[layer_name] = (_points(value, where, allow_yaw=True),)
                continue
            vertices, offsets = _ragged(value, where)
            if len(offsets) > 1:
                found[layer_name] = (vertices, offsets)
        return found

    @staticmethod
    def _pose(pose: object, where: str) -> tuple[float, float, float]:
        try:
            arr = np.asarray(pose, dtype=np.float64)
        except (TypeError, ValueError):
            raise TypeError(f"{where}: expected (x, y, psi) numbers") from None
        if arr.shape != (3,):
            raise ValueError(f"{where}: expected (x, y, psi), got shape {arr.shape}")
        x, y, psi = arr.tolist()
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(psi)):
            raise ValueError(f"{where}: must be finite")
        return (x, y, psi)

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


#: The ego's own box in the ego frame (views.ego_box()), drawn by ego_marker.
_EGO_BOX = ego_box()
_EGO_BOX.flags.writeable = False


def _world_ego_box(pose: tuple[float, float, float]) -> npt.NDArray[np.float64]:
    """The ego's own box in the world frame of ``pose``."""
    return np.array([[pose[0], pose[1], pose[2] % (2 * math.pi), _EGO_BOX[0, 3], _EGO_BOX[0, 4]]])


class _Frame:
    """A sample's boxes in its own frame, their channels, its ego pose (None: the ego frame) and the
    view's heading."""

    __slots__ = ("boxes", "channels", "pose", "heading")

    def __init__(
        self,
        boxes: npt.NDArray[np.float64],
        channels: npt.NDArray[np.int64],
        pose: tuple[float, float, float] | None,
        heading: float,
    ) -> None:
        self.boxes = boxes
        self.channels = channels
        self.pose = pose
        self.heading = heading

    def ego_frame_boxes(self) -> npt.NDArray[np.float64]:
        """The boxes in the ego frame (computed in numpy; rendering applies the pose in C++)."""
        return self.boxes if self.pose is None else world_to_ego(self.boxes, self.pose)


def _boxes(value: object, where: str) -> npt.NDArray[np.float64]:
    """An (N, 5) float64 array of finite boxes with length and width > 0."""
    try:
        boxes = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"{where}: expected an (N, 5) array of numbers") from None
    if boxes.ndim == 1 and boxes.shape[0] == 0:
        boxes = boxes.reshape(0, 5)
    if boxes.ndim != 2 or boxes.shape[1] != 5:
        raise ValueError(f"{where}: expected shape (N, 5) of (x, y, yaw, length, width), got {boxes.shape}")
    if len(boxes) and not (np.isfinite(boxes.sum()) and boxes[:, 3:].min() > 0):  # one pass when valid
        bad = ~np.isfinite(boxes).all(axis=1)
        if bad.any():
            raise ValueError(f"{where}: row {int(np.argmax(bad))} is not finite")
        bad = ~((boxes[:, 3] > 0) & (boxes[:, 4] > 0))
        if bad.any():
            raise ValueError(f"{where}: row {int(np.argmax(bad))}: length and width must be > 0")
    return boxes


def _points(value: object, where: str, allow_yaw: bool = False) -> npt.NDArray[np.float64]:
    """An (M, 2) float64 array of finite (X, Y); (M, 3) poses lose their yaw when allow_yaw."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"{where}: expected an (M, 2) array of numbers") from None
    if allow_yaw and arr.ndim == 2 and arr.shape[1] == 3:
        arr = np.ascontiguousarray(arr[:, :2])
    if arr.ndim != 2 or arr.shape[1] != 2:
        shape = "(T, 2) or (T, 3)" if allow_yaw else "(M, 2)"
        raise ValueError(f"{where}: expected shape {shape}, got {arr.shape}")
    if allow_yaw and len(arr) == 0:
        raise ValueError(f"{where}: expected at least one pose")
    _check_vertices(arr, where)
    return arr


def _check_vertices(arr: npt.NDArray[np.float64], where: str) -> None:
    """Refuses non-finite vertices and vertices too far to draw, before anything is drawn."""
    if len(arr) == 0 or np.abs(arr).max() <= _MAX_COORDINATE:  # False for NaN too
        return
    ok = np.abs(arr) <= _MAX_COORDINATE
    if not ok.all():
        i = int(np.argmax(~ok.all(axis=1)))
        what = "is not finite" if not np.isfinite(arr[i]).all() else "is too far from the origin"
        raise ValueError(f"{where}: vertex {i} {what}")


def _ragged(value: object, where: str) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
    """Flat (M, 2) float64 vertices and (P + 1,) int64 offsets of a polygon or polyline layer input:
    {"vertices", "offsets"}, a list of (M_i, 2) arrays or a (P, M, 2) array."""
    if isinstance(value, Mapping):
        return _ragged_dict(value, where)
    if isinstance(value, np.ndarray) and value.ndim == 3:
        if value.shape[2] != 2:
            raise ValueError(f"{where}: expected shape (P, M, 2), got {value.shape}")
        p, m = value.shape[0], value.shape[1]
        vertices = np.ascontiguousarray(value.reshape(p * m, 2), dtype=np.float64)
        _check_vertices(vertices, where)
        return vertices, np.arange(p + 1, dtype=np.int64) * m
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)):
        raise TypeError(
            f"{where}: expected a list of (M, 2) vertex arrays or {{'vertices': (M, 2), 'offsets': (P + 1,)}}"
        )
    pieces = [_points(p, f"{where}[{k}]") for k, p in enumerate(value)]
    offsets = np.zeros(len(pieces) + 1, np.int64)
    np.cumsum([len(p) for p in pieces], out=offsets[1:])
    vertices = np.concatenate(pieces) if pieces else np.zeros((0, 2))
    return vertices, offsets


def _ragged_dict(
    value: Mapping[str, Any], where: str
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
    unknown = [k for k in value if k not in ("vertices", "offsets")]
    if unknown or "vertices" not in value or "offsets" not in value:
        raise ValueError(
            f"{where}: expected a dict with exactly 'vertices' and 'offsets', got keys {list(value)}"
        )
    vertices = _points(value["vertices"], f"{where}['vertices']")
    try:
        offsets = np.asarray(value["offsets"])
    except (TypeError, ValueError):
        raise TypeError(f"{where}['offsets']: expected a (P + 1,) integer array") from None
    if offsets.dtype.kind not in "iu" or offsets.ndim != 1 or len(offsets) == 0:
        raise TypeError(
            f"{where}['offsets']: expected a (P + 1,) integer array, got {offsets.dtype} {offsets.shape}"
        )
    offsets = offsets.astype(np.int64, copy=False)
    if offsets[0] != 0 or offsets[-1] != len(vertices):
        raise ValueError(
            f"{where}['offsets']: must start at 0 and end at the number of vertices ({len(vertices)}), "
            f"got {int(offsets[0])} .. {int(offsets[-1])}"
        )
    if (offsets[1:] < offsets[:-1]).any():
        raise ValueError(f"{where}['offsets']: must be non-decreasing")
    return vertices, offsets


def _legacy_layer(key: str, cfg: object) -> Layer | None:
    """The layer of a legacy keyword (map_polygons, map_polylines, history), or None when it is off."""
    if cfg is None or cfg is False:
        return None
    if cfg is True:
        cfg = {}
    if not isinstance(cfg, Mapping):
        raise TypeError(f"{key}: expected None, True or a dict of options, got {type(cfg).__name__}")
    options = dict(_LEGACY_OPTIONS[key])
    unknown = [k for k in cfg if k not in options or k == "kind"]
    if unknown:
        raise ValueError(
            f"{key}: unknown option(s) {unknown}; expected some of {[k for k in options if k != 'kind']}"
        )
    options.update(cfg)
    try:
        return Layer(name=key, **options)
    except (TypeError, ValueError) as e:  # name the keyword, as the user wrote it
        raise type(e)(str(e).replace(f"layer {key!r}", key)) from None


def _from_dict(d: Mapping[str, Any]) -> PlanView:
    """Unpickling: :meth:`PlanView.from_dict`."""
    return PlanView.from_dict(d)
