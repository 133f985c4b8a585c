"""planview.nuscenes against hand-derived rows, against the devkit's Box.corners() formula written out
here, the two entry points and the two frames against each other, real pyquaternion quaternions when
installed, and bad inputs."""

from __future__ import annotations

import math

import numpy as np
import planview as pv
import pytest
from planview import nuscenes

TWO_PI = 2 * math.pi
CAR_WLH = (1.9, 4.5, 1.6)  # width, length, height: nuScenes' order


# --- stand-ins for the devkit's classes, written out here ------------------------------------------


def rotation_matrix_wxyz(q):
    """The rotation matrix of a quaternion (w, x, y, z), normalised first as pyquaternion does."""
    w, x, y, z = np.asarray(q, np.float64) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def about_z(angle):
    """(w, x, y, z) of the turn by ``angle`` about +z."""
    return (math.cos(angle / 2), 0.0, 0.0, math.sin(angle / 2))


def about_axis(axis, angle):
    a = np.asarray(axis, np.float64) / np.linalg.norm(axis)
    return (math.cos(angle / 2), *(math.sin(angle / 2) * a))


def hamilton(p, q):
    """The product p q of quaternions (w, x, y, z): the rotation q, then p."""
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return (
        pw * qw - px * qx - py * qy - pz * qz,
        pw * qx + px * qw + py * qz - pz * qy,
        pw * qy - px * qz + py * qw + pz * qx,
        pw * qz + px * qy - py * qx + pz * qw,
    )


class TinyQuaternion:
    """What the module reads of a pyquaternion.Quaternion: ``elements`` and ``rotation_matrix``."""

    def __init__(self, wxyz):
        self.elements = np.array(wxyz, np.float64)

    @property
    def rotation_matrix(self):
        return rotation_matrix_wxyz(self.elements)


class QOnly:
    def __init__(self, wxyz):
        self.q = np.array(wxyz, np.float64)


class MatrixOnly:
    def __init__(self, wxyz):
        self.rotation_matrix = rotation_matrix_wxyz(wxyz)


class FakeBox:
    """The attributes of nuscenes.utils.data_classes.Box the module reads."""

    def __init__(self, center, wlh, orientation):
        self.center = np.array(center)  # as the devkit stores them
        self.wlh = np.array(wlh)
        self.orientation = orientation


def devkit_bottom_corners(center, wlh, rotation):
    """Box.corners() of the devkit, written out: x = length, y = width, z = height in the box's own
    frame, turned by the orientation's matrix and moved to the centre; then its bottom_corners()
    columns [2, 3, 7, 6] (front-right, front-left, rear-left, rear-right). Returns (4, 3)."""
    width, length, height = wlh
    x = length / 2 * np.array([1, 1, 1, 1, -1, -1, -1, -1])
    y = width / 2 * np.array([1, -1, -1, 1, 1, -1, -1, 1])
    z = height / 2 * np.array([1, 1, -1, -1, 1, 1, -1, -1])
    corners = rotation @ np.vstack([x, y, z]) + np.asarray(center, np.float64).reshape(3, 1)
    return corners[:, [2, 3, 7, 6]].T


def to_plan(points_xy, frame):
    """The frames' point maps, written out: ego (x forward, y left) -> (-y, x); LIDAR_TOP (x right,
    y forward) -> (x, y)."""
    p = np.asarray(points_xy, np.float64)
    if frame == "ego":
        return np.stack([-p[..., 1], p[..., 0]], axis=-1)
    return p.copy()


def front(yaw):
    """planview's front direction R(yaw) (0, 1)."""
    return np.array([-math.sin(yaw), math.cos(yaw)])


def assert_same_angles(a, b, tol=1e-12):
    d = np.mod(np.asarray(a) - np.asarray(b) + math.pi, TWO_PI) - math.pi
    assert np.abs(d).max(initial=0.0) < tol, (a, b)


def assert_same_point_sets(got, want, tol=1e-9):
    """Each point of ``want`` has exactly one point of ``got`` within tol, and the other way round."""
    d = np.linalg.norm(np.asarray(got)[:, None, :] - np.asarray(want)[None, :, :], axis=-1)
    close = d < tol
    assert (close.sum(axis=0) == 1).all() and (close.sum(axis=1) == 1).all(), d


# --- hand-derived rows -----------------------------------------------------------------------------

L, W = CAR_WLH[1], CAR_WLH[0]

