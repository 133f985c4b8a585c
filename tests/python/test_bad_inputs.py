"""Every bad input raises ValueError or TypeError naming the argument, before anything is written.

For pv.render the caller's `out` is filled with a sentinel (7) first and must be unchanged afterwards.
"""

from __future__ import annotations

import math

import numpy as np
import planview as pv
import pytest

SENTINEL = 7
GRID = pv.PlanGrid(size=(16, 12), x_range=(-3.0, 3.0), y_range=(0.0, 8.0))
C = 3
GOOD_BOXES = np.array([[0.0, 4.0, 0.3, 3.0, 2.0], [1.0, 2.0, 1.0, 1.0, 1.0]])
GOOD_CLASSES = np.array([0, 2])


def fresh_out(dtype=np.uint8, shape=(C, 16, 12)):
    return np.full(shape, SENTINEL, dtype=dtype)


def unchanged(out):
    return np.array_equal(out, np.full_like(out, SENTINEL))


def check_rejected(exc, name, fn, out=None):
    """fn() raises exc whose message names `name`; `out` (if given) still holds the sentinel."""
    with pytest.raises(exc) as info:
        fn()
    assert name in str(info.value), f"message does not name {name!r}: {info.value}"
    if out is not None:
        assert unchanged(out), "out was written although the input was rejected"


def test_good_inputs_are_accepted():
    # the baseline every case below perturbs
    out = fresh_out()
    assert pv.render(GOOD_BOXES, GOOD_CLASSES, GRID, C, out=out) is out
    assert out[0].sum() > 0 and out[2].sum() > 0 and out[1].sum() == 0


# --- boxes -------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "boxes",
    [
        np.zeros((2, 4)),
        np.zeros((2, 6)),
        np.zeros((2, 1, 5)),
        np.zeros((1, 2, 5)),
        np.ones(5),  # one box needs shape (1, 5)
        np.float64(1.0),
    ],
    ids=["N4", "N6", "3d", "3d-b", "flat5", "scalar"],
)
def test_render_boxes_wrong_shape(boxes):
    out = fresh_out()
    n = len(boxes) if np.ndim(boxes) >= 1 else 1
    classes = np.zeros(n if np.ndim(boxes) != 3 else boxes.shape[0], int)
    check_rejected(ValueError, "boxes", lambda: pv.render(boxes, classes, GRID, C, out=out), out)


@pytest.mark.parametrize(
    "boxes",
    [
        [["a", "b", "c", "d", "e"]],
        np.array([[0, 1, 0, 1, 1]], dtype=object),
        np.ones((1, 5), dtype=bool),
        np.ones((1, 5), dtype=complex),
        None,
        "boxes",
    ],
    ids=["strings", "object", "bool", "complex", "None", "str"],
)
def test_render_boxes_wrong_dtype(boxes):
    out = fresh_out()
    check_rejected(TypeError, "boxes", lambda: pv.render(boxes, [0], GRID, C, out=out), out)


def test_render_boxes_ragged():
    out = fresh_out()
    ragged = [[0.0, 1.0, 0.0, 1.0, 1.0], [0.0, 1.0, 0.0]]
    check_rejected((TypeError, ValueError), "boxes", lambda: pv.render(ragged, [0, 0], GRID, C, out=out), out)


@pytest.mark.parametrize("col", range(5), ids=["x", "y", "yaw", "length", "width"])
@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf], ids=["nan", "inf", "-inf"])
def test_render_boxes_not_finite(col, value):
    boxes = GOOD_BOXES.copy()
    boxes[1, col] = value  # the last box: the first was already valid, still nothing may be written
    for dt in (np.uint8, np.bool_, np.float32, np.float64):
        out = fresh_out(dt)
        check_rejected(
            ValueError, "boxes", lambda out=out: pv.render(boxes, GOOD_CLASSES, GRID, C, out=out), out
        )


