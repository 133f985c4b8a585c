"""Differentiable rendering: _core.render_grad and _core.render_soft, and planview.torch.render /
render_batch, against finite differences (gradcheck and central differences of pv.render),
hand-derived area derivatives and a numpy transcription of the soft forward."""

from __future__ import annotations

import numpy as np
import planview as pv
import pytest
from planview import _core

# 0.5 m x 0.75 m pixels on purpose: sx != sy.
GRID = pv.PlanGrid(size=(12, 14), x_range=(-3.0, 4.0), y_range=(0.0, 9.0))
SX, SY = 0.5, 0.75
# Boxes away from pixel-edge coincidences, inside the grid, not overlapping within a class.
BOXES = np.array(
    [
        [0.31, 2.13, 0.41, 2.33, 1.07],
        [2.23, 4.37, 2.03, 1.41, 0.73],
        [-1.61, 4.52, -0.73, 1.27, 0.91],
    ]
)
CLASSES = np.array([0, 1, 0])


def forward(boxes, softness):
    if softness == 0:
        return pv.render(boxes, CLASSES, GRID, 2, dtype=np.float64, mode="coverage")
    return _core.render_soft(boxes, CLASSES, GRID, 2, softness, np.float64)


def sigmoid(z):
    return 1.0 / (1.0 + np.exp(-z))


def soft_numpy(boxes, classes, grid, num_classes, tau):
    """The product of four sigmoids per box, summed per class and clamped at 1, written from the
    definition (every pixel, no cutoff)."""
    h, w = grid.height, grid.width
    (x0, x1), (y0, y1) = grid.x_range, grid.y_range
    sx, sy = (x1 - x0) / w, (y1 - y0) / h
    X = x0 + (np.arange(w) + 0.5) * sx
    Y = y1 - (np.arange(h) + 0.5) * sy
    X, Y = np.meshgrid(X, Y)
    out = np.zeros((num_classes, h, w))
    for (x, y, yaw, length, width), c in zip(boxes, classes):
        s = np.cos(yaw) * (X - x) + np.sin(yaw) * (Y - y)
        t = -np.sin(yaw) * (X - x) + np.cos(yaw) * (Y - y)
        v = sigmoid((width / 2 - s) / tau) * sigmoid((width / 2 + s) / tau)
        v = v * sigmoid((length / 2 - t) / tau) * sigmoid((length / 2 + t) / tau)
        out[c] += v
    return np.minimum(out, 1.0)


@pytest.mark.parametrize("softness", [0.0, 0.3])
def test_core_gradient_matches_central_differences(softness):
    rng = np.random.default_rng(1)
    G = rng.standard_normal((2, GRID.height, GRID.width))
    grad = _core.render_grad(BOXES, CLASSES, GRID, 2, G, softness)
    assert grad.shape == (3, 5) and grad.dtype == np.float64
    eps = 1e-6
    fd = np.zeros_like(BOXES)
    for i in range(BOXES.shape[0]):
        for k in range(5):
            e = np.zeros_like(BOXES)
            e[i, k] = eps
            up, down = (G * forward(BOXES + e, softness)).sum(), (G * forward(BOXES - e, softness)).sum()
            fd[i, k] = (up - down) / (2 * eps)
    np.testing.assert_allclose(grad, fd, rtol=1e-6, atol=1e-6)


# Boxes of class 0 that overlap (0 and 1 cross, 2 lies wholly inside 1), away from pixel-edge
# coincidences, so that the clamp min(1, sum) binds where they overlap.
OVERLAPPING = np.array(
    [
        [0.37, 4.11, 0.43, 3.71, 1.93],
        [1.13, 4.62, -0.61, 4.17, 3.41],
        [1.21, 4.55, 0.29, 0.93, 0.57],
        [-1.52, 2.07, 1.17, 1.33, 0.81],
    ]
)
OVERLAPPING_CLASSES = np.array([0, 0, 0, 1])