# (frame, center, heading from the frame's +x, expected row): worked out by hand from the frames'
# axes, ego x forward / y left, LIDAR_TOP x right / y forward, plan X right / Y forward.
HAND_CASES = [
    ("ego", (10.0, 0.0, 0.8), 0.0, (0.0, 10.0, 0.0, L, W)),  # 10 m ahead, heading forward
    ("ego", (10.0, 0.0, 0.8), math.pi / 2, (0.0, 10.0, math.pi / 2, L, W)),  # heading left
    ("ego", (10.0, 0.0, 0.8), math.pi, (0.0, 10.0, math.pi, L, W)),  # heading towards the ego
    ("ego", (10.0, 0.0, 0.8), -math.pi / 2, (0.0, 10.0, 3 * math.pi / 2, L, W)),  # heading right
    ("ego", (0.0, 3.0, 0.8), 0.0, (-3.0, 0.0, 0.0, L, W)),  # 3 m to the left
    ("ego", (-5.0, -2.0, 0.8), 0.0, (2.0, -5.0, 0.0, L, W)),  # behind and to the right
    ("lidar", (0.0, 10.0, -1.0), math.pi / 2, (0.0, 10.0, 0.0, L, W)),  # ahead, heading forward (+y)
    ("lidar", (0.0, 10.0, -1.0), math.pi, (0.0, 10.0, math.pi / 2, L, W)),  # heading left (-x)
    ("lidar", (0.0, 10.0, -1.0), 0.0, (0.0, 10.0, 3 * math.pi / 2, L, W)),  # heading right (+x)
    ("lidar", (0.0, 10.0, -1.0), -math.pi / 2, (0.0, 10.0, math.pi, L, W)),  # heading towards the ego
    ("lidar", (-3.0, 0.0, -1.0), math.pi / 2, (-3.0, 0.0, 0.0, L, W)),  # 3 m to the left
]


@pytest.mark.parametrize("frame, center, heading, row", HAND_CASES)
def test_hand_derived_rows_from_devkit_boxes(frame, center, heading, row):
    box = FakeBox(center, CAR_WLH, TinyQuaternion(about_z(heading)))
    got = nuscenes.boxes_from_devkit([box], frame=frame)
    assert got.shape == (1, 5) and got.dtype == np.float64
    np.testing.assert_allclose(got[0, [0, 1, 3, 4]], np.array(row)[[0, 1, 3, 4]], rtol=0, atol=1e-12)
    assert_same_angles(got[0, 2], row[2])


@pytest.mark.parametrize("frame, center, heading, row", HAND_CASES)
def test_hand_derived_rows_from_arrays(frame, center, heading, row):
    got = nuscenes.boxes_from_arrays([center], [CAR_WLH], [heading], frame=frame)
    assert got.shape == (1, 5) and got.dtype == np.float64
    np.testing.assert_allclose(got[0, [0, 1, 3, 4]], np.array(row)[[0, 1, 3, 4]], rtol=0, atol=1e-12)
    assert_same_angles(got[0, 2], row[2])


@pytest.mark.parametrize("frame, heading", [("ego", math.pi / 2), ("lidar", math.pi)])
def test_a_car_heading_left_points_to_minus_x(frame, heading):
    center = (10.0, 0.0, 0.0) if frame == "ego" else (0.0, 10.0, 0.0)
    row = nuscenes.boxes_from_devkit([FakeBox(center, CAR_WLH, TinyQuaternion(about_z(heading)))], frame)[0]
    assert row[2] == pytest.approx(math.pi / 2, abs=1e-12)
    np.testing.assert_allclose(front(row[2]), [-1.0, 0.0], atol=1e-12)
    # Its front corners are the ones on the -X side.
    corners = pv.box_corners(row)
    np.testing.assert_allclose(corners[:2, 0], [-L / 2, -L / 2], atol=1e-12)


def test_sizes_are_length_then_width_and_z_is_dropped():
    got = nuscenes.boxes_from_arrays([[1.0, 2.0, 99.0]], [[0.8, 5.0, 2.0]], [0.0], frame="lidar")
    np.testing.assert_array_equal(got[0, [0, 1, 3, 4]], [1.0, 2.0, 5.0, 0.8])
    two_columns = nuscenes.boxes_from_arrays([[1.0, 2.0]], [[0.8, 5.0]], [0.0], frame="lidar")
    np.testing.assert_array_equal(two_columns, got)


