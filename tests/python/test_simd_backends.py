"""Every SIMD backend writes the scalar kernel's image bit for bit, and PLANVIEW_ISA selects them.

The scalar kernel itself is checked against shapely in test_render_reference.py; here the
fast kernels are checked against it on thousands of random scenes: random grids (square and
non-square pixels, 1 px to a few hundred), boxes of every size and yaw, exact axis-aligned
boxes, boxes on and beyond the grid's edges, every output dtype.
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys

import numpy as np
import planview as pv
import pytest

DTYPES = (np.uint8, np.bool_, np.float32, np.float64)


def random_scene(rng: np.random.Generator):
    h, w = (int(v) for v in rng.integers(1, 200, 2))
    x0, y0 = rng.uniform(-40, 10, 2)
    grid = pv.PlanGrid((h, w), (x0, x0 + rng.uniform(0.5, 80)), (y0, y0 + rng.uniform(0.5, 80)))
    n = int(rng.integers(0, 60))
    boxes = np.column_stack(
        [
            rng.uniform(x0 - 10, x0 + 90, n),
            rng.uniform(y0 - 10, y0 + 90, n),
            rng.uniform(-20, 20, n),
            rng.exponential(4, n) + 1e-4,
            rng.exponential(2, n) + 1e-4,
        ]
    )
    kind = rng.integers(0, 4)
    if kind == 0:  # exact multiples of pi/2
        boxes[:, 2] = rng.integers(-8, 8, n) * (np.pi / 2)
    elif kind == 1:  # centres and sizes on the pixel lattice (edges through centres and boundaries)
        sx, sy = (grid.x_range[1] - x0) / w, (grid.y_range[1] - y0) / h
        boxes[:, 0] = x0 + rng.integers(-5, w + 5, n) * sx / 2
        boxes[:, 1] = y0 + rng.integers(-5, h + 5, n) * sy / 2
        boxes[:, 3] = rng.integers(1, 40, n) * sy / 2
        boxes[:, 4] = rng.integers(1, 40, n) * sx / 2
        boxes[:, 2] = 0.0
    classes = rng.integers(0, 3, n)
    return boxes, classes, grid


@pytest.fixture
def restore_backend():
    previous = pv.simd_backend()
    yield
    pv.set_simd_backend(previous)


@pytest.mark.parametrize("backend", [b for b in pv.simd_backends() if b != "scalar"])
def test_backend_matches_scalar_bit_for_bit(backend, restore_backend):
    rng = np.random.default_rng(1234)
    for trial in range(2000):
        boxes, classes, grid = random_scene(rng)
        dtype = DTYPES[trial % len(DTYPES)]
        pv.set_simd_backend("scalar")
        expected = pv.render(boxes, classes, grid, 3, dtype=dtype)
        pv.set_simd_backend(backend)
        got = pv.render(boxes, classes, grid, 3, dtype=dtype)
        assert got.tobytes() == expected.tobytes(), f"trial {trial}: {backend} differs from scalar"


COVERAGE_DTYPES = (np.uint8, np.float32, np.float64)


@pytest.mark.parametrize("backend", [b for b in pv.simd_backends() if b != "scalar"])
def test_coverage_backend_matches_scalar_bit_for_bit(backend, restore_backend):
    """mode="coverage" (render and render_batch): the SIMD coverage kernels write the scalar ones'
    bytes, for every output dtype and both combines."""
    rng = np.random.default_rng(4321)
    for trial in range(2000):
        boxes, classes, grid = random_scene(rng)
        dtype = COVERAGE_DTYPES[trial % len(COVERAGE_DTYPES)]
        combine = ("sum", "max")[(trial // len(COVERAGE_DTYPES)) % 2]
        kwargs = {"dtype": dtype, "mode": "coverage", "combine": combine}
        pv.set_simd_backend("scalar")
        expected = pv.render(boxes, classes, grid, 3, **kwargs)
        pv.set_simd_backend(backend)
        got = pv.render(boxes, classes, grid, 3, **kwargs)
        assert got.tobytes() == expected.tobytes(), f"trial {trial}: {backend} coverage differs from scalar"
        if trial % 20 == 0:
            frames = rng.integers(0, 3, len(boxes))
            batch = pv.render_batch(boxes, classes, frames, 3, grid, 3, threads=2, **kwargs)
            pv.set_simd_backend("scalar")
            for f in range(3):
                mine = frames == f
                assert (
                    batch[f].tobytes() == pv.render(boxes[mine], classes[mine], grid, 3, **kwargs).tobytes()
                )


@pytest.mark.parametrize("backend", pv.simd_backends())
def test_many_boxes_beyond_the_stack_chunk(backend, restore_backend):
    # More boxes than one set-up chunk (256): the rest are drawn box by box; same image.
    rng = np.random.default_rng(7)
    grid = pv.PlanGrid((96, 80), (-10, 10), (0, 24))
    boxes = np.column_stack(
        [
            rng.uniform(-12, 12, 700),
            rng.uniform(-2, 26, 700),
            rng.uniform(0, 7, 700),
            rng.uniform(0.1, 3, 700),
            rng.uniform(0.1, 2, 700),
        ]
    )
    classes = rng.integers(0, 2, 700)
    pv.set_simd_backend("scalar")
    # Independent of chunking: OR of per-box renders.
    expected = np.zeros((2, 96, 80), bool)
    for b, c in zip(boxes, classes):
        expected[c] |= pv.render(b[None], [0], grid, 1, dtype=bool)[0]
    pv.set_simd_backend(backend)
    assert np.array_equal(pv.render(boxes, classes, grid, 2, dtype=bool), expected)


def test_set_simd_backend_rejects_unknown_names(restore_backend):
    with pytest.raises(ValueError, match="backend"):
        pv.set_simd_backend("neon9000")
    assert pv.simd_backends()[0] == "scalar"
    assert pv.simd_backend() in pv.simd_backends()


def _import_with_isa(isa: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PLANVIEW_ISA=isa)
    return subprocess.run(
        [sys.executable, "-c", "import planview as pv; print(pv.simd_backend())"],
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )


@pytest.mark.parametrize("isa", pv.simd_backends())
def test_planview_isa_environment_variable_selects_backend(isa):
    result = _import_with_isa(isa)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == isa


def test_planview_isa_typo_fails_at_import():
    result = _import_with_isa("avx3")
    assert result.returncode != 0
    assert "unknown SIMD backend 'avx3'" in result.stderr


def test_planview_isa_of_another_architecture_fails_at_import():
    # A known name this CPU cannot run (neon on x86-64, avx2 on AArch64) is refused too.
    other = "avx2" if platform.machine().lower() in ("aarch64", "arm64") else "neon"
    result = _import_with_isa(other)
    assert result.returncode != 0
    assert f"PLANVIEW_ISA={other} is not supported on this CPU" in result.stderr


def _cpu_flags() -> set[str]:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("flags"):
                    return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return set()


@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64") or not _cpu_flags(), reason="x86-64 Linux")
def test_backends_follow_the_cpu_flags():
    # /proc/cpuinfo, read independently of the CPUID dispatch: SSE2 always; AVX2 with avx2;
    # AVX-512 (masked byte stores) needs avx512f, avx512bw, avx512vl and bmi2. The default is the best.
    flags = _cpu_flags()
    expected = ["scalar", "sse2"]
    if "avx2" in flags:
        expected.append("avx2")
        if {"avx512f", "avx512bw", "avx512vl", "bmi2"} <= flags:
            expected.append("avx512")
    assert pv.simd_backends() == expected
    result = subprocess.run(
        [sys.executable, "-c", "import planview as pv; print(pv.simd_backend())"],
        env={k: v for k, v in os.environ.items() if k != "PLANVIEW_ISA"},
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == expected[-1]