@pytest.mark.parametrize("col", [3, 4], ids=["length", "width"])
@pytest.mark.parametrize("value", [0.0, -0.0, -1.0, -1e-300, -5e-324])
def test_render_boxes_size_not_positive(col, value):
    boxes = GOOD_BOXES.copy()
    boxes[1, col] = value
    out = fresh_out()
    check_rejected(ValueError, "boxes", lambda: pv.render(boxes, GOOD_CLASSES, GRID, C, out=out), out)


# --- classes -----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "classes",
    [[0], [0, 1, 2], [], np.array([[0, 1]]), np.zeros((2, 1), int)],
    ids=["short", "long", "empty", "2d", "2x1"],
)
def test_render_classes_wrong_length_or_shape(classes):
    out = fresh_out()
    check_rejected(ValueError, "classes", lambda: pv.render(GOOD_BOXES, classes, GRID, C, out=out), out)


@pytest.mark.parametrize(
    "classes",
    [
        np.array([0.0, 1.0]),
        np.array([0.5, 1.0]),
        np.array([True, False]),
        ["a", "b"],
        None,
        np.array([0, 1], dtype=object),
    ],
    ids=["float-integral", "float", "bool", "strings", "None", "object"],
)
def test_render_classes_wrong_dtype(classes):
    out = fresh_out()
    check_rejected(TypeError, "classes", lambda: pv.render(GOOD_BOXES, classes, GRID, C, out=out), out)


@pytest.mark.parametrize(
    "bad",
    [
        np.int64(-1),
        np.int64(C),
        np.int64(C + 10),
        np.int64(2**31),
        np.int64(2**32),  # 0 after a cast to int32: must not slip through as class 0
        np.int64(2**32 + 1),
        np.int64(-(2**63)),
        np.uint64(2**64 - 1),
        np.uint64(2**63),
        np.uint64(2**32),
        np.uint32(2**32 - 1),
        np.int8(-1),
        np.uint8(255),
    ],
)
def test_render_classes_out_of_range(bad):
    classes = np.array([0, bad], dtype=np.asarray(bad).dtype)
    out = fresh_out()
    check_rejected(ValueError, "classes", lambda: pv.render(GOOD_BOXES, classes, GRID, C, out=out), out)


# --- num_classes and grid ------------------------------------------------------------------------


@pytest.mark.parametrize("num_classes", [0, -1, -(2**31)])
def test_render_num_classes_not_positive(num_classes):
    out = fresh_out()
    check_rejected(
        ValueError, "num_classes", lambda: pv.render(np.zeros((0, 5)), [], GRID, num_classes, out=out), out
    )


@pytest.mark.parametrize("num_classes", [2.0, "3", None])
def test_render_num_classes_wrong_type(num_classes):
    out = fresh_out()
    check_rejected(
        TypeError, "num_classes", lambda: pv.render(GOOD_BOXES, GOOD_CLASSES, GRID, num_classes, out=out), out
    )


@pytest.mark.parametrize(
    "num_classes", [2**31 + 1, 2**32 + 2, 2**40, 2**63, 2**64 + 2, -(2**32) + 3, -(2**40)]
)
def test_render_num_classes_beyond_int(num_classes):
    # Must not wrap around to a small valid count (2**32 + 2 -> 2): refused one way or the other.
    out = fresh_out()
    check_rejected(
        (TypeError, ValueError),
        "num_classes",
        lambda: pv.render(GOOD_BOXES, GOOD_CLASSES, GRID, num_classes, out=out),
        out,
    )


def test_render_num_classes_too_many_channels():
    # more than 2^20 channels is refused (on a 1 x 1 grid the request itself is small)
    g = pv.PlanGrid(size=(1, 1))
    check_rejected(ValueError, "num_classes", lambda: pv.render(np.zeros((0, 5)), [], g, 2**20 + 1))


