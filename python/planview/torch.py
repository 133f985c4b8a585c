"""PyTorch integration (``import planview.torch``): a DataLoader collate_fn that renders plan views,
:func:`collate`; a loader that renders them in the process that consumes them, :func:`loader`; and a
differentiable renderer, :func:`render` and :func:`render_batch`, whose backward (in C++)
gives the gradient with respect to the boxes' (x, y, yaw, length, width).

This module imports torch; ``import planview`` does not.
"""

from __future__ import annotations

import math
import pickle
import re
import threading
import time
import traceback
import warnings
import weakref
from collections import deque
from collections.abc import Iterator, Mapping, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from typing import Any

import numpy as np
import torch
from torch.utils.data import DataLoader, default_collate, default_convert, get_worker_info

from . import _core
from ._core import PlanGrid
from .spec import PlanView

__all__ = [
    "PLAN_VIEW_KEY",
    "PlanViewCollate",
    "PlanViewIterator",
    "PlanViewLoader",
    "SampleError",
    "collate",
    "loader",
    "render",
    "render_batch",
]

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


# --- the loader: samples from the workers, pixels rendered in the main process ----------------------


class SampleError(RuntimeError):
    """A sample that :func:`loader` could not load (the dataset raised) or render (the spec rejected
    it), named by its dataset index: ``index`` (None for an iterable dataset's samples; the list of
    indices when a batched ``__getitems__`` raised). The original exception is its ``__cause__``
    when it could be passed back from the worker; its traceback is in the message."""

    def __init__(self, message: str, index: Any = None) -> None:
        """message: what went wrong, naming the sample; index: its dataset index."""
        super().__init__(message)
        self.index = index

    def __reduce__(self) -> tuple[Any, tuple[str, Any]]:
        """Pickles with its index."""
        return (SampleError, (str(self), self.index))


class _Failure:
    """An exception raised while loading a sample, carried to the main process in the sample's place
    (in order, with the batch) and raised there as a :class:`SampleError`."""

    __slots__ = ("index", "summary", "traceback", "exception")

    def __init__(self, index: Any, exc: BaseException) -> None:
        self.index = index
        self.summary = f"{type(exc).__name__}: {exc}"
        self.traceback = ""
        self.exception: BaseException | None = exc
        if get_worker_info() is not None:
            # Sent to the main process, the exception loses its traceback (and may not pickle at
            # all): the text goes along.
            self.traceback = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
            try:
                pickle.dumps(exc)
            except Exception:
                self.exception = None

    def error(self) -> SampleError:
        where = f"dataset[{self.index!r}]" if self.index is not None else "a sample of the dataset"
        if isinstance(self.index, list):
            where = f"dataset.__getitems__({self.index!r})"
        message = f"{where}: {self.summary}"
        if self.traceback:
            message += "\n\nOriginal traceback, in the DataLoader worker:\n" + self.traceback
        return SampleError(message, self.index)


class _IndexedSamples(torch.utils.data.Dataset):  # type: ignore[type-arg]
    """A map-style dataset's items as (index, sample) pairs; an exception becomes a _Failure."""

    def __init__(self, dataset: Any) -> None:
        self.dataset = dataset

    def __len__(self) -> int:
        return len(self.dataset)

    def __getitem__(self, index: Any) -> tuple[Any, Any]:
        try:
            return (index, self.dataset[index])
        except Exception as exc:
            return (index, _Failure(index, exc))


class _IndexedBatchedSamples(_IndexedSamples):
    """_IndexedSamples for a dataset with a batched ``__getitems__``, which the DataLoader calls."""

    def __getitems__(self, indices: list[Any]) -> list[tuple[Any, Any]]:
        try:
            samples = self.dataset.__getitems__(indices)
        except Exception as exc:
            failure = _Failure(list(indices), exc)
            return [(i, failure) for i in indices]
        return list(zip(indices, samples))


