"""PlanGrid(ego_heading=psi): every renderer against the same renderer given inputs turned by numpy
in the test on a heading-0 grid, a quarter turn against np.rot90, gradients by gradcheck, the grid's
value semantics (repr, ==, hash, pickle) and the heading precondition; the point transforms against
hand-derived numbers."""

from __future__ import annotations

import math
import pickle

import numpy as np
import planview as pv
import pytest
from planview import _core

PSIS = [0.7, -2.1, math.pi / 2, 3.0]
CENTRED = dict(size=(96, 80), x_range=(-24.0, 24.0), y_range=(-20.0, 30.0))


def turn_boxes(boxes, psi):
    """Boxes turned counter-clockwise by psi about the origin, written out here: (c x - s y,
    s x + c y), yaw + psi wrapped to [0, 2 pi) as np.mod does."""
    b = np.array(boxes, np.float64)
    c, s = math.cos(psi), math.sin(psi)
    out = b.copy()
    out[:, 0] = c * b[:, 0] - s * b[:, 1]
    out[:, 1] = s * b[:, 0] + c * b[:, 1]
    out[:, 2] = np.mod(b[:, 2] + psi, 2 * math.pi)
    return out


def turn_points(points, psi):
    p = np.array(points, np.float64)
    c, s = math.cos(psi), math.sin(psi)
    return np.stack([c * p[:, 0] - s * p[:, 1], s * p[:, 0] + c * p[:, 1]], axis=1)


def scene(n=40, seed=3):
    rng = np.random.default_rng(seed)
    boxes = np.column_stack(
        [
            rng.uniform(-20, 20, n),
            rng.uniform(-20, 20, n),
            rng.uniform(0, 6.28, n),
            rng.uniform(0.5, 5, (n, 2)),
        ]
    )
    return boxes, np.arange(n) % 3


# --- the grid ------------------------------------------------------------------------------------


def test_grid_heading_value_semantics():
    g0 = pv.PlanGrid(**CENTRED)
    g = pv.PlanGrid(**CENTRED, ego_heading=0.5)
    assert g0.ego_heading == 0.0 and g.ego_heading == 0.5
    assert g != g0 and g == pv.PlanGrid(**CENTRED, ego_heading=0.5)
    assert hash(g) == hash(pv.PlanGrid(**CENTRED, ego_heading=0.5))
    assert repr(g0) == "PlanGrid(size=(96, 80), x_range=(-24.0, 24.0), y_range=(-20.0, 30.0))"
    assert repr(g) == "PlanGrid(size=(96, 80), x_range=(-24.0, 24.0), y_range=(-20.0, 30.0), ego_heading=0.5)"
    assert eval(repr(g), {"PlanGrid": pv.PlanGrid}) == g
    for protocol in range(2, pickle.HIGHEST_PROTOCOL + 1):  # pybind11 pickles from protocol 2
        assert pickle.loads(pickle.dumps(g, protocol=protocol)) == g
    # A state pickled before ego_heading existed (6 entries) still loads, with heading 0.
    old = pv.PlanGrid.__new__(pv.PlanGrid)
    old.__setstate__((96, 80, -24.0, 24.0, -20.0, 30.0))
    assert old == g0
    with pytest.raises(TypeError):
        pv.PlanGrid((8, 8), (0, 8), (0, 8), 0.5)  # keyword only


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_bad_heading_raises_naming_it(bad):
    with pytest.raises(ValueError, match="ego_heading"):
        pv.PlanGrid(ego_heading=bad)


# --- every renderer ------------------------------------------------------------------------------


@pytest.mark.parametrize("psi", PSIS)
@pytest.mark.parametrize("dtype", [np.uint8, np.bool_, np.float32, np.float64])
def test_binary_render_and_batch_equal_turned_boxes(psi, dtype):
    boxes, classes = scene()
    turned, flat = pv.PlanGrid(**CENTRED, ego_heading=psi), pv.PlanGrid(**CENTRED)
    img = pv.render(boxes, classes, turned, 3, dtype)
    ref = pv.render(turn_boxes(boxes, psi), classes, flat, 3, dtype)
    np.testing.assert_array_equal(img, ref)
    assert ref.sum() > 300
    frames = np.arange(len(boxes)) % 2
    batch = pv.render_batch(boxes, classes, frames, 2, turned, 3, dtype, threads=2)
    np.testing.assert_array_equal(
        batch, pv.render_batch(turn_boxes(boxes, psi), classes, frames, 2, flat, 3, dtype)
    )
    # The heading really turns: the picture differs from the unturned one.
    assert (img != pv.render(boxes, classes, flat, 3, dtype)).any()


