"""planview.views (north-up and world-frame transforms) and planview.spec.PlanView (the scene spec):
against hand-computed rotations and brute-force masks from pixel centres."""

from __future__ import annotations

import json
import math
import pickle
import subprocess
import sys

import numpy as np
import planview as pv
import pytest
from _helpers import pixel_centres

HALF_PI = math.pi / 2
# 0.25 m pixels centred on the ego: centres at +-0.125, +-0.375, ..., so the edges of the boxes below
# (multiples of 0.05 m that are not odd multiples of 0.125) never pass through a pixel centre.
CENTRED = ((128, 128), (-16.0, 16.0), (-16.0, 16.0))


def centred_grid() -> pv.PlanGrid:
    return pv.PlanGrid(*CENTRED)


def axis_aligned_mask(cx, cy, half_x, half_y, grid_args=CENTRED) -> np.ndarray:
    """Pixels whose centre lies strictly inside the axis-aligned rectangle |X - cx| < half_x,
    |Y - cy| < half_y (brute force over pixel centres; no centre lies on an edge in these tests)."""
    px, py = pixel_centres(*grid_args)
    return ((np.abs(px - cx) < half_x) & (np.abs(py - cy) < half_y)).astype(np.uint8)


# --- views -------------------------------------------------------------------------------------


def test_rotate_boxes_quarter_turn_by_hand():
    boxes = np.array([[1.0, 0.0, 0.2, 4.0, 2.0], [0.0, 1.0, 0.0, 1.0, 0.5], [3.0, -2.0, 1.5 * math.pi, 2, 1]])
    got = pv.rotate_boxes(boxes, HALF_PI)
    # R(90 deg): (x, y) -> (-y, x); yaw + pi/2, wrapped into [0, 2 pi)
    expected = np.array(
        [[0.0, 1.0, 0.2 + HALF_PI, 4.0, 2.0], [-1.0, 0.0, HALF_PI, 1.0, 0.5], [2.0, 3.0, 0.0, 2, 1]]
    )
    np.testing.assert_allclose(got, expected, atol=1e-12)
    assert (got[:, 2] >= 0).all() and (got[:, 2] < 2 * math.pi).all()
    np.testing.assert_array_equal(boxes[0], [1.0, 0.0, 0.2, 4.0, 2.0])  # input untouched


def test_rotate_boxes_thirty_degrees_and_half_turn_by_hand():
    got = pv.rotate_boxes([[2.0, 0.0, 0.0, 4.5, 1.9]], math.pi / 6)
    np.testing.assert_allclose(got, [[math.sqrt(3), 1.0, math.pi / 6, 4.5, 1.9]], atol=1e-12)
    got = pv.rotate_boxes([[3.0, 4.0, 1.0, 2.0, 1.0]], math.pi)
    np.testing.assert_allclose(got, [[-3.0, -4.0, 1.0 + math.pi, 2.0, 1.0]], atol=1e-12)
    got = pv.rotate_boxes([[3.0, 4.0, 1.0, 2.0, 1.0]], -HALF_PI)  # clockwise: (x, y) -> (y, -x)
    np.testing.assert_allclose(got, [[4.0, -3.0, 1.0 - HALF_PI + 2 * math.pi, 2.0, 1.0]], atol=1e-12)
    assert pv.rotate_boxes(np.zeros((0, 5)), 1.0).shape == (0, 5)