class _UnindexedSamples(torch.utils.data.IterableDataset):  # type: ignore[type-arg]
    """An iterable dataset's samples as (None, sample) pairs (they have no index)."""

    def __init__(self, dataset: Any) -> None:
        self.dataset = dataset

    def __iter__(self) -> Iterator[tuple[None, Any]]:
        for sample in self.dataset:
            yield (None, sample)

    def __len__(self) -> int:
        return len(self.dataset)


class _SampleBatch:
    """What a worker sends for one batch: the dataset indices, the samples (their tensor-valued keys
    taken out), the keys in order, those tensor-valued keys collated (default_collate stacks tensors
    straight into shared memory in a worker: one segment per key instead of one per sample) and,
    where the workers prepare the boxes, the batch's draw list for pv.render_batch: (boxes, channels,
    frame_index) concatenated over the samples, else None."""

    __slots__ = ("indices", "samples", "keys", "collated", "prepared")

    def __init__(
        self,
        indices: list[Any],
        samples: list[Any],
        keys: list[Any],
        collated: dict[Any, Any],
        prepared: tuple[np.ndarray, np.ndarray, np.ndarray] | None,
    ) -> None:
        self.indices = indices
        self.samples = samples
        self.keys = keys
        self.collated = collated
        self.prepared = prepared

    def __getstate__(self) -> tuple[Any, ...]:
        return (self.indices, self.samples, self.keys, self.collated, self.prepared)

    def __setstate__(self, state: tuple[Any, ...]) -> None:
        self.indices, self.samples, self.keys, self.collated, self.prepared = state


def _prepares_in_workers(spec: PlanView) -> bool:
    """Whether spec.render_batch draws its batches with one pv.render_batch call of the boxes that
    spec.prepare gives (binary mode, no layers), so that the workers can prepare them."""
    return spec.mode == "binary" and not spec.layers


class _GatherSamples:
    """The loader's collate_fn, run in the workers: gathers the samples, and with a spec (one for
    which :func:`_prepares_in_workers` holds) turns their boxes into the batch's draw list, the
    per-sample Python work of rendering, so that the main process only runs the C++ renderer."""

    def __init__(self, spec: PlanView | None) -> None:
        self.spec = spec

    def __call__(self, pairs: list[tuple[Any, Any]]) -> _SampleBatch:
        indices = [p[0] for p in pairs]
        samples = [p[1] for p in pairs]
        keys: list[Any] = []
        collated: dict[Any, Any] = {}
        prepared = None
        if samples and all(isinstance(s, Mapping) for s in samples):
            keys = list(samples[0].keys())
            if all(s.keys() == samples[0].keys() for s in samples):
                prepared = self._prepare(samples)
                for key in keys:
                    if key != PLAN_VIEW_KEY and all(isinstance(s[key], torch.Tensor) for s in samples):
                        collated[key] = _collate_or_list([s[key] for s in samples])
                if collated:
                    samples = [{k: v for k, v in s.items() if k not in collated} for s in samples]
        return _SampleBatch(indices, samples, keys, collated, prepared)

    def _prepare(self, samples: list[Mapping[str, Any]]) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        spec = self.spec
        if spec is None or any(s.get("values") is not None for s in samples):
            return None  # per-box values: spec.render_batch draws frame by frame
        try:
            parts = [spec.prepare({k: _as_numpy(v) for k, v in s.items()}) for s in samples]
        except (TypeError, ValueError):
            return None  # rendered in the main process, whose error names the sample
        boxes = np.concatenate([p[0] for p in parts])
        channels = np.concatenate([p[1] for p in parts])
        frame_index = np.repeat(np.arange(len(parts), dtype=np.int64), [len(p[0]) for p in parts])
        return (boxes, channels, frame_index)


def _sample_name(index: Any, position: int) -> str:
    return f"dataset[{index!r}]" if index is not None else f"sample {position} of the batch"


