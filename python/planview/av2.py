"""Argoverse 2 input: motion-forecasting scenarios, sensor-dataset logs and their vector maps.

:func:`read_scenario` reads a motion-forecasting scenario (``scenario_<id>.parquet``, with the
``log_map_archive_<id>.json`` beside it), :func:`read_sensor_log` a sensor-dataset log directory
(``annotations.feather``, ``city_SE3_egovehicle.feather``, ``map/log_map_archive_*.json``) and
:func:`read_map` a map alone. Each reader indexes its file once; ``sample(...)`` then returns the
input of one :class:`planview.PlanView` call in the world (city) frame, with an ``"ego_pose"``, in a
few array slices, so that a PyTorch ``Dataset.__getitem__`` can call it per item. Files are read with
pyarrow (``pip install planview[av2]``); the ``av2`` package is not needed.

**Argoverse 2's conventions** (av2-api: ``datasets/motion_forecasting/data_schema.py``, the sensor
dataset's README, ``map/README.md``):

- The **city frame** of a log or scenario: x east, y north, z up, metres. Track positions, ego poses
  and map vertices are in it. Headings are counter-clockwise from the city's +x (east), in radians.
- The **egovehicle frame**: x forward, y left, z up. Sensor-dataset cuboids are in it: a centre
  (tx_m, ty_m, tz_m), a size (length_m along the cuboid's x, its front; width_m along its y) and a
  rotation, a unit quaternion (qw, qx, qy, qz) turning the cuboid's axes into the egovehicle's.
  ``city_SE3_egovehicle`` gives, per timestamp, the rotation R and translation t with
  p_city = R p_ego + t.

**planview's** world frame (:mod:`planview.views`) has X right (east), Y up (north), and measures a
yaw counter-clockwise from +Y. A row (x, y, yaw, length, width) faces f(yaw) = R(yaw) (0, 1) =
(-sin yaw, cos yaw); a city heading h faces d(h) = (cos h, sin h). f(yaw) = d(h) gives
-sin yaw = cos h and cos yaw = sin h, so yaw = h - pi/2, wrapped to [0, 2 pi):
:func:`planview.yaw_from_heading`. Positions are unchanged, (X, Y) = (x, y): the city frame seen from
above *is* a planview world frame, and samples carry ``"ego_pose"`` = (x, y, yaw_from_heading(h)) of
the ego so that a PlanView takes them to the ego frame itself.

Sensor cuboids are taken to the city frame at read time, all at once: centre = R (tx, ty, tz) + t,
and the heading is that of the cuboid's front axis in the city seen from above, atan2 of the first two
components of R R_box (1, 0, 0) (the ZYX yaw of the composed rotation, as
:func:`planview.heading_from_quaternion` measures one rotation). For a level ego and a cuboid turned
about z only (AV2's cuboids are) it is heading(R) + heading(R_box) exactly; the ego's roll and pitch
(a degree or two) change it by a second-order amount.

Map layers come as **ragged arrays**, ``{"vertices": (M, 2) float64, "offsets": (P + 1,) int64}``:
polygon or polyline i is ``vertices[offsets[i]:offsets[i + 1]]`` (:func:`split_ragged` gives the
list :func:`planview.render_polygons` and :func:`planview.render_polylines` take). The arrays are
built once per map, shared by every sample and read-only.
"""

from __future__ import annotations

import bisect
import json
import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, NamedTuple, Union

import numpy as np
import numpy.typing as npt

from .headings import heading_from_quaternion, yaw_from_heading

__all__ = [
    "CATEGORY_CLASSES",
    "CENTERLINE_SPACING",
    "OBJECT_CLASSES",
    "OBJECT_SIZES",
    "Scenario",
    "SensorLog",
    "VectorMap",
    "read_map",
    "read_scenario",
    "read_sensor_log",
    "spec",
    "SPEC_CHANNELS",
    "split_ragged",
]

PathLike = Union[str, Path]
#: A ragged map layer: {"vertices": (M, 2) float64, "offsets": (P + 1,) int64}.
Ragged = dict[str, npt.NDArray[Any]]
Sample = dict[str, Any]

#: Plan-view footprints (length, width) in metres of the motion-forecasting object types, which carry
#: no size. vehicle (4.0 x 2.0) and cyclist and motorcyclist (2.0 x 0.7) are the sizes av2-api's own
#: scenario visualisation draws (``datasets/motion_forecasting/viz/scenario_visualization.py``); the
#: sensor dataset's log in tests/data/av2 has REGULAR_VEHICLE cuboids of median 4.14 x 1.89 m,
#: PEDESTRIAN 0.60 x 0.71 m, BICYCLE 1.62 x 0.50 m. bus: a standard 12 m (40 ft) city bus, 2.6 m
#: wide. pedestrian: a walking person's footprint, about 0.7 m each way. riderless_bicycle: an adult
#: bicycle, 1.7 m long and 0.6 m across the handlebars. construction (cones, barrels): 0.5 m. static,
#: background and unknown are not one kind of object: a neutral 1 m square.
OBJECT_SIZES: Mapping[str, tuple[float, float]] = {
    "vehicle": (4.0, 2.0),
    "pedestrian": (0.7, 0.7),
    "motorcyclist": (2.0, 0.7),
    "cyclist": (2.0, 0.7),
    "bus": (12.0, 2.6),
    "static": (1.0, 1.0),
    "background": (1.0, 1.0),
    "construction": (0.5, 0.5),
    "riderless_bicycle": (1.7, 0.6),
    "unknown": (1.0, 1.0),
}

#: The default class map of :func:`read_scenario`: AV2 motion-forecasting object type -> planview
#: class name, or None to drop the type. Vehicles and buses are "vehicle"; cyclists, motorcyclists
#: and riderless bicycles (which take up a two-wheeler's road space whether ridden or not) are
#: "cyclist". static, background, construction and unknown are dropped: av2-api's visualisation
#: draws none of them as a road user, and their footprints are not known.
OBJECT_CLASSES: Mapping[str, str | None] = {
    "vehicle": "vehicle",
    "bus": "vehicle",
    "pedestrian": "pedestrian",
    "cyclist": "cyclist",
    "motorcyclist": "cyclist",
    "riderless_bicycle": "cyclist",
    "static": None,
    "background": None,
    "construction": None,
    "unknown": None,
}

