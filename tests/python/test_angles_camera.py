"""Angles, yaw composition, KITTI conversions and the pinhole camera, against hand-derived values,
independent trigonometry and the six real KITTI frames in tests/data/kitti.

Conventions under test: yaw is counter-clockwise seen from above, 0 heading +Y; a heading
yaw points along (-sin yaw, cos yaw) in the plan (X right, Y forward). KITTI's rotation_y turns about the
camera's y axis (down), so an object with rotation_y = ry heads along camera (x, z) = (cos ry, -sin ry);
yaw = wrap(-ry - pi/2), and the same map takes KITTI's alpha to the local yaw.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import planview as pv
import pytest
from _helpers import kitti_objects, kitti_p2

PI = math.pi
TWO_PI = 2 * math.pi
# pi to 60 digits, for exact residues of huge angles.
PI_EXACT = Fraction("3.14159265358979323846264338327950288419716939937510582097494459")


def circular_close(a, b, tol):
    """|a - b| modulo 2 pi below tol, by independent trigonometry (chord length)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.all(np.hypot(np.cos(a) - np.cos(b), np.sin(a) - np.sin(b)) <= tol)


# --- wrap_angle --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "angle, expected",
    [
        (0.0, 0.0),
        (1.0, 1.0),
        (PI, PI),
        (-PI, PI),  # -pi + 2pi is exactly pi in binary64 (2*pi is exactly twice pi)
        (-PI / 2, 3 * PI / 2),
        (3 * PI / 2, 3 * PI / 2),
        (7.0, 7.0 - TWO_PI),
        (-7.0, -7.0 + 2 * TWO_PI),
        (-1.0, TWO_PI - 1.0),
    ],
)
def test_wrap_angle_hand_values(angle, expected):
    got = pv.wrap_angle(angle)
    assert 0.0 <= got < TWO_PI
    assert got == pytest.approx(expected, abs=4e-16)


@pytest.mark.parametrize("k", [1, 2, 4, 8, -1, -2, -4, -8])
def test_wrap_angle_exact_multiples_are_zero(k):
    # k * (binary64 2 pi) is exact for powers of two, so it wraps to exactly 0.
    assert pv.wrap_angle(k * TWO_PI) == 0.0


@pytest.mark.parametrize("k", [3, 5, 7, 100, -3, -100])
def test_wrap_angle_rounded_multiples_are_near_zero(k):
    # k * 2 pi is rounded for other k: the result is within a few ulps of 0 modulo 2 pi, never 2 pi.
    got = pv.wrap_angle(k * TWO_PI)
    assert 0.0 <= got < TWO_PI
    assert min(got, TWO_PI - got) <= abs(k) * 1e-15


@pytest.mark.parametrize("tiny", [-1e-300, -5e-324, -1e-17, -np.nextafter(0.0, 1.0)])
def test_wrap_angle_tiny_negative_stays_below_two_pi(tiny):
    # -tiny + 2 pi rounds to exactly 2 pi in binary64; the result must still lie in [0, 2 pi).
    got = pv.wrap_angle(tiny)
    assert 0.0 <= got < TWO_PI
    assert min(got, TWO_PI - got) <= 1e-15


@pytest.mark.parametrize("angle", [1e6, 1e10, -1e10, 1e15, 123456789.125])
def test_wrap_angle_huge_matches_exact_residue(angle):
    """Against the exact residue modulo the true 2 pi (60-digit rational pi). The library reduces modulo
    the binary64 value of 2 pi, which differs from 2 pi by delta = |2pi_64 - 2pi| < 2.5e-16, so after k
    turns it may drift by k * delta: that is the derived tolerance."""
    two_pi_exact = 2 * PI_EXACT
    a = Fraction(angle)
    k = math.floor(a / two_pi_exact)
    residue = float(a - k * two_pi_exact)
    delta = abs(Fraction(TWO_PI) - two_pi_exact)
    tol = float((abs(k) + 1) * delta) + 1e-15
    got = pv.wrap_angle(angle)
    assert 0.0 <= got < TWO_PI
    assert abs(pv.angle_difference(got, residue)) <= tol


def test_wrap_angle_astronomical_is_in_range():
    for a in (1e300, -1e300, 1.7976931348623157e308, -1.7976931348623157e308):
        got = pv.wrap_angle(a)
        assert np.isfinite(got) and 0.0 <= got < TWO_PI


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_wrap_angle_nan_and_inf_give_nan(bad):
    assert np.isnan(pv.wrap_angle(bad))
    assert np.isnan(pv.angle_difference(bad, 0.0))
    assert np.isnan(pv.angle_difference(0.0, bad))


