"""planview.av2 on the real Argoverse 2 files in tests/data/av2.

Expected values come from the raw columns, read here with pyarrow, and from independent numpy code
(quaternion products for the SE(3) poses, shapely for polygons), never from planview.av2 itself.
"""

from __future__ import annotations

import json
import math
import pickle
import shutil
import subprocess
import sys
from collections import defaultdict

import numpy as np
import planview as pv
import pytest
import shapely
from _helpers import REPO, pixel_centres

pa = pytest.importorskip("pyarrow")
import pyarrow.compute as pc  # noqa: E402
import pyarrow.feather as feather  # noqa: E402
import pyarrow.parquet as parquet  # noqa: E402
from planview import av2  # noqa: E402

DATA = REPO / "tests" / "data" / "av2"
SCENARIO_DIR = DATA / "motion_forecasting" / "0a1e6f0a-1817-4a98-b02e-db8c9327d151"
PARQUET = SCENARIO_DIR / "scenario_0a1e6f0a-1817-4a98-b02e-db8c9327d151.parquet"
SCENARIO_MAP = SCENARIO_DIR / "log_map_archive_0a1e6f0a-1817-4a98-b02e-db8c9327d151.json"
LOG = DATA / "sensor" / "val" / "7fab2350-7eaf-3b7e-a39d-6937a4c1bede"
LOG_MAP = LOG / "map" / "log_map_archive_7fab2350-7eaf-3b7e-a39d-6937a4c1bede____PIT_city_47896.json"
TWO_PI = 2 * math.pi

#: AV2's motion-forecasting object types (av2-api data_schema.py, ObjectType).
AV2_OBJECT_TYPES = {
    "vehicle",
    "pedestrian",
    "motorcyclist",
    "cyclist",
    "bus",
    "static",
    "background",
    "construction",
    "riderless_bicycle",
    "unknown",
}
#: AV2's 30 sensor-dataset annotation categories (av2-api datasets/sensor/constants.py).
AV2_CATEGORIES = set(
    """ANIMAL ARTICULATED_BUS BICYCLE BICYCLIST BOLLARD BOX_TRUCK BUS CONSTRUCTION_BARREL CONSTRUCTION_CONE
    DOG LARGE_VEHICLE MESSAGE_BOARD_TRAILER MOBILE_PEDESTRIAN_CROSSING_SIGN MOTORCYCLE MOTORCYCLIST
    OFFICIAL_SIGNALER PEDESTRIAN RAILED_VEHICLE REGULAR_VEHICLE SCHOOL_BUS SIGN STOP_SIGN STROLLER
    TRAFFIC_LIGHT_TRAILER TRUCK TRUCK_CAB VEHICULAR_TRAILER WHEELCHAIR WHEELED_DEVICE WHEELED_RIDER""".split()
)
PLANVIEW_CLASSES = {"vehicle", "pedestrian", "cyclist", None}


def angle_gap(a, b):
    """|a - b| on the circle, in [0, pi]."""
    return np.abs((np.asarray(a) - np.asarray(b) + math.pi) % TWO_PI - math.pi)


def front(yaw):
    """The facing direction of a planview row: R(yaw) (0, 1)."""
    yaw = np.asarray(yaw)
    return np.stack([-np.sin(yaw), np.cos(yaw)], axis=-1)


def split(layer):
    vertices, offsets = layer["vertices"], layer["offsets"]
    return [vertices[offsets[k] : offsets[k + 1]] for k in range(len(offsets) - 1)]


def xy(vertices):
    return np.array([[v["x"], v["y"]] for v in vertices])


# --- raw data, read independently -------------------------------------------------------------------


@pytest.fixture(scope="module")
def scenario():
    return av2.read_scenario(PARQUET)


