"""PyTorch integration: a DataLoader collate_fn that renders plan views (``import planview.torch``).

This module imports torch; ``import planview`` does not. The name ``planview.torch.render`` is
reserved for a differentiable renderer.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import torch
from torch.utils.data import default_collate, default_convert, get_worker_info

from .spec import PlanView

__all__ = ["PLAN_VIEW_KEY", "PlanViewCollate", "collate"]

#: The key of the rendered batch in the collated dict.
PLAN_VIEW_KEY = "plan_view"


class PlanViewCollate:
    """A DataLoader collate_fn rendering plan views (see :func:`collate`); picklable, so it works
    with worker processes started by fork or spawn."""

    def __init__(self, spec: PlanView, threads: int | None = None) -> None:
        """spec: the scene spec; threads: render threads, see :func:`collate`."""
        if not isinstance(spec, PlanView):
            raise TypeError(f"spec: expected a planview.PlanView, got {type(spec).__name__}")
        if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int) or threads < 0):
            raise ValueError(f"threads: expected None or an int >= 0, got {threads!r}")
        self.spec = spec
        self.threads = threads

    def __call__(self, samples: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
        """Collate a list of sample dicts into one dict with "plan_view" and the samples' keys."""
        if isinstance(samples, Mapping) or not isinstance(samples, Sequence):
            raise TypeError(f"samples: expected a list of sample dicts, got {type(samples).__name__}")
        if len(samples) == 0:
            raise ValueError("samples: empty batch")
        keys = list(samples[0].keys()) if isinstance(samples[0], Mapping) else []
        for i, s in enumerate(samples):
            if not isinstance(s, Mapping):
                raise TypeError(f"samples[{i}]: expected a dict, got {type(s).__name__}")
            if PLAN_VIEW_KEY in s:
                raise ValueError(f"samples[{i}]: has a {PLAN_VIEW_KEY!r} key, which collate produces")
            if set(s.keys()) != set(keys):
                raise ValueError(
                    f"samples[{i}]: keys {sorted(s.keys())} differ from samples[0]'s {sorted(keys)}"
                )
        threads = self.threads
        if threads is None:
            threads = 1 if get_worker_info() is not None else 0
        plan = np.empty((len(samples), *self.spec.shape), self.spec.dtype)
        self.spec.render_batch(samples, out=plan, threads=threads)
        batch: dict[str, Any] = {PLAN_VIEW_KEY: torch.from_numpy(plan)}
        for key in keys:
            batch[key] = _collate_or_list([s[key] for s in samples])
        return batch

    def __repr__(self) -> str:
        """collate(spec, threads)."""
        return f"planview.torch.collate({self.spec!r}, threads={self.threads!r})"


def _collate_or_list(values: list[Any]) -> Any:
    """default_collate(values) where the values stack; otherwise (ragged shapes or lengths, or types
    default_collate does not take, such as None) the list of default_convert(value)."""
    try:
        return default_collate(values)
    except (RuntimeError, TypeError, ValueError):
        return [default_convert(v) for v in values]  # type: ignore[no-untyped-call]


def collate(spec: PlanView, threads: int | None = None) -> PlanViewCollate:
    """A DataLoader ``collate_fn`` that renders each batch's plan views with ``spec``.

    Given a list of samples (dicts with the keys :class:`~planview.PlanView` reads, "boxes",
    "classes" and optionally "ego_heading" and "ego_pose", plus any others), it returns a dict whose
    "plan_view" is one (B, C, H, W) tensor of the spec's dtype (float32 by default), rendered by
    :meth:`PlanView.render_batch` into a numpy array and wrapped with ``torch.from_numpy`` (no copy).
    Every key of the samples, "boxes" and "classes" included, is also collated as
    ``torch.utils.data.default_collate`` would where the values stack, and as a list (of
    ``default_convert`` of each value: numpy arrays become tensors) where they do not, e.g. "boxes"
    with different numbers of boxes per sample. All samples must have the same keys, and none may be
    "plan_view".

    threads: render threads; None (the default) uses 1 inside a DataLoader worker process (the
    workers already run in parallel) and all cores in the main process, 0 means all cores. The
    returned object is picklable, so DataLoader workers work under fork and spawn alike.
    """
    return PlanViewCollate(spec, threads)