def test_world_to_ego_by_hand():
    # An ego at (10, 5) heading pi/2 (towards the world's -X): a box at (7, 5), 3 m further along -X,
    # heading the same way, is straight ahead at (0, 3) with yaw 0.
    np.testing.assert_allclose(
        pv.world_to_ego([[7.0, 5.0, HALF_PI, 4.0, 2.0]], (10.0, 5.0, HALF_PI)),
        [[0.0, 3.0, 0.0, 4.0, 2.0]],
        atol=1e-12,
    )
    # and a box at (10, 8), 3 m along the world's +Y, is on the ego's right: (3, 0), yaw -pi/2 = 3pi/2
    np.testing.assert_allclose(
        pv.world_to_ego([[10.0, 8.0, 0.0, 4.0, 2.0]], (10.0, 5.0, HALF_PI)),
        [[3.0, 0.0, 1.5 * math.pi, 4.0, 2.0]],
        atol=1e-12,
    )
    # heading 0: a pure translation
    np.testing.assert_allclose(
        pv.world_to_ego([[4.0, 6.0, 0.5, 1.0, 1.0]], np.array([1.0, 2.0, 0.0])), [[3.0, 4.0, 0.5, 1, 1]]
    )
    # heading pi: (0, -5) behind the origin in world terms is 5 m ahead of an ego facing -Y
    np.testing.assert_allclose(
        pv.world_to_ego([[0.0, -5.0, math.pi, 1.0, 1.0]], (0.0, 0.0, math.pi)),
        [[0.0, 5.0, 0.0, 1.0, 1.0]],
        atol=1e-12,
    )


def test_world_to_ego_then_north_up_is_a_translation():
    boxes = [[13.0, 9.0, 1.0, 4.0, 2.0], [8.0, 1.0, 6.0, 1.0, 0.5]]
    got = pv.rotate_boxes(pv.world_to_ego(boxes, (10.0, 5.0, 0.7)), 0.7)
    np.testing.assert_allclose(got, [[3.0, 4.0, 1.0, 4.0, 2.0], [-2.0, -4.0, 6.0, 1.0, 0.5]], atol=1e-12)


def test_view_function_errors():
    with pytest.raises(ValueError, match="boxes"):
        pv.rotate_boxes([[1.0, 2.0, 3.0]], 0.0)
    with pytest.raises(ValueError, match="heading"):
        pv.rotate_boxes([[1.0, 2.0, 3.0, 1.0, 1.0]], math.nan)
    with pytest.raises(TypeError, match="heading"):
        pv.rotate_boxes([[1.0, 2.0, 3.0, 1.0, 1.0]], "north")
    with pytest.raises(ValueError, match="ego_pose"):
        pv.world_to_ego([[1.0, 2.0, 3.0, 1.0, 1.0]], (1.0, 2.0))
    with pytest.raises(ValueError, match="ego_pose"):
        pv.world_to_ego([[1.0, 2.0, 3.0, 1.0, 1.0]], (1.0, math.inf, 0.0))
    with pytest.raises(ValueError, match="length"):
        pv.ego_box(0.0)
    with pytest.raises(ValueError, match="width"):
        pv.ego_box(4.0, -1.0)


def test_ego_box():
    np.testing.assert_array_equal(pv.ego_box(), [[0.0, 0.0, 0.0, 4.5, 1.9]])
    np.testing.assert_array_equal(pv.ego_box(5, 2), [[0.0, 0.0, 0.0, 5.0, 2.0]])


# --- the spec's views against hand-rotated boxes ------------------------------------------------


def test_north_up_with_zero_heading_equals_travel():
    boxes = [[-1.8, 15.0, 0.3, 4.5, 1.9], [4.0, 9.0, 2.0, 0.6, 0.6], [0.0, -7.0, 5.0, 4.0, 2.0]]
    sample = {"boxes": boxes, "classes": ["vehicle", "pedestrian", "vehicle"], "ego_heading": 0.0}
    grid = centred_grid()
    north = pv.PlanView(grid, view="north", ego_marker=True)(sample)
    travel = pv.PlanView(grid, view="travel", ego_marker=True)(sample)
    assert north.sum() > 0
    np.testing.assert_array_equal(north, travel)