@pytest.fixture(scope="module")
def raw_tracks():
    """(track_id, timestep) -> row dict of the parquet, and track_id -> its sorted timesteps."""
    table = parquet.read_table(PARQUET).to_pylist()
    rows = {(r["track_id"], r["timestep"]): r for r in table}
    steps = defaultdict(list)
    for r in table:
        steps[r["track_id"]].append(r["timestep"])
    return rows, {k: sorted(v) for k, v in steps.items()}, table[0]


@pytest.fixture(scope="module")
def log():
    return av2.read_sensor_log(LOG)


@pytest.fixture(scope="module")
def raw_log():
    annotations = feather.read_table(LOG / "annotations.feather").to_pylist()
    poses = {
        r["timestamp_ns"]: r for r in feather.read_table(LOG / "city_SE3_egovehicle.feather").to_pylist()
    }
    by_key = {(r["timestamp_ns"], r["track_uuid"]): r for r in annotations}
    assert len(by_key) == len(annotations), "a track_uuid is unique within a timestamp"
    return annotations, by_key, poses


# --- independent SE(3) ------------------------------------------------------------------------------


def quat_mul(p, q):
    """Hamilton product of quaternions (w, x, y, z)."""
    pw, pv_ = p[0], np.asarray(p[1:])
    qw, qv = q[0], np.asarray(q[1:])
    w = pw * qw - pv_ @ qv
    v = pw * qv + qw * pv_ + np.cross(pv_, qv)
    return np.array([w, *v])


def quat_rotate(q, v):
    """v turned by the unit quaternion q: the vector part of q (0, v) q*."""
    q = np.asarray(q, float) / np.linalg.norm(q)
    conj = q * np.array([1, -1, -1, -1])
    return quat_mul(quat_mul(q, np.array([0.0, *v])), conj)[1:]


def quat(row):
    return np.array([row["qw"], row["qx"], row["qy"], row["qz"]])


def translation(row):
    return np.array([row["tx_m"], row["ty_m"], row["tz_m"]])


def ego_from_city(pose_row, p_city):
    """The SE(3) inverse of city_SE3_egovehicle applied to a city point: R^T (p - t), R^T from q*."""
    conj = quat(pose_row) * np.array([1, -1, -1, -1])
    return quat_rotate(conj, np.asarray(p_city) - translation(pose_row))


def heading_of(q):
    """The heading of a rotation's x axis seen from above."""
    forward = quat_rotate(q, [1.0, 0.0, 0.0])
    return math.atan2(forward[1], forward[0])


# --- tables -----------------------------------------------------------------------------------------


def test_object_tables_cover_every_av2_type():
    assert set(av2.OBJECT_SIZES) == AV2_OBJECT_TYPES
    assert set(av2.OBJECT_CLASSES) == AV2_OBJECT_TYPES
    assert set(av2.CATEGORY_CLASSES) == AV2_CATEGORIES and len(AV2_CATEGORIES) == 30
    assert set(av2.OBJECT_CLASSES.values()) <= PLANVIEW_CLASSES
    assert set(av2.CATEGORY_CLASSES.values()) <= PLANVIEW_CLASSES
    for length, width in av2.OBJECT_SIZES.values():
        assert length >= width > 0
    assert av2.OBJECT_CLASSES["bus"] == "vehicle" and av2.OBJECT_CLASSES["static"] is None
    assert av2.CATEGORY_CLASSES["REGULAR_VEHICLE"] == "vehicle" and av2.CATEGORY_CLASSES["BOLLARD"] is None


# --- scenarios --------------------------------------------------------------------------------------


def test_scenario_metadata_matches_the_file(scenario, raw_tracks):
    rows, steps, first = raw_tracks
    assert scenario.num_steps == len(scenario) == first["num_timestamps"] == 110
    assert set(scenario.track_ids) == set(steps) and "AV" in scenario.track_ids
    assert len(scenario.track_ids) == len(steps)
    assert scenario.scenario_id == first["scenario_id"]
    assert scenario.city == first["city"]
    assert scenario.focal_track_id == first["focal_track_id"]
    assert scenario.num_observed_steps == 1 + max(step for (_, step), r in rows.items() if r["observed"])
    ts = scenario.timestamps_ns
    assert ts.dtype == np.int64 and ts.shape == (110,)
    assert abs(ts[0] - first["start_timestamp"]) < 1000 and abs(ts[-1] - first["end_timestamp"]) < 1000
    assert np.all(np.abs(np.diff(ts) - 100_000_000) < 1000)  # 10 Hz
    np.testing.assert_allclose(scenario.times, np.arange(110) / 10, atol=1e-9)
    assert scenario.track_types == {tid: rows[(tid, s[0])]["object_type"] for tid, s in steps.items()}