def test_wrap_angle_arrays_random():
    rng = np.random.default_rng(1)
    a = rng.uniform(-100, 100, (40, 25))
    got = pv.wrap_angle(a)
    assert got.shape == a.shape and got.dtype == np.float64
    assert np.all((got >= 0) & (got < TWO_PI))
    # Same direction, independently: cos and sin agree.
    assert circular_close(got, a, 1e-12)
    # And the result is a + 2 pi k for an integer k.
    k = (got - a) / TWO_PI
    assert np.allclose(k, np.round(k), atol=1e-12)


def test_wrap_angle_accepts_lists_and_nan_inside_arrays():
    got = pv.wrap_angle([-PI / 2, np.nan, 0.0])
    assert got[0] == pytest.approx(3 * PI / 2) and np.isnan(got[1]) and got[2] == 0.0


# --- angle_difference --------------------------------------------------------------------------


def test_angle_difference_pi_boundary_is_plus_pi():
    # The range is (-pi, pi]: a half turn either way is +pi, never -pi.
    assert pv.angle_difference(PI, 0.0) == PI
    assert pv.angle_difference(0.0, PI) == PI
    assert pv.angle_difference(3 * PI / 2, PI / 2) == PI
    assert pv.angle_difference(PI / 2, 3 * PI / 2) == PI
    assert pv.angle_difference(-PI / 2, PI / 2) == PI


@pytest.mark.parametrize(
    "a, b, expected",
    [
        (0.1, 0.0, 0.1),
        (0.0, 0.1, -0.1),
        (0.1, TWO_PI - 0.1, 0.2),  # across the 0 / 2 pi seam
        (TWO_PI - 0.1, 0.1, -0.2),
        (5.0, 5.0, 0.0),
        (1.0, 1.0 + 10 * TWO_PI, 0.0),
        (PI + 0.25, 0.0, -(PI - 0.25)),
    ],
)
def test_angle_difference_hand_values(a, b, expected):
    assert pv.angle_difference(a, b) == pytest.approx(expected, abs=1e-12)


def test_angle_difference_random_against_atan2():
    rng = np.random.default_rng(2)
    a = rng.uniform(-20, 20, 5000)
    b = rng.uniform(-20, 20, 5000)
    got = pv.angle_difference(a, b)
    assert np.all((got > -PI) & (got <= PI))
    ref = np.arctan2(np.sin(a - b), np.cos(a - b))  # independent, in [-pi, pi]
    assert np.allclose(got, ref, atol=1e-12)
    # a == b + difference modulo 2 pi
    assert circular_close(b + got, a, 1e-12)


def test_angle_difference_broadcasts():
    a = np.linspace(0, 6, 4)
    b = np.linspace(0, 1, 3)[:, None]
    got = pv.angle_difference(a, b)
    assert got.shape == (3, 4)
    assert np.allclose(got, np.arctan2(np.sin(a - b), np.cos(a - b)), atol=1e-12)


# --- compose_yaw / local_yaw -------------------------------------------------------------------


@pytest.mark.parametrize(
    "theta_l, x, f, expected",
    [
        (1.0, 0.0, 500.0, 1.0),  # on the optical axis the local yaw is the yaw
        (0.0, 500.0, 500.0, 7 * PI / 4),  # 45 degrees right of the axis: -pi/4 wrapped
        (PI / 4, 500.0, 500.0, 0.0),
        (0.0, -500.0 * math.sqrt(3.0), 500.0, PI / 3),  # atan(-sqrt 3) = -pi/3
        (PI, 721.5377, 721.5377, 3 * PI / 4),
    ],
)
def test_compose_yaw_hand_values(theta_l, x, f, expected):
    got = pv.compose_yaw(theta_l, x, f)
    assert 0.0 <= got < TWO_PI
    assert abs(pv.angle_difference(got, expected)) <= 1e-12


def test_local_yaw_hand_values():
    assert pv.local_yaw(0.0, 500.0, 500.0) == pytest.approx(PI / 4)
    assert abs(pv.angle_difference(pv.local_yaw(7 * PI / 4, 500.0, 500.0), 0.0)) <= 1e-12
    assert pv.local_yaw(PI / 3, -500.0 * math.sqrt(3.0), 500.0) == pytest.approx(0.0, abs=1e-12)