def test_north_up_quarter_turn_against_brute_force_masks():
    # Box (3, 10) with yaw 0, length 4 along Y, width 2 along X. Turned by pi/2 it sits at (-10, 3)
    # with its length along -X: the rectangle |X + 10| < 2, |Y - 3| < 1. The ego (4.5 x 1.9 at the
    # origin) becomes |X| < 2.25, |Y| < 0.95.
    spec = pv.PlanView(centred_grid(), view="north", ego_marker=True, dtype=np.uint8)
    img = spec({"boxes": [[3.0, 10.0, 0.0, 4.0, 2.0]], "classes": [0], "ego_heading": HALF_PI})
    assert img.shape == (3, 128, 128) and img.dtype == np.uint8
    np.testing.assert_array_equal(img[0], axis_aligned_mask(-10.0, 3.0, 2.0, 1.0))
    np.testing.assert_array_equal(img[1], 0)
    np.testing.assert_array_equal(img[2], axis_aligned_mask(0.0, 0.0, 2.25, 0.95))
    assert img[0].sum() == 16 * 8 and img[2].sum() == 18 * 8  # 4 m x 2 m and 4.5 m x 1.9 m at 0.25 m


def test_north_up_equals_render_of_hand_rotated_boxes():
    psi = 0.4
    c, s = math.cos(psi), math.sin(psi)
    boxes = np.array([[-1.8, 15.0, 0.3, 4.5, 1.9], [4.0, 9.0, 2.0, 0.6, 0.6], [6.0, -3.0, 6.1, 4.0, 2.0]])
    classes = [0, 1, 0]
    rotated = [[c * x - s * y, s * x + c * y, yaw + psi, ln, wd] for x, y, yaw, ln, wd in boxes]
    rotated.append([0.0, 0.0, psi, 4.5, 1.9])  # the ego
    grid = centred_grid()
    expected = pv.render(rotated, classes + [2], grid, 3, np.float32)
    spec = pv.PlanView(grid, view="north", ego_marker=True)
    got = spec({"boxes": boxes, "classes": classes, "ego_heading": psi})
    assert got.dtype == np.float32 and expected.sum() > 0
    np.testing.assert_array_equal(got, expected)


def test_world_frame_sample_equals_render_of_hand_transformed_boxes():
    # ego at (100, 50) heading pi/2: world (97, 50) is 3 m ahead, world (100, 53) 3 m to the right
    sample = {
        "boxes": [[97.0, 50.0, HALF_PI, 4.0, 2.0], [100.0, 53.0, 0.0, 0.6, 0.6]],
        "classes": ["vehicle", "pedestrian"],
        "ego_pose": (100.0, 50.0, HALF_PI),
    }
    grid = centred_grid()
    travel = pv.PlanView(grid)(sample)
    expected = pv.render([[0.0, 3.0, 0.0, 4.0, 2.0], [3.0, 0.0, 1.5 * math.pi, 0.6, 0.6]], [0, 1], grid, 2)
    np.testing.assert_array_equal(travel, expected)
    # north up: the world translated by (-100, -50), the heading taken from the pose
    north = pv.PlanView(grid, view="north")(sample)
    expected = pv.render([[-3.0, 0.0, HALF_PI, 4.0, 2.0], [0.0, 3.0, 0.0, 0.6, 0.6]], [0, 1], grid, 2)
    np.testing.assert_array_equal(north, expected)
    np.testing.assert_array_equal(north[0], axis_aligned_mask(-3.0, 0.0, 2.0, 1.0))


# --- the class map -----------------------------------------------------------------------------


def test_class_names_and_indices_give_identical_images():
    boxes = [[-1.8, 15.0, 0.3, 4.5, 1.9], [4.0, 9.0, 2.0, 0.6, 0.6], [1.0, 30.0, 1.0, 4.0, 2.0]]
    spec = pv.PlanView()
    by_index = spec({"boxes": boxes, "classes": [0, 1, 0]})
    expected = pv.render(boxes, [0, 1, 0], pv.PlanGrid(), 2, np.float32)
    np.testing.assert_array_equal(by_index, expected)
    for classes in (
        ["vehicle", "pedestrian", "vehicle"],
        np.array(["vehicle", "pedestrian", "vehicle"]),
        ("vehicle", 1, "vehicle"),
        np.array([0, 1, 0], np.int32),
    ):
        np.testing.assert_array_equal(spec({"boxes": boxes, "classes": classes}), expected)