@pytest.mark.parametrize("t", [0, 49, 50, 109])
def test_scenario_boxes_match_the_raw_rows(scenario, raw_tracks, t):
    rows, _, _ = raw_tracks
    sample = scenario.sample(t)
    boxes, classes, ids = sample["boxes"], sample["classes"], sample["track_ids"]
    expected = {
        tid
        for (tid, step), r in rows.items()
        if step == t and tid != "AV" and av2.OBJECT_CLASSES[r["object_type"]] is not None
    }
    assert boxes.dtype == np.float64 and boxes.shape == (len(expected), 5)
    assert len(classes) == len(ids) == len(boxes) and set(ids) == expected
    for box, cls, tid in zip(boxes, classes, ids):
        r = rows[(tid, t)]
        assert box[0] == r["position_x"] and box[1] == r["position_y"]
        assert 0 <= box[2] < TWO_PI
        assert angle_gap(box[2], r["heading"] - math.pi / 2) < 1e-12
        np.testing.assert_allclose(
            front(box[2]), [math.cos(r["heading"]), math.sin(r["heading"])], atol=1e-12
        )
        assert tuple(box[3:]) == av2.OBJECT_SIZES[r["object_type"]]
        assert cls == av2.OBJECT_CLASSES[r["object_type"]]


def raw_history(rows, steps, track, t, seconds):
    kept = [s for s in steps[track] if t - seconds * 10 - 1e-9 <= s <= t]
    return np.array([[rows[(track, s)]["position_x"], rows[(track, s)]["position_y"]] for s in kept])


@pytest.mark.parametrize("t", [0, 1, 30, 50, 109])
def test_scenario_ego_pose_and_history_follow_the_av_track(scenario, raw_tracks, t):
    rows, steps, _ = raw_tracks
    sample = scenario.sample(t)
    av = rows[("AV", t)]
    np.testing.assert_array_equal(
        sample["ego_pose"], pv.ego_pose_from_heading(av["position_x"], av["position_y"], av["heading"])
    )
    assert sample["ego"] == "AV" and sample["t"] == t and sample["timestamp_ns"] == scenario.timestamps_ns[t]
    history = sample["history"]
    assert history.shape == (min(t, 50) + 1, 2)
    np.testing.assert_array_equal(history, raw_history(rows, steps, "AV", t, 5.0))
    np.testing.assert_array_equal(
        scenario.sample(t, history=1.0)["history"], raw_history(rows, steps, "AV", t, 1.0)
    )
    assert "history" not in scenario.sample(t, history=0)
    assert "history" not in scenario.sample(t, history=None)


def test_any_track_can_be_the_ego(scenario, raw_tracks):
    rows, steps, _ = raw_tracks
    late = max((tid for tid in steps if tid != "AV"), key=lambda tid: steps[tid][0])  # starts latest
    for ego in (scenario.focal_track_id, late):
        t = steps[ego][0] + 3
        sample = scenario.sample(t, ego=ego)
        r = rows[(ego, t)]
        np.testing.assert_array_equal(
            sample["ego_pose"], pv.ego_pose_from_heading(r["position_x"], r["position_y"], r["heading"])
        )
        assert ego not in sample["track_ids"] and "AV" in sample["track_ids"]
        np.testing.assert_array_equal(sample["history"], raw_history(rows, steps, ego, t, 5.0))
        assert sample["ego"] == ego
    assert len(scenario.sample(steps[late][0], ego=late)["history"]) == 1