class _BufferPool:
    """Batch buffers reused from one batch to the next, so that no batch pays for fresh pages.

    A buffer is handed out as a tensor over a numpy view of it; the tensor's storage holds that view,
    and the view's finalizer gives the buffer back when the storage is freed, i.e. when nothing (the
    tensor, its views, a .numpy() of it) refers to the batch any more. A batch kept by the caller is
    therefore never written again. At most ``keep`` idle buffers are kept, more are freed: the
    default, 4, covers the render jobs that may be queued but not started, plus one."""

    def __init__(self, frame_shape: tuple[int, ...], dtype: np.dtype[Any], keep: int = 4) -> None:
        self.frame_shape = frame_shape
        self.dtype = dtype
        self.keep = keep
        self.allocated = 0  # buffers created so far
        self._idle: list[np.ndarray] = []
        self._lock = threading.Lock()

    def take(self, frames: int) -> tuple[torch.Tensor, np.ndarray]:
        """A (frames, *frame_shape) tensor and the numpy array to render into (the same memory)."""
        buffer = None
        with self._lock:
            for i, idle in enumerate(self._idle):
                if idle.shape[0] >= frames:
                    buffer = self._idle.pop(i)
                    break
            else:
                self.allocated += 1
        if buffer is None:
            buffer = np.empty((frames, *self.frame_shape), self.dtype)
        view = buffer[:frames]
        weakref.finalize(view, self._give_back, buffer).atexit = False
        return torch.from_numpy(view), view

    def _give_back(self, buffer: np.ndarray) -> None:
        with self._lock:
            if len(self._idle) < self.keep:
                self._idle.append(buffer)

    @property
    def idle(self) -> int:
        """The number of buffers waiting for reuse."""
        with self._lock:
            return len(self._idle)


class _RenderClock:
    """The render threads' time and batch count, over a loader's life (all its passes)."""

    def __init__(self) -> None:
        self.seconds = 0.0
        self.batches = 0
        self._lock = threading.Lock()

    def add(self, seconds: float) -> None:
        with self._lock:
            self.seconds += seconds
            self.batches += 1


def _timed_render(
    clock: _RenderClock, spec: PlanView, pool: _BufferPool | None, threads: int, batch: _SampleBatch
) -> list[dict[str, Any]]:
    """[_render_samples(...)], its time added to the clock. In a list that the caller empties: the
    executor's thread holds the future a moment after the result is taken, and the batch must not be
    kept alive by it (its buffer would not come back when the caller drops the batch)."""
    start = time.perf_counter()
    result = _render_samples(spec, pool, threads, batch)
    clock.add(time.perf_counter() - start)
    return [result]


def _render_samples(
    spec: PlanView, pool: _BufferPool | None, threads: int, batch: _SampleBatch
) -> dict[str, Any]:
    """The batch dict of collate(spec) from a worker's _SampleBatch; runs on a render thread.
    pool None: pinned memory, from torch's caching host allocator."""
    indices, samples, keys, collated = batch.indices, batch.samples, batch.keys, batch.collated
    for position, s in enumerate(samples):
        if isinstance(s, _Failure):
            error = s.error()
            raise error from s.exception
        if not isinstance(s, Mapping):
            name = _sample_name(indices[position], position)
            raise SampleError(f"{name}: expected a dict, got {type(s).__name__}", indices[position])
    first = set(keys)
    for position, s in enumerate(samples):
        name = _sample_name(indices[position], position)
        if PLAN_VIEW_KEY in s:
            raise SampleError(
                f"{name}: has a {PLAN_VIEW_KEY!r} key, which the loader produces", indices[position]
            )
        if set(s.keys()) | set(collated) != first:
            raise SampleError(
                f"{name}: keys {sorted(map(str, s.keys()))} differ from "
                f"{_sample_name(indices[0], 0)}'s {sorted(map(str, first))}",
                indices[position],
            )
    shape = (len(samples), *spec.shape)
    if pool is None:
        plan = torch.empty(shape, dtype=_torch_dtype(spec.dtype), pin_memory=True)
        out = plan.numpy()
    else:
        plan, out = pool.take(len(samples))
    try:
        if batch.prepared is not None:
            _render_prepared(spec, batch.prepared, out, threads)
        else:
            spec.render_batch(_with_collated(samples, collated), out=out, threads=threads)
    except (TypeError, ValueError) as exc:
        raise _render_error(exc, indices) from exc
    result: dict[str, Any] = {PLAN_VIEW_KEY: plan}
    for key in keys:
        result[key] = collated[key] if key in collated else _collate_or_list([s[key] for s in samples])
    if pool is None:
        from torch.utils.data._utils.pin_memory import pin_memory

        for key in keys:
            result[key] = pin_memory(result[key])
    return result


