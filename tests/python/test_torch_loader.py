"""planview.torch.loader: workers send the samples, the main process renders the batches into reused
buffers. Its batches against collate(spec)'s, spec(sample) and hand-prepared pv.render (fork, spawn,
no workers), kept batches never overwritten, early exits, errors named by dataset index, samplers."""

from __future__ import annotations

import gc
import multiprocessing
import threading
import warnings

import numpy as np
import planview as pv
import pytest

torch = pytest.importorskip("torch")
import planview.torch as pvt  # noqa: E402
from _collate_data import GRID_ARGS, SceneDataset  # noqa: E402
from _loader_data import (  # noqa: E402
    BatchedSceneDataset,
    FailingSceneDataset,
    SceneStream,
    TensorSceneDataset,
)
from test_torch_collate import check_batch, direct, make_spec  # noqa: E402
from torch.utils.data import DataLoader  # noqa: E402
from torch.utils.data.distributed import DistributedSampler  # noqa: E402


def context(method):
    if method not in multiprocessing.get_all_start_methods():
        pytest.skip(f"no {method} start method here")
    return multiprocessing.get_context(method)


def render_threads():
    return [t for t in threading.enumerate() if t.name.startswith("planview-render")]


def check_pixels(batch, dataset):
    """Each frame of the batch against pv.render of its sample's hand-prepared boxes."""
    for j, i in enumerate(batch["index"].tolist()):
        np.testing.assert_array_equal(batch["plan_view"][j].numpy(), direct(dataset[i]))


def assert_same_batch(got, expected):
    """Two batch dicts hold the same keys in the same order and equal values of the same types."""
    assert list(got) == list(expected)
    for key, value in expected.items():
        if isinstance(value, torch.Tensor):
            assert isinstance(got[key], torch.Tensor) and got[key].dtype == value.dtype, key
            assert torch.equal(got[key], value), key
        elif isinstance(value, list) and value and isinstance(value[0], torch.Tensor):
            assert len(got[key]) == len(value), key
            for g, e in zip(got[key], value):
                assert g.dtype == e.dtype and torch.equal(g, e), key
        else:
            assert got[key] == value, key


def test_batches_equal_collate_and_per_sample_rendering():
    spec = make_spec()
    dataset = SceneDataset(10)
    loader = pvt.loader(dataset, spec, batch_size=4)
    assert len(loader) == 3
    batches = list(loader)
    assert len(batches) == 3
    assert loader.batches_rendered == 3 and loader.render_seconds > 0
    for k, batch in enumerate(batches):
        indices = list(range(4 * k, min(4 * k + 4, 10)))
        check_batch(batch, indices)  # pixels against hand-turned boxes, every other key as collate
        samples = [dataset[i] for i in indices]
        assert_same_batch(batch, pvt.collate(spec)(samples))
        for j, sample in enumerate(samples):
            np.testing.assert_array_equal(batch["plan_view"][j].numpy(), spec(sample))


def test_uint8_travel_batches_equal_collate():
    spec = pv.PlanView(pv.PlanGrid(*GRID_ARGS), ego_marker=True, dtype=np.uint8)
    dataset = SceneDataset(7, fixed_boxes=3)  # equal-sized boxes: stacked, not listed
    batches = list(pvt.loader(dataset, spec, batch_size=3))
    assert [b["plan_view"].shape[0] for b in batches] == [3, 3, 1]
    for k, batch in enumerate(batches):
        samples = [dataset[i] for i in range(3 * k, min(3 * k + 3, 7))]
        assert batch["plan_view"].dtype == torch.uint8 and batch["boxes"].shape == (len(samples), 3, 5)
        assert_same_batch(batch, pvt.collate(spec)(samples))
        expected = [direct(s, view="travel").astype(np.uint8) for s in samples]  # binary: 0 or 1
        np.testing.assert_array_equal(batch["plan_view"].numpy(), np.stack(expected))


@pytest.mark.parametrize("method", ["fork", "spawn"])
def test_two_workers(method):
    loader = pvt.loader(
        SceneDataset(10), make_spec(), batch_size=4, num_workers=2, multiprocessing_context=context(method)
    )
    assert len(loader) == 3
    batches = list(loader)
    assert len(batches) == 3
    for k, batch in enumerate(batches):
        check_batch(batch, list(range(4 * k, min(4 * k + 4, 10))))
    assert not render_threads()