def test_scenario_class_override(scenario, raw_tracks):
    rows, _, _ = raw_tracks
    classes = {**av2.OBJECT_CLASSES, "pedestrian": None, "static": "obstacle"}
    other = av2.read_scenario(PARQUET, classes=classes)
    t = 20
    sample = other.sample(t)
    assert "pedestrian" not in sample["classes"]
    statics = [tid for (tid, s), r in rows.items() if s == t and r["object_type"] == "static"]
    assert statics, "the scenario has static objects at this step"
    by_id = dict(zip(sample["track_ids"], zip(sample["classes"], sample["boxes"])))
    for tid in statics:
        cls, box = by_id[tid]
        assert cls == "obstacle" and tuple(box[3:]) == av2.OBJECT_SIZES["static"]
    # a partial map drops the types it leaves out
    only_vehicles = av2.read_scenario(PARQUET, classes={"vehicle": "car"}).sample(t)
    expected = {
        tid for (tid, s), r in rows.items() if s == t and tid != "AV" and r["object_type"] == "vehicle"
    }
    assert set(only_vehicles["track_ids"]) == expected and set(only_vehicles["classes"]) == {"car"}


@pytest.mark.parametrize(
    "classes, error",
    [
        ({"vehicle": 3}, TypeError),
        ({"vehicle": ""}, ValueError),
        ({"car": "vehicle"}, ValueError),
        ({"REGULAR_VEHICLE": "vehicle"}, ValueError),
        (["vehicle"], TypeError),
    ],
)
def test_bad_class_maps_name_classes(classes, error):
    with pytest.raises(error, match="classes"):
        av2.read_scenario(PARQUET, classes=classes)
    sensor_classes = {"REGULAR_VEHICLE": 3} if classes == {"vehicle": 3} else classes
    if sensor_classes != {"REGULAR_VEHICLE": "vehicle"}:
        with pytest.raises((TypeError, ValueError), match="classes"):
            av2.read_sensor_log(LOG, classes=sensor_classes)


def test_bad_t_and_ego(scenario, raw_tracks):
    _, steps, _ = raw_tracks
    for t in (-1, 110, 10**6):
        with pytest.raises(IndexError, match="t: "):
            scenario.sample(t)
    for t in (1.5, "3", True, None):
        with pytest.raises(TypeError, match="t: "):
            scenario.sample(t)
    assert scenario.sample(np.int64(7))["t"] == 7
    with pytest.raises(ValueError, match="ego: no track 'nobody'"):
        scenario.sample(0, ego="nobody")
    with pytest.raises(TypeError, match="ego"):
        scenario.sample(0, ego=5)
    short = next(tid for tid, s in steps.items() if s[0] > 0)
    with pytest.raises(ValueError, match=rf"ego: track '{short}' is not present at t=0"):
        scenario.sample(0, ego=short)
    for history, error in ((-1.0, ValueError), (math.nan, ValueError), ("5", TypeError), (True, TypeError)):
        with pytest.raises(error, match="history"):
            scenario.sample(0, history=history)


def test_sample_arrays_are_shared_and_read_only(scenario):
    a, b = scenario.sample(10), scenario.sample(80, ego=scenario.focal_track_id)
    for key in ("drivable_area", "crosswalk", "lane_boundary"):
        assert a[key]["vertices"] is b[key]["vertices"] and a[key]["offsets"] is b[key]["offsets"]
        with pytest.raises(ValueError):
            a[key]["vertices"][0, 0] = 0.0
    for key in ("ego_pose", "history"):
        assert not a[key].flags.writeable
    assert a["boxes"].flags.writeable  # a new array per sample
    a["boxes"][:] = 0
    assert scenario.sample(10)["boxes"].any()
    assert "lane_centerline" not in a
    assert (
        scenario.sample(10, lane_centerlines=True)["lane_centerline"]["vertices"]
        is (scenario.map.lane_centerline["vertices"])
    )