@pytest.mark.parametrize("grid", [None, (512, 512), "grid", object()])
def test_render_grid_wrong_type(grid):
    out = fresh_out()
    check_rejected(TypeError, "grid", lambda: pv.render(GOOD_BOXES, GOOD_CLASSES, grid, C, out=out), out)


# --- out and dtype -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "shape", [(C, 12, 16), (C + 1, 16, 12), (C - 1, 16, 12), (16, 12), (1, C, 16, 12), (C, 16, 13)]
)
def test_render_out_wrong_shape(shape):
    out = fresh_out(shape=shape)
    check_rejected(ValueError, "out", lambda: pv.render(GOOD_BOXES, GOOD_CLASSES, GRID, C, out=out), out)


@pytest.mark.parametrize("dt", [np.int32, np.int8, np.uint16, np.int64, np.float16, np.complex64, np.uint32])
def test_render_out_wrong_dtype(dt):
    out = fresh_out(dt)
    check_rejected(TypeError, "out", lambda: pv.render(GOOD_BOXES, GOOD_CLASSES, GRID, C, out=out), out)


def test_render_out_not_contiguous():
    big = fresh_out(shape=(C, 16, 24))
    view = big[:, :, ::2]  # right shape, strided
    assert view.shape == (C, 16, 12) and not view.flags.c_contiguous
    check_rejected(ValueError, "out", lambda: pv.render(GOOD_BOXES, GOOD_CLASSES, GRID, C, out=view), big)
    fortran = np.asfortranarray(fresh_out())
    check_rejected(
        ValueError, "out", lambda: pv.render(GOOD_BOXES, GOOD_CLASSES, GRID, C, out=fortran), fortran
    )
    rev = fresh_out()[::-1]
    check_rejected(ValueError, "out", lambda: pv.render(GOOD_BOXES, GOOD_CLASSES, GRID, C, out=rev), rev)


def test_render_out_read_only():
    out = fresh_out()
    out.flags.writeable = False
    check_rejected(ValueError, "out", lambda: pv.render(GOOD_BOXES, GOOD_CLASSES, GRID, C, out=out), out)
    ro = np.broadcast_to(np.uint8(SENTINEL), (C, 16, 12))
    check_rejected(ValueError, "out", lambda: pv.render(GOOD_BOXES, GOOD_CLASSES, GRID, C, out=ro), ro)


@pytest.mark.parametrize("out", [[0] * 3, "out", 5, (1, 2)])
def test_render_out_not_an_array(out):
    check_rejected(TypeError, "out", lambda: pv.render(GOOD_BOXES, GOOD_CLASSES, GRID, C, out=out))


@pytest.mark.parametrize(
    "out_dtype, dtype",
    [(np.uint8, np.float32), (np.float32, np.float64), (np.bool_, np.uint8), (np.float64, "bool")],
)
def test_render_dtype_conflicts_with_out(out_dtype, dtype):
    out = fresh_out(out_dtype)
    with pytest.raises(TypeError) as info:
        pv.render(GOOD_BOXES, GOOD_CLASSES, GRID, C, dtype=dtype, out=out)
    assert "out" in str(info.value) or "dtype" in str(info.value)
    assert unchanged(out)


@pytest.mark.parametrize("dtype", [np.int32, np.float16, np.int64, "complex128", np.uint16])
def test_render_unsupported_dtype(dtype):
    check_rejected(TypeError, "dtype", lambda: pv.render(GOOD_BOXES, GOOD_CLASSES, GRID, C, dtype=dtype))


def test_render_unknown_dtype_name_names_the_argument():
    # regression: in b0e94a2 numpy's "data type 'nonsense' not understood" came through unnamed
    check_rejected(TypeError, "dtype", lambda: pv.render(GOOD_BOXES, GOOD_CLASSES, GRID, C, dtype="nonsense"))