def test_compose_yaw_is_heading_relative_to_viewing_ray():
    """Independent geometry: an object at plan (X, Y) = (d x/f, d) is seen along the ray whose yaw is
    atan2(-X, Y) (yaw 0 = +Y, counter-clockwise). The local yaw is the heading relative to that ray,
    so yaw = theta_l + atan2(-X, Y)."""
    rng = np.random.default_rng(3)
    n = 2000
    f = rng.uniform(100, 2000, n)
    x = rng.uniform(-1000, 1000, n)
    d = rng.uniform(0.5, 80, n)
    theta_l = rng.uniform(-10, 10, n)
    plan_x, plan_y = d * x / f, d
    expected = theta_l + np.arctan2(-plan_x, plan_y)
    got = pv.compose_yaw(theta_l, x, f)
    assert np.all((got >= 0) & (got < TWO_PI))
    assert circular_close(got, expected, 1e-12)


def test_compose_and_local_yaw_are_inverse():
    rng = np.random.default_rng(4)
    theta = rng.uniform(-3 * PI, 3 * PI, 3000)
    x = rng.uniform(-2000, 2000, 3000)
    f = rng.uniform(50, 3000, 3000)
    back = pv.compose_yaw(pv.local_yaw(theta, x, f), x, f)
    assert np.all(np.abs(pv.angle_difference(back, theta)) <= 1e-12)
    there = pv.local_yaw(pv.compose_yaw(theta, x, f), x, f)
    assert np.all(np.abs(pv.angle_difference(there, theta)) <= 1e-12)


def test_compose_yaw_broadcasts_scalars_and_arrays():
    theta_l = np.array([0.0, 0.5, 1.0, 2.0])  # (4,)
    x = np.array([[-300.0], [0.0], [300.0]])  # (3, 1)
    got = pv.compose_yaw(theta_l, x, 600.0)
    assert got.shape == (3, 4)
    assert circular_close(got, theta_l[None, :] - np.arctan(x / 600.0), 1e-12)
    assert np.ndim(pv.compose_yaw(0.5, 10.0, 600.0)) == 0
    got = pv.local_yaw(0.25, [10.0, 20.0], [600.0, 700.0])
    assert got.shape == (2,)
    assert circular_close(got, 0.25 + np.arctan(np.array([10 / 600, 20 / 700])), 1e-12)


# --- KITTI conversions -------------------------------------------------------------------------


@pytest.mark.parametrize(
    "ry, yaw",
    [
        (-PI / 2, 0.0),  # heading camera +z (forward) = plan +Y
        (0.0, 3 * PI / 2),  # heading camera +x (right) = plan +X, i.e. yaw -pi/2
        (PI / 2, PI),  # heading camera -z (towards the camera) = plan -Y
        (PI, PI / 2),  # heading camera -x (left) = plan -X
        (-PI, PI / 2),
    ],
)
def test_yaw_from_kitti_hand_values(ry, yaw):
    got = pv.yaw_from_kitti(ry)
    assert 0.0 <= got < TWO_PI
    assert got == pytest.approx(yaw, abs=1e-15)


@pytest.mark.parametrize(
    "yaw, ry",
    [(0.0, -PI / 2), (3 * PI / 2, 0.0), (PI, PI / 2), (PI / 2, -PI), (-PI / 2, 0.0), (TWO_PI, -PI / 2)],
)
def test_yaw_to_kitti_hand_values(yaw, ry):
    got = pv.yaw_to_kitti(yaw)
    assert -PI <= got < PI  # KITTI's range
    assert got == pytest.approx(ry, abs=1e-15)


def test_kitti_heading_vectors_agree():
    """Independent: KITTI heading (x, z) = (cos ry, -sin ry) must equal the plan heading
    (-sin yaw, cos yaw) with plan X = camera x, plan Y = camera z."""
    ry = np.random.default_rng(5).uniform(-PI, PI, 4000)
    yaw = pv.yaw_from_kitti(ry)
    assert np.all((yaw >= 0) & (yaw < TWO_PI))
    assert np.allclose(-np.sin(yaw), np.cos(ry), atol=1e-15)
    assert np.allclose(np.cos(yaw), -np.sin(ry), atol=1e-15)