# --- geometry: planview's corners against the devkit's ----------------------------------------------


def random_boxes(n, seed):
    rng = np.random.default_rng(seed)
    centers = np.column_stack([rng.uniform(-40, 40, (n, 2)), rng.uniform(-2, 2, n)])
    wlh = rng.uniform(0.3, 12.0, (n, 3))
    headings = rng.uniform(-3 * math.pi, 3 * math.pi, n)
    # q and -q are the same rotation; unnormalised quaternions are accepted like pyquaternion's
    scale = rng.choice([-1.0, 1.0], n) * rng.uniform(0.5, 2.0, n)
    quats = [scale[i] * np.array(about_z(headings[i])) for i in range(n)]
    return centers, wlh, headings, quats


@pytest.mark.parametrize("frame", nuscenes.FRAMES)
@pytest.mark.parametrize("orientation_class", [TinyQuaternion, QOnly, MatrixOnly, tuple])
def test_plan_corners_equal_the_devkit_corners(frame, orientation_class):
    centers, wlh, _, quats = random_boxes(200, seed=11)
    boxes = [FakeBox(c, s, orientation_class(q)) for c, s, q in zip(centers, wlh, quats)]
    rows = nuscenes.boxes_from_devkit(boxes, frame=frame)
    assert rows.shape == (200, 5)
    assert ((rows[:, 2] >= 0) & (rows[:, 2] < TWO_PI)).all()
    plan_corners = pv.box_corners(rows)
    for i in range(len(boxes)):
        devkit = devkit_bottom_corners(centers[i], wlh[i], rotation_matrix_wxyz(quats[i]))
        want = to_plan(devkit[:, :2], frame)
        assert_same_point_sets(plan_corners[i], want)
        # As sets, a box and the box turned by pi agree; the order (front-right, front-left,
        # rear-left, rear-right in both) also fixes the front.
        np.testing.assert_allclose(plan_corners[i], want, rtol=0, atol=1e-9)


@pytest.mark.parametrize("frame", nuscenes.FRAMES)
def test_tilted_boxes_keep_the_heading_of_the_ground_projection(frame):
    """A box pitched and rolled a little (a lidar frame a degree off level): the yaw is that of its
    length axis projected on the ground, the devkit's quaternion_yaw, atan2(R[1, 0], R[0, 0])."""
    rng = np.random.default_rng(5)
    for _ in range(50):
        heading = rng.uniform(-math.pi, math.pi)
        tilt = about_axis(rng.normal(size=3), rng.uniform(-0.05, 0.05))
        q = hamilton(about_z(heading), tilt)
        r = rotation_matrix_wxyz(q)
        length_axis_heading = math.atan2(r[1, 0], r[0, 0])
        row = nuscenes.boxes_from_devkit([FakeBox((4.0, 1.0, 0.0), CAR_WLH, TinyQuaternion(q))], frame)[0]
        want_front = to_plan(r[:2, 0], frame)
        want_front /= np.linalg.norm(want_front)
        np.testing.assert_allclose(front(row[2]), want_front, atol=1e-12)
        expected = nuscenes.boxes_from_arrays([(4.0, 1.0)], [CAR_WLH], [length_axis_heading], frame)
        np.testing.assert_allclose(row, expected[0], atol=1e-12)


# --- the entry points and the frames against each other ---------------------------------------------


@pytest.mark.parametrize("frame", nuscenes.FRAMES)
def test_devkit_boxes_equal_arrays(frame):
    centers, wlh, headings, quats = random_boxes(100, seed=2)
    from_arrays = nuscenes.boxes_from_arrays(centers, wlh, headings, frame=frame)
    for orientation_class in (TinyQuaternion, QOnly, MatrixOnly, tuple, list):
        boxes = [FakeBox(c, s, orientation_class(q)) for c, s, q in zip(centers, wlh, quats)]
        from_devkit = nuscenes.boxes_from_devkit(iter(boxes), frame=frame)
        np.testing.assert_allclose(from_devkit[:, [0, 1, 3, 4]], from_arrays[:, [0, 1, 3, 4]], atol=1e-12)
        assert_same_angles(from_devkit[:, 2], from_arrays[:, 2])
    assert ((from_arrays[:, 2] >= 0) & (from_arrays[:, 2] < TWO_PI)).all()