#: The default class map of :func:`read_sensor_log`: the 30 AV2 sensor-dataset annotation categories
#: (av2-api ``datasets/sensor/constants.py``, ``AnnotationCategories``) -> planview class name, or
#: None to drop. Every motor vehicle, trailer and rail vehicle is "vehicle". People on foot, and the
#: strollers and wheelchairs that move among them (nuScenes files both as pedestrians), are
#: "pedestrian", as are official signalers. Riders (BICYCLIST, MOTORCYCLIST, WHEELED_RIDER) and their
#: two-wheelers and wheeled devices, ridden or parked, are "cyclist", as the forecasting map does
#: with riderless bicycles (a ridden bicycle has both a BICYCLE and a BICYCLIST cuboid, which overlap).
#: Traffic furniture (bollards, cones, barrels, signs, sign and light trailers) and animals are dropped.
CATEGORY_CLASSES: Mapping[str, str | None] = {
    "REGULAR_VEHICLE": "vehicle",
    "LARGE_VEHICLE": "vehicle",
    "BUS": "vehicle",
    "SCHOOL_BUS": "vehicle",
    "ARTICULATED_BUS": "vehicle",
    "BOX_TRUCK": "vehicle",
    "TRUCK": "vehicle",
    "TRUCK_CAB": "vehicle",
    "VEHICULAR_TRAILER": "vehicle",
    "RAILED_VEHICLE": "vehicle",
    "PEDESTRIAN": "pedestrian",
    "OFFICIAL_SIGNALER": "pedestrian",
    "STROLLER": "pedestrian",
    "WHEELCHAIR": "pedestrian",
    "BICYCLIST": "cyclist",
    "MOTORCYCLIST": "cyclist",
    "WHEELED_RIDER": "cyclist",
    "BICYCLE": "cyclist",
    "MOTORCYCLE": "cyclist",
    "WHEELED_DEVICE": "cyclist",
    "BOLLARD": None,
    "CONSTRUCTION_CONE": None,
    "CONSTRUCTION_BARREL": None,
    "STOP_SIGN": None,
    "SIGN": None,
    "MOBILE_PEDESTRIAN_CROSSING_SIGN": None,
    "MESSAGE_BOARD_TRAILER": None,
    "TRAFFIC_LIGHT_TRAILER": None,
    "DOG": None,
    "ANIMAL": None,
}

#: Metres between the points of a computed lane centreline (at most; both ends are kept). AV2's
#: motion-forecasting maps store centrelines at about this spacing.
CENTERLINE_SPACING = 2.0

_PYARROW_HINT = (
    "planview.av2 reads Argoverse 2 files with pyarrow, which is missing: pip install planview[av2]"
)
#: Slack on history windows for the rounding of the files' timestamps (scenarios store theirs as
#: doubles, which at 3e17 ns are 64 ns apart).
_TIME_TOLERANCE_NS = 1000
_REAL_TYPES = (int, float, np.integer, np.floating)
#: A sensor log's map file name ends in "____<CITY>_city_<number>.json".
_CITY = re.compile(r"____([A-Z]+)_city_\d+\.json$")
_MAP_KEYS = ("drivable_areas", "lane_segments", "pedestrian_crossings")
_SCENARIO_COLUMNS = (
    "track_id",
    "object_type",
    "timestep",
    "position_x",
    "position_y",
    "heading",
    "observed",
    "scenario_id",
    "focal_track_id",
    "city",
    "start_timestamp",
    "end_timestamp",
    "num_timestamps",
)
_QUATERNION = ("qw", "qx", "qy", "qz")
_TRANSLATION = ("tx_m", "ty_m", "tz_m")
_ANNOTATION_COLUMNS = (
    "timestamp_ns",
    "track_uuid",
    "category",
    "length_m",
    "width_m",
    *_QUATERNION,
    *_TRANSLATION,
)
_POSE_COLUMNS = ("timestamp_ns", *_QUATERNION, *_TRANSLATION)


# --- small helpers ---------------------------------------------------------------------------------


def _pyarrow() -> tuple[Any, Any]:
    """pyarrow's parquet and feather modules, imported on first use (pyarrow is an optional extra)."""
    try:
        import pyarrow.feather as feather  # type: ignore[import-untyped]
        import pyarrow.parquet as parquet  # type: ignore[import-untyped]
    except ImportError as e:
        raise ImportError(_PYARROW_HINT) from e
    return parquet, feather


def _read_only(arr: npt.NDArray[Any]) -> npt.NDArray[Any]:
    arr.flags.writeable = False
    return arr


def _freeze(value: Any) -> None:
    if isinstance(value, np.ndarray):
        value.flags.writeable = False
    elif isinstance(value, dict):
        for item in value.values():
            _freeze(item)


class _ReadOnlyState:
    """Unpickling (e.g. in a spawned DataLoader worker) makes arrays writeable again; this restores
    the read-only flag of every array held, as documented for the shared index arrays."""

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        _freeze(self.__dict__)


def _index(value: Any, count: int, name: str) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name}: expected an integer index, got {value!r}")
    i = int(value)
    if not 0 <= i < count:
        raise IndexError(f"{name}: {i} is out of range [0, {count})")
    return i


def _history_window_ns(history: Any) -> int | None:
    """The history window in nanoseconds, with the timestamp slack, or None for no history."""
    if history is None:
        return None
    if isinstance(history, (bool, np.bool_)) or not isinstance(history, _REAL_TYPES):
        raise TypeError(f"history: expected seconds (a number) or None, got {history!r}")
    seconds = float(history)
    if not (math.isfinite(seconds) and seconds >= 0):
        raise ValueError(f"history: expected seconds >= 0, got {seconds}")
    return None if seconds == 0 else round(seconds * 1e9) + _TIME_TOLERANCE_NS


def _class_map(
    classes: Mapping[str, str | None] | None, defaults: Mapping[str, str | None], kind: str
) -> dict[str, str | None]:
    """A validated copy of a user's class map; keys must be AV2 names (a typo would drop a class)."""
    if classes is None:
        return dict(defaults)
    if not isinstance(classes, Mapping):
        raise TypeError(f"classes: expected a mapping of AV2 {kind} to a class name or None, got {classes!r}")
    checked: dict[str, str | None] = {}
    for key, value in classes.items():
        if key not in defaults:
            raise ValueError(f"classes: {key!r} is not an AV2 {kind}; expected some of {', '.join(defaults)}")
        if value is not None and not isinstance(value, str):
            raise TypeError(f"classes: the class of {key!r} must be a str or None, got {value!r}")
        if value == "":
            raise ValueError(f"classes: the class of {key!r} is an empty name; use None to drop it")
        checked[key] = value
    return checked


