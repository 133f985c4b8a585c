"""pv.render_batch: many frames into (B, C, H, W), against the brute-force reference, and the SIMD
backend switch (set_simd_backend, PLANVIEW_ISA)."""

from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import planview as pv
import pytest
import shapely
from _helpers import boundary_distance, pixel_centres, polygons

pytestmark = pytest.mark.skipif(not hasattr(pv, "render_batch"), reason="no render_batch")

GRID_ARGS = ((48, 64), (-8.0, 8.0), (0.0, 12.0))


def random_scene(rng, n, batch_size):
    boxes = np.column_stack(
        [
            rng.uniform(-9, 9, n),
            rng.uniform(-1, 13, n),
            rng.uniform(-2 * math.pi, 2 * math.pi, n),
            rng.uniform(0.05, 6, n),
            rng.uniform(0.05, 3, n),
        ]
    )
    return boxes, rng.integers(0, 3, n), rng.integers(0, batch_size, n)


def reference_frames(boxes, classes, frames, batch_size, num_classes, grid_args):
    """(B, C, H, W) bool reference and a mask of ambiguous pixels, by shapely on pixel centres."""
    px, py = pixel_centres(*grid_args)
    polys = polygons(boxes)
    h, w = grid_args[0]
    ref = np.zeros((batch_size, num_classes, h, w), bool)
    unsure = np.zeros_like(ref)
    for i in range(len(boxes)):
        ref[frames[i], classes[i]] |= shapely.contains_xy(polys[i], px, py)
        unsure[frames[i], classes[i]] |= np.abs(boundary_distance(boxes[i], px, py)) < 1e-9
    return ref, unsure


@pytest.mark.parametrize("threads", [0, 1, 2, 3, 64])
def test_render_batch_against_reference(backend, threads):
    rng = np.random.default_rng(1000 + threads)
    batch_size = 7
    boxes, classes, frames = random_scene(rng, 300, batch_size)
    frames[frames == 4] = 5  # frame 4 has no boxes: it must come out all zero
    img = pv.render_batch(boxes, classes, frames, batch_size, pv.PlanGrid(*GRID_ARGS), 3, threads=threads)
    assert img.shape == (batch_size, 3, 48, 64) and img.dtype == np.uint8
    ref, unsure = reference_frames(boxes, classes, frames, batch_size, 3, GRID_ARGS)
    assert unsure.sum() == 0
    assert np.array_equal(img.astype(bool), ref)
    assert not img[4].any() and img.sum() > 1000


def test_render_batch_frames_equal_render():
    # Documented: frame f equals render() of the boxes with frame_index == f (also > 256 boxes per frame).
    rng = np.random.default_rng(1100)
    batch_size = 3
    boxes, classes, frames = random_scene(rng, 1200, batch_size)
    g = pv.PlanGrid(*GRID_ARGS)
    for dt in (np.uint8, np.bool_, np.float32, np.float64):
        img = pv.render_batch(boxes, classes, frames, batch_size, g, 3, dtype=dt)
        assert img.dtype == np.dtype(dt)
        for f in range(batch_size):
            sel = frames == f
            assert np.array_equal(img[f], pv.render(boxes[sel], classes[sel], g, 3, dtype=dt))


def test_render_batch_out_in_place_and_torch():
    rng = np.random.default_rng(1200)
    boxes, classes, frames = random_scene(rng, 100, 4)
    g = pv.PlanGrid(*GRID_ARGS)
    expected = pv.render_batch(boxes, classes, frames, 4, g, 3)
    out = np.full((4, 3, 48, 64), 7, np.uint8)
    assert pv.render_batch(boxes, classes, frames, 4, g, 3, out=out) is out
    assert np.array_equal(out, expected)
    torch = pytest.importorskip("torch")
    t = torch.full((4, 3, 48, 64), 7.0, dtype=torch.float32)
    arr = t.numpy()
    assert pv.render_batch(boxes, classes, frames, 4, g, 3, out=arr) is arr
    assert torch.equal(t, torch.from_numpy(expected.astype(np.float32)))


def test_render_batch_empty():
    img = pv.render_batch(np.zeros((0, 5)), [], [], 5, pv.PlanGrid(size=(4, 6)), 2)
    assert img.shape == (5, 2, 4, 6) and not img.any()


# --- bad inputs ------------------------------------------------------------------------------------

SENTINEL = 7
BOXES = np.array([[0.0, 5.0, 0.3, 3.0, 2.0], [1.0, 2.0, 1.0, 1.0, 1.0]])
CLASSES = np.array([0, 2])
FRAMES = np.array([0, 1])


def batch_out(dtype=np.uint8, shape=(2, 3, 48, 64)):
    return np.full(shape, SENTINEL, dtype)


def check_rejected(exc, name, fn, out=None):
    with pytest.raises(exc) as info:
        fn()
    assert name in str(info.value), f"message does not name {name!r}: {info.value}"
    if out is not None:
        assert np.array_equal(out, np.full_like(out, SENTINEL)), "out was written"