def test_several_names_share_a_channel():
    spec = pv.PlanView(classes={"car": 0, "truck": 0, "pedestrian": 1})
    assert spec.num_channels == 2 and spec.channel_names == ["car/truck", "pedestrian"]
    boxes = [[-5.0, 15.0, 0.0, 4.5, 1.9], [5.0, 20.0, 0.0, 8.0, 2.5], [0.0, 9.0, 0.0, 0.6, 0.6]]
    got = spec({"boxes": boxes, "classes": ["car", "truck", "pedestrian"]})
    np.testing.assert_array_equal(got, pv.render(boxes, [0, 0, 1], pv.PlanGrid(), 2, np.float32))


def test_num_channels_and_shape():
    assert pv.PlanView().num_channels == 2
    assert pv.PlanView(ego_marker=True).num_channels == 3
    assert pv.PlanView(ego_marker=True).channel_names == ["vehicle", "pedestrian", "ego"]
    assert pv.PlanView(pv.PlanGrid((64, 32)), classes={"a": 0}).shape == (1, 64, 32)


def test_ego_marker_in_travel_view_is_the_ego_box():
    spec = pv.PlanView(centred_grid(), ego_marker=True)
    img = spec({"boxes": np.zeros((0, 5)), "classes": []})
    np.testing.assert_array_equal(img[:2], 0)
    np.testing.assert_array_equal(img[2], axis_aligned_mask(0.0, 0.0, 0.95, 2.25))  # width along X


# --- options: dtype, out, coverage -------------------------------------------------------------


def test_dtypes_out_and_coverage():
    boxes = [[0.3, 2.1, 0.7, 4.0, 2.0], [-3.0, 5.0, 0.0, 0.6, 0.6]]
    sample = {"boxes": boxes, "classes": ["vehicle", "pedestrian"]}
    grid = centred_grid()
    for dtype in (np.uint8, np.bool_, np.float64):
        img = pv.PlanView(grid, dtype=dtype)(sample)
        assert img.dtype == dtype
        np.testing.assert_array_equal(img, pv.render(boxes, [0, 1], grid, 2, dtype))
    out = np.full((2, 128, 128), 9, np.uint8)
    assert pv.PlanView(grid, dtype=np.uint8)(sample, out=out) is out
    np.testing.assert_array_equal(out, pv.render(boxes, [0, 1], grid, 2))
    cov = pv.PlanView(grid, mode="coverage", combine="max")(sample)
    assert cov.dtype == np.float32
    np.testing.assert_array_equal(cov, pv.render(boxes, [0, 1], grid, 2, mode="coverage", combine="max"))
    # the pedestrian, 0.6 m x 0.6 m, covers 0.36 m^2 = 5.76 pixels of 0.0625 m^2
    assert abs(float(cov[1].sum()) - 5.76) < 1e-4


# --- pickling and dicts ------------------------------------------------------------------------


def sample_scene():
    return {
        "boxes": [[-1.8, 5.0, 0.3, 4.5, 1.9], [4.0, -9.0, 2.0, 0.6, 0.6], [-7.0, -2.0, 1.0, 4.0, 2.0]],
        "classes": ["vehicle", "pedestrian", "vehicle"],
        "ego_heading": 2.5,
    }