def _only_json_in(directory: Path) -> Path | None:
    found = sorted(directory.glob("log_map_archive_*.json"))
    return found[0] if len(found) == 1 else None


# --- tables ----------------------------------------------------------------------------------------


def _read_table(path: Path, reader: Any, name: str, columns: Sequence[str], kind: str) -> Any:
    if not path.is_file():
        raise FileNotFoundError(f"{name}: no such file: {path}")
    try:
        table = reader(path)
    except (OSError, ValueError) as e:
        raise ValueError(f"{name}: cannot read {path} as {kind}: {e}") from None
    missing = [c for c in columns if c not in table.column_names]
    if missing:
        raise ValueError(f"{name}: {path} is not an Argoverse 2 {kind} file: no column {', '.join(missing)}")
    if table.num_rows == 0:
        raise ValueError(f"{name}: {path} has no rows")
    for column in columns:
        if table.column(column).null_count:
            raise ValueError(f"{name}: {path}: column {column!r} has missing values")
    return table


def _numbers(table: Any, column: str, dtype: Any, name: str, path: Path) -> npt.NDArray[Any]:
    values = np.asarray(table.column(column).to_numpy(), dtype=dtype)
    if values.dtype.kind == "f" and not np.isfinite(values).all():
        row = int(np.flatnonzero(~np.isfinite(values))[0])
        raise ValueError(f"{name}: {path}: column {column!r} is not finite at row {row}")
    return values


def _codes(table: Any, column: str) -> tuple[npt.NDArray[np.int64], list[str]]:
    """A string column as integer codes into its distinct values, in order of first appearance."""
    import pyarrow as pa  # type: ignore[import-untyped]

    values = table.column(column).combine_chunks()
    if pa.types.is_dictionary(values.type):
        values = values.dictionary_decode()
    encoded = values.dictionary_encode()
    return encoded.indices.to_numpy().astype(np.int64), [str(v) for v in encoded.dictionary.to_pylist()]


def _first(table: Any, column: str) -> Any:
    return table.column(column)[0].as_py()


# --- maps ------------------------------------------------------------------------------------------


def _ragged(parts: Sequence[npt.NDArray[np.float64]]) -> Ragged:
    offsets = np.zeros(len(parts) + 1, np.int64)
    np.cumsum([len(p) for p in parts], out=offsets[1:])
    vertices = np.concatenate(parts) if parts else np.zeros((0, 2))
    vertices = np.ascontiguousarray(vertices, dtype=np.float64)
    return {"vertices": _read_only(vertices), "offsets": _read_only(offsets)}


def split_ragged(layer: Mapping[str, npt.NDArray[Any]]) -> list[npt.NDArray[np.float64]]:
    """A ragged layer ``{"vertices", "offsets"}`` as a list of (M_i, 2) arrays (read-only views),
    the form :func:`planview.render_polygons` and :func:`planview.render_polylines` take."""
    vertices, offsets = layer["vertices"], layer["offsets"]
    return [vertices[a:b] for a, b in zip(offsets[:-1].tolist(), offsets[1:].tolist())]


def _xy(vertices: Any) -> npt.NDArray[np.float64]:
    """(x, y) of a list of {x, y, z} vertices (z dropped: plan views are flat)."""
    xy = np.array([(v["x"], v["y"]) for v in vertices], dtype=np.float64).reshape(-1, 2)
    if len(xy) == 0:
        raise ValueError("no vertices")
    if not np.isfinite(xy).all():
        raise ValueError("a vertex is not finite")
    return xy


def _crosswalk_polygon(
    edge1: npt.NDArray[np.float64], edge2: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """A pedestrian crossing's outline from its two long edges: edge1 forwards, then edge2 backwards
    (edge1[0], edge1[1], edge2[1], edge2[0]) when the edges run the same way, as in AV2's maps; an
    edge2 running the other way is taken forwards, so the ring never crosses itself."""
    if float(np.dot(edge1[-1] - edge1[0], edge2[-1] - edge2[0])) >= 0:
        edge2 = edge2[::-1]
    return np.concatenate([edge1, edge2])


def _resample(line: npt.NDArray[np.float64], count: int) -> npt.NDArray[np.float64]:
    """count points evenly spaced by arc length along a polyline, both ends included."""
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(line, axis=0).T))])
    if arc[-1] == 0:
        return np.repeat(line[:1], count, axis=0)
    at = np.linspace(0.0, arc[-1], count)
    return np.column_stack([np.interp(at, arc, line[:, 0]), np.interp(at, arc, line[:, 1])])


def _length(line: npt.NDArray[np.float64]) -> float:
    return float(np.hypot(*np.diff(line, axis=0).T).sum())