def call(out=None, **kw):
    args = {
        "boxes": BOXES,
        "classes": CLASSES,
        "frame_index": FRAMES,
        "batch_size": 2,
        "grid": pv.PlanGrid(*GRID_ARGS),
        "num_classes": 3,
        "out": out,
    }
    args.update(kw)
    return lambda: pv.render_batch(**args)


def test_render_batch_good_baseline():
    out = batch_out()
    call(out)()
    assert out[0, 0].any() and out[1, 2].any() and not out[0, 1:].any()


@pytest.mark.parametrize(
    "frames, exc",
    [
        (np.array([0, 2]), ValueError),  # == batch_size
        (np.array([0, -1]), ValueError),
        (np.array([0, 2**40]), ValueError),
        (np.array([0, 2**63 + 1], np.uint64), ValueError),
        (np.array([0]), ValueError),  # wrong length
        (np.array([[0, 1]]), ValueError),
        (np.array([0.0, 1.0]), TypeError),
        (np.array([True, False]), TypeError),
        (None, TypeError),
    ],
    ids=["eq-batch", "negative", "huge", "uint64", "short", "2d", "float", "bool", "None"],
)
def test_render_batch_bad_frame_index(frames, exc):
    out = batch_out()
    check_rejected(exc, "frame_index", call(out, frame_index=frames), out)


@pytest.mark.parametrize("batch_size", [0, -1])
def test_render_batch_bad_batch_size(batch_size):
    out = batch_out()
    check_rejected(ValueError, "batch_size", call(out, batch_size=batch_size), out)


@pytest.mark.parametrize("batch_size", [2.0, None, "2"])
def test_render_batch_batch_size_wrong_type(batch_size):
    check_rejected(TypeError, "batch_size", call(batch_out(), batch_size=batch_size))


def test_render_batch_bad_threads():
    out = batch_out()
    check_rejected(ValueError, "threads", call(out, threads=-1), out)
    check_rejected(TypeError, "threads", call(out, threads=1.5), out)


@pytest.mark.parametrize(
    "kw, name, exc",
    [
        ({"boxes": np.zeros((2, 4))}, "boxes", ValueError),
        ({"boxes": np.array([[0.0, 5.0, 0.3, 3.0, 2.0], [1.0, np.nan, 1.0, 1.0, 1.0]])}, "boxes", ValueError),
        ({"boxes": np.array([[0.0, 5.0, 0.3, 3.0, 2.0], [1.0, 2.0, 1.0, 0.0, 1.0]])}, "boxes", ValueError),
        ({"classes": np.array([0, 3])}, "classes", ValueError),
        ({"classes": np.array([0.0, 1.0])}, "classes", TypeError),
        ({"num_classes": 0}, "num_classes", ValueError),
        ({"grid": (48, 64)}, "grid", TypeError),
    ],
)
def test_render_batch_bad_render_arguments(kw, name, exc):
    out = batch_out()
    check_rejected(exc, name, call(out, **kw), out)


@pytest.mark.parametrize("shape", [(3, 48, 64), (3, 3, 48, 64), (2, 3, 64, 48), (1, 2, 3, 48, 64)])
def test_render_batch_out_wrong_shape(shape):
    out = batch_out(shape=shape)
    check_rejected(ValueError, "out", call(out), out)


def test_render_batch_out_wrong_dtype_layout():
    out = batch_out(np.int32)
    check_rejected(TypeError, "out", call(out), out)
    big = batch_out(shape=(2, 3, 48, 128))
    check_rejected(ValueError, "out", call(big[..., ::2]), big)
    ro = batch_out()
    ro.flags.writeable = False
    check_rejected(ValueError, "out", call(ro), ro)


# --- SIMD backend switch ---------------------------------------------------------------------------


def test_simd_backend_switch():
    names = pv.simd_backends()
    assert names[0] == "scalar" and len(set(names)) == len(names)
    assert set(names) <= {"scalar", "sse2", "avx2", "avx512", "neon"}
    current = pv.simd_backend()
    assert current in names
    try:
        for name in names:
            before = pv.simd_backend()
            assert pv.set_simd_backend(name) == before
            assert pv.simd_backend() == name
    finally:
        pv.set_simd_backend(current)
    assert pv.simd_backend() == current


@pytest.mark.parametrize("name", ["bogus", "", "AVX2", "avx1024"])
def test_set_simd_backend_unknown_name(name):
    current = pv.simd_backend()
    with pytest.raises(ValueError) as info:
        pv.set_simd_backend(name)
    assert "backend" in str(info.value)
    assert pv.simd_backend() == current


def test_set_simd_backend_wrong_type():
    with pytest.raises(TypeError):
        pv.set_simd_backend(3)


def _import_with_isa(value):
    env = {**os.environ, "PLANVIEW_ISA": value}
    return subprocess.run(
        [sys.executable, "-c", "import planview as pv; print(pv.simd_backend())"],
        capture_output=True,
        text=True,
        env=env,
        timeout=60,
    )


def test_planview_isa_environment_variable():
    r = _import_with_isa("scalar")
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "scalar"
    best = pv.simd_backends()[-1]
    r = _import_with_isa(best)
    assert r.returncode == 0 and r.stdout.strip() == best
    r = _import_with_isa("bogus")
    assert r.returncode != 0 and "bogus" in r.stderr