def test_pickle_round_trip_renders_identically():
    spec = pv.PlanView(
        pv.PlanGrid((96, 80), (-20, 20), (-24, 24)),
        classes={"car": 0, "bike": 1, "pedestrian": 2},
        view="north",
        ego_marker=True,
        mode="coverage",
        dtype=np.float64,
        combine="max",
    )
    for protocol in (2, pickle.HIGHEST_PROTOCOL):
        back = pickle.loads(pickle.dumps(spec, protocol=protocol))
        assert back == spec and back is not spec
        assert back.grid == spec.grid and back.classes == spec.classes and back.view == "north"
        assert back.ego_marker and back.mode == "coverage" and back.combine == "max"
        assert back.dtype == np.float64
    sample = sample_scene()
    sample["classes"] = ["car", "pedestrian", "bike"]
    back = pickle.loads(pickle.dumps(spec))
    img = spec(sample)
    assert img.shape == (4, 96, 80) and img[:3].sum() > 0 and img[3].sum() > 0
    np.testing.assert_array_equal(back(sample), img)


def test_to_dict_is_json_and_round_trips():
    spec = pv.PlanView(pv.PlanGrid((64, 48), (-8, 8), (0, 20)), view="north", ego_marker=True, dtype="uint8")
    d = spec.to_dict()
    assert d == {
        "version": 2,
        "grid": {"size": [64, 48], "x_range": [-8.0, 8.0], "y_range": [0.0, 20.0]},
        "classes": {"vehicle": 0, "pedestrian": 1},
        "view": "north",
        "ego_marker": True,
        "mode": "binary",
        "combine": "sum",
        "dtype": "uint8",
    }
    back = pv.PlanView.from_dict(json.loads(json.dumps(d)))
    assert back == spec and back.to_dict() == d
    np.testing.assert_array_equal(back(sample_scene()), spec(sample_scene()))
    assert pv.PlanView.from_dict({"version": 1}) == pv.PlanView()
    assert pv.PlanView() != spec


@pytest.mark.parametrize(
    ("d", "match"),
    [
        ({"version": 1, "colour": "red"}, "unknown key.*colour"),
        ({"version": 1, "grid": {"size": [8, 8], "origin": [0, 0]}}, "grid: unknown key.*origin"),
        ({"grid": {"size": [8, 8]}}, "version"),
        ({"version": 3}, "version: unsupported"),
        ({"version": 1, "view": "south"}, "view"),
        ({"version": 1, "mode": "fuzzy"}, "mode"),
        ({"version": 1, "combine": "min"}, "combine"),
        ({"version": 1, "dtype": "int32"}, "dtype"),
        ({"version": 1, "dtype": "bool", "mode": "coverage"}, "dtype"),
        ({"version": 1, "classes": {"a": 0, "b": 2}}, "classes"),
        ({"version": 1, "classes": {}}, "classes"),
        ({"version": 1, "grid": {"size": [0, 8]}}, "size"),
    ],
)
def test_from_dict_rejects_bad_dicts(d, match):
    with pytest.raises(ValueError, match=match):
        pv.PlanView.from_dict(d)


def test_constructor_type_errors():
    with pytest.raises(TypeError, match="grid"):
        pv.PlanView(grid=(512, 512))
    with pytest.raises(TypeError, match="classes"):
        pv.PlanView(classes=["vehicle", "pedestrian"])
    with pytest.raises(TypeError, match="classes"):
        pv.PlanView(classes={"vehicle": 0.0})
    with pytest.raises(TypeError, match="ego_marker"):
        pv.PlanView(ego_marker="yes")


# --- malformed samples -------------------------------------------------------------------------

GOOD = [[0.0, 10.0, 0.0, 4.5, 1.9]]