def _centerline(left: npt.NDArray[np.float64], right: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """The midline of a lane: both boundaries resampled to the same number of points by arc length
    (one every CENTERLINE_SPACING metres of the longer one, at least 2) and averaged pairwise."""
    if float(np.dot(left[-1] - left[0], right[-1] - right[0])) < 0:
        right = right[::-1]  # AV2 runs both boundaries along the lane; pair the ends up if not
    count = max(2, math.ceil(max(_length(left), _length(right)) / CENTERLINE_SPACING) + 1)
    return 0.5 * (_resample(left, count) + _resample(right, count))


def _unique_boundaries(
    lanes: Sequence[tuple[npt.NDArray[np.float64], str, npt.NDArray[np.float64], str]],
) -> tuple[list[npt.NDArray[np.float64]], list[str]]:
    """Every lane's left and right boundary once: neighbouring lanes share a boundary, with the same
    vertices in the same or (opposite directions of travel) reversed order. The first lane holding a
    boundary gives its mark type and direction."""
    seen: set[bytes] = set()
    lines, marks = [], []
    for left, left_mark, right, right_mark in lanes:
        for line, mark in ((left, left_mark), (right, right_mark)):
            # Exact comparison: a shared boundary is the same decimal text in the file.
            if line.tobytes() in seen or line[::-1].tobytes() in seen:
                continue
            seen.add(line.tobytes())
            lines.append(line)
            marks.append(mark)
    return lines, marks


class VectorMap(_ReadOnlyState):
    """An Argoverse 2 vector map's plan-view layers, in its city frame (see the module docstring).

    Attributes, each a ragged layer ``{"vertices": (M, 2) float64 C-contiguous, "offsets": (P + 1,)
    int64}`` (part i = ``vertices[offsets[i]:offsets[i + 1]]``), read-only, parts in file order:

    - ``drivable_area``: the drivable areas' ``area_boundary`` polygons (open rings).
    - ``crosswalk``: each pedestrian crossing's quadrilateral from its two edges, edge1[0],
      edge1[1], edge2[1], edge2[0] when the edges run the same way (as on AV2's maps); an edge2
      running the other way is taken forwards instead, so that the ring never crosses itself.
    - ``lane_boundary``: the left and right boundary polylines of every lane segment (all lane
      types: vehicle, bike, bus), each once when two lanes share it (in either direction), as the
      first lane holding it runs.
    - ``lane_centerline``: the midline of each lane segment, one per segment in file order: both
      boundaries resampled by arc length to the same number of points, one per CENTERLINE_SPACING
      (2 m) of the longer (at least 2), and averaged pairwise (the method of av2-api's
      ``compute_midpoint_line``). Forecasting maps also store a ``centerline``; on the sample
      scenario this midline stays within 0.15 m of it.

    ``lane_boundary_marks``: tuple of the AV2 mark type (``"SOLID_WHITE"``, ``"DASHED_YELLOW"``,
    ``"NONE"``, ...) of each lane_boundary polyline, aligned with its parts. ``source``: the JSON path.
    """

    def __init__(
        self,
        drivable_area: Ragged,
        crosswalk: Ragged,
        lane_boundary: Ragged,
        lane_boundary_marks: Sequence[str],
        lane_centerline: Ragged,
        source: Path | None = None,
    ) -> None:
        """Built by :func:`read_map`; the layers as described in the class docstring."""
        self.drivable_area = drivable_area
        self.crosswalk = crosswalk
        self.lane_boundary = lane_boundary
        self.lane_boundary_marks = tuple(lane_boundary_marks)
        self.lane_centerline = lane_centerline
        self.source = source
        _freeze(self.__dict__)

    def layers(self, lane_centerlines: bool = False) -> dict[str, Ragged]:
        """The layers by sample key: "drivable_area", "crosswalk", "lane_boundary" and, with
        lane_centerlines, "lane_centerline". New dicts around the shared read-only arrays."""
        layers = {
            "drivable_area": dict(self.drivable_area),
            "crosswalk": dict(self.crosswalk),
            "lane_boundary": dict(self.lane_boundary),
        }
        if lane_centerlines:
            layers["lane_centerline"] = dict(self.lane_centerline)
        return layers

    def __repr__(self) -> str:
        counts = ", ".join(
            f"{key}={len(layer['offsets']) - 1}" for key, layer in self.layers(lane_centerlines=True).items()
        )
        return f"VectorMap({counts})"


def _map_elements(data: dict[str, Any], key: str, parse: Any, path: Path, name: str) -> list[Any]:
    elements = data[key]
    if not isinstance(elements, dict):
        raise ValueError(f"{name}: {path}: {key!r} is not an object of elements by id")
    parsed = []
    for element_id, element in elements.items():
        try:
            parsed.append(parse(element))
        except (KeyError, TypeError, ValueError, IndexError) as e:
            raise ValueError(f"{name}: {path}: {key}[{element_id}] is malformed: {e!r}") from None
    return parsed


def _lane(element: dict[str, Any]) -> tuple[npt.NDArray[np.float64], str, npt.NDArray[np.float64], str]:
    left, right = _xy(element["left_lane_boundary"]), _xy(element["right_lane_boundary"])
    return left, str(element["left_lane_mark_type"]), right, str(element["right_lane_mark_type"])


def _crosswalk(element: dict[str, Any]) -> npt.NDArray[np.float64]:
    return _crosswalk_polygon(_xy(element["edge1"]), _xy(element["edge2"]))


def _load_map(path: Path, name: str) -> VectorMap:
    if not path.is_file():
        raise FileNotFoundError(f"{name}: no such file: {path}")
    try:
        data = json.loads(path.read_text())
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ValueError(f"{name}: {path} is not JSON: {e}") from None
    if not isinstance(data, dict) or any(key not in data for key in _MAP_KEYS):
        raise ValueError(
            f"{name}: {path} is not an Argoverse 2 map: expected the keys {', '.join(_MAP_KEYS)}"
        )
    areas = _map_elements(data, "drivable_areas", lambda e: _xy(e["area_boundary"]), path, name)
    crosswalks = _map_elements(data, "pedestrian_crossings", _crosswalk, path, name)
    lanes = _map_elements(data, "lane_segments", _lane, path, name)
    boundaries, marks = _unique_boundaries(lanes)
    return VectorMap(
        drivable_area=_ragged(areas),
        crosswalk=_ragged(crosswalks),
        lane_boundary=_ragged(boundaries),
        lane_boundary_marks=marks,
        lane_centerline=_ragged([_centerline(left, right) for left, _, right, _ in lanes]),
        source=path,
    )


def read_map(json_path: PathLike) -> VectorMap:
    """Read an Argoverse 2 map JSON (``log_map_archive_*.json``) into a :class:`VectorMap`.

    Uses its ``drivable_areas``, ``lane_segments`` and ``pedestrian_crossings`` (vertices {x, y, z},
    z dropped). Raises FileNotFoundError naming json_path when the file is missing, ValueError naming
    it for a file that is not JSON, lacks one of those keys or has a malformed element (named by id).
    """
    return _load_map(Path(json_path), "json_path")


# --- motion-forecasting scenarios ------------------------------------------------------------------


class _TrackRows(NamedTuple):
    """A scenario's rows as arrays: one per (track, timestep)."""

    track: npt.NDArray[np.int64]  # index into track_ids
    object_type: npt.NDArray[np.int64]  # index into type_names
    step: npt.NDArray[np.int64]
    x: npt.NDArray[np.float64]
    y: npt.NDArray[np.float64]
    yaw: npt.NDArray[np.float64]
    observed: npt.NDArray[np.bool_]
    track_ids: list[str]
    type_names: list[str]


class Scenario(_ReadOnlyState):
    """An Argoverse 2 motion-forecasting scenario, indexed for :meth:`sample`; see :func:`read_scenario`.

    Attributes: ``scenario_id``, ``city`` and ``focal_track_id`` (str); ``num_steps`` (110 in AV2:
    11 s at 10 Hz) and ``num_observed_steps`` (50: the steps before the forecast); ``track_ids``
    (list of str in file order, the ego "AV" included); ``track_types`` (track id -> AV2 object type);
    ``timestamps_ns`` ((num_steps,) int64, the steps' times, from the file's start and end
    timestamps); ``times`` ((num_steps,) float64, seconds since step 0); ``map`` (a
    :class:`VectorMap` or None); ``source`` (the parquet path). ``len(scenario)`` is num_steps.
    """

    def __init__(
        self,
        rows: _TrackRows,
        num_steps: int,
        timestamps_ns: npt.NDArray[np.int64],
        info: Mapping[str, str],
        classes: Mapping[str, str | None],
        vector_map: VectorMap | None,
        source: Path | None = None,
    ) -> None:
        """Built by :func:`read_scenario`, which parses and checks the rows."""
        self.scenario_id = info["scenario_id"]
        self.city = info["city"]
        self.focal_track_id = info["focal_track_id"]
        self.num_steps = num_steps
        self.num_observed_steps = int(rows.step[rows.observed].max()) + 1 if rows.observed.any() else 0
        self.track_ids = list(rows.track_ids)
        self.timestamps_ns = _read_only(np.asarray(timestamps_ns, np.int64))
        self.times = _read_only((self.timestamps_ns - self.timestamps_ns[0]) / 1e9)
        self._times_ns = self.timestamps_ns.tolist()
        self.map = vector_map
        self.source = source
        self._track_index = {track_id: i for i, track_id in enumerate(self.track_ids)}
        self._index_tracks(rows)
        self._index_boxes(rows, classes)
        _freeze(self.__dict__)

    def _index_tracks(self, rows: _TrackRows) -> None:
        """Rows sorted by (track, step): each track's poses are one contiguous run."""
        order = np.lexsort((rows.step, rows.track))
        track, step = rows.track[order], rows.step[order]
        self._track_starts = np.searchsorted(track, np.arange(len(self.track_ids) + 1)).tolist()
        self._track_steps = step
        self._steps_by_track = step.tolist()
        self._track_xy = np.ascontiguousarray(np.column_stack([rows.x[order], rows.y[order]]))
        self._track_poses = np.column_stack([rows.x[order], rows.y[order], rows.yaw[order]])
        # (track, step) -> row of the track-sorted arrays, -1 where the track is absent
        self._pose_row = np.full((len(self.track_ids), self.num_steps), -1, np.int64)
        self._pose_row[track, step] = np.arange(len(order))
        first_type = rows.object_type[order][np.asarray(self._track_starts[:-1])]
        self.track_types = {tid: rows.type_names[t] for tid, t in zip(self.track_ids, first_type)}

    def _index_boxes(self, rows: _TrackRows, classes: Mapping[str, str | None]) -> None:
        """The boxes of the kept classes sorted by (step, track), with each step's start."""
        class_of_type = [classes.get(name) for name in rows.type_names]
        kept_type = np.array([c is not None for c in class_of_type], bool)
        order = np.lexsort((rows.track, rows.step))
        order = order[kept_type[rows.object_type[order]]]
        types = rows.object_type[order]
        sizes = np.array([OBJECT_SIZES.get(name, OBJECT_SIZES["unknown"]) for name in rows.type_names])
        sizes = sizes.reshape(-1, 2)[types]
        self._boxes = np.column_stack([rows.x[order], rows.y[order], rows.yaw[order], sizes])
        self._box_classes = [class_of_type[t] for t in types.tolist()]
        self._box_track_ids = [self.track_ids[k] for k in rows.track[order].tolist()]
        self._step_starts = np.searchsorted(rows.step[order], np.arange(self.num_steps + 1)).tolist()
        # (track, step) -> row of the box arrays, so sample() can leave the ego out
        self._box_row = np.full((len(self.track_ids), self.num_steps), -1, np.int64)
        self._box_row[rows.track[order], rows.step[order]] = np.arange(len(order))

    def __len__(self) -> int:
        """The number of steps."""
        return self.num_steps

    def __repr__(self) -> str:
        return (
            f"Scenario({self.scenario_id!r}, city={self.city!r}, num_steps={self.num_steps}, "
            f"tracks={len(self.track_ids)}, map={self.map!r})"
        )

    def _track(self, ego: Any) -> int:
        track = self._track_index.get(ego) if isinstance(ego, str) else None
        if track is None:
            if not isinstance(ego, str):
                raise TypeError(f"ego: expected a track id (str), got {ego!r}")
            raise ValueError(f"ego: no track {ego!r} in scenario {self.scenario_id}")
        return track

    def _absent(self, ego: str, track: int, t: int) -> ValueError:
        steps = self._track_steps[self._track_starts[track] : self._track_starts[track + 1]]
        span = f"steps {steps[0]} to {steps[-1]}"
        return ValueError(f"ego: track {ego!r} is not present at t={t} (it has {len(steps)} {span})")

    def _boxes_without(self, track: int, t: int) -> tuple[npt.NDArray[np.float64], list[str], list[str]]:
        """Step t's boxes, classes and track ids, less those of ``track``."""
        start, stop = self._step_starts[t], self._step_starts[t + 1]
        skip = int(self._box_row[track, t])
        if skip < 0:
            return (
                self._boxes[start:stop].copy(),
                self._box_classes[start:stop],
                self._box_track_ids[start:stop],
            )
        boxes = np.concatenate((self._boxes[start:skip], self._boxes[skip + 1 : stop]))
        classes = self._box_classes[start:skip] + self._box_classes[skip + 1 : stop]
        return boxes, classes, self._box_track_ids[start:skip] + self._box_track_ids[skip + 1 : stop]

    def sample(
        self, t: int, ego: str = "AV", history: float | None = 5.0, lane_centerlines: bool = False
    ) -> Sample:
        """The plan-view sample of step t (0 <= t < num_steps) seen by track ``ego``, in the city frame.

        Keys:

        - "boxes": (N, 5) float64, a new array: (x, y, yaw_from_heading(heading), length, width) of
          every track present at step t whose object type maps to a class, except the ego; sizes
          from :data:`OBJECT_SIZES`. Ordered by track (file order).
        - "classes": list of N class names (:data:`OBJECT_CLASSES` or read_scenario's ``classes``).
        - "track_ids": list of the N boxes' track ids.
        - "ego_pose": (3,) float64 (x, y, yaw_from_heading(heading)) of the ego at t, the same as
          :func:`planview.ego_pose_from_heading`.
        - "history": (T, 2) float64 city positions of the ego over the last ``history`` seconds, up
          to and including t, oldest first (T = 1 at t = 0 or for a track that starts at t); left
          out when history is 0 or None.
        - "drivable_area", "crosswalk", "lane_boundary" and, with lane_centerlines,
          "lane_centerline": the map's ragged layers (see :class:`VectorMap`), when there is a map.
        - "t" (int), "timestamp_ns" (int) and "ego" (str).

        "ego_pose", "history" and the map layers' arrays are read-only views shared between samples:
        copy them before writing. Any track can be the ego. Raises TypeError or IndexError naming t
        for a step that is not an integer in range, TypeError or ValueError naming ego for an unknown
        track or one absent at t, and ValueError naming history for a negative or non-finite one.
        """
        t = _index(t, self.num_steps, "t")
        track = self._track(ego)
        pose_row = int(self._pose_row[track, t])
        if pose_row < 0:
            raise self._absent(ego, track, t)
        window_ns = _history_window_ns(history)
        boxes, classes, track_ids = self._boxes_without(track, t)
        out: Sample = {
            "boxes": boxes,
            "classes": classes,
            "track_ids": track_ids,
            "ego_pose": self._track_poses[pose_row],
            "t": t,
            "timestamp_ns": self._times_ns[t],
            "ego": ego,
        }
        if window_ns is not None:
            # bisect on lists: numpy's searchsorted costs microseconds per call on a scalar
            first_step = bisect.bisect_left(self._times_ns, self._times_ns[t] - window_ns)
            first = bisect.bisect_left(self._steps_by_track, first_step, self._track_starts[track], pose_row)
            out["history"] = self._track_xy[first : pose_row + 1]
        if self.map is not None:
            out.update(self.map.layers(lane_centerlines))
        return out


def _scenario_rows(table: Any, name: str, path: Path) -> tuple[_TrackRows, int]:
    track, track_ids = _codes(table, "track_id")
    object_type, type_names = _codes(table, "object_type")
    step = _numbers(table, "timestep", np.int64, name, path)
    num_steps = int(_first(table, "num_timestamps"))
    if step.min() < 0 or step.max() >= num_steps:
        raise ValueError(f"{name}: {path}: a timestep lies outside [0, num_timestamps = {num_steps})")
    cells = track * num_steps + step
    if len(np.unique(cells)) != len(cells):
        raise ValueError(f"{name}: {path}: a track has two rows for one timestep")
    heading = _numbers(table, "heading", np.float64, name, path)
    rows = _TrackRows(
        track=track,
        object_type=object_type,
        step=step,
        x=_numbers(table, "position_x", np.float64, name, path),
        y=_numbers(table, "position_y", np.float64, name, path),
        yaw=np.asarray(yaw_from_heading(heading)),
        observed=np.asarray(table.column("observed").to_numpy(), bool),
        track_ids=track_ids,
        type_names=type_names,
    )
    return rows, num_steps


def read_scenario(
    parquet: PathLike,
    map_json: PathLike | None = None,
    classes: Mapping[str, str | None] | None = None,
) -> Scenario:
    """Read an Argoverse 2 motion-forecasting scenario (``scenario_<id>.parquet``) into a :class:`Scenario`.

    map_json: the scenario's map; by default the ``log_map_archive_*.json`` beside the parquet when
    there is exactly one (else the scenario has no map). classes: AV2 object type -> class name or
    None (dropped), default :data:`OBJECT_CLASSES`; its keys must be AV2 object types, and types it
    leaves out are dropped (``{**OBJECT_CLASSES, "bus": None}`` drops buses).

    The rows are indexed once here (by step and by track, the map's layers flattened), so that
    :meth:`Scenario.sample` is a few slices. Step times are ``linspace(start_timestamp,
    end_timestamp, num_timestamps)``, as av2-api computes them. Raises ImportError without pyarrow,
    FileNotFoundError naming parquet or map_json for a missing file, ValueError naming parquet for a
    file that is not an AV2 scenario (missing columns or values, non-finite numbers, timesteps out of
    range, two rows for one track and step) and TypeError or ValueError naming classes for a bad map.
    """
    parquet_module, _ = _pyarrow()
    path = Path(parquet)
    class_map = _class_map(classes, OBJECT_CLASSES, "object type")
    table = _read_table(path, parquet_module.read_table, "parquet", _SCENARIO_COLUMNS, "parquet")
    rows, num_steps = _scenario_rows(table, "parquet", path)
    start, end = float(_first(table, "start_timestamp")), float(_first(table, "end_timestamp"))
    timestamps_ns = np.rint(np.linspace(start, end, num_steps)).astype(np.int64)
    if map_json is None:
        found = _only_json_in(path.parent)
        vector_map = None if found is None else _load_map(found, "map_json")
    else:
        vector_map = _load_map(Path(map_json), "map_json")
    info = {key: str(_first(table, key)) for key in ("scenario_id", "city", "focal_track_id")}
    return Scenario(rows, num_steps, timestamps_ns, info, class_map, vector_map, source=path)


# --- sensor-dataset logs ---------------------------------------------------------------------------


def _rotations(q_wxyz: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """(N, 3, 3) rotation matrices of (N, 4) quaternions (w, x, y, z), normalised first."""
    q = q_wxyz / np.linalg.norm(q_wxyz, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], axis=1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], axis=1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=1),
        ],
        axis=1,
    )