def test_the_same_box_in_both_frames_gives_the_same_row():
    """LIDAR_TOP is the ego frame turned by -pi/2 about z (ignoring its offset): a point (x, y) of the
    ego frame is (-y, x) in it, and a heading grows by pi/2."""
    centers, wlh, headings, _ = random_boxes(100, seed=8)
    lidar_centers = np.column_stack([-centers[:, 1], centers[:, 0], centers[:, 2]])
    ego = nuscenes.boxes_from_arrays(centers, wlh, headings, frame="ego")
    lidar = nuscenes.boxes_from_arrays(lidar_centers, wlh, headings + math.pi / 2, frame="lidar")
    np.testing.assert_allclose(lidar[:, [0, 1, 3, 4]], ego[:, [0, 1, 3, 4]], atol=1e-12)
    assert_same_angles(lidar[:, 2], ego[:, 2], tol=1e-12)


def test_global_boxes_through_world_to_ego_match_the_ego_frame():
    """The module docstring's note: global (x east, y north) boxes read with frame="lidar" are world
    rows for pv.world_to_ego. The ego-frame boxes are worked out here: p_ego = R(-H) (p - g),
    heading - H, for an ego at g heading H from east."""
    centers, wlh, headings, _ = random_boxes(60, seed=4)
    g, big_h = np.array([310.0, -42.0]), 2.2
    c, s = math.cos(-big_h), math.sin(-big_h)
    d = centers[:, :2] - g
    ego_xy = np.column_stack([c * d[:, 0] - s * d[:, 1], s * d[:, 0] + c * d[:, 1]])
    ego = nuscenes.boxes_from_arrays(ego_xy, wlh, headings - big_h, frame="ego")
    world = nuscenes.boxes_from_arrays(centers, wlh, headings, frame="lidar")
    via_world = pv.world_to_ego(world, pv.ego_pose_from_heading(g[0], g[1], big_h))
    np.testing.assert_allclose(via_world[:, [0, 1, 3, 4]], ego[:, [0, 1, 3, 4]], atol=1e-9)
    assert_same_angles(via_world[:, 2], ego[:, 2], tol=1e-12)


def test_empty_inputs_give_zero_rows():
    for got in (
        nuscenes.boxes_from_devkit([]),
        nuscenes.boxes_from_devkit(iter(()), frame="lidar"),
        nuscenes.boxes_from_arrays([], [], []),
        nuscenes.boxes_from_arrays(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0), frame="lidar"),
    ):
        assert got.shape == (0, 5) and got.dtype == np.float64


def test_zero_yaws_are_positive_zero():
    got = nuscenes.boxes_from_arrays([[0.0, 0.0, 0.0]], [CAR_WLH], [-0.0])
    assert math.copysign(1.0, got[0, 0]) == 1.0 and math.copysign(1.0, got[0, 2]) == 1.0


# --- real pyquaternion --------------------------------------------------------------------------------


def test_real_pyquaternion():
    pyquaternion = pytest.importorskip("pyquaternion")
    angles = [0.0, 0.3, math.pi / 2, 2.5, math.pi, -1.2, -math.pi / 2, 7.0]
    centers = [(10.0, 0.0, 0.5), (3.0, -4.0, 0.1), (0.0, 3.0, 1.0), (-6.0, 2.0, 0.0)] * 2
    boxes = [
        FakeBox(c, CAR_WLH, pyquaternion.Quaternion(axis=[0, 0, 1], angle=a)) for c, a in zip(centers, angles)
    ]
    ego = nuscenes.boxes_from_devkit(boxes, frame="ego")
    # Ego frame by hand: (X, Y) = (-y, x), yaw = the angle about +z, wrapped.
    want_ego = np.array([(-c[1], c[0], a % TWO_PI, L, W) for c, a in zip(centers, angles)])
    np.testing.assert_allclose(ego[:, [0, 1, 3, 4]], want_ego[:, [0, 1, 3, 4]], atol=1e-12)
    assert_same_angles(ego[:, 2], want_ego[:, 2])
    lidar = nuscenes.boxes_from_devkit(boxes, frame="lidar")
    # LIDAR_TOP by hand: (X, Y) = (x, y), yaw = the angle about +z minus a quarter turn.
    want_lidar = np.array([(c[0], c[1], (a - math.pi / 2) % TWO_PI, L, W) for c, a in zip(centers, angles)])
    np.testing.assert_allclose(lidar[:, [0, 1, 3, 4]], want_lidar[:, [0, 1, 3, 4]], atol=1e-12)
    assert_same_angles(lidar[:, 2], want_lidar[:, 2])
    # The devkit's yaw_pitch_roll[0] is the heading boxes_from_arrays takes.
    yaws = [b.orientation.yaw_pitch_roll[0] for b in boxes]
    from_arrays = nuscenes.boxes_from_arrays(centers, [CAR_WLH] * len(boxes), yaws, frame="lidar")
    np.testing.assert_allclose(from_arrays[:, [0, 1, 3, 4]], lidar[:, [0, 1, 3, 4]], atol=1e-12)
    assert_same_angles(from_arrays[:, 2], lidar[:, 2])