def test_kitti_round_trip():
    rng = np.random.default_rng(6)
    ry = rng.uniform(-PI, PI, 4000)
    back = pv.yaw_to_kitti(pv.yaw_from_kitti(ry))
    assert np.all((back >= -PI) & (back < PI))
    assert np.allclose(back, ry, atol=1e-14)
    yaw = rng.uniform(-10, 10, 4000)
    again = pv.yaw_from_kitti(pv.yaw_to_kitti(yaw))
    assert np.all(np.abs(pv.angle_difference(again, yaw)) <= 1e-14)


# --- the six real KITTI frames -----------------------------------------------------------------

ROUNDING = 0.005  # every label number is written with two decimals


def _atan2_rounding_bound(x, z):
    """Largest change of atan2(x, z) when x and z each move by up to ROUNDING: atan2 is monotone in x
    and in z on that square (z > 0, |x| > ROUNDING), so the extremes are at its corners."""
    base = math.atan2(x, z)
    return max(
        abs(math.atan2(x + sx * ROUNDING, z + sz * ROUNDING) - base) for sx in (-1, 1) for sz in (-1, 1)
    )


def test_kitti_sample_is_complete():
    objects = kitti_objects()
    # Counted by hand from label_2/000000..000005.txt (non-DontCare lines: 1, 3, 2, 1, 2, 1).
    assert len(objects) == 10
    assert sorted({o["frame"] for o in objects}) == [
        "000000",
        "000001",
        "000002",
        "000003",
        "000004",
        "000005",
    ]


def test_kitti_alpha_rotation_y_agree_through_compose_yaw():
    """KITTI's ry = alpha + atan2(x, z) is the paper's theta = theta_l - atan(x_px / f) with x_px = f x / z.

    Tolerance per object, derived:
      * alpha and ry are each rounded to 0.005, so their difference carries up to 0.010;
      * x and z are rounded to 0.005, moving atan2(x, z) by at most _atan2_rounding_bound(x, z);
      * the devkit does not say from which centre alpha's bearing is measured: the labels are in camera 0,
        the images and 2D boxes in camera 2, whose centres are b = |P2[0,3]| / f = 6.2 cm apart. A lateral
        shift of the viewpoint by up to b changes the bearing by at most b z / (x^2 + z^2).
    With the first two terms only, nine of the ten objects agree; the near Misc object of 000002 (z = 8.55 m,
    where the viewpoint term is 6 mrad) exceeds them by 0.5 mrad, which is why the third term is there.
    """
    p2 = kitti_p2()
    f = p2[0, 0]
    baseline = abs(p2[0, 3]) / f
    print("\nframe  type        alpha     ry      x      z   residual  rounding  +viewpoint")
    for o in kitti_objects():
        x, z = o["x"], o["z"]
        yaw = pv.compose_yaw(pv.yaw_from_kitti(o["alpha"]), f * x / z, f)
        residual = pv.angle_difference(yaw, pv.yaw_from_kitti(o["rotation_y"]))
        rounding = 2 * ROUNDING + _atan2_rounding_bound(x, z)
        tol = rounding + baseline * z / (x * x + z * z) + 1e-12
        print(
            f"{o['frame']} {o['type']:<10} {o['alpha']:6.2f} {o['rotation_y']:6.2f} {x:6.2f} {z:6.2f}"
            f"  {residual:+.5f}   {rounding:.5f}   {tol:.5f}"
        )
        assert abs(residual) <= tol, o


def test_kitti_projection_inverts_exactly():
    """Exact algebra on the real calibration: P2 = K [I | t] with t = K^-1 P2[:, 3], so a point at camera-0
    (x, z) has image column u = cx + f x2 / z2 with x2 = x + (P2[0,3] - cx P2[2,3]) / f, z2 = z + P2[2,3].
    plan_position(u, z2) must give back X = x2, and image_column(x2, z2) must give u."""
    p2 = kitti_p2()
    f, cx, cy = p2[0, 0], p2[0, 2], p2[1, 2]
    cam = pv.Camera(f, cx, cy)
    for o in kitti_objects():
        x, z = o["x"], o["z"]
        u = (f * x + cx * z + p2[0, 3]) / (z + p2[2, 3])  # the full pinhole projection with P2
        x2 = x + (p2[0, 3] - cx * p2[2, 3]) / f
        z2 = z + p2[2, 3]
        plan_x, plan_y = cam.plan_position(u, z2)
        assert plan_y == z2
        assert plan_x == pytest.approx(x2, abs=1e-9)
        assert cam.image_column(x2, z2) == pytest.approx(u, abs=1e-9)


RIGID = {"Car", "Van", "Truck", "Tram", "Misc"}