def _columns(table: Any, names: Sequence[str], name: str, path: Path) -> npt.NDArray[np.float64]:
    return np.column_stack([_numbers(table, c, np.float64, name, path) for c in names])


def _quaternions(table: Any, name: str, path: Path) -> npt.NDArray[np.float64]:
    q = _columns(table, _QUATERNION, name, path)
    if not (np.linalg.norm(q, axis=1) > 0.5).all():
        raise ValueError(f"{name}: {path}: a rotation (qw, qx, qy, qz) is not a unit quaternion")
    return q


class _EgoPoses(NamedTuple):
    """city_SE3_egovehicle at each annotation timestamp."""

    rotation: npt.NDArray[np.float64]  # (K, 3, 3)
    translation: npt.NDArray[np.float64]  # (K, 3)
    pose: npt.NDArray[np.float64]  # (K, 3) planview ego poses (x, y, yaw)


def _ego_poses(table: Any, timestamps: npt.NDArray[np.int64], name: str, path: Path) -> _EgoPoses:
    stamps = _numbers(table, "timestamp_ns", np.int64, name, path)
    order = np.argsort(stamps, kind="stable")
    stamps = stamps[order]
    at = np.minimum(np.searchsorted(stamps, timestamps), len(stamps) - 1)
    missing = stamps[at] != timestamps
    if missing.any():
        raise ValueError(f"{name}: {path}: no ego pose at annotation timestamp {timestamps[missing][0]} ns")
    rows = order[at]
    q = _quaternions(table, name, path)[rows]
    translation = _columns(table, _TRANSLATION, name, path)[rows]
    yaw = np.asarray(yaw_from_heading(heading_from_quaternion(q)))
    pose = np.column_stack([translation[:, :2], yaw])
    return _EgoPoses(_rotations(q), translation, pose)