@pytest.mark.parametrize("dt", [">f8", ">f4"] if np.little_endian else ["<f8", "<f4"])
def test_render_out_non_native_byte_order(dt):
    # regression: in b0e94a2 a '>f8' out was accepted and filled with native-endian 1.0 (read back: 3e-319)
    out = fresh_out(np.dtype(dt))
    expected = pv.render(GOOD_BOXES, GOOD_CLASSES, GRID, C, dtype=np.float64)
    try:
        pv.render(GOOD_BOXES, GOOD_CLASSES, GRID, C, out=out)
    except (TypeError, ValueError) as e:  # refusing it is fine too ...
        assert "out" in str(e)
        assert unchanged(out)
    else:  # ... but if accepted, the values must be right
        assert np.array_equal(out.astype(np.float64), expected)


# --- PlanGrid ------------------------------------------------------------------------------------


@pytest.mark.parametrize("size", [(0, 5), (5, 0), (0, 0), (-1, 5), (5, -3), (-(2**40), -(2**40))])
def test_plan_grid_size_not_positive(size):
    check_rejected(ValueError, "size", lambda: pv.PlanGrid(size=size))


@pytest.mark.parametrize(
    "size", [(2**16, 2**16), (2**31, 1), (1, 2**31), (2**62, 2**62), (2**63 - 1, 2**63 - 1)]
)
def test_plan_grid_too_many_pixels(size):
    check_rejected(ValueError, "size", lambda: pv.PlanGrid(size=size))
    # the limit itself is fine (1 m pixels)
    limit = pv.PlanGrid(size=(1, pv.max_pixels_per_channel), x_range=(0.0, 2.0**31 - 1), y_range=(0.0, 1.0))
    assert limit.width == 2**31 - 1


@pytest.mark.parametrize(
    "x_range, y_range, size",
    [
        ((0.0, 1.0), (0.0, 2e6), (1, 1)),
        ((0.0, 2e6), (0.0, 1.0), (1, 1)),
        ((0.0, 8e-307), (0.15625, 464.2), (83, 12)),
    ],
)
def test_plan_grid_needle_pixels(x_range, y_range, size):
    # pixels more than 1e6 times longer than wide (the last: a fuzzer's grid, 1e-308 m x 5.6 m pixels)
    check_rejected(ValueError, "size", lambda: pv.PlanGrid(size=size, x_range=x_range, y_range=y_range))
    edge = pv.PlanGrid(size=(1, 1), x_range=(0.0, 1.0), y_range=(0.0, 1e6))  # exactly 1e6: accepted
    assert edge.pixel_size == (1e6, 1.0)  # (sy, sx)


@pytest.mark.parametrize("size", [(5.5, 5), (5,), (1, 2, 3), "55", None])
def test_plan_grid_size_wrong_type(size):
    check_rejected(TypeError, "size", lambda: pv.PlanGrid(size=size))


BAD_RANGES = [
    (1.0, 0.0),
    (1.0, 1.0),
    (np.nan, 1.0),
    (0.0, np.nan),
    (-np.inf, 0.0),
    (0.0, np.inf),
    (5.0, -5.0),
]


@pytest.mark.parametrize(
    "rng", BAD_RANGES, ids=["inverted", "empty", "nan0", "nan1", "-inf", "inf", "inverted2"]
)
@pytest.mark.parametrize("which", ["x_range", "y_range"])
def test_plan_grid_bad_range(rng, which):
    check_rejected(ValueError, which, lambda: pv.PlanGrid(size=(4, 4), **{which: rng}))


@pytest.mark.parametrize("which", ["x_range", "y_range"])
def test_plan_grid_range_wrong_type(which):
    check_rejected(TypeError, which, lambda: pv.PlanGrid(**{which: (0.0, "1")}))
    check_rejected(TypeError, which, lambda: pv.PlanGrid(**{which: (0.0, 1.0, 2.0)}))