def _render_prepared(
    spec: PlanView, prepared: tuple[np.ndarray, np.ndarray, np.ndarray], out: np.ndarray, threads: int
) -> None:
    """Renders the workers' draw list into out: what spec.render_batch draws for these samples."""
    boxes, channels, frame_index = prepared
    grid = spec.grid
    if grid.ego_heading != 0:
        grid = PlanGrid(grid.size, grid.x_range, grid.y_range, ego_heading=0.0)
    _core.render_batch(
        boxes, channels, frame_index, out.shape[0], grid, spec.num_channels, spec.dtype, out, threads
    )


def _with_collated(samples: list[Mapping[str, Any]], collated: dict[Any, Any]) -> list[Mapping[str, Any]]:
    """The samples with their tensor-valued keys back (as arrays, which the spec reads), taken from
    the worker's stacked (or listed) tensors."""
    if not collated:
        return samples
    return [{**s, **{k: _as_numpy(v[j]) for k, v in collated.items()}} for j, s in enumerate(samples)]


def _as_numpy(value: Any) -> Any:
    """A CPU tensor as a numpy array (no copy); anything else as it is."""
    if isinstance(value, torch.Tensor) and value.device.type == "cpu":
        return value.detach().numpy()
    return value


def _render_error(exc: Exception, indices: list[Any]) -> SampleError:
    """The spec's error for samples[k] of the batch, renamed after its dataset index."""
    match = re.match(r"samples\[(\d+)\]", str(exc))
    if match is None or int(match.group(1)) >= len(indices):
        return SampleError(f"rendering the batch of dataset indices {indices}: {exc}")
    position = int(match.group(1))
    name = _sample_name(indices[position], position)
    return SampleError(name + str(exc)[match.end() :], indices[position])


def _accelerator_available() -> bool:
    accelerator = getattr(torch, "accelerator", None)
    if accelerator is not None:
        return bool(accelerator.is_available())
    return bool(torch.cuda.is_available())