@pytest.mark.parametrize(
    ("sample", "error", "match"),
    [
        ({"classes": [0]}, ValueError, r"sample: missing key 'boxes'"),
        ({"boxes": GOOD}, ValueError, r"sample: missing key 'classes'"),
        ({"boxes": [[0.0, 1.0, 2.0]], "classes": [0]}, ValueError, r"sample\['boxes'\]: expected shape"),
        ({"boxes": [["a", 1, 2, 3, 4]], "classes": [0]}, TypeError, r"sample\['boxes'\]"),
        ({"boxes": [[0.0, np.nan, 0, 1, 1]], "classes": [0]}, ValueError, r"sample\['boxes'\]: row 0"),
        ({"boxes": [GOOD[0], [0, 1, 0, 0, 1]], "classes": [0, 0]}, ValueError, r"\['boxes'\]: row 1"),
        ({"boxes": GOOD, "classes": [0, 1]}, ValueError, r"sample\['classes'\]: expected 1"),
        ({"boxes": GOOD, "classes": "vehicle"}, TypeError, r"sample\['classes'\]"),
        ({"boxes": GOOD, "classes": ["truck"]}, ValueError, r"sample\['classes'\]: unknown class 'truck'"),
        ({"boxes": GOOD, "classes": [2]}, ValueError, r"sample\['classes'\]: channel 2 at 0"),
        ({"boxes": GOOD, "classes": [-1]}, ValueError, r"sample\['classes'\]: channel -1"),
        ({"boxes": GOOD, "classes": [0.0]}, TypeError, r"sample\['classes'\]: element 0"),
        ({"boxes": GOOD, "classes": [0], "ego_pose": (1, 2)}, ValueError, r"sample\['ego_pose'\]"),
        ({"boxes": GOOD, "classes": [0], "ego_pose": (1, 2, np.inf)}, ValueError, r"\['ego_pose'\]"),
    ],
)
def test_malformed_samples_name_the_key(sample, error, match):
    out = np.full((2, 512, 512), 7, np.float32)
    with pytest.raises(error, match=match):
        pv.PlanView()(sample, out=out)
    assert (out == 7).all()


def test_north_view_needs_a_heading():
    spec = pv.PlanView(view="north")
    with pytest.raises(ValueError, match="ego_heading"):
        spec({"boxes": GOOD, "classes": [0]})
    with pytest.raises(ValueError, match=r"sample\['ego_heading'\]"):
        spec({"boxes": GOOD, "classes": [0], "ego_heading": math.nan})
    with pytest.raises(ValueError, match=r"sample\['ego_heading'\]: .*disagrees"):
        spec({"boxes": GOOD, "classes": [0], "ego_heading": 0.5, "ego_pose": (0, 0, 0.6)})
    # the same angle given twice is fine; the travel view ignores the heading
    spec({"boxes": GOOD, "classes": [0], "ego_heading": 0.5 + 2 * math.pi, "ego_pose": (0, 0, 0.5)})
    pv.PlanView()({"boxes": GOOD, "classes": [0], "ego_heading": math.nan})
    with pytest.raises(TypeError, match="sample"):
        spec([GOOD, [0]])


# --- render_batch ------------------------------------------------------------------------------


def random_samples(rng, count, world=False):
    """Random ego-frame samples; with world=True the same boxes placed in the world at a random ego
    pose (x_e, y_e, psi) by hand: (x, y) -> R(psi) (x, y) + (x_e, y_e), yaw -> yaw + psi."""
    samples = []
    for i in range(count):
        n = int(rng.integers(0, 7))
        boxes = np.column_stack(
            [
                rng.uniform(-20, 20, n),
                rng.uniform(-20, 20, n),
                rng.uniform(0, 2 * math.pi, n),
                rng.uniform(0.3, 6, n),
                rng.uniform(0.3, 3, n),
            ]
        )
        classes = [["vehicle", "pedestrian"][k] for k in rng.integers(0, 2, n)]
        xe, ye, psi = float(rng.uniform(-50, 50)), float(rng.uniform(-50, 50)), float(rng.uniform(-4, 4))
        sample = {"boxes": boxes, "classes": classes, "ego_heading": psi, "frame": i}
        if world:
            c, s = math.cos(psi), math.sin(psi)
            placed = boxes.copy()
            placed[:, 0] = c * boxes[:, 0] - s * boxes[:, 1] + xe
            placed[:, 1] = s * boxes[:, 0] + c * boxes[:, 1] + ye
            placed[:, 2] = boxes[:, 2] + psi
            sample["boxes"] = placed
            sample["ego_pose"] = (xe, ye, psi)
        samples.append(sample)
    return samples