def test_real_pyquaternion_corners():
    pyquaternion = pytest.importorskip("pyquaternion")
    centers, wlh, headings, _ = random_boxes(50, seed=21)
    boxes = [
        FakeBox(c, s, pyquaternion.Quaternion(axis=[0, 0, 1], angle=h))
        for c, s, h in zip(centers, wlh, headings)
    ]
    for frame in nuscenes.FRAMES:
        plan_corners = pv.box_corners(nuscenes.boxes_from_devkit(boxes, frame=frame))
        for i, box in enumerate(boxes):
            devkit = devkit_bottom_corners(centers[i], wlh[i], rotation_matrix_wxyz(box.orientation.elements))
            np.testing.assert_allclose(plan_corners[i], to_plan(devkit[:, :2], frame), rtol=0, atol=1e-9)


# --- bad inputs -------------------------------------------------------------------------------------

ONE = FakeBox((1.0, 2.0, 0.0), CAR_WLH, TinyQuaternion(about_z(0.4)))


@pytest.mark.parametrize("frame, error", [("camera", ValueError), ("EGO", ValueError), (0, TypeError)])
def test_bad_frame(frame, error):
    with pytest.raises(error, match="frame"):
        nuscenes.boxes_from_devkit([ONE], frame=frame)
    with pytest.raises(error, match="frame"):
        nuscenes.boxes_from_arrays([[0.0, 0.0]], [[1.0, 2.0]], [0.0], frame=frame)


@pytest.mark.parametrize(
    "boxes, error, match",
    [
        (None, TypeError, r"^boxes: expected an iterable"),
        (3, TypeError, r"^boxes: expected an iterable"),
        ("boxes", TypeError, r"^boxes: expected an iterable"),
        (ONE, TypeError, r"^boxes: .*single Box"),
        ([ONE, object()], TypeError, r"^boxes\[1\]: expected a nuScenes Box"),
        (
            [FakeBox((1.0, math.nan, 0.0), CAR_WLH, ONE.orientation)],
            ValueError,
            r"^boxes\[0\]\.center.*finite",
        ),
        (
            [FakeBox((1.0, 2.0, math.inf), CAR_WLH, ONE.orientation)],
            ValueError,
            r"^boxes\[0\]\.center.*finite",
        ),
        (
            [FakeBox((1.0, 2.0, 3.0, 4.0), CAR_WLH, ONE.orientation)],
            ValueError,
            r"^boxes\[0\]\.center.*shape",
        ),
        ([FakeBox(("a", "b", "c"), CAR_WLH, ONE.orientation)], TypeError, r"^boxes\[0\]\.center"),
        (
            [ONE, FakeBox((1.0, 2.0, 0.0), (1.9, 0.0, 1.6), ONE.orientation)],
            ValueError,
            r"^boxes\[1\]\.wlh.*> 0",
        ),
        ([FakeBox((1.0, 2.0, 0.0), (-1.9, 4.5, 1.6), ONE.orientation)], ValueError, r"^boxes\[0\]\.wlh.*> 0"),
        ([FakeBox((1.0, 2.0, 0.0), (1.9, 4.5, -1.0), ONE.orientation)], ValueError, r"^boxes\[0\]\.wlh.*> 0"),
        ([FakeBox((1.0, 2.0, 0.0), (1.9, math.nan, 1.6), ONE.orientation)], ValueError, r"^boxes\[0\]\.wlh"),
        ([FakeBox((1.0, 2.0, 0.0), (1.9,), ONE.orientation)], ValueError, r"^boxes\[0\]\.wlh.*shape"),
    ],
)
def test_bad_boxes(boxes, error, match):
    with pytest.raises(error, match=match):
        nuscenes.boxes_from_devkit(boxes)


