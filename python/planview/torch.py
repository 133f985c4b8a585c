"""PyTorch integration (``import planview.torch``): a DataLoader collate_fn that renders plan views,
and a differentiable renderer, :func:`render` and :func:`render_batch`, whose backward (in C++)
gives the gradient with respect to the boxes' (x, y, yaw, length, width).

This module imports torch; ``import planview`` does not.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import torch
from torch.utils.data import default_collate, default_convert, get_worker_info

from . import _core
from .spec import PlanView

__all__ = ["PLAN_VIEW_KEY", "PlanViewCollate", "collate", "render", "render_batch"]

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
        in_worker = get_worker_info() is not None
        threads = self.threads
        if threads is None:
            threads = 1 if in_worker else 0
        plan = _empty_tensor((len(samples), *self.spec.shape), self.spec.dtype, shared=in_worker)
        self.spec.render_batch(samples, out=plan.numpy(), threads=threads)
        batch: dict[str, Any] = {PLAN_VIEW_KEY: plan}
        for key in keys:
            batch[key] = _collate_or_list([s[key] for s in samples])
        return batch

    def __repr__(self) -> str:
        """collate(spec, threads)."""
        return f"planview.torch.collate({self.spec!r}, threads={self.threads!r})"


def _torch_dtype(dtype: np.dtype[Any]) -> torch.dtype:
    """The torch dtype of a numpy dtype (bool, uint8, float32 or float64 here)."""
    return torch.from_numpy(np.empty(0, dtype)).dtype


def _empty_tensor(shape: tuple[int, ...], dtype: np.dtype[Any], shared: bool = False) -> torch.Tensor:
    """An uninitialized C-contiguous CPU tensor; with shared=True its storage is in shared memory, as
    default_collate allocates in a DataLoader worker: the worker then hands it to the main process
    without the copy that ``share_memory_()`` makes of a private tensor."""
    if not shared:
        # numpy rather than torch.empty: numpy asks for transparent huge pages for large arrays, so
        # first touching a fresh 128 MiB batch costs a third as much here (15 ms against 44 ms).
        return torch.from_numpy(np.empty(shape, dtype))
    storage = torch.UntypedStorage._new_shared(math.prod(shape) * dtype.itemsize)
    return torch.empty(0, dtype=_torch_dtype(dtype)).set_(storage, 0, shape)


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
    :meth:`PlanView.render_batch` straight into the tensor's memory (no copy). Inside a DataLoader
    worker that tensor is allocated in shared memory, as ``default_collate`` allocates its output
    there, so the batch reaches the main process without ``share_memory_()``'s copy of every pixel;
    :func:`loader` goes further and renders in the main process, where the pixels are consumed.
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


def _numpy_ids(ids: Any, name: str) -> np.ndarray:
    """Class ids or frame indices (a tensor or anything numpy takes) as an int64 numpy array."""
    if isinstance(ids, torch.Tensor):
        if ids.is_floating_point() or ids.is_complex():
            raise TypeError(f"{name}: expected an integer tensor, got {ids.dtype}")
        ids = ids.detach().cpu().numpy()
    arr = np.asarray(ids)
    if arr.dtype.kind not in "iu":
        raise TypeError(f"{name}: expected integers, got dtype {arr.dtype}")
    return arr.astype(np.int64, copy=False).reshape(-1)


class _Render(torch.autograd.Function):
    """The differentiable render of one frame; see :func:`render`."""

    @staticmethod
    def forward(
        ctx: Any, boxes: torch.Tensor, classes: np.ndarray, grid: Any, num_classes: int, softness: float
    ) -> torch.Tensor:
        b = boxes.detach().cpu().numpy().astype(np.float64, copy=False)
        dtype = np.float64 if boxes.dtype == torch.float64 else np.float32
        if softness == 0:
            image = _core.render(b, classes, grid, num_classes, dtype, mode="coverage")
        else:
            image = _core.render_soft(b, classes, grid, num_classes, softness, dtype)
        ctx.save_for_backward(boxes)
        ctx.args = (b, classes, grid, num_classes, softness)
        return torch.from_numpy(image).to(boxes.device)

    @staticmethod
    def backward(ctx: Any, grad_out: torch.Tensor) -> tuple[torch.Tensor | None, None, None, None, None]:
        (boxes,) = ctx.saved_tensors
        b, classes, grid, num_classes, softness = ctx.args
        g = grad_out.detach().cpu()
        if g.dtype not in (torch.float32, torch.float64):
            g = g.to(torch.float64)
        # float32 and float64 cross at zero copy; the C++ gradient reads either in place.
        grad = _core.render_grad(b, classes, grid, num_classes, g.contiguous().numpy(), softness)
        return torch.from_numpy(grad).to(dtype=boxes.dtype, device=boxes.device), None, None, None, None


def render(
    boxes: torch.Tensor,
    classes: Any,
    grid: Any,
    num_classes: int,
    mode: str = "coverage",
    softness: float = 0.0,
) -> torch.Tensor:
    """Differentiable render of boxes (N, 5) of (x, y, yaw, length, width) into a (C, H, W) tensor.

    boxes: a float32 or float64 tensor (requires_grad for a gradient); the result has its dtype and
    device (rendering runs on the CPU). classes: (N,) integer ids, a tensor or an array.
    softness = 0: the exact area coverage of ``pv.render(mode="coverage")`` (boxes of a class add,
    saturating at 1). softness = tau > 0 (metres): each box is the product of the sigmoids
    sigmoid(d_k / tau) of the signed distances d_k (positive inside) of the pixel centre to its four
    edge lines (``planview._core.render_soft``). The backward, in C++ (``_core.render_grad``), gives
    dL/d(x, y, yaw, length, width): for softness 0 the exact boundary integrals along the edges
    (Reynolds transport), for tau > 0 the analytic derivative. Both are the gradients of the
    saturated per-class sum min(1, S): pixels where overlapping boxes of a class give S > 1 pass none.
    Only mode="coverage" is differentiable; other modes raise ValueError.
    """
    if mode != "coverage":
        raise ValueError(f"mode: only 'coverage' is differentiable, got {mode!r}")
    if not isinstance(boxes, torch.Tensor) or boxes.dtype not in (torch.float32, torch.float64):
        raise TypeError("boxes: expected a float32 or float64 torch tensor")
    softness = float(softness)
    if not ((softness == 0 or softness >= 1e-9) and np.isfinite(softness)):
        raise ValueError(f"softness: must be 0 or finite and >= 1e-9 (metres), got {softness!r}")
    ids = _numpy_ids(classes, "classes")
    out: torch.Tensor = _Render.apply(boxes, ids, grid, int(num_classes), softness)
    return out


def render_batch(
    boxes: torch.Tensor,
    classes: Any,
    frame_index: Any,
    batch_size: int,
    grid: Any,
    num_classes: int,
    mode: str = "coverage",
    softness: float = 0.0,
) -> torch.Tensor:
    """Differentiable render of a batch into a (batch_size, C, H, W) tensor: frame f is
    :func:`render` of the boxes with frame_index == f (integers in [0, batch_size))."""
    frames = _numpy_ids(frame_index, "frame_index")
    ids = _numpy_ids(classes, "classes")
    if frames.shape[0] != ids.shape[0] or (
        isinstance(boxes, torch.Tensor) and boxes.shape[0] != ids.shape[0]
    ):
        raise ValueError("frame_index: expected one entry per box")
    if batch_size < 0 or (frames.size and (frames.min() < 0 or frames.max() >= batch_size)):
        raise ValueError("frame_index: values must lie in [0, batch_size)")
    images = []
    for f in range(batch_size):
        sel = np.nonzero(frames == f)[0]
        index = torch.from_numpy(sel).to(boxes.device)
        images.append(render(boxes.index_select(0, index), ids[sel], grid, num_classes, mode, softness))
    if not images:
        dtype = boxes.dtype if isinstance(boxes, torch.Tensor) else torch.float32
        return torch.zeros((0, int(num_classes), grid.height, grid.width), dtype=dtype)
    return torch.stack(images)