def test_scenario_survives_pickling_read_only(scenario):
    clone = pickle.loads(pickle.dumps(scenario))
    a, b = scenario.sample(42, lane_centerlines=True), clone.sample(42, lane_centerlines=True)
    assert a.keys() == b.keys()
    for key in a:
        if isinstance(a[key], dict):
            for part in a[key]:
                np.testing.assert_array_equal(a[key][part], b[key][part])
                assert not b[key][part].flags.writeable
        elif isinstance(a[key], np.ndarray):
            np.testing.assert_array_equal(a[key], b[key])
        else:
            assert a[key] == b[key]
    assert not b["history"].flags.writeable and not b["ego_pose"].flags.writeable


def test_map_beside_the_parquet_is_optional(tmp_path):
    shutil.copy(PARQUET, tmp_path / PARQUET.name)
    alone = av2.read_scenario(tmp_path / PARQUET.name)
    assert alone.map is None
    assert not {"drivable_area", "crosswalk", "lane_boundary"} & alone.sample(5).keys()
    explicit = av2.read_scenario(tmp_path / PARQUET.name, map_json=SCENARIO_MAP)
    assert len(explicit.sample(5)["crosswalk"]["offsets"]) == 7
    for name in ("log_map_archive_a.json", "log_map_archive_b.json"):
        shutil.copy(SCENARIO_MAP, tmp_path / name)
    assert av2.read_scenario(tmp_path / PARQUET.name).map is None  # two candidates: neither is guessed


def test_samples_render_through_planview(scenario, log):
    spec = pv.PlanView(classes={"vehicle": 0, "pedestrian": 1, "cyclist": 2}, history=True)
    for sample in (scenario.sample(60), log.sample(60)):
        img = spec(sample)
        assert img.shape == (4, 512, 512)
        assert img[0].any() and img[3].any()


# --- maps -------------------------------------------------------------------------------------------


def distinct_boundaries(data):
    """Each lane boundary of the JSON once, as a tuple of vertices, shared ones in either direction."""
    seen = {}
    for lane in data["lane_segments"].values():
        for side in ("left", "right"):
            line = tuple(map(tuple, xy(lane[f"{side}_lane_boundary"])))
            if line not in seen and line[::-1] not in seen:
                seen[line] = lane[f"{side}_lane_mark_type"]
    return seen


@pytest.mark.parametrize("path", [SCENARIO_MAP, LOG_MAP], ids=["forecasting", "sensor"])
def test_map_layers_match_the_json(path):
    data = json.loads(path.read_text())
    vector_map = av2.read_map(path)
    layers = vector_map.layers(lane_centerlines=True)
    for layer in layers.values():
        vertices, offsets = layer["vertices"], layer["offsets"]
        assert vertices.dtype == np.float64 and vertices.ndim == 2 and vertices.shape[1] == 2
        assert vertices.flags.c_contiguous and not vertices.flags.writeable
        assert offsets.dtype == np.int64 and offsets[0] == 0 and offsets[-1] == len(vertices)
        assert np.all(np.diff(offsets) > 0) and not offsets.flags.writeable
    areas = split(layers["drivable_area"])
    assert len(areas) == len(data["drivable_areas"])
    for area, element in zip(areas, data["drivable_areas"].values()):
        np.testing.assert_array_equal(area, xy(element["area_boundary"]))
    boundaries = distinct_boundaries(data)
    lines = split(layers["lane_boundary"])
    assert len(lines) == len(boundaries) == len(vector_map.lane_boundary_marks)
    found = set()
    for line, mark in zip(lines, vector_map.lane_boundary_marks):
        key = tuple(map(tuple, line))
        key = key if key in boundaries else key[::-1]
        assert boundaries[key] == mark
        found.add(key)
    assert found == set(boundaries)
    assert len(split(layers["crosswalk"])) == len(data["pedestrian_crossings"])
    assert len(split(layers["lane_centerline"])) == len(data["lane_segments"])