# The reference, collate(spec), passes tensor boxes to numpy, which warns about torch's __array__.
@pytest.mark.filterwarnings("ignore:__array__ implementation:DeprecationWarning")
def test_tensor_valued_keys_from_workers():
    """Tensor boxes and a tensor "image" are stacked in the worker (images) or listed (ragged boxes)
    exactly as collate(spec) does, and the boxes are still rendered."""
    dataset = TensorSceneDataset(10)
    loader = pvt.loader(
        dataset, make_spec(), batch_size=4, num_workers=2, multiprocessing_context=context("fork")
    )
    for k, batch in enumerate(loader):
        indices = list(range(4 * k, min(4 * k + 4, 10)))
        assert batch["image"].shape == (len(indices), 2, 3)
        assert batch["image"][:, 0, 0].tolist() == [float(i) for i in indices]
        assert_same_batch(batch, pvt.collate(make_spec())([dataset[i] for i in indices]))
        for j, i in enumerate(indices):
            np.testing.assert_array_equal(batch["plan_view"][j].numpy(), direct(SceneDataset(10)[i]))


def test_a_kept_batch_is_never_overwritten():
    """Batch 1's tensor, a view of batch 2 and a numpy view of batch 3 are kept while 17 more batches
    are rendered (into reused buffers: at most a few are ever allocated); they still hold their
    samples' pixels, rendered independently by pv.render."""
    dataset = SceneDataset(80)
    loader = pvt.loader(dataset, make_spec(), batch_size=4)
    kept = {}
    for k, batch in enumerate(loader):
        if k == 1:
            kept["tensor"] = batch["plan_view"]
        elif k == 2:
            kept["view"] = batch["plan_view"][1:3]
        elif k == 3:
            kept["numpy"] = batch["plan_view"].numpy()
    del batch
    assert k == 19
    assert loader._pool.allocated <= 6  # 3 kept, the rest reused
    np.testing.assert_array_equal(kept["tensor"].numpy(), np.stack([direct(dataset[i]) for i in range(4, 8)]))
    np.testing.assert_array_equal(kept["view"].numpy(), np.stack([direct(dataset[i]) for i in (9, 10)]))
    np.testing.assert_array_equal(kept["numpy"], np.stack([direct(dataset[i]) for i in range(12, 16)]))


def test_buffers_are_reused_once_released():
    """Dropping each batch before the next: three buffers serve every batch (the one the caller
    holds, the one rendered ahead, the one rendering); a released buffer goes back to the pool."""
    loader = pvt.loader(SceneDataset(40), make_spec(), batch_size=4)
    pointers = set()
    for batch in loader:
        pointers.add(batch["plan_view"].data_ptr())
        del batch
    assert loader._pool.allocated == len(pointers) <= 3
    kept = list(loader)  # keeping every batch: each needs its own buffer
    assert len({b["plan_view"].data_ptr() for b in kept}) == 10
    for k, batch in enumerate(kept):
        np.testing.assert_array_equal(batch["plan_view"][0].numpy(), direct(SceneDataset(40)[4 * k]))
    del kept, batch
    gc.collect()
    assert loader._pool.idle == 2  # released, up to the pool's two idle buffers


@pytest.mark.parametrize("persistent", [False, True])
def test_break_and_del_shut_down(persistent):
    before = set(multiprocessing.active_children())
    loader = pvt.loader(
        SceneDataset(40),
        make_spec(),
        batch_size=2,
        num_workers=2,
        multiprocessing_context=context("fork"),
        persistent_workers=persistent,
    )
    for k, batch in enumerate(loader):
        check_batch(batch, [2 * k, 2 * k + 1])
        if k == 2:
            break
    assert not render_threads()
    workers = set(multiprocessing.active_children()) - before
    assert len(workers) == (2 if persistent else 0)
    iterator = iter(loader)
    check_batch(next(iterator), [0, 1])
    assert len(render_threads()) == 1
    del iterator
    assert not render_threads()
    del loader, batch
    gc.collect()
    for worker in workers:
        worker.join(timeout=30)
    assert set(multiprocessing.active_children()) - before == set()


def test_close_stops_the_iterator():
    iterator = iter(pvt.loader(SceneDataset(10), make_spec(), batch_size=2))
    check_batch(next(iterator), [0, 1])
    iterator.close()
    assert not render_threads()
    with pytest.raises(StopIteration):
        next(iterator)


@pytest.mark.parametrize("num_workers", [0, 2])
def test_a_failing_sample_is_named_by_its_index(num_workers):
    kwargs = {"multiprocessing_context": context("fork")} if num_workers else {}
    dataset = FailingSceneDataset(12, bad=6)
    iterator = iter(pvt.loader(dataset, make_spec(), batch_size=4, num_workers=num_workers, **kwargs))
    check_batch(next(iterator), [0, 1, 2, 3])
    with pytest.raises(
        pvt.SampleError, match=r"^dataset\[6\]: KeyError: 'no frame file for sample 6'"
    ) as info:
        next(iterator)
    assert info.value.index == 6
    assert isinstance(info.value.__cause__, KeyError)
    if num_workers:
        assert "Original traceback, in the DataLoader worker" in str(info.value)
        assert "in __getitem__" in str(info.value)
    check_batch(next(iterator), [8, 9, 10, 11])  # the next batch still comes
    with pytest.raises(StopIteration):
        next(iterator)


