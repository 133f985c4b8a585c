"""PlanView's named layers: channel layout, the sample forms (lists, (P, M, 2) arrays, ragged
vertices + offsets), world-frame samples drawn against an independent point-in-polygon reference,
seam-free coverage of tiles, colorize's painting order, and the versioned dict format."""

from __future__ import annotations

import json
import math
import pickle

import numpy as np
import planview as pv
import pytest
import shapely
from _helpers import pixel_centres

GRID = pv.PlanGrid((64, 80), (-20, 20), (-12, 20))
ROAD = np.array([[-10, -5], [12, -4], [11, 9], [2, 1.3], [-9, 14.0]])
CROSSING = np.array([[-3, 10], [3, 10], [3, 13], [-3, 13.0]])
LANES = [np.array([[-15, -10], [-3, -2], [4, -9], [16, 18.0]]), np.array([[0, -11], [1, 18.0]])]

LAYERS = [
    pv.Layer("drivable_area", "polygons"),
    pv.Layer("crosswalk", "polygons"),
    pv.Layer("lane_boundary", "polylines", thickness=0.4),
    pv.Layer("history", "history", thickness=0.6, fade=False),
]


def ragged(shapes):
    shapes = [np.asarray(s, float) for s in shapes]
    offsets = np.concatenate([[0], np.cumsum([len(s) for s in shapes])]).astype(np.int64)
    return {"vertices": np.concatenate(shapes), "offsets": offsets}


def to_world(points, pose):
    """Ego-frame points to the world frame, written out: p_world = R(psi) p_ego + t."""
    x, y, psi = pose
    p = np.asarray(points, float)
    c, s = math.cos(psi), math.sin(psi)
    return np.column_stack([c * p[:, 0] - s * p[:, 1] + x, s * p[:, 0] + c * p[:, 1] + y])


def inside_mask(polygon, grid, margin=1e-6):
    """Pixel centres strictly inside / strictly outside the ego-frame polygon (shapely), and the
    pixels within `margin` of its boundary, which the test leaves out."""
    xs, ys = pixel_centres(grid.size, grid.x_range, grid.y_range)
    pts = shapely.points(xs.ravel(), ys.ravel())
    poly = shapely.Polygon(polygon)
    inside = shapely.contains(poly, pts).reshape(grid.size)
    near = (shapely.distance(poly.boundary, pts) < margin).reshape(grid.size)
    return inside, near


def test_channels_follow_the_layers_and_shared_names_share_one():
    spec = pv.PlanView(
        GRID,
        classes={"vehicle": 0, "pedestrian": 1, "cyclist": 1},
        ego_marker=True,
        layers=[
            pv.Layer("drivable_area", "polygons"),
            {"name": "parking", "kind": "polygons", "channel": "drivable_area"},
            pv.Layer("lane_boundary", "polylines"),
        ],
    )
    assert spec.channel_names == ["vehicle", "pedestrian/cyclist", "ego", "drivable_area", "lane_boundary"]
    assert spec.layer_channels == {"drivable_area": 3, "parking": 3, "lane_boundary": 4}
    assert spec.layers["lane_boundary"].thickness == 0.3 and spec.layers["parking"].channel == "drivable_area"
    assert spec.shape == (5, 64, 80)


@pytest.mark.parametrize(
    ("layers", "error", "match"),
    [
        ([pv.Layer("a", "polygons"), pv.Layer("a", "polylines")], ValueError, "two layers are named 'a'"),
        ([{"name": "boxes", "kind": "polygons"}], ValueError, "'boxes' is a sample key"),
        ([{"name": "road", "kind": "polygons", "channel": "vehicle"}], ValueError, "channel 'vehicle'"),
        ([{"name": "road", "kind": "areas"}], ValueError, "kind: expected"),
        ([{"name": "road", "kind": "polygons", "thickness": 1.0}], ValueError, "'thickness' is for"),
        ([{"name": "lane", "kind": "polylines", "fade": True}], ValueError, "'fade' is for history"),
        ([{"name": "lane", "kind": "polylines", "thickness": 0}], ValueError, "'thickness' must be"),
        ([{"name": "lane", "kind": "polylines", "width": 1}], ValueError, "unknown option"),
        ([{"kind": "polylines"}], ValueError, "needs 'name'"),
        ([{"name": "trail", "kind": "history"}], ValueError, "fade=True needs a float dtype"),
        ("drivable_area", TypeError, "layers: expected a list"),
        ([3], TypeError, "Layer objects or dicts"),
    ],
)
def test_bad_layers(layers, error, match):
    with pytest.raises(error, match=match):
        pv.PlanView(GRID, dtype=np.uint8, layers=layers)