_VIEWS, _MODES = ["travel", "north"], ["binary", "coverage"]


@pytest.mark.parametrize("view", _VIEWS)
@pytest.mark.parametrize("mode", _MODES)
@pytest.mark.parametrize("world", [False, True])
def test_render_batch_equals_per_sample(view, mode, world):
    rng = np.random.default_rng([_VIEWS.index(view), _MODES.index(mode), int(world)])
    samples = random_samples(rng, 7, world)
    spec = pv.PlanView(pv.PlanGrid((64, 64), (-16, 16), (-16, 16)), view=view, ego_marker=True, mode=mode)
    batch = spec.render_batch(samples, threads=2)
    assert batch.shape == (7, 3, 64, 64) and batch.dtype == np.float32
    for b, sample in enumerate(samples):
        np.testing.assert_array_equal(batch[b], spec(sample))
    out = np.full((7, 3, 64, 64), 5, np.float32)
    assert spec.render_batch(samples, out=out) is out
    np.testing.assert_array_equal(out, batch)


def test_render_batch_world_samples_match_their_ego_frame_originals():
    # random_samples(world=True) places ego-frame boxes in the world at the ego's pose: brought back,
    # they render as the originals (up to the round trip's rounding: compare coverages closely)
    ego_frame = random_samples(np.random.default_rng(7), 5)
    world = random_samples(np.random.default_rng(7), 5, world=True)
    for view in _VIEWS:
        spec = pv.PlanView(pv.PlanGrid((64, 64), (-16, 16), (-16, 16)), view=view, mode="coverage")
        got, expected = spec.render_batch(world), spec.render_batch(ego_frame)
        assert expected.sum() > 10
        np.testing.assert_allclose(got, expected, atol=1e-4)


def test_render_batch_uses_one_batch_call(monkeypatch):
    from planview import spec as spec_module

    calls = []
    real = spec_module.render_batch

    def counting(*args, **kwargs):
        calls.append(args[3])
        return real(*args, **kwargs)

    monkeypatch.setattr(spec_module, "render_batch", counting)
    samples = random_samples(np.random.default_rng(3), 5)
    pv.PlanView().render_batch(samples)
    assert calls == [5]


def test_render_batch_empty_and_errors():
    spec = pv.PlanView(pv.PlanGrid((8, 8)))
    empty = spec.render_batch([])
    assert empty.shape == (0, 2, 8, 8) and empty.dtype == np.float32
    samples = [{"boxes": GOOD, "classes": [0]}, {"boxes": GOOD, "classes": ["bus"]}]
    out = np.full((2, 2, 8, 8), 7, np.float32)
    with pytest.raises(ValueError, match=r"samples\[1\]\['classes'\]: unknown class 'bus'"):
        spec.render_batch(samples, out=out)
    with pytest.raises(ValueError, match=r"samples\[0\]: missing key 'classes'"):
        spec.render_batch([{"boxes": GOOD}], out=out[:1])
    with pytest.raises(ValueError, match="out: expected shape"):
        spec.render_batch(samples[:1], out=out)
    with pytest.raises(TypeError, match="out: expected dtype"):
        spec.render_batch(samples[:1], out=np.zeros((1, 2, 8, 8), np.uint8))
    with pytest.raises(TypeError, match="samples"):
        spec.render_batch(samples[0])
    assert (out == 7).all()


def test_package_imports_without_torch():
    code = (
        "import sys; sys.modules['torch'] = None\n"
        "import planview as pv\n"
        "spec = pv.PlanView(pv.PlanGrid((8, 8), (-4, 4), (0, 8)))\n"
        "img = spec({'boxes': [[0, 4, 0, 2, 2]], 'classes': ['vehicle']})\n"
        "assert img.shape == (2, 8, 8) and img.sum() == 4\n"
        "assert 'planview.torch' not in sys.modules\n"
        "try:\n"
        "    import planview.torch\n"
        "except ImportError:\n"
        "    print('no torch')\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "no torch"