def _projected_box_columns(o, p2):
    """Image columns of the 8 corners of the labelled 3D box, projected with P2 (independent geometry)."""
    c, s = math.cos(o["rotation_y"]), math.sin(o["rotation_y"])
    cols = []
    for dl in (-o["length"] / 2, o["length"] / 2):
        for dw in (-o["width"] / 2, o["width"] / 2):
            for dh in (0.0, -o["height"]):
                # object frame: x along the heading (length), z across (width); y down
                px = o["x"] + c * dl + s * dw
                pz = o["z"] - s * dl + c * dw
                py = o["y"] + dh
                h = p2 @ np.array([px, py, pz, 1.0])
                cols.append(h[0] / h[2])
    return min(cols), max(cols)


def test_kitti_2d_box_centre_gives_plan_position():
    """The paper's X = d (u - cx) / f with u the 2D box centre and d = the labelled z, against the labels.

    Reference: x2 z / z2, the lateral position of the object's centre in the image-2 camera frame, scaled
    as plan_position scales it (see test_kitti_projection_inverts_exactly); it differs from the labelled x
    by the camera-0 to camera-2 offset (6 cm). Bounds, derived:
      * every object (all ten are untruncated): the projected 3D centre u_c lies inside the 2D box, since
        the centre lies inside the convex 3D box whose image the 2D box bounds, so
        |X - ref| <= z (right - left) / (2 f);
      * rigid objects: their 2D boxes are the image bounding boxes of the projected 3D boxes to within
        2 px on each side (asserted below), so the 2D centre is within 2 px of the centre c3 of the
        projected corners' columns, and |X - ref| <= z (|c3 - u_c| + 2) / f.
    Near objects have the largest errors (the printout shows them; run pytest -s).
    """
    p2 = kitti_p2()
    f, cx, cy = p2[0, 0], p2[0, 2], p2[1, 2]
    cam = pv.Camera(f, cx, cy)
    print("\nframe  type        z      x   X(2D)  X-x    |X-ref|  bound  (rigid bound)")
    for o in kitti_objects():
        x, z = o["x"], o["z"]
        assert o["truncated"] == 0.0  # the premise of the first bound
        u = (o["left"] + o["right"]) / 2
        plan_x, plan_y = cam.plan_position(u, z)
        assert plan_y == z
        z2 = z + p2[2, 3]
        x2 = x + (p2[0, 3] - cx * p2[2, 3]) / f
        ref = x2 * z / z2
        u_c = cx + f * x2 / z2
        err = abs(plan_x - ref)
        bound = z * (o["right"] - o["left"]) / (2 * f)
        line = (
            f"{o['frame']} {o['type']:<10} {z:6.2f} {x:6.2f} {plan_x:6.2f} {plan_x - x:+.3f}"
            f"  {err:.3f}   {bound:.3f}"
        )
        assert err <= bound
        if o["type"] in RIGID:
            lo, hi = _projected_box_columns(o, p2)
            assert abs(o["left"] - lo) <= 2.0 and abs(o["right"] - hi) <= 2.0, (o, lo, hi)
            rigid_bound = z * (abs((lo + hi) / 2 - u_c) + 2.0) / f
            line += f"  ({rigid_bound:.3f})"
            assert err <= rigid_bound
        print(line)


# --- Camera --------------------------------------------------------------------------------------


def test_camera_attributes_and_repr():
    cam = pv.Camera(721.5377, 609.5593, 172.854)
    assert (cam.f, cam.cx, cam.cy) == (721.5377, 609.5593, 172.854)
    assert "721.5377" in repr(cam)
    assert cam == pv.Camera(721.5377, 609.5593, 172.854)
    assert not (cam == pv.Camera(721.0, 609.5593, 172.854))


@pytest.mark.parametrize(
    "width, hfov, height, f, cx, cy",
    [
        (640, 90.0, None, 320.0, 320.0, 0.0),  # tan 45 = 1
        (640, 90.0, 352, 320.0, 320.0, 176.0),
        (640, 60.0, 352, 320.0 * math.sqrt(3.0), 320.0, 176.0),  # tan 30 = 1/sqrt 3
        (1000, 120.0, None, 500.0 / math.sqrt(3.0), 500.0, 0.0),  # tan 60 = sqrt 3
        (1242, math.degrees(2 * math.atan(621 / 721.5377)), 375, 721.5377, 621.0, 187.5),
    ],
)
def test_camera_from_fov_hand_values(width, hfov, height, f, cx, cy):
    cam = pv.Camera.from_fov(width, hfov, height=height)
    assert cam.f == pytest.approx(f, rel=1e-14)
    assert cam.cx == cx and cam.cy == cy