class PlanViewLoader:
    """An iterable over rendered batches; see :func:`loader`."""

    def __init__(
        self,
        dataset: Any,
        spec: PlanView,
        batch_size: int = 1,
        num_workers: int = 0,
        *,
        threads: int = 0,
        pin_memory: bool = False,
        **dataloader_kwargs: Any,
    ) -> None:
        """See :func:`loader`."""
        if not isinstance(spec, PlanView):
            raise TypeError(f"spec: expected a planview.PlanView, got {type(spec).__name__}")
        if isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1:
            raise ValueError(
                f"batch_size: expected an int >= 1 (the loader renders batches), got {batch_size!r}"
            )
        if isinstance(threads, bool) or not isinstance(threads, int) or threads < 0:
            raise ValueError(f"threads: expected an int >= 0 (0: all cores), got {threads!r}")
        if "collate_fn" in dataloader_kwargs:
            raise TypeError("collate_fn: the loader collates the batches itself (as collate(spec) does)")
        self.dataset = dataset
        self.spec = spec
        self.threads = threads
        self.pin_memory = bool(pin_memory)
        self._pinned = self.pin_memory and _accelerator_available()
        if self.pin_memory and not self._pinned:
            warnings.warn(
                "pin_memory=True but no accelerator is available: the batches are not pinned",
                UserWarning,
                stacklevel=3,
            )
        if isinstance(dataset, torch.utils.data.IterableDataset):
            samples: Any = _UnindexedSamples(dataset)
        elif callable(getattr(dataset, "__getitems__", None)):
            samples = _IndexedBatchedSamples(dataset)
        else:
            samples = _IndexedSamples(dataset)
        #: The DataLoader of the samples (its collate_fn gathers them; no pixels), which the loader wraps.
        self.dataloader = DataLoader(
            samples,
            batch_size=batch_size,
            num_workers=num_workers,
            collate_fn=_GatherSamples(spec if _prepares_in_workers(spec) else None),
            **dataloader_kwargs,
        )
        self._pool = None if self._pinned else _BufferPool(spec.shape, spec.dtype)
        self._clock = _RenderClock()

    @property
    def batch_size(self) -> int | None:
        """The batch size (None when a batch_sampler was given)."""
        return self.dataloader.batch_size

    @property
    def num_workers(self) -> int:
        """The number of worker processes loading samples."""
        return self.dataloader.num_workers

    @property
    def sampler(self) -> Any:
        """The sampler of dataset indices (e.g. a DistributedSampler: call its set_epoch)."""
        return self.dataloader.sampler

    @property
    def batch_sampler(self) -> Any:
        """The batch sampler."""
        return self.dataloader.batch_sampler

    @property
    def render_seconds(self) -> float:
        """Seconds the render threads spent making batches (checking the samples, rendering, collating
        the other keys), summed over both threads and all passes. That work overlaps the caller's
        use of the previous batches: the time the caller waits for batches is what it costs."""
        return self._clock.seconds

    @property
    def batches_rendered(self) -> int:
        """The number of batches made so far, over all passes."""
        return self._clock.batches

    def __iter__(self) -> PlanViewIterator:
        """A new pass over the dataset."""
        return PlanViewIterator(self)

    def __len__(self) -> int:
        """The number of batches, as ``len(DataLoader(...))``."""
        return len(self.dataloader)

    def __repr__(self) -> str:
        """loader(dataset, spec, ...)."""
        return (
            f"planview.torch.loader({type(self.dataset).__name__}, {self.spec!r}, "
            f"batch_size={self.batch_size}, num_workers={self.num_workers}, threads={self.threads}, "
            f"pin_memory={self.pin_memory})"
        )


class PlanViewIterator:
    """One pass of a :class:`PlanViewLoader`: takes the workers' samples in this thread, renders them
    on background threads ahead of the caller, and yields the batch dicts in order.

    :meth:`close` (also called at the end, on ``del`` and when a ``for`` loop is left early) stops the
    render threads and releases the DataLoader iterator, whose workers then exit (unless they are
    persistent, in which case the DataLoader keeps them for the next pass)."""

    #: Batches queued for rendering beyond the one the caller asks for.
    AHEAD = 2
    #: Render threads: two, so that one batch's Python work (checks, collating the other keys)
    #: overlaps the other's C++ render, which releases the GIL.
    RENDER_THREADS = 2

    def __init__(self, owner: PlanViewLoader) -> None:
        """Starts the workers (before the render threads, so that fork copies no running thread)."""
        self._spec = owner.spec
        self._pool = owner._pool
        self._clock = owner._clock
        self._threads = owner.threads
        self._samples: Iterator[_SampleBatch] | None = iter(owner.dataloader)
        self._executor: ThreadPoolExecutor | None = ThreadPoolExecutor(
            self.RENDER_THREADS, thread_name_prefix="planview-render"
        )
        self._pending: deque[Future[list[dict[str, Any]]]] = deque()

    def __iter__(self) -> PlanViewIterator:
        """Itself."""
        return self

    def __next__(self) -> dict[str, Any]:
        """The next batch dict; raises the workers' and the renderer's errors in batch order."""
        if self._executor is None:
            raise StopIteration
        self._top_up()
        if not self._pending:
            self.close()
            raise StopIteration
        return self._pending.popleft().result().pop()

    def _top_up(self) -> None:
        """Takes samples from the DataLoader and queues their render until AHEAD + 1 are queued (the
        one to return and those ahead); fetching overlaps the render already queued."""
        assert self._executor is not None
        while self._samples is not None and len(self._pending) < self.AHEAD + 1:
            try:
                batch = next(self._samples)
            except StopIteration:
                self._samples = None
                return
            except Exception as exc:
                failed: Future[list[dict[str, Any]]] = Future()
                failed.set_exception(exc)
                self._pending.append(failed)
                return
            self._pending.append(
                self._executor.submit(
                    _timed_render, self._clock, self._spec, self._pool, self._threads, batch
                )
            )

    def close(self) -> None:
        """Stops rendering (a render under way finishes) and releases the DataLoader iterator; the
        iterator then yields nothing more."""
        executor, self._executor = getattr(self, "_executor", None), None
        for future in getattr(self, "_pending", ()):
            future.cancel()
        if executor is not None:
            executor.shutdown(wait=True)
        self._pending = deque()
        self._samples = None

    def __del__(self) -> None:
        self.close()


