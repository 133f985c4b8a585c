"""PlanView with the grid's ego_heading, per-box values and the map and history layers: each
rendered sample against drawing the same things directly with pv.render, pv.render_polygons,
pv.render_polylines and pv.render_history; serialization and the errors."""

from __future__ import annotations

import json
import math
import pickle

import numpy as np
import planview as pv
import pytest

GRID = pv.PlanGrid((96, 80), (-24, 24), (-20, 30))
EGO = [0.0, 0.0, 0.0, 4.5, 1.9]  # pv.ego_box()
ROAD = [[-10, -5], [12, -4], [11, 9], [2, 1.3], [-9, 14.0]]
CROSSING = [[-3, 20], [3, 20], [3, 23], [-3, 23.0]]
LANES = [[[-15, -12], [-3, -2], [4, -9], [16, 18.0]], [[0, -18], [1, 18.0]]]
HISTORY = [[0.3, -9.0, 0.1], [0.5, -6.0, 0.1], [0.2, -3.0, 0.0], [0.0, 0.0, 0.0]]


def sample(**extra):
    s = {
        "boxes": np.array(
            [[-1.8, 15.0, 0.1, 4.5, 1.9], [4.0, 9.0, 0.3, 0.6, 0.6], [6.3, -7.7, 2.0, 4.1, 1.8]]
        ),
        "classes": ["vehicle", "pedestrian", "vehicle"],
    }
    s.update(extra)
    return s


def grid_with(heading):
    return pv.PlanGrid(GRID.size, GRID.x_range, GRID.y_range, ego_heading=heading)


def test_north_view_is_the_grid_heading():
    spec = pv.PlanView(GRID, view="north", ego_marker=True)
    s = sample(ego_heading=2.2)
    boxes = np.concatenate([s["boxes"], [EGO]])
    expected = pv.render(boxes, [0, 1, 0, 2], grid_with(2.2), 3, np.float32)
    np.testing.assert_array_equal(spec(s), expected)
    assert expected[2].sum() > 20  # the ego, turned (8.55 m2, 0.31 m2 pixels)
    # The batch (one render_batch call on boxes turned by prepare) equals frame by frame.
    samples = [sample(ego_heading=h) for h in (0.0, 0.4, -2.5, math.pi)]
    batch = spec.render_batch(samples)
    for b, s in zip(batch, samples):
        np.testing.assert_array_equal(b, spec(s))
    # A grid heading in the travel view turns every sample by it.
    travel = pv.PlanView(grid_with(0.9))
    np.testing.assert_array_equal(
        travel(sample()), pv.render(sample()["boxes"], [0, 1, 0], grid_with(0.9), 2, np.float32)
    )
    np.testing.assert_array_equal(travel.render_batch([sample()])[0], travel(sample()))


@pytest.mark.parametrize("combine", ["sum", "max", "overwrite"])
def test_per_box_values(combine):
    spec = pv.PlanView(GRID, ego_marker=True, combine=combine)
    values = np.array([8.5, 1.2, 12.0])
    got = spec(sample(values=values))
    how = "overwrite" if combine == "overwrite" else "max"
    boxes = np.concatenate([sample()["boxes"], [EGO]])
    expected = pv.render(boxes, [0, 1, 0, 2], GRID, 3, np.float32, values=[*values, 1.0], combine=how)
    np.testing.assert_array_equal(got, expected)
    assert set(np.unique(got[0])) == {0.0, 8.5, 12.0}
    np.testing.assert_array_equal(spec.render_batch([sample(values=values), sample()])[0], got)
    with pytest.raises(ValueError, match=r"sample\['values'\]: expected shape \(3,\)"):
        spec(sample(values=[1.0, 2.0]))
    with pytest.raises(ValueError, match="values.*mode='binary'"):
        pv.PlanView(GRID, mode="coverage")(sample(values=values))
    with pytest.raises(ValueError, match="combine"):
        pv.PlanView(GRID, mode="coverage", combine="overwrite")


@pytest.mark.parametrize("mode", ["binary", "coverage"])
@pytest.mark.parametrize("heading", [0.0, 0.8])
def test_layers_against_direct_rendering(mode, heading):
    spec = pv.PlanView(
        GRID,
        view="north",
        ego_marker=True,
        mode=mode,
        map_polygons=True,
        map_polylines={"thickness": 0.9},
        history={"thickness": 0.5},
    )
    assert spec.channel_names == ["vehicle", "pedestrian", "ego", "map", "history"]
    assert spec.shape == (5, 96, 80)
    s = sample(ego_heading=heading, map_polygons=[ROAD, CROSSING], map_polylines=LANES, history=HISTORY)
    got = spec(s)
    g = grid_with(heading)
    boxes = np.concatenate([s["boxes"], [EGO]])
    expected = pv.render(boxes, [0, 1, 0, 2], g, 5, np.float32, mode=mode)
    pv.render_polygons([np.array(ROAD), np.array(CROSSING)], [3, 3], g, 5, out=expected, mode=mode)
    pv.render_polylines([np.array(p) for p in LANES], [3, 3], g, 5, 0.9, out=expected, mode=mode)
    pv.render_history(np.array(HISTORY), g, 4, 5, 0.5, fade=True, out=expected, mode=mode)
    np.testing.assert_array_equal(got, expected)
    assert (got[3] > 0).sum() > 500 and (got[4] > 0).sum() > 10
    if mode == "binary":  # faded: 1 at the newest segment, less before
        assert got[4].max() == 1.0 and 0 < got[4][got[4] > 0].min() < 1
    # The batch renders frame by frame here and agrees.
    batch = spec.render_batch([s, sample(ego_heading=1.0)])
    np.testing.assert_array_equal(batch[0], got)
    np.testing.assert_array_equal(batch[1], spec(sample(ego_heading=1.0)))
    assert batch[1][3:].sum() == 0  # no layer inputs: empty layer channels