def test_plan_grid_pixel_size_underflow():
    # 1e-300 m over 2^30 columns: the pixel width is subnormal and its inverse overflows
    with pytest.raises(ValueError) as info:
        pv.PlanGrid(size=(1, 2**30), x_range=(0.0, 1e-300))
    assert "size" in str(info.value) or "x_range" in str(info.value)


@pytest.mark.parametrize("which", ["x_range", "y_range"])
def test_plan_grid_extent_overflow(which):
    kwargs = {which: (-1e308, 1e308), "size": (2, 2)}
    try:
        g = pv.PlanGrid(**kwargs)
    except ValueError as e:  # refusing the grid is the expected fix ...
        assert which in str(e) or "size" in str(e)
        return
    # ... or, if accepted, it must work: finite pixel centres at +-5e307, and a 1 m box at the origin
    # contains none of them.
    centres = g.pixel_to_plan(np.array([[0.0, 0.0], [1.0, 1.0]]))
    assert np.all(np.isfinite(centres))
    box = np.array([[0.0, 0.5, 0.0, 1.0, 1.0]])
    assert pv.render(box, [0], g, 1).sum() == 0


def test_plan_grid_unpickle_invalid_state():
    g = pv.PlanGrid.__new__(pv.PlanGrid)
    check_rejected(ValueError, "size", lambda: g.__setstate__((0, 5, 0.0, 1.0, 0.0, 1.0)))
    g = pv.PlanGrid.__new__(pv.PlanGrid)
    check_rejected(ValueError, "x_range", lambda: g.__setstate__((5, 5, 1.0, 0.0, 0.0, 1.0)))


def test_plan_grid_transforms_wrong_shape():
    g = pv.PlanGrid()
    check_rejected(ValueError, "xy", lambda: g.plan_to_pixel(np.zeros((4, 3))))
    check_rejected(ValueError, "rc", lambda: g.pixel_to_plan(np.zeros(3)))
    check_rejected(TypeError, "xy", lambda: g.plan_to_pixel([["a", "b"]]))


def test_box_helpers_wrong_shape():
    check_rejected(ValueError, "boxes", lambda: pv.box_corners(np.zeros((3, 4))))
    check_rejected(TypeError, "boxes", lambda: pv.box_corners([["a"] * 5]))
    check_rejected(ValueError, "boxes", lambda: pv.box_contains(np.zeros((3, 4)), np.zeros((2, 2))))
    check_rejected(ValueError, "points", lambda: pv.box_contains(GOOD_BOXES, np.zeros((2, 3))))


# --- angles and camera ---------------------------------------------------------------------------


@pytest.mark.parametrize("f", [0.0, -0.0, -1.0, np.nan, np.inf, -np.inf, np.array([500.0, 0.0])])
@pytest.mark.parametrize("fn", [pv.compose_yaw, pv.local_yaw], ids=["compose_yaw", "local_yaw"])
def test_yaw_composition_focal_not_positive(fn, f):
    check_rejected(ValueError, "f", lambda: fn(0.5, 10.0, f))


@pytest.mark.parametrize("f", [0.0, -1.0, np.nan, np.inf])
def test_camera_focal_not_positive(f):
    check_rejected(ValueError, "f", lambda: pv.Camera(f, 320.0, 240.0))


@pytest.mark.parametrize("arg, value", [("cx", np.nan), ("cx", np.inf), ("cy", np.nan), ("cy", -np.inf)])
def test_camera_principal_point_not_finite(arg, value):
    kwargs = {"f": 500.0, "cx": 320.0, "cy": 240.0, arg: value}
    check_rejected(ValueError, arg, lambda: pv.Camera(**kwargs))


def test_camera_unpickle_invalid_state():
    c = pv.Camera.__new__(pv.Camera)
    check_rejected(ValueError, "f", lambda: c.__setstate__((0.0, 1.0, 1.0)))


@pytest.mark.parametrize("hfov", [0.0, -10.0, 180.0, 200.0, np.nan, np.inf])
def test_camera_from_fov_bad_hfov(hfov):
    check_rejected(ValueError, "hfov", lambda: pv.Camera.from_fov(640, hfov))