class SensorLog(_ReadOnlyState):
    """An Argoverse 2 sensor-dataset log, its cuboids already in the city frame; see :func:`read_sensor_log`.

    Attributes: ``log_id`` (the directory name), ``city`` (from the map's file name, e.g. "PIT", or
    None), ``timestamps`` ((K,) int64 ns, the sorted distinct annotation timestamps, one sample
    each), ``map`` (a :class:`VectorMap` or None), ``source`` (the log directory). ``len(log)`` is K.
    """

    def __init__(
        self,
        annotations: Mapping[str, Any],
        frame_starts: Sequence[int],
        timestamps: npt.NDArray[np.int64],
        ego_poses: npt.NDArray[np.float64],
        vector_map: VectorMap | None,
        source: Path,
    ) -> None:
        """Built by :func:`read_sensor_log`: ``annotations`` holds the kept cuboids sorted by
        timestamp ("boxes", "centers", "classes", "categories", "track_uuids"), frame_starts the
        first of each timestamp's (K + 1 entries)."""
        self.log_id = source.name
        self.source = source
        self.timestamps = _read_only(np.asarray(timestamps, np.int64))
        self._times_ns = self.timestamps.tolist()
        self.map = vector_map
        match = (
            None if vector_map is None or vector_map.source is None else _CITY.search(vector_map.source.name)
        )
        self.city = match.group(1) if match else None
        self._boxes = annotations["boxes"]
        self._centers = annotations["centers"]
        self._classes = list(annotations["classes"])
        self._categories = list(annotations["categories"])
        self._track_uuids = list(annotations["track_uuids"])
        self._starts = list(frame_starts)
        self._ego_poses = ego_poses
        self._ego_xy = np.ascontiguousarray(ego_poses[:, :2])
        _freeze(self.__dict__)

    def __len__(self) -> int:
        """The number of annotated timestamps."""
        return len(self.timestamps)

    def __repr__(self) -> str:
        return f"SensorLog({self.log_id!r}, city={self.city!r}, timestamps={len(self)}, map={self.map!r})"

    def _span(self, i: Any) -> tuple[int, int, int]:
        i = _index(i, len(self), "i")
        return i, self._starts[i], self._starts[i + 1]

    def sample(self, i: int, history: float | None = 5.0, lane_centerlines: bool = False) -> Sample:
        """The plan-view sample of annotation timestamp i (0 <= i < len(log)), in the city frame.

        Keys as :meth:`Scenario.sample`'s: "boxes" ((N, 5) float64, a new array: the city-frame x,
        y and yaw of the cuboids whose category maps to a class, with their own length_m and
        width_m; see the module docstring), "classes", "track_ids" (the cuboids' track_uuid),
        "ego_pose" ((3,), the ego's (x, y, yaw_from_heading(heading)) from city_SE3_egovehicle at
        this timestamp), "history" ((T, 2) the ego's city positions at the annotation timestamps of
        the last ``history`` seconds up to and including this one, oldest first; none for 0 or
        None), the map layers when there is a map, "index" (i) and "timestamp_ns". "ego_pose",
        "history" and the layers' arrays are shared read-only views. Raises TypeError or IndexError
        naming i, and ValueError naming history for a negative or non-finite one.
        """
        i, start, stop = self._span(i)
        window_ns = _history_window_ns(history)
        out: Sample = {
            "boxes": self._boxes[start:stop].copy(),
            "classes": self._classes[start:stop],
            "track_ids": self._track_uuids[start:stop],
            "ego_pose": self._ego_poses[i],
            "index": i,
            "timestamp_ns": self._times_ns[i],
        }
        if window_ns is not None:
            first = bisect.bisect_left(self._times_ns, self._times_ns[i] - window_ns)
            out["history"] = self._ego_xy[first : i + 1]
        if self.map is not None:
            out.update(self.map.layers(lane_centerlines))
        return out

    def track_uuids(self, i: int) -> list[str]:
        """The track_uuid of each box of ``sample(i)``, in order."""
        _, start, stop = self._span(i)
        return self._track_uuids[start:stop]

    def categories(self, i: int) -> list[str]:
        """The AV2 annotation category of each box of ``sample(i)``, in order."""
        _, start, stop = self._span(i)
        return self._categories[start:stop]

    def centers(self, i: int) -> npt.NDArray[np.float64]:
        """(N, 3) city-frame cuboid centres (x, y, z) of ``sample(i)``'s boxes, a read-only view."""
        _, start, stop = self._span(i)
        return self._centers[start:stop]