def test_layers_in_the_world_frame():
    """With "ego_pose" the layers, like the boxes, are world-frame: taken to the ego frame by
    R(-psi)(p - e), written out here, then drawn on the north-up grid."""
    pose = (100.0, 50.0, 0.6)
    spec = pv.PlanView(GRID, view="north", map_polylines=True, history={"fade": False})
    c, s_ = math.cos(pose[2]), math.sin(pose[2])

    def to_ego(p):
        d = np.asarray(p, np.float64)[:, :2] - pose[:2]
        return np.stack([c * d[:, 0] + s_ * d[:, 1], -s_ * d[:, 0] + c * d[:, 1]], axis=1)

    world_lane = np.array(LANES[0]) + pose[:2]
    world_hist = np.array(HISTORY)[:, :2] + pose[:2]
    got = spec(
        {"boxes": [], "classes": [], "ego_pose": pose, "map_polylines": [world_lane], "history": world_hist}
    )
    g = grid_with(pose[2])
    expected = np.zeros((4, 96, 80), np.float32)
    pv.render_polylines([to_ego(world_lane)], [2], g, 4, 0.3, out=expected)
    pv.render_history(to_ego(world_hist), g, 3, 4, 0.5, fade=False, out=expected)
    np.testing.assert_array_equal(got, expected)
    assert got[2].sum() > 50 and got[3].sum() > 10


def test_shared_and_named_layer_channels():
    spec = pv.PlanView(
        classes={"car": 0},
        map_polygons={"channel": "road"},
        map_polylines={"channel": "lanes"},
        history={"channel": "lanes", "fade": False},
        dtype=np.uint8,
    )
    assert spec.channel_names == ["car", "road", "lanes"] and spec.num_channels == 3
    img = spec({"boxes": [], "classes": [], "map_polygons": [ROAD], "history": HISTORY})
    assert img[1].sum() > 0 and img[2].sum() > 0 and img.dtype == np.uint8
    # A layer key without the layer is ignored.
    np.testing.assert_array_equal(pv.PlanView()({**sample(), "history": HISTORY}), pv.PlanView()(sample()))


def test_serialization_with_heading_and_layers():
    spec = pv.PlanView(
        grid_with(0.25),
        view="north",
        map_polygons=True,
        history={"thickness": 0.7, "fade": True},
        combine="overwrite",
    )
    d = spec.to_dict()
    assert d["grid"]["ego_heading"] == 0.25
    assert d["layers"] == [
        {"name": "map_polygons", "kind": "polygons", "channel": "map"},
        {"name": "history", "kind": "history", "channel": "history", "thickness": 0.7, "fade": True},
    ]
    back = pv.PlanView.from_dict(json.loads(json.dumps(d)))
    assert back == spec and back.grid.ego_heading == 0.25 and back.layers == spec.layers
    assert pickle.loads(pickle.dumps(spec)) == spec
    names = {"PlanView": pv.PlanView, "PlanGrid": pv.PlanGrid, "Layer": pv.Layer, "np": np}
    assert eval(repr(spec), names) == spec
    s = sample(ego_heading=0.5, values=[1.0, 2.0, 3.0], map_polygons=[ROAD], history=HISTORY)
    np.testing.assert_array_equal(back(s), spec(s))
    # Without the new settings the dict is as before (no "ego_heading", no layer keys).
    assert set(pv.PlanView().to_dict()) == {
        "version",
        "grid",
        "classes",
        "view",
        "ego_marker",
        "mode",
        "combine",
        "dtype",
    }
    assert set(pv.PlanView().to_dict()["grid"]) == {"size", "x_range", "y_range"}


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"history": {"width": 1}}, ValueError, "history: unknown option"),
        ({"map_polylines": {"thickness": -1}}, ValueError, "map_polylines: 'thickness'"),
        ({"map_polylines": {"thickness": "wide"}}, TypeError, "map_polylines: 'thickness'"),
        ({"history": {"fade": 1}}, TypeError, "history: 'fade'"),
        ({"map_polygons": "yes"}, TypeError, "map_polygons"),
        ({"map_polygons": {"channel": "vehicle"}}, ValueError, "map_polygons: channel 'vehicle'"),
        ({"map_polygons": {"channel": ""}}, TypeError, "map_polygons: 'channel'"),
        ({"history": True, "dtype": np.uint8}, ValueError, "history: fade=True needs a float dtype"),
    ],
)
def test_bad_layer_options(kwargs, error, match):
    with pytest.raises(error, match=match):
        pv.PlanView(**kwargs)


def test_malformed_layer_inputs_write_nothing():
    spec = pv.PlanView(GRID, map_polygons=True, map_polylines=True, history=True)
    out = np.full(spec.shape, 7, np.float32)
    for bad, match in [
        ({"history": [[0.0, np.nan]]}, r"sample\['history'\]: vertex 0 is not finite"),
        ({"history": [[0.0, 1.0, 2.0, 3.0]]}, r"sample\['history'\]: expected shape \(T, 2\) or \(T, 3\)"),
        ({"map_polygons": [ROAD, [[1.0, 2.0, 3.0]]]}, r"sample\['map_polygons'\]\[1\]"),
        ({"map_polylines": "lane"}, r"sample\['map_polylines'\]"),
    ]:
        with pytest.raises((ValueError, TypeError), match=match):
            spec(sample(**bad), out=out)
        assert (out == 7).all()
    with pytest.raises(ValueError, match=r"samples\[1\]\['history'\]"):
        spec.render_batch([sample(), sample(history=[[np.inf, 0.0]])])