def test_camera_plan_position_hand_values():
    cam = pv.Camera(500.0, 320.0, 240.0)
    plan_x, plan_y = cam.plan_position(420.0, 10.0)  # 100 px right at 10 m: X = 10 * 100 / 500
    assert plan_x == pytest.approx(2.0) and plan_y == 10.0
    plan_x, plan_y = cam.plan_position(220.0, 25.0)
    assert plan_x == pytest.approx(-5.0) and plan_y == 25.0
    plan_x, plan_y = cam.plan_position(320.0, 7.0)  # on the principal point: straight ahead
    assert plan_x == 0.0 and plan_y == 7.0
    assert cam.image_column(2.0, 10.0) == pytest.approx(420.0)
    assert cam.image_column(-5.0, 25.0) == pytest.approx(220.0)
    assert cam.horizontal_offset(420.0) == pytest.approx(100.0)


def test_camera_plan_position_broadcasts_and_inverts():
    cam = pv.Camera(721.5377, 609.5593, 172.854)
    u = np.array([[0.0], [300.0], [1241.0]])  # (3, 1)
    depth = np.array([1.0, 5.0, 20.0, 70.0])  # (4,)
    plan_x, plan_y = cam.plan_position(u, depth)
    assert plan_x.shape == (3, 4) and plan_y.shape == (3, 4)
    assert np.allclose(plan_x, depth * (u - 609.5593) / 721.5377, rtol=1e-14, atol=1e-12)
    assert np.array_equal(plan_y, np.broadcast_to(depth, (3, 4)))
    back = cam.image_column(plan_x, plan_y)
    assert back.shape == (3, 4)
    assert np.allclose(back, np.broadcast_to(u, (3, 4)), atol=1e-9)
    rng = np.random.default_rng(7)
    xs, ys = rng.uniform(-40, 40, 500), rng.uniform(0.5, 80, 500)
    u2 = cam.image_column(xs, ys)
    assert np.allclose(u2, 609.5593 + 721.5377 * xs / ys, rtol=1e-13)
    px, py = cam.plan_position(u2, ys)
    assert np.allclose(px, xs, atol=1e-9) and np.array_equal(py, ys)


def test_boxes_from_detections_hand_computation():
    cam = pv.Camera(500.0, 320.0, 240.0)
    boxes = pv.boxes_from_detections(cam, [420.0, 220.0], [10.0, 20.0], [0.5, 1.0], 4.0, [2.0, 1.8])
    assert boxes.shape == (2, 5) and boxes.dtype == np.float64
    # x = d (u - cx) / f, y = d, yaw = wrap(theta_l - atan((u - cx) / f)); sizes passed through
    expected = np.array(
        [
            [2.0, 10.0, 0.5 - math.atan(0.2), 4.0, 2.0],
            [-4.0, 20.0, 1.0 + math.atan(0.2), 4.0, 1.8],
        ]
    )
    assert np.allclose(boxes, expected, rtol=1e-14, atol=1e-14)
    # The yaw wraps into [0, 2 pi): a local yaw of 0 right of the axis gives 2 pi - atan(0.2).
    b = pv.boxes_from_detections(cam, 420.0, 10.0, 0.0, 4.0, 2.0)
    assert b.shape == (1, 5)
    assert b[0, 2] == pytest.approx(TWO_PI - math.atan(0.2))


def test_boxes_from_detections_broadcasts_and_flattens_in_c_order():
    cam = pv.Camera(400.0, 300.0, 200.0)
    u = np.array([[100.0], [300.0]])  # (2, 1)
    depth = np.array([5.0, 10.0, 40.0])  # (3,)
    boxes = pv.boxes_from_detections(cam, u, depth, 0.25, 4.5, 1.9)
    assert boxes.shape == (6, 5)
    uu, dd = np.broadcast_arrays(u, depth)
    uu, dd = uu.ravel(), dd.ravel()
    assert np.allclose(boxes[:, 0], dd * (uu - 300.0) / 400.0, rtol=1e-14)
    assert np.array_equal(boxes[:, 1], dd)
    assert circular_close(boxes[:, 2], 0.25 - np.arctan((uu - 300.0) / 400.0), 1e-12)
    assert np.all(boxes[:, 3] == 4.5) and np.all(boxes[:, 4] == 1.9)