def loader(
    dataset: Any,
    spec: PlanView,
    batch_size: int = 1,
    num_workers: int = 0,
    *,
    threads: int = 0,
    pin_memory: bool = False,
    **dataloader_kwargs: Any,
) -> PlanViewLoader:
    """An iterable like ``DataLoader(dataset, batch_size, num_workers=..., collate_fn=collate(spec))``
    that yields the same batch dicts (see :func:`collate`) faster: the workers send only the samples,
    and the pixels are rendered in this process, where they are consumed.

    A DataLoader worker's batch reaches the main process through shared memory; a plan view batch is
    large (64 x 2 x 512 x 512 is 32 MiB of uint8, 128 MiB of float32) and costs far more to allocate
    there and to hand over than to render (3-10 ms for 64 frames). So here the workers load and gather
    the samples (boxes, classes, ...: kilobytes; tensor-valued keys are stacked in the worker, as
    default_collate does) and, for a binary spec without layers, also turn each sample's boxes into
    the batch's draw list (:meth:`PlanView.prepare`, the per-sample Python part of rendering). This
    process renders each batch, what :meth:`PlanView.render_batch` draws, on ``threads`` threads
    (0: all cores) with the GIL released, on background threads two batches ahead of the caller, into
    buffers reused from batch to batch. A buffer is reused only once nothing refers to its batch's
    tensor any more: a batch the caller keeps is never overwritten (it costs a fresh buffer instead).

    dataset: a map-style dataset of sample dicts (or an iterable dataset); spec: the
    :class:`~planview.PlanView`; batch_size, num_workers and ``dataloader_kwargs`` (shuffle, sampler,
    e.g. a DistributedSampler, batch_sampler, drop_last, generator, worker_init_fn,
    multiprocessing_context, persistent_workers, prefetch_factor, timeout, ...) go to the DataLoader
    of the samples (:attr:`PlanViewLoader.dataloader`); collate_fn may not be given. With spawn or
    forkserver the dataset must be importable by the workers (as for any DataLoader).
    pin_memory: the batch's tensors in pinned (page-locked) memory for asynchronous copies to the
    accelerator; the plan view is then allocated per batch from torch's pinned-memory cache, which
    reuses blocks only after the copies made from them have finished. Without an accelerator it
    warns and does nothing, as the DataLoader does.

    An exception in the dataset's ``__getitem__`` (in a worker or not) or a sample the spec rejects
    is raised in the caller's process as :class:`SampleError` naming the sample's dataset index
    (``dataset[17]: KeyError: ...``), when the batch holding it is reached. ``len()`` is the
    DataLoader's. Leaving a loop early, ``del`` of the iterator or its exhaustion stop the render
    thread and the workers (persistent workers stay with the loader until it is deleted).
    """
    return PlanViewLoader(
        dataset,
        spec,
        batch_size,
        num_workers,
        threads=threads,
        pin_memory=pin_memory,
        **dataloader_kwargs,
    )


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
