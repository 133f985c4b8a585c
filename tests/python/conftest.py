"""Shared fixtures: run rasterizer tests once per SIMD backend this CPU supports."""

from __future__ import annotations

import planview as pv
import pytest

BACKENDS = pv.simd_backends() if hasattr(pv, "simd_backends") else ["default"]


@pytest.fixture(params=BACKENDS)
def backend(request):
    """Selects one SIMD kernel for the test (all backends must match the reference) and restores the
    previous one afterwards."""
    if request.param == "default":
        yield "default"
        return
    previous = pv.set_simd_backend(request.param)
    try:
        assert pv.simd_backend() == request.param
        yield request.param
    finally:
        pv.set_simd_backend(previous)