def test_sample_forms_draw_the_same():
    spec = pv.PlanView(GRID, dtype=np.uint8, layers=LAYERS)
    base = {"boxes": [], "classes": [], "history": [[0.0, -8.0], [0.2, -4.0], [0.0, 0.0]]}
    as_lists = spec({**base, "drivable_area": [ROAD], "crosswalk": [CROSSING], "lane_boundary": LANES})
    as_ragged = spec(
        {
            **base,
            "drivable_area": ragged([ROAD]),
            "crosswalk": ragged([CROSSING]),
            "lane_boundary": ragged(LANES),
        }
    )
    as_array = spec(
        {**base, "drivable_area": ROAD[None], "crosswalk": CROSSING[None], "lane_boundary": LANES}
    )
    np.testing.assert_array_equal(as_ragged, as_lists)
    np.testing.assert_array_equal(as_array, as_lists)
    assert all(as_lists[k].sum() > 10 for k in range(2, 6))


@pytest.mark.parametrize("pose", [(0.0, 0.0, 0.0), (512.3, -1730.8, 2.6), (-40.0, 7.5, -0.9)])
def test_world_frame_polygons_match_point_in_polygon(pose):
    """A world-frame sample with "ego_pose": each polygon channel is the set of pixel centres inside
    the ego-frame polygon (shapely), away from its boundary; the ego frame is the world frame
    moved by the pose, so the ego-frame shapes are the world ones moved back."""
    spec = pv.PlanView(GRID, dtype=np.uint8, layers=LAYERS[:2])
    sample = {
        "boxes": [],
        "classes": [],
        "ego_pose": pose,
        "drivable_area": ragged([to_world(ROAD, pose)]),
        "crosswalk": [to_world(CROSSING, pose)],
    }
    img = spec(sample)
    for channel, polygon in ((2, ROAD), (3, CROSSING)):
        inside, near = inside_mask(polygon, GRID)
        assert inside.sum() > 20
        np.testing.assert_array_equal(img[channel][~near], inside[~near].astype(np.uint8))


def test_world_frame_boxes_and_history_follow_the_pose():
    pose = (305.0, 88.0, 1.1)
    spec = pv.PlanView(GRID, dtype=np.float32, ego_marker=True, layers=LAYERS[3:])
    ego_boxes = np.array([[3.0, 8.0, 0.4, 4.5, 1.9], [-6.0, -2.0, 2.0, 0.8, 0.8]])
    world = np.column_stack([to_world(ego_boxes[:, :2], pose), ego_boxes[:, 2] + pose[2], ego_boxes[:, 3:]])
    history = np.array([[0.0, -9.0], [0.5, -4.0], [0.0, 0.0]])
    sample = {
        "boxes": world,
        "classes": ["vehicle", "pedestrian"],
        "ego_pose": pose,
        "history": to_world(history, pose),
    }
    img = spec(sample)
    xs, ys = pixel_centres(GRID.size, GRID.x_range, GRID.y_range)
    pts = shapely.points(xs.ravel(), ys.ravel())
    for channel, box in ((0, ego_boxes[0]), (1, ego_boxes[1]), (2, [0.0, 0.0, 0.0, 4.5, 1.9])):
        x, y, yaw, length, width = box
        signs = ((1, 1), (-1, 1), (-1, -1), (1, -1))
        corners = np.array([[sw * width / 2, sl * length / 2] for sw, sl in signs])
        c, s = math.cos(yaw), math.sin(yaw)
        poly = shapely.Polygon(corners @ np.array([[c, s], [-s, c]]) + [x, y])
        inside = shapely.contains(poly, pts).reshape(GRID.size)
        near = (shapely.distance(poly.boundary, pts) < 1e-6).reshape(GRID.size)
        np.testing.assert_array_equal(img[channel][~near], inside[~near])
    # The history: centres within thickness / 2 of the polyline are in, except near the square caps.
    line = shapely.LineString(history)
    dist = shapely.distance(line, pts).reshape(GRID.size)
    assert (img[3][dist < 0.3 - 1e-6] == 1).all()
    assert (img[3][dist > 0.3 * math.sqrt(2) + 1e-6] == 0).all()