@pytest.mark.parametrize("width", [0.0, -640.0, np.nan, np.inf])
def test_camera_from_fov_bad_width(width):
    check_rejected(ValueError, "width", lambda: pv.Camera.from_fov(width, 90.0))


@pytest.mark.parametrize("height", [0.0, -1.0, np.nan, np.inf])
def test_camera_from_fov_bad_height(height):
    check_rejected(ValueError, "height", lambda: pv.Camera.from_fov(640, 90.0, height=height))


@pytest.mark.parametrize(
    "plan_y", [0.0, -0.0, -5.0, np.nan, np.array([10.0, 0.0]), np.array([[1.0], [-1.0]])]
)
def test_camera_image_column_behind_camera(plan_y):
    cam = pv.Camera(500.0, 320.0, 240.0)
    check_rejected(ValueError, "Y", lambda: cam.image_column(1.0, plan_y))


CAM = pv.Camera(500.0, 320.0, 240.0)
GOOD_DET = {"u": [300.0, 400.0], "depth": [10.0, 20.0], "local_yaw": [0.0, 1.0], "length": 4.0, "width": 1.9}


@pytest.mark.parametrize("depth", [0.0, -1.0, [10.0, 0.0], [10.0, -20.0], -0.0])
def test_boxes_from_detections_depth_not_positive(depth):
    det = {**GOOD_DET, "depth": depth}
    check_rejected(ValueError, "depth", lambda: pv.boxes_from_detections(CAM, **det))


@pytest.mark.parametrize("arg", ["length", "width"])
@pytest.mark.parametrize("value", [0.0, -1.0, [1.0, 0.0]])
def test_boxes_from_detections_size_not_positive(arg, value):
    det = {**GOOD_DET, arg: value}
    check_rejected(ValueError, arg, lambda: pv.boxes_from_detections(CAM, **det))


@pytest.mark.parametrize("arg", list(GOOD_DET))
@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_boxes_from_detections_not_finite(arg, value):
    det = {**GOOD_DET, arg: [1.0, value] if arg != "depth" else [5.0, value]}
    check_rejected(ValueError, arg, lambda: pv.boxes_from_detections(CAM, **det))


@pytest.mark.parametrize("arg", list(GOOD_DET))
def test_boxes_from_detections_not_numeric(arg):
    det = {**GOOD_DET, arg: ["a", "b"]}
    check_rejected(TypeError, arg, lambda: pv.boxes_from_detections(CAM, **det))


@pytest.mark.parametrize(
    "shapes",
    [{"u": [1.0, 2.0, 3.0]}, {"depth": np.ones(3)}, {"local_yaw": np.zeros((2, 3))}, {"width": np.ones(4)}],
)
def test_boxes_from_detections_shapes_do_not_broadcast(shapes):
    det = {**GOOD_DET, **shapes}
    (name,) = shapes
    check_rejected(ValueError, name, lambda: pv.boxes_from_detections(CAM, **det))


def test_boxes_from_detections_camera_wrong_type():
    check_rejected(TypeError, "camera", lambda: pv.boxes_from_detections((500, 320, 240), **GOOD_DET))


def test_nothing_crashes_on_extreme_but_valid_boxes():
    # Finite, positive, huge or tiny: accepted and rendered without touching memory outside out.
    big = fresh_out(shape=(C + 2, 16, 12))
    out = big[1 : C + 1]
    boxes = np.array(
        [
            [1e308, -1e308, 1e300, 1e308, 1e308],
            [0.0, 4.0, -1e300, 5e-324, 1.7976931348623157e308],
            [-1e-300, 1e-300, math.pi, 1.7976931348623157e308, 5e-324],
            [0.0, 4.0, 1e20, 1.7976931348623157e308, 1.7976931348623157e308],
        ]
    )
    pv.render(boxes, [0, 1, 2, 0], GRID, C, out=out)
    assert np.all((out == 0) | (out == 1))
    assert np.all(big[0] == SENTINEL) and np.all(big[-1] == SENTINEL)