@pytest.mark.parametrize("psi", PSIS)
def test_values_coverage_and_soft_equal_turned_boxes(psi):
    boxes, classes = scene()
    turned, flat = pv.PlanGrid(**CENTRED, ego_heading=psi), pv.PlanGrid(**CENTRED)
    rot = turn_boxes(boxes, psi)
    values = 1.0 + (np.arange(len(boxes)) * 37) % 200
    for combine in ("max", "overwrite"):
        np.testing.assert_array_equal(
            pv.render(boxes, classes, turned, 3, np.float32, values=values, combine=combine),
            pv.render(rot, classes, flat, 3, np.float32, values=values, combine=combine),
        )
    for dtype, tol in ((np.float32, 1e-6), (np.float64, 1e-12)):
        for combine in ("sum", "max"):
            np.testing.assert_allclose(
                pv.render(boxes, classes, turned, 3, dtype, mode="coverage", combine=combine),
                pv.render(rot, classes, flat, 3, dtype, mode="coverage", combine=combine),
                rtol=0,
                atol=tol,
            )
    np.testing.assert_allclose(
        _core.render_soft(boxes, classes, turned, 3, 0.3, np.float64),
        _core.render_soft(rot, classes, flat, 3, 0.3, np.float64),
        rtol=0,
        atol=1e-12,
    )


@pytest.mark.parametrize("psi", PSIS)
@pytest.mark.parametrize("mode", ["binary", "coverage"])
def test_layers_equal_turned_points(psi, mode):
    turned, flat = pv.PlanGrid(**CENTRED, ego_heading=psi), pv.PlanGrid(**CENTRED)
    road = np.array([[-10, -5], [12, -4], [11, 9], [2, 1.3], [-9, 14.0]])  # concave
    lanes = [np.array([[-15, -12], [-3, -2], [4, -9], [16, 18.0]]), np.array([[0, -18], [1, 18.0]])]
    poses = np.array([[0.3, -9.0, 0.1], [0.5, -6.0, 0.1], [0.2, -3.0, 0.0], [0.0, 0.0, 0.0]])
    dtype = np.float64

    def draw(grid, turn):
        img = np.zeros((3, 96, 80), dtype)
        pv.render_polygons([turn(road)], [0], grid, 3, out=img, mode=mode)
        pv.render_polylines([turn(p) for p in lanes], [1, 1], grid, 3, 0.9, out=img, mode=mode)
        pv.render_history(turn(poses[:, :2]), grid, 2, 3, thickness=0.5, out=img, mode=mode)
        return img

    img = draw(turned, lambda p: p)
    ref = draw(flat, lambda p: turn_points(p, psi))
    if mode == "binary":
        np.testing.assert_array_equal(img, ref)
    else:
        np.testing.assert_allclose(img, ref, rtol=0, atol=1e-11)
    assert (ref[0] > 0).sum() > 100 and (ref[1] > 0).sum() > 50 and (ref[2] > 0).sum() > 10
    # (T, 3) history poses: the yaw is ignored, the points turned.
    h3 = pv.render_history(poses, turned, 0, 1, thickness=0.5, mode=mode)
    np.testing.assert_array_equal(h3, pv.render_history(poses[:, :2], turned, 0, 1, thickness=0.5, mode=mode))


def test_quarter_turn_is_rot90():
    """A square grid centred on the ego: a quarter turn maps pixel centres onto pixel centres, so the
    picture is np.rot90 of the unturned one (counter-clockwise, as the turn), exactly in binary mode.
    The boxes keep every pixel centre at least 1e-4 m from their edges (checked), so the rounding of
    cos(pi/2) != 0 decides no pixel."""
    w = 64
    flat = pv.PlanGrid(size=(w, w), x_range=(-8.0, 8.0), y_range=(-8.0, 8.0))
    quarter = pv.PlanGrid(size=(w, w), x_range=(-8.0, 8.0), y_range=(-8.0, 8.0), ego_heading=math.pi / 2)
    boxes = np.array(
        [[2.31, 5.07, 0.41, 3.3, 1.7], [-4.44, 1.93, 2.2, 2.6, 0.93], [0.61, -3.38, 1.1, 5.3, 2.1]]
    )
    classes = np.array([0, 1, 0])
    centres = flat.pixel_to_plan(
        np.stack(np.meshgrid(np.arange(w), np.arange(w), indexing="ij"), -1).reshape(-1, 2)
    )
    for x, y, yaw, length, width in boxes:
        d = centres - (x, y)
        s = math.cos(yaw) * d[:, 0] + math.sin(yaw) * d[:, 1]
        t = -math.sin(yaw) * d[:, 0] + math.cos(yaw) * d[:, 1]
        assert np.minimum(abs(abs(s) - width / 2), abs(abs(t) - length / 2)).min() > 1e-4
    img0 = pv.render(boxes, classes, flat, 2)
    img1 = pv.render(boxes, classes, quarter, 2)
    assert img0.sum() > 300
    np.testing.assert_array_equal(img1, np.rot90(img0, axes=(1, 2)))
    # Coverage: the same up to rounding.
    cov0 = pv.render(boxes, classes, flat, 2, np.float64, mode="coverage")
    cov1 = pv.render(boxes, classes, quarter, 2, np.float64, mode="coverage")
    np.testing.assert_allclose(cov1, np.rot90(cov0, axes=(1, 2)), rtol=0, atol=1e-12)