def _city_boxes(
    table: Any, rows: npt.NDArray[np.int64], poses: _EgoPoses, frame: npt.NDArray[np.int64], path: Path
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Cuboid rows taken from the egovehicle frame to the city frame, all at once (module docstring):
    the boxes (N, 5) and the centres (N, 3), read-only."""
    rotation, translation = poses.rotation[frame], poses.translation[frame]
    box_centers = _columns(table, _TRANSLATION, "log_dir", path)[rows]
    centers = np.einsum("nij,nj->ni", rotation, box_centers) + translation
    box_front = _rotations(_quaternions(table, "log_dir", path)[rows])[:, :, 0]
    front = np.einsum("nij,nj->ni", rotation, box_front)
    yaw = np.asarray(yaw_from_heading(np.arctan2(front[:, 1], front[:, 0])))
    sizes = _columns(table, ("length_m", "width_m"), "log_dir", path)[rows]
    if not (sizes > 0).all():
        raise ValueError(f"log_dir: {path}: a cuboid's length_m or width_m is not > 0")
    boxes = np.column_stack([centers[:, :2], yaw, sizes])
    return _read_only(boxes), _read_only(np.ascontiguousarray(centers))


def read_sensor_log(log_dir: PathLike, classes: Mapping[str, str | None] | None = None) -> SensorLog:
    """Read an Argoverse 2 sensor-dataset log directory into a :class:`SensorLog`.

    Reads ``annotations.feather`` (cuboids in the egovehicle frame), ``city_SE3_egovehicle.feather``
    (ego poses; one must exist at every annotation timestamp) and, when there is exactly one,
    ``map/log_map_archive_*.json``. Every cuboid is taken to the city frame here, vectorised.
    classes: AV2 annotation category -> class name or None (dropped), default
    :data:`CATEGORY_CLASSES`; its keys must be AV2 categories, and categories it leaves out are
    dropped. Raises ImportError without pyarrow, FileNotFoundError naming log_dir for a missing
    directory or file, ValueError naming log_dir for files that are not AV2's (missing columns or
    values, non-finite numbers, sizes not > 0, an annotation timestamp without a pose) and TypeError
    or ValueError naming classes for a bad map.
    """
    _, feather = _pyarrow()
    path = Path(log_dir)
    if not path.is_dir():
        raise FileNotFoundError(f"log_dir: no such directory: {path}")
    class_map = _class_map(classes, CATEGORY_CLASSES, "annotation category")
    table = _read_table(
        path / "annotations.feather", feather.read_table, "log_dir", _ANNOTATION_COLUMNS, "feather"
    )
    pose_table = _read_table(
        path / "city_SE3_egovehicle.feather", feather.read_table, "log_dir", _POSE_COLUMNS, "feather"
    )
    stamps = _numbers(table, "timestamp_ns", np.int64, "log_dir", path)
    timestamps = np.unique(stamps)
    poses = _ego_poses(pose_table, timestamps, "log_dir", path)
    category, category_names = _codes(table, "category")
    class_of_code = [class_map.get(name) for name in category_names]
    kept = np.array([c is not None for c in class_of_code], bool)[category]
    rows = np.flatnonzero(kept)
    rows = rows[np.argsort(stamps[rows], kind="stable")]
    frame = np.searchsorted(timestamps, stamps[rows])
    boxes, centers = _city_boxes(table, rows, poses, frame, path)
    uuids = table.column("track_uuid").to_pylist()
    annotations = {
        "boxes": boxes,
        "centers": centers,
        "classes": [class_of_code[c] for c in category[rows].tolist()],
        "categories": [category_names[c] for c in category[rows].tolist()],
        "track_uuids": [str(uuids[r]) for r in rows.tolist()],
    }
    starts = np.searchsorted(frame, np.arange(len(timestamps) + 1)).tolist()
    map_path = _only_json_in(path / "map")
    vector_map = None if map_path is None else _load_map(map_path, "log_dir")
    return SensorLog(annotations, starts, timestamps, _read_only(poses.pose), vector_map, path)


#: The channels of :func:`spec`, in order (its ``channel_names``).
SPEC_CHANNELS = (
    "vehicle",
    "pedestrian/cyclist",
    "ego",
    "drivable_area",
    "crosswalk",
    "lane_boundary",
    "history",
)


def spec(
    grid: Any = None,
    mode: str = "binary",
    dtype: npt.DTypeLike = np.uint8,
    view: str = "travel",
    lane_centerlines: bool = False,
    lane_thickness: float = 0.2,
    history_thickness: float = 0.5,
) -> Any:
    """A ready :class:`planview.PlanView` for the samples of :func:`read_scenario` and
    :func:`read_sensor_log`.

    Channels (:data:`SPEC_CHANNELS`): vehicles; pedestrians and cyclists; the ego's own box
    (4.5 m x 1.9 m); the drivable area (polygons); pedestrian crossings (polygons); lane boundaries
    (polylines, ``lane_thickness`` metres); the ego's history (``history_thickness`` metres, fading
    with age in float outputs and in coverage mode, solid in binary uint8). ``lane_centerlines=True``
    adds a "lane_centerline" channel before the history (samples then need
    ``sample(..., lane_centerlines=True)``).

    grid: a :class:`planview.PlanGrid`; default 512 x 512 px over 64 m x 64 m centred on the ego
    (X and Y in [-32, 32)), which suits both views. mode: "binary" or "coverage" (where map tiles
    that share an edge add up without a seam). dtype: uint8 (default), bool (binary only), float32
    or float64. view: "travel" (the ego heads up) or "north" (north up, from the sample's
    ``"ego_pose"``).

    Example::

        import planview as pv
        from planview import av2

        scenario = av2.read_scenario("scenario_<id>.parquet")
        spec = av2.spec()
        img = spec(scenario.sample(49))        # (7, 512, 512) uint8
        rgb = spec.colorize(img)               # map under the objects
    """
    from ._core import PlanGrid
    from .spec import Layer, PlanView

    if grid is None:
        grid = PlanGrid(x_range=(-32.0, 32.0), y_range=(-32.0, 32.0))
    fade = mode == "coverage" or np.dtype(dtype).kind == "f"
    layers = [
        Layer("drivable_area", "polygons"),
        Layer("crosswalk", "polygons"),
        Layer("lane_boundary", "polylines", thickness=lane_thickness),
    ]
    if lane_centerlines:
        layers.append(Layer("lane_centerline", "polylines", thickness=lane_thickness))
    layers.append(Layer("history", "history", thickness=history_thickness, fade=fade))
    return PlanView(
        grid,
        classes={"vehicle": 0, "pedestrian": 1, "cyclist": 1},
        view=view,
        ego_marker=True,
        mode=mode,
        dtype=dtype,
        layers=layers,
    )