# --- vectorized functions: broadcasting and non-numbers ---------------------------------------------

_CAM = pv.Camera(500.0, 320.0, 240.0)
VECTORIZED = [
    ("angle_difference", lambda a, b: pv.angle_difference(a, b), "a, b"),
    ("compose_yaw", lambda a, b: pv.compose_yaw(a, b, 500.0), "theta_l, x, f"),
    ("local_yaw", lambda a, b: pv.local_yaw(a, b, 500.0), "theta, x, f"),
    ("plan_position", lambda a, b: _CAM.plan_position(a, b + 1.0), "u, depth"),
    ("image_column", lambda a, b: _CAM.image_column(a, b + 1.0), "X, Y"),
]


@pytest.mark.parametrize("name, fn, names", VECTORIZED, ids=[v[0] for v in VECTORIZED])
def test_vectorized_shapes_do_not_broadcast(name, fn, names):
    check_rejected(ValueError, names, lambda: fn(np.ones(3), np.ones(4)))
    check_rejected(ValueError, names, lambda: fn(np.ones((2, 3)), np.ones((3, 2))))


@pytest.mark.parametrize(
    "fn, name",
    [
        (lambda v: pv.wrap_angle(v), "angle"),
        (lambda v: pv.yaw_from_kitti(v), "angle"),
        (lambda v: pv.yaw_to_kitti(v), "yaw"),
        (lambda v: pv.angle_difference(v, 0.0), "a"),
        (lambda v: pv.compose_yaw(v, 1.0, 500.0), "theta_l"),
        (lambda v: _CAM.plan_position(v, 10.0), "u"),
        (lambda v: _CAM.horizontal_offset(v), "u"),
        (lambda v: _CAM.image_column(v, 10.0), "X"),
    ],
)
@pytest.mark.parametrize(
    "value", ["a", np.array([1, "a"], dtype=object), 1 + 2j], ids=["str", "object", "complex"]
)
def test_vectorized_not_numbers(fn, name, value):
    check_rejected(TypeError, name, lambda: fn(value))


@pytest.mark.parametrize(
    "fn, name",
    [
        (lambda v: pv.wrap_angle(v), "angle"),
        (lambda v: pv.compose_yaw(v, 1.0, 500.0), "theta_l"),
        (lambda v: _CAM.plan_position(v, 10.0), "u"),
        (lambda v: _CAM.image_column(v, 10.0), "X"),
    ],
    ids=["wrap_angle", "compose_yaw", "plan_position", "image_column"],
)
def test_vectorized_none_is_not_a_number(fn, name):
    check_rejected(TypeError, name, lambda: fn(None))


def test_box_helpers_not_finite():
    check_rejected(ValueError, "boxes", lambda: pv.box_corners([[0.0, 0.0, np.nan, 1.0, 1.0]]))
    check_rejected(ValueError, "boxes", lambda: pv.box_contains([[0.0, 0.0, 0.0, np.inf, 1.0]], [[0.0, 0.0]]))
    check_rejected(
        ValueError, "points", lambda: pv.box_contains([[0.0, 0.0, 0.0, 1.0, 1.0]], [[np.nan, 0.0]])
    )


def test_render_output_larger_than_memory_is_refused():
    # 2^20 channels of 2^30 pixels: refused before numpy tries to allocate 2^50 bytes
    g = pv.PlanGrid(size=(2**15, 2**15))
    check_rejected(ValueError, "num_classes", lambda: pv.render(np.zeros((0, 5)), [], g, 2**20))
    check_rejected(
        ValueError, "num_classes", lambda: pv.render(np.zeros((0, 5)), [], g, 2**20, dtype=np.float64)
    )