@pytest.mark.parametrize(
    "orientation, error, match",
    [
        (TinyQuaternion((0.0, 0.0, 0.0, 0.0)), ValueError, r"orientation\.elements: the zero quaternion"),
        (TinyQuaternion((1.0, math.nan, 0.0, 0.0)), ValueError, r"orientation\.elements.*finite"),
        (QOnly((1.0, 0.0, 0.0)), ValueError, r"orientation\.q.*shape \(4,\)"),
        ((1.0, 0.0, 0.0), ValueError, r"orientation.*shape \(4,\)"),
        ("wxyz", TypeError, r"orientation: expected a quaternion"),
        (None, TypeError, r"orientation: expected a quaternion"),
        (2.0 * np.eye(3), ValueError, r"orientation: not a rotation matrix"),
        (np.diag([1.0, 1.0, -1.0]), ValueError, r"orientation: not a rotation matrix"),
        (MatrixOnly((1.0, 0.0, 0.0, 0.0)).rotation_matrix[:2], ValueError, r"orientation.*shape"),
        # The length axis turned to point straight up: no heading seen from above.
        (TinyQuaternion(about_axis((0, 1, 0), -math.pi / 2)), ValueError, r"orientation.*vertical"),
        (MatrixOnly(about_axis((0, 1, 0), -math.pi / 2)), ValueError, r"orientation.*vertical"),
    ],
)
def test_bad_orientations(orientation, error, match):
    with pytest.raises(error, match=r"^boxes\[0\]\." + match):
        nuscenes.boxes_from_devkit([FakeBox((1.0, 2.0, 0.0), CAR_WLH, orientation)])


GOOD = dict(center=[[1.0, 2.0, 0.0], [3.0, 4.0, 0.0]], wlh=[CAR_WLH, CAR_WLH], yaw=[0.0, 1.0])


@pytest.mark.parametrize(
    "changes, error, match",
    [
        (dict(center=[[1.0, 2.0, 0.0, 1.0]] * 2), ValueError, r"^center: expected shape"),
        (dict(center=[1.0, 2.0]), ValueError, r"^center: expected shape"),
        (dict(center=[[1.0, 2.0, 0.0], [3.0, 4.0]]), ValueError, r"^center: expected an array"),
        (dict(center=[[1.0, math.nan, 0.0]] * 2), ValueError, r"^center: must be finite"),
        (dict(center=[["1", "2", "0"]] * 2), TypeError, r"^center: expected real numbers"),
        (dict(center=[[True, False]] * 2), TypeError, r"^center: expected real numbers"),
        (dict(center=None), TypeError, r"^center: expected real numbers"),
        (dict(wlh=[[1.9]] * 2), ValueError, r"^wlh: expected shape"),
        (dict(wlh=[CAR_WLH]), ValueError, r"^wlh: 1 rows, but center has 2"),
        (dict(wlh=[CAR_WLH, (1.9, 0.0, 1.6)]), ValueError, r"^wlh: sizes must be > 0, row 1"),
        (dict(wlh=[CAR_WLH, (-1.0, 4.5)]), ValueError, r"^wlh: expected an array"),
        (dict(wlh=[(1.9, 4.5, -0.1), CAR_WLH]), ValueError, r"^wlh: sizes must be > 0, row 0"),
        (dict(wlh=[CAR_WLH, (1.9, math.inf, 1.6)]), ValueError, r"^wlh: must be finite"),
        (dict(yaw=[0.0]), ValueError, r"^yaw: 1 values, but center has 2"),
        (dict(yaw=[[0.0], [1.0]]), ValueError, r"^yaw: expected shape \(N,\)"),
        (dict(yaw=0.0), ValueError, r"^yaw: expected shape \(N,\)"),
        (dict(yaw=[0.0, math.nan]), ValueError, r"^yaw: must be finite"),
        (dict(yaw=["a", "b"]), TypeError, r"^yaw: expected real numbers"),
    ],
)
def test_bad_arrays(changes, error, match):
    with pytest.raises(error, match=match):
        nuscenes.boxes_from_arrays(**{**GOOD, **changes})


def test_good_arrays_accept_integers_and_lists():
    got = nuscenes.boxes_from_arrays([[1, 2, 0], [3, 4, 0]], [[2, 5, 1], [2, 5, 1]], [0, 0], frame="lidar")
    np.testing.assert_allclose(got[:, [0, 1, 3, 4]], [[1, 2, 5, 2], [3, 4, 5, 2]])