def test_coverage_tiles_leave_no_seam():
    """Two drivable-area tiles that share an edge through the middle of a pixel column: their
    coverages add to the union's (shapely's exact areas), where max would leave 0.5."""
    grid = pv.PlanGrid((16, 16), (0, 16), (0, 16))
    left = [[1.0, 2.0], [8.5, 2.0], [8.5, 12.0], [1.0, 12.0]]
    right = [[8.5, 2.0], [14.25, 2.0], [14.25, 12.0], [8.5, 12.0]]
    sample = {"boxes": [], "classes": [], "drivable_area": [left, right]}
    got = pv.PlanView(grid, mode="coverage", layers=LAYERS[:1])(sample)[2]
    union = shapely.union(shapely.Polygon(left), shapely.Polygon(right))
    expected = np.zeros((16, 16))
    for r in range(16):
        for c in range(16):
            expected[r, c] = shapely.box(c, 15 - r, c + 1, 16 - r).intersection(union).area
    np.testing.assert_allclose(got, expected, atol=1e-6)
    assert got[8, 8] == pytest.approx(1.0)
    with_max = pv.PlanView(grid, mode="coverage", combine="max", layers=LAYERS[:1])(sample)[2]
    assert with_max[8, 8] == pytest.approx(0.5)


def test_malformed_layer_inputs_write_nothing():
    spec = pv.PlanView(GRID, dtype=np.float32, layers=LAYERS)
    out = np.full(spec.shape, 7, np.float32)
    good = {"boxes": [], "classes": [], "drivable_area": [ROAD]}
    for bad, match in [
        (
            {"crosswalk": {"vertices": CROSSING, "offsets": [0, 3]}},
            r"\['crosswalk'\]\['offsets'\]: must start",
        ),
        ({"crosswalk": {"vertices": CROSSING, "offsets": [0, 3, 2, 4]}}, "non-decreasing"),
        ({"crosswalk": {"vertices": CROSSING, "offsets": [0.0, 4.0]}}, "integer array"),
        ({"crosswalk": {"vertices": CROSSING}}, "exactly 'vertices' and 'offsets'"),
        ({"lane_boundary": [LANES[0], [[0.0, np.nan]]]}, r"\['lane_boundary'\]\[1\]: vertex 0 is not finite"),
        ({"lane_boundary": [[[1e300, 0.0], [0.0, 0.0]]]}, "too far"),
        ({"history": [[0.0, 1.0, 2.0, 3.0]]}, r"\['history'\]: expected shape"),
        ({"ego_pose": [0.0, np.inf, 0.0]}, r"\['ego_pose'\]: must be finite"),
    ]:
        with pytest.raises((ValueError, TypeError), match=match):
            spec({**good, **bad}, out=out)
        assert (out == 7).all()


def test_colorize_paints_layers_under_objects_by_name():
    spec = pv.PlanView(GRID, dtype=np.uint8, ego_marker=True, layers=LAYERS[:3])
    img = spec({"boxes": [[0.0, 5.0, 0.0, 4.5, 1.9]], "classes": ["vehicle"], "drivable_area": [ROAD]})
    rgb = spec.colorize(img)
    named = pv.pictures.NAMED_COLOURS
    both = (img[0] == 1) & (img[3] == 1)
    road_only = (img[0] == 0) & (img[3] == 1) & (img[2] == 0)
    assert both.any() and road_only.any()
    assert (rgb[both] == named["vehicle"]).all()  # the vehicle, channel 0, on top of the road, channel 3
    assert (rgb[road_only] == named["drivable_area"]).all()
    assert (rgb[img.sum(axis=0) == 0] == pv.pictures.BACKGROUND).all()
    with pytest.raises(ValueError, match="img: expected shape"):
        spec.colorize(img[:2])


def test_dict_format_is_versioned():
    spec = pv.PlanView(
        GRID, view="north", mode="coverage", layers=LAYERS[:3] + [pv.Layer("history", "history")]
    )
    d = spec.to_dict()
    assert d["version"] == 2 and d["layers"][2] == {
        "name": "lane_boundary",
        "kind": "polylines",
        "channel": "lane_boundary",
        "thickness": 0.4,
    }
    back = pv.PlanView.from_dict(json.loads(json.dumps(d)))
    assert back == spec and back.layers == spec.layers
    assert pickle.loads(pickle.dumps(spec)) == spec
    env = {"PlanView": pv.PlanView, "PlanGrid": pv.PlanGrid, "Layer": pv.Layer, "np": np}
    assert eval(repr(spec), env) == spec
    # A version-1 dict (layers as the keys map_polygons, map_polylines, history) still loads.
    v1 = {
        "version": 1,
        "map_polygons": {"channel": "map"},
        "history": {"channel": "history", "thickness": 0.7},
    }
    old = pv.PlanView.from_dict(v1)
    assert old.channel_names == ["vehicle", "pedestrian", "map", "history"]
    assert old.layers["history"] == pv.Layer(
        "history", "history", channel="history", thickness=0.7, fade=True
    )
    with pytest.raises(ValueError, match="version: unsupported spec version 3"):
        pv.PlanView.from_dict({"version": 3})
    with pytest.raises(ValueError, match="unknown key"):
        pv.PlanView.from_dict({"version": 2, "map_polygons": True})