@pytest.mark.parametrize("path", [SCENARIO_MAP, LOG_MAP], ids=["forecasting", "sensor"])
def test_crosswalks_are_simple_quads_of_their_edges(path):
    data = json.loads(path.read_text())
    quads = split(av2.read_map(path).crosswalk)
    for quad, element in zip(quads, data["pedestrian_crossings"].values()):
        edge1, edge2 = xy(element["edge1"]), xy(element["edge2"])
        assert quad.shape == (4, 2)
        assert shapely.Polygon(quad).is_valid
        assert {tuple(p) for p in quad} == {tuple(p) for p in np.concatenate([edge1, edge2])}
        np.testing.assert_array_equal(quad[:2], edge1)


def test_crosswalk_with_edges_in_opposite_directions_stays_simple(tmp_path):
    data = json.loads(SCENARIO_MAP.read_text())
    for element in data["pedestrian_crossings"].values():
        element["edge2"] = element["edge2"][::-1]
        e1, e2 = xy(element["edge1"]), xy(element["edge2"])
        assert not shapely.Polygon([e1[0], e1[1], e2[1], e2[0]]).is_valid  # the naive order would cross
    path = tmp_path / "log_map_archive_reversed.json"
    path.write_text(json.dumps(data))
    for quad in split(av2.read_map(path).crosswalk):
        assert shapely.Polygon(quad).is_valid


@pytest.mark.parametrize("path", [SCENARIO_MAP, LOG_MAP], ids=["forecasting", "sensor"])
def test_lane_centerlines_run_midway_between_the_boundaries(path):
    data = json.loads(path.read_text())
    centerlines = split(av2.read_map(path).lane_centerline)
    for line, lane in zip(centerlines, data["lane_segments"].values()):
        left, right = xy(lane["left_lane_boundary"]), xy(lane["right_lane_boundary"])
        np.testing.assert_allclose(line[0], (left[0] + right[0]) / 2, atol=1e-9)
        np.testing.assert_allclose(line[-1], (left[-1] + right[-1]) / 2, atol=1e-9)
        longest = max(shapely.LineString(left).length, shapely.LineString(right).length)
        assert len(line) >= 2 and longest / (len(line) - 1) <= av2.CENTERLINE_SPACING + 1e-9
        if "centerline" in lane:  # forecasting maps store AV2's own centreline
            assert (
                shapely.LineString(line).hausdorff_distance(shapely.LineString(xy(lane["centerline"]))) < 0.25
            )


@pytest.mark.parametrize("source", ["scenario", "log"])
def test_polygon_layers_render_as_point_in_polygon(scenario, log, source):
    sample = scenario.sample(60) if source == "scenario" else log.sample(100)
    polygons = split(sample["drivable_area"]) + split(sample["crosswalk"])
    ego_frame = [pv.world_points_to_ego(p, sample["ego_pose"]) for p in polygons]
    grid = pv.PlanGrid((160, 160), (-40.0, 40.0), (-40.0, 40.0))
    img = pv.render_polygons(ego_frame, [0] * len(ego_frame), grid, 1)[0].astype(bool)
    xs, ys = pixel_centres(grid.size, grid.x_range, grid.y_range)
    points = shapely.points(xs, ys)
    inside = np.zeros(grid.size, bool)
    near_edge = np.zeros(grid.size, bool)
    for p in ego_frame:
        shape = shapely.Polygon(p)
        inside |= shapely.contains_xy(shape, xs, ys)
        near_edge |= shapely.distance(shape.boundary, points) < 1e-9
    assert inside.sum() > 1000 and (~inside).sum() > 1000  # both sides well represented
    np.testing.assert_array_equal(img[~near_edge], inside[~near_edge])


# --- sensor logs ------------------------------------------------------------------------------------