@pytest.mark.parametrize("softness", [0.0, 0.3])
def test_clamped_gradient_of_overlapping_boxes_matches_central_differences(softness):
    """L = sum G * min(1, S): pixels where S > 1 pass no gradient (central differences of the clamped
    forward)."""
    rng = np.random.default_rng(7)
    G = rng.standard_normal((2, GRID.height, GRID.width))

    def fwd(boxes):
        if softness == 0:
            return pv.render(boxes, OVERLAPPING_CLASSES, GRID, 2, dtype=np.float64, mode="coverage")
        return _core.render_soft(boxes, OVERLAPPING_CLASSES, GRID, 2, softness, np.float64)

    assert (fwd(OVERLAPPING) == 1.0).sum() > 3  # the clamp binds on some pixels
    grad = _core.render_grad(OVERLAPPING, OVERLAPPING_CLASSES, GRID, 2, G, softness)
    eps = 1e-6
    fd = np.zeros_like(OVERLAPPING)
    for i in range(OVERLAPPING.shape[0]):
        for k in range(5):
            e = np.zeros_like(OVERLAPPING)
            e[i, k] = eps
            fd[i, k] = ((G * fwd(OVERLAPPING + e)).sum() - (G * fwd(OVERLAPPING - e)).sum()) / (2 * eps)
    np.testing.assert_allclose(grad, fd, rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("softness", [0.0, 0.3])
def test_float32_upstream_gradient_is_read_as_its_values(softness):
    """A float32 grad_out (read in place, C-contiguous, or converted, strided) gives the gradient of
    the float64 array holding the same values, bit for bit."""
    rng = np.random.default_rng(9)
    G32 = rng.standard_normal((2, GRID.height, GRID.width)).astype(np.float32)
    expected = _core.render_grad(OVERLAPPING, OVERLAPPING_CLASSES, GRID, 2, G32.astype(np.float64), softness)
    np.testing.assert_array_equal(
        _core.render_grad(OVERLAPPING, OVERLAPPING_CLASSES, GRID, 2, G32, softness), expected
    )
    strided = np.empty((2, GRID.height, 2 * GRID.width), np.float32)[:, :, ::2]
    strided[...] = G32
    np.testing.assert_array_equal(
        _core.render_grad(OVERLAPPING, OVERLAPPING_CLASSES, GRID, 2, strided, softness), expected
    )


def test_a_box_inside_another_of_its_class_gets_no_gradient():
    """Box 2 lies wholly inside box 1 (same class), more than a pixel from its edges: every pixel it
    touches is covered by box 1 entirely, so the image does not depend on it, its gradient is 0, and
    box 1's equals its gradient alone."""
    rng = np.random.default_rng(8)
    G = rng.standard_normal((1, GRID.height, GRID.width))
    pair = OVERLAPPING[[1, 2]]
    grad = _core.render_grad(pair, [0, 0], GRID, 1, G, 0.0)
    np.testing.assert_allclose(grad[1], 0.0, atol=1e-12)
    np.testing.assert_allclose(
        grad[0], _core.render_grad(pair[:1], [0], GRID, 1, G, 0.0)[0], rtol=0, atol=1e-12
    )


def test_area_derivatives_exact():
    """With G = 1, L is the total covered area in pixels, l * w / (sx * sy): dL/dl = w / (sx sy),
    dL/dw = l / (sx sy), and moving or turning an interior box changes nothing."""
    G = np.ones((2, GRID.height, GRID.width))
    grad = _core.render_grad(BOXES, CLASSES, GRID, 2, G, 0.0)
    area = 1 / (SX * SY)
    np.testing.assert_allclose(grad[:, 3], BOXES[:, 4] * area, rtol=1e-12)
    np.testing.assert_allclose(grad[:, 4], BOXES[:, 3] * area, rtol=1e-12)
    np.testing.assert_allclose(grad[:, :3], 0, atol=1e-11)


def test_gradient_of_a_box_crossing_the_grid_edge():
    """A yaw-0 box straddling the left edge x0 = -3: the covered area is (x + w/2 - x0) * l / (sx sy),
    so dL/dx = l / (sx sy), dL/dl = (x + w/2 - x0) / (sx sy), dL/dw = l / (2 sx sy)."""
    box = np.array([[-3.2, 3.1, 0.0, 1.3, 1.0]])
    G = np.ones((1, GRID.height, GRID.width))
    grad = _core.render_grad(box, [0], GRID, 1, G, 0.0)[0]
    a = 1 / (SX * SY)
    np.testing.assert_allclose(grad, [1.3 * a, 0, grad[2], 0.3 * a, 1.3 * a / 2], atol=1e-11)
    # Yaw: the part inside turns about a centre outside; compare with central differences.
    e = 1e-6
    plus, minus = box.copy(), box.copy()
    plus[0, 2] += e
    minus[0, 2] -= e
    fd = (pv.render(plus, [0], GRID, 1, np.float64, mode="coverage").sum()
          - pv.render(minus, [0], GRID, 1, np.float64, mode="coverage").sum()) / (2 * e)  # fmt: skip
    assert grad[2] == pytest.approx(fd, abs=1e-6)


def test_soft_forward_matches_numpy():
    for tau in (0.05, 0.3, 1.0):
        for dtype, atol in ((np.float64, 2e-7), (np.float32, 3e-7)):
            got = _core.render_soft(BOXES, CLASSES, GRID, 2, tau, dtype)
            assert got.dtype == dtype and got.shape == (2, GRID.height, GRID.width)
            np.testing.assert_allclose(got, soft_numpy(BOXES, CLASSES, GRID, 2, tau), rtol=0, atol=atol)


def test_bad_arguments():
    G = np.zeros((2, GRID.height, GRID.width))
    with pytest.raises(ValueError, match="softness"):
        _core.render_soft(BOXES, CLASSES, GRID, 2, 0.0)
    with pytest.raises(ValueError, match="softness"):
        _core.render_grad(BOXES, CLASSES, GRID, 2, G, -1.0)
    # Below 1e-9 m, 1 / softness and the sigmoids' slopes overflow (the fuzzer's 3e-319 gave NaN).
    for tiny in (3e-319, 1e-300, 9.9e-10):
        with pytest.raises(ValueError, match="softness"):
            _core.render_grad(BOXES, CLASSES, GRID, 2, G, tiny)
        with pytest.raises(ValueError, match="softness"):
            _core.render_soft(BOXES, CLASSES, GRID, 2, tiny)
    assert np.isfinite(_core.render_grad(BOXES, CLASSES, GRID, 2, G, 1e-9)).all()
    with pytest.raises(ValueError, match="grad_out"):
        _core.render_grad(BOXES, CLASSES, GRID, 2, G[:1])
    with pytest.raises(ValueError, match="classes"):
        _core.render_grad(BOXES, [0, 1, 2], GRID, 2, G)
    with pytest.raises(TypeError, match="dtype"):
        _core.render_soft(BOXES, CLASSES, GRID, 2, 0.1, np.uint8)


# planview.torch.render and render_batch (torch optional for the rest of this file).


@pytest.fixture(scope="module")
def pvt():
    pytest.importorskip("torch")
    import planview.torch as pvt

    return pvt


@pytest.mark.parametrize("softness", [0.0, 0.25])
def test_torch_gradcheck(pvt, softness):
    import torch

    boxes = torch.tensor(BOXES, dtype=torch.float64, requires_grad=True)
    classes = torch.tensor(CLASSES)
    assert torch.autograd.gradcheck(
        lambda b: pvt.render(b, classes, GRID, 2, softness=softness), (boxes,), eps=1e-6, atol=1e-5
    )


@pytest.mark.parametrize("softness", [0.0, 0.25])
def test_torch_gradcheck_overlapping_boxes(pvt, softness):
    import torch

    boxes = torch.tensor(OVERLAPPING, dtype=torch.float64, requires_grad=True)
    classes = torch.tensor(OVERLAPPING_CLASSES)
    assert torch.autograd.gradcheck(
        lambda b: pvt.render(b, classes, GRID, 2, softness=softness), (boxes,), eps=1e-6, atol=1e-5
    )


@pytest.mark.parametrize("softness", [0.0, 0.25])
def test_torch_forward_and_dtypes(pvt, softness):
    import torch

    for dtype in (torch.float32, torch.float64):
        boxes = torch.tensor(BOXES, dtype=dtype, requires_grad=True)
        out = pvt.render(boxes, CLASSES, GRID, 2, softness=softness)
        assert out.dtype == dtype and out.shape == (2, GRID.height, GRID.width)
        ref = forward(BOXES, softness) if softness == 0 else soft_numpy(BOXES, CLASSES, GRID, 2, softness)
        np.testing.assert_allclose(
            out.detach().double().numpy(), ref, atol=1e-6 if dtype == torch.float32 else 2e-7
        )
        out.sum().backward()
        assert boxes.grad.dtype == dtype and boxes.grad.shape == (3, 5)


def test_torch_area_gradient(pvt):
    """d(total covered area in pixels)/d(length) = width / (sx sy) and vice versa; d/dx = d/dy = 0."""
    import torch

    boxes = torch.tensor(BOXES, dtype=torch.float64, requires_grad=True)
    pvt.render(boxes, CLASSES, GRID, 2).sum().backward()
    g = boxes.grad.numpy()
    np.testing.assert_allclose(g[:, 3], BOXES[:, 4] / (SX * SY), rtol=1e-12)
    np.testing.assert_allclose(g[:, 4], BOXES[:, 3] / (SX * SY), rtol=1e-12)
    np.testing.assert_allclose(g[:, :2], 0, atol=1e-11)


@pytest.mark.parametrize("softness", [0.0, 0.25])
def test_torch_render_batch_equals_per_frame(pvt, softness):
    import torch

    rng = np.random.default_rng(3)
    G = torch.from_numpy(rng.standard_normal((3, 2, GRID.height, GRID.width)))
    frames = np.array([2, 0, 2])
    boxes = torch.tensor(BOXES, requires_grad=True)
    batch = pvt.render_batch(boxes, CLASSES, torch.tensor(frames), 3, GRID, 2, softness=softness)
    assert batch.shape == (3, 2, GRID.height, GRID.width)
    (batch * G).sum().backward()
    for f in range(3):
        sel = np.nonzero(frames == f)[0]
        if softness:
            ref = soft_numpy(BOXES[sel], CLASSES[sel], GRID, 2, softness)
        else:
            ref = pv.render(BOXES[sel], CLASSES[sel], GRID, 2, dtype=np.float64, mode="coverage")
        np.testing.assert_allclose(batch[f].detach().numpy(), ref, atol=2e-7)
        if len(sel):
            g = _core.render_grad(BOXES[sel], CLASSES[sel], GRID, 2, G[f].numpy(), softness)
            np.testing.assert_allclose(boxes.grad.numpy()[sel], g, rtol=1e-12, atol=1e-12)


def test_torch_bad_arguments(pvt):
    import torch

    with pytest.raises(ValueError, match="mode"):
        pvt.render(torch.tensor(BOXES), CLASSES, GRID, 2, mode="binary")
    with pytest.raises(TypeError, match="boxes"):
        pvt.render(BOXES, CLASSES, GRID, 2)
    with pytest.raises(ValueError, match="frame_index"):
        pvt.render_batch(torch.tensor(BOXES), CLASSES, [0, 1, 3], 3, GRID, 2)


def test_fit_boxes_example_converges(pvt):
    """examples/fit_boxes.py's default run brings the pose errors below 5 cm and 1 degree."""
    import pathlib
    import re
    import subprocess
    import sys

    script = pathlib.Path(__file__).resolve().parents[2] / "examples" / "fit_boxes.py"
    out = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, check=True, timeout=60
    ).stdout
    before = re.search(r"before: position (\S+) m, yaw (\S+) deg, size (\S+) m", out)
    after = re.search(r"after:  position (\S+) m, yaw (\S+) deg, size (\S+) m", out)
    assert before and after, out
    assert float(before[1]) > 0.3 and float(before[2]) > 5
    assert float(after[1]) < 0.05 and float(after[2]) < 1.0 and float(after[3]) < 0.05