def test_a_sample_the_spec_rejects_is_named_by_its_index():
    iterator = iter(
        pvt.loader(
            FailingSceneDataset(8, bad=5, error="class"),
            make_spec(),
            batch_size=4,
            num_workers=2,
            multiprocessing_context=context("fork"),
        )
    )
    check_batch(next(iterator), [0, 1, 2, 3])
    with pytest.raises(pvt.SampleError, match=r"^dataset\[5\]\['classes'\]: unknown class 'bus'") as info:
        next(iterator)
    assert info.value.index == 5 and isinstance(info.value.__cause__, ValueError)


def test_distributed_sampler_gives_disjoint_halves():
    dataset = SceneDataset(10)
    seen = []
    for rank in (0, 1):
        sampler = DistributedSampler(dataset, num_replicas=2, rank=rank, shuffle=True, seed=3)
        loader = pvt.loader(dataset, make_spec(), batch_size=2, sampler=sampler)
        assert len(loader) == 3 and loader.sampler is sampler
        indices = []
        for batch in loader:
            check_pixels(batch, dataset)
            indices += batch["index"].tolist()
        assert sorted(indices) == sorted(sampler)
        seen.append(indices)
    assert len(seen[0]) == len(seen[1]) == 5
    assert set(seen[0]).isdisjoint(seen[1]) and set(seen[0]) | set(seen[1]) == set(range(10))


def test_dataloader_options_pass_through():
    dataset = SceneDataset(10)
    generator = torch.Generator().manual_seed(5)
    loader = pvt.loader(dataset, make_spec(), batch_size=4, shuffle=True, drop_last=True, generator=generator)
    assert len(loader) == 2 and loader.batch_size == 4
    batches = list(loader)
    reference = DataLoader(
        range(10), batch_size=4, shuffle=True, drop_last=True, generator=torch.Generator().manual_seed(5)
    )
    assert [b["index"].tolist() for b in batches] == [b.tolist() for b in reference]
    for batch in batches:
        check_pixels(batch, dataset)


def test_iterable_and_batched_datasets():
    batches = list(pvt.loader(SceneStream(6), make_spec(), batch_size=2))
    assert [b["index"].tolist() for b in batches] == [[0, 1], [2, 3], [4, 5]]
    for batch in batches:
        check_batch(batch, batch["index"].tolist())

    dataset = BatchedSceneDataset(6)
    batches = list(pvt.loader(dataset, make_spec(), batch_size=3))
    assert dataset.calls == [[0, 1, 2], [3, 4, 5]]  # the dataset's own batched fetch
    check_batch(batches[1], [3, 4, 5])
    failing = iter(pvt.loader(BatchedSceneDataset(6, bad=4), make_spec(), batch_size=3))
    check_batch(next(failing), [0, 1, 2])
    with pytest.raises(pvt.SampleError, match=r"dataset.__getitems__\(\[3, 4, 5\]\): OSError") as info:
        next(failing)
    assert info.value.index == [3, 4, 5]


def test_pin_memory_without_an_accelerator_warns_and_renders():
    if torch.accelerator.is_available():
        pytest.skip("an accelerator is present: pinning happens")
    with pytest.warns(UserWarning, match="no accelerator"):
        loader = pvt.loader(SceneDataset(6), make_spec(), batch_size=3, pin_memory=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the samples' DataLoader does not warn a second time
        batches = list(loader)
    for k, batch in enumerate(batches):
        assert not batch["plan_view"].is_pinned()
        check_batch(batch, [3 * k, 3 * k + 1, 3 * k + 2])


def test_bad_arguments():
    with pytest.raises(TypeError, match="spec"):
        pvt.loader(SceneDataset(4), pv.PlanGrid())
    with pytest.raises(ValueError, match="batch_size"):
        pvt.loader(SceneDataset(4), make_spec(), batch_size=None)
    with pytest.raises(ValueError, match="threads"):
        pvt.loader(SceneDataset(4), make_spec(), threads=-1)
    with pytest.raises(TypeError, match="collate_fn"):
        pvt.loader(SceneDataset(4), make_spec(), collate_fn=pvt.collate(make_spec()))
    bad_keys = [SceneDataset(4)[0], {"boxes": [], "classes": []}]
    with pytest.raises(
        pvt.SampleError, match=r"dataset\[1\]: keys \['boxes', 'classes'\] differ from dataset\[0\]'s"
    ):
        list(pvt.loader(bad_keys, make_spec(), batch_size=2))