# --- gradients -----------------------------------------------------------------------------------

GRAD_GRID = dict(size=(12, 14), x_range=(-3.5, 3.5), y_range=(-4.5, 4.5))  # 0.5 m x 0.75 m pixels
GRAD_BOXES = np.array(
    [[0.31, 1.13, 0.41, 1.33, 1.07], [1.23, -1.37, 2.03, 1.41, 0.73], [-1.61, 0.52, -0.73, 1.27, 0.91]]
)
GRAD_CLASSES = np.array([0, 1, 0])


@pytest.mark.parametrize("softness", [0.0, 0.25])
def test_gradcheck_with_heading(softness):
    torch = pytest.importorskip("torch")
    import planview.torch as pvt

    grid = pv.PlanGrid(**GRAD_GRID, ego_heading=0.7)
    boxes = torch.tensor(GRAD_BOXES, dtype=torch.float64, requires_grad=True)
    classes = torch.tensor(GRAD_CLASSES)
    assert torch.autograd.gradcheck(
        lambda b: pvt.render(b, classes, grid, 2, softness=softness), (boxes,), eps=1e-6, atol=1e-5
    )


@pytest.mark.parametrize("softness", [0.0, 0.25])
def test_gradient_is_chain_ruled(softness):
    """d/d(x, y) at the given boxes = R(psi)^T d/d(x', y') at the turned boxes; yaw, sizes as is."""
    psi = 0.7
    rng = np.random.default_rng(1)
    g_out = rng.uniform(-1, 1, (2, 12, 14))
    got = _core.render_grad(
        GRAD_BOXES, GRAD_CLASSES, pv.PlanGrid(**GRAD_GRID, ego_heading=psi), 2, g_out, softness
    )
    at_turned = _core.render_grad(
        turn_boxes(GRAD_BOXES, psi), GRAD_CLASSES, pv.PlanGrid(**GRAD_GRID), 2, g_out, softness
    )
    c, s = math.cos(psi), math.sin(psi)
    expected = at_turned.copy()
    expected[:, 0] = c * at_turned[:, 0] + s * at_turned[:, 1]
    expected[:, 1] = -s * at_turned[:, 0] + c * at_turned[:, 1]
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-12)
    assert abs(got[:, :2]).max() > 1e-3


# --- the point transforms ------------------------------------------------------------------------


def test_point_transforms_against_hand_numbers():
    # (1, 0) by a quarter turn is (0, 1); (2, 0) by 30 degrees is (sqrt 3, 1).
    np.testing.assert_allclose(
        pv.rotate_points([[1.0, 0.0], [2.0, 0.0]], [math.pi / 2, 0][0])[0], [0, 1], atol=1e-15
    )
    np.testing.assert_allclose(pv.rotate_points([[2.0, 0.0]], math.pi / 6), [[math.sqrt(3), 1.0]], atol=1e-15)
    # An ego at (1, 2) heading 30 degrees: world (1 + sqrt 3, 3) is (sqrt 3, 1) away from it, and
    # R(-30 deg) (sqrt 3, 1) = (3/2 + 1/2, -sqrt 3/2 + sqrt 3/2) = (2, 0).
    np.testing.assert_allclose(
        pv.world_points_to_ego([[1 + math.sqrt(3), 3.0]], (1.0, 2.0, math.pi / 6)), [[2.0, 0.0]], atol=1e-15
    )
    # An ego at (10, 5) heading pi/2 (towards -X): world (7, 5) is 3 m straight ahead, (0, 3).
    np.testing.assert_allclose(
        pv.world_points_to_ego([[7.0, 5.0]], (10.0, 5.0, math.pi / 2)), [[0, 3]], atol=1e-15
    )
    with pytest.raises(ValueError, match="heading"):
        pv.rotate_points([[0.0, 0.0]], math.nan)
    with pytest.raises(ValueError, match="points"):
        pv.rotate_points([1.0, 2.0, 3.0], 0.1)