def test_sensor_log_timestamps(log, raw_log):
    annotations, _, _ = raw_log
    expected = np.unique([r["timestamp_ns"] for r in annotations])
    assert log.timestamps.dtype == np.int64 and np.all(np.diff(log.timestamps) > 0)
    np.testing.assert_array_equal(log.timestamps, expected)
    assert len(log) == len(expected) == 156
    assert log.log_id == LOG.name and log.city == "PIT"


@pytest.mark.parametrize("i", [0, 77, 155])
def test_sensor_boxes_go_back_to_their_ego_frame_annotations(log, raw_log, i):
    annotations, by_key, poses = raw_log
    stamp = int(log.timestamps[i])
    sample = log.sample(i)
    pose = poses[stamp]
    expected = {
        r["track_uuid"]
        for r in annotations
        if r["timestamp_ns"] == stamp and av2.CATEGORY_CLASSES[r["category"]] is not None
    }
    assert set(sample["track_ids"]) == expected and len(sample["track_ids"]) == len(expected)
    assert log.track_uuids(i) == sample["track_ids"]
    centers = log.centers(i)
    np.testing.assert_array_equal(sample["boxes"][:, :2], centers[:, :2])
    for box, center, uuid, cls, category in zip(
        sample["boxes"], centers, sample["track_ids"], sample["classes"], log.categories(i)
    ):
        r = by_key[(stamp, uuid)]
        np.testing.assert_allclose(ego_from_city(pose, center), translation(r), atol=1e-9)
        assert box[3] == r["length_m"] and box[4] == r["width_m"]
        assert category == r["category"] and cls == av2.CATEGORY_CLASSES[r["category"]]
        heading = heading_of(quat_mul(quat(pose), quat(r)))  # the box's front axis, in the city
        np.testing.assert_allclose(front(box[2]), [math.cos(heading), math.sin(heading)], atol=1e-9)
        # for a nearly level ego, the sum of the two headings, as a check on the composition order
        assert angle_gap(heading, heading_of(quat(pose)) + heading_of(quat(r))) < 1e-3


@pytest.mark.parametrize("i", [0, 3, 60, 155])
def test_sensor_ego_pose_and_history(log, raw_log, i):
    _, _, poses = raw_log
    stamp = int(log.timestamps[i])
    sample = log.sample(i)
    pose = poses[stamp]
    assert sample["timestamp_ns"] == stamp and sample["index"] == i
    np.testing.assert_allclose(
        sample["ego_pose"],
        pv.ego_pose_from_heading(pose["tx_m"], pose["ty_m"], heading_of(quat(pose))),
        atol=1e-12,
    )
    past = [int(s) for s in log.timestamps if 0 <= stamp - s <= 5_000_000_000]
    expected = np.array([[poses[s]["tx_m"], poses[s]["ty_m"]] for s in past])
    np.testing.assert_array_equal(sample["history"], expected)
    assert "history" not in log.sample(i, history=None)


def test_sensor_class_override(raw_log):
    annotations, _, _ = raw_log
    pedestrians = av2.read_sensor_log(LOG, classes={"PEDESTRIAN": "person"})
    stamp = int(pedestrians.timestamps[50])
    sample = pedestrians.sample(50)
    expected = [r for r in annotations if r["timestamp_ns"] == stamp and r["category"] == "PEDESTRIAN"]
    assert expected and len(sample["boxes"]) == len(expected)
    assert set(sample["classes"]) == {"person"} and set(pedestrians.categories(50)) == {"PEDESTRIAN"}


def test_sensor_sample_bad_index(log):
    for i in (-1, len(log)):
        with pytest.raises(IndexError, match="i: "):
            log.sample(i)
    with pytest.raises(TypeError, match="i: "):
        log.sample(2.0)
    with pytest.raises(IndexError, match="i: "):
        log.centers(len(log))


# --- bad files --------------------------------------------------------------------------------------


def test_missing_files_name_the_argument(tmp_path):
    with pytest.raises(FileNotFoundError, match="parquet"):
        av2.read_scenario(tmp_path / "scenario_none.parquet")
    with pytest.raises(FileNotFoundError, match="map_json"):
        av2.read_scenario(PARQUET, map_json=tmp_path / "none.json")
    with pytest.raises(FileNotFoundError, match="json_path"):
        av2.read_map(tmp_path / "none.json")
    with pytest.raises(FileNotFoundError, match="log_dir"):
        av2.read_sensor_log(tmp_path / "no_log")
    with pytest.raises(FileNotFoundError, match="log_dir: .*annotations.feather"):
        av2.read_sensor_log(tmp_path)


def test_malformed_files_name_the_argument(tmp_path):
    with pytest.raises(ValueError, match="parquet"):
        av2.read_scenario(SCENARIO_MAP)  # JSON, not parquet
    table = parquet.read_table(PARQUET)
    parquet.write_table(table.drop(["heading"]), tmp_path / "scenario_x.parquet")
    with pytest.raises(ValueError, match="parquet: .*heading"):
        av2.read_scenario(tmp_path / "scenario_x.parquet")
    doubled = pa.concat_tables([table, table.slice(0, 1)])
    parquet.write_table(doubled, tmp_path / "scenario_y.parquet")
    with pytest.raises(ValueError, match="parquet: .*two rows"):
        av2.read_scenario(tmp_path / "scenario_y.parquet")
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(ValueError, match="json_path"):
        av2.read_map(tmp_path / "bad.json")
    (tmp_path / "empty.json").write_text("{}")
    with pytest.raises(ValueError, match="json_path: .*lane_segments"):
        av2.read_map(tmp_path / "empty.json")
    data = json.loads(SCENARIO_MAP.read_text())
    lane_id = next(iter(data["lane_segments"]))
    del data["lane_segments"][lane_id]["left_lane_boundary"]
    (tmp_path / "broken.json").write_text(json.dumps(data))
    with pytest.raises(ValueError, match=rf"lane_segments\[{lane_id}\]"):
        av2.read_map(tmp_path / "broken.json")


def test_sensor_log_without_a_pose_at_an_annotation_timestamp(tmp_path):
    shutil.copy(LOG / "annotations.feather", tmp_path / "annotations.feather")
    poses = feather.read_table(LOG / "city_SE3_egovehicle.feather")
    first = feather.read_table(LOG / "annotations.feather").column("timestamp_ns")[0].as_py()
    keep = pc.not_equal(poses.column("timestamp_ns"), first)
    feather.write_feather(poses.filter(keep), tmp_path / "city_SE3_egovehicle.feather")
    with pytest.raises(ValueError, match=f"log_dir: .*no ego pose at annotation timestamp {first}"):
        av2.read_sensor_log(tmp_path)
    feather.write_feather(poses.filter(pc.invert(keep)), tmp_path / "city_SE3_egovehicle.feather")
    with pytest.raises(ValueError, match="log_dir: .*no ego pose"):
        av2.read_sensor_log(tmp_path)


def test_missing_pyarrow_raises_with_the_install_hint(monkeypatch):
    for name in ("pyarrow", "pyarrow.parquet", "pyarrow.feather"):
        monkeypatch.setitem(sys.modules, name, None)
    with pytest.raises(ImportError, match=r"pip install planview\[av2\]"):
        av2.read_scenario(PARQUET)
    with pytest.raises(ImportError, match=r"pip install planview\[av2\]"):
        av2.read_sensor_log(LOG)


def test_module_imports_without_pyarrow():
    code = "import sys; sys.modules['pyarrow'] = None; import planview.av2; print('ok')"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "ok"


def test_public_names_have_docstrings():
    for name in av2.__all__:
        obj = getattr(av2, name)
        if callable(obj):
            assert obj.__doc__, name
    for cls in (av2.Scenario, av2.SensorLog, av2.VectorMap):
        for name, member in vars(cls).items():
            if callable(member) and (not name.startswith("_") or name in ("__init__", "__len__")):
                assert member.__doc__, f"{cls.__name__}.{name}"
