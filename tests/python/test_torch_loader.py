"""planview.torch.loader: workers send the samples, the main process renders the batches into reused
buffers. Its batches against collate(spec)'s, spec(sample) and hand-prepared pv.render (fork, spawn,
no workers), kept batches never overwritten, early exits, errors named by dataset index, samplers."""

from __future__ import annotations

import gc
import math
import multiprocessing
import threading
import warnings

import numpy as np
import planview as pv
import pytest

torch = pytest.importorskip("torch")
import planview.torch as pvt  # noqa: E402
from _collate_data import GRID_ARGS, NAMES, SceneDataset  # noqa: E402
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


def hand_turned(sample):
    """The sample's boxes and channels as drawn in the north view with the ego's box, turned by hand
    (as in test_torch_collate.direct)."""
    boxes = [list(map(float, b)) for b in sample["boxes"]] + [[0.0, 0.0, 0.0, 4.5, 1.9]]
    channels = [NAMES.index(c) for c in sample["classes"]] + [2]
    c, s = math.cos(sample["ego_heading"]), math.sin(sample["ego_heading"])
    psi = sample["ego_heading"]
    return [[c * x - s * y, s * x + c * y, yaw + psi, ln, wd] for x, y, yaw, ln, wd in boxes], channels


def test_binary_specs_have_their_boxes_prepared_in_the_workers():
    """The workers send the batch's draw list: every sample's boxes turned and with the ego's box, and
    their frame index; the main process then only runs the C++ renderer."""
    dataset = SceneDataset(10)
    loader = pvt.loader(
        dataset, make_spec(), batch_size=4, num_workers=1, multiprocessing_context=context("fork")
    )
    sent = next(iter(loader.dataloader))
    boxes, channels, frame_index = sent.prepared
    offset = 0
    for j in range(4):
        expected_boxes, expected_channels = hand_turned(dataset[j])
        n = len(expected_boxes)
        assert frame_index[offset : offset + n].tolist() == [j] * n
        np.testing.assert_allclose(
            boxes[offset : offset + n][:, [0, 1, 3, 4]],
            np.array(expected_boxes)[:, [0, 1, 3, 4]],
            atol=1e-12,
        )
        yaw_diff = np.angle(np.exp(1j * (boxes[offset : offset + n, 2] - np.array(expected_boxes)[:, 2])))
        assert np.abs(yaw_diff).max() < 1e-12
        assert channels[offset : offset + n].tolist() == expected_channels
        offset += n
    assert offset == len(boxes)
    coverage = pv.PlanView(pv.PlanGrid(*GRID_ARGS), view="north", ego_marker=True, mode="coverage")
    assert next(iter(pvt.loader(dataset, coverage, batch_size=4).dataloader)).prepared is None


def test_coverage_specs_render_as_collate():
    """Coverage mode (drawn frame by frame by spec.render_batch in this process) against pv.render of
    the hand-turned boxes in coverage mode, and against collate(spec)."""
    spec = pv.PlanView(pv.PlanGrid(*GRID_ARGS), view="north", ego_marker=True, mode="coverage")
    dataset = SceneDataset(6)
    loader = pvt.loader(dataset, spec, batch_size=3, num_workers=1, multiprocessing_context=context("fork"))
    for k, batch in enumerate(loader):
        samples = [dataset[i] for i in range(3 * k, 3 * k + 3)]
        assert_same_batch(batch, pvt.collate(spec)(samples))
        for j, sample in enumerate(samples):
            boxes, channels = hand_turned(sample)
            expected = pv.render(boxes, channels, pv.PlanGrid(*GRID_ARGS), 3, np.float32, mode="coverage")
            np.testing.assert_allclose(batch["plan_view"][j].numpy(), expected, atol=1e-6)


def test_per_box_values_render_as_collate():
    """Samples with per-box values (drawn frame by frame by spec.render_batch here): each box draws
    its value, composited by max, the ego's box 1."""
    dataset = [{**SceneDataset(8)[i], "values": [2.0 + i + 0.5 * b for b in range(i % 4)]} for i in range(8)]
    spec = make_spec()
    for k, batch in enumerate(pvt.loader(dataset, spec, batch_size=4, num_workers=0)):
        samples = dataset[4 * k : 4 * k + 4]
        assert_same_batch(batch, pvt.collate(spec)(samples))
        for j, sample in enumerate(samples):
            boxes, channels = hand_turned(sample)
            values = [*sample["values"], 1.0]
            expected = pv.render(
                boxes, channels, pv.PlanGrid(*GRID_ARGS), 3, np.float32, values=values, combine="max"
            )
            np.testing.assert_array_equal(batch["plan_view"][j].numpy(), expected)
        assert batch["plan_view"].max() > 2.0


def test_layer_specs_render_as_collate():
    """A spec with a polygon layer renders in this process with spec.render_batch (the workers do
    not prepare it): frames equal spec(sample) and collate(spec)'s, and the layer's channel is drawn
    where a sample has the layer's input."""
    spec = pv.PlanView(pv.PlanGrid(*GRID_ARGS), ego_marker=True, map_polygons=True)  # travel view
    square = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]
    dataset = [{**SceneDataset(6)[i], "map_polygons": [square] if i % 2 else None} for i in range(6)]
    loader = pvt.loader(dataset, spec, batch_size=3, num_workers=1, multiprocessing_context=context("fork"))
    assert next(iter(loader.dataloader)).prepared is None
    for k, batch in enumerate(loader):
        samples = dataset[3 * k : 3 * k + 3]
        assert_same_batch(batch, pvt.collate(spec)(samples))
        for j, sample in enumerate(samples):
            np.testing.assert_array_equal(batch["plan_view"][j].numpy(), spec(sample))
            # the 2 m x 2 m square, edges on pixel borders, is 8 x 8 pixels of 0.25 m
            assert batch["plan_view"][j, 3].sum() == (64 if sample["map_polygons"] else 0)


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
    """Batch 1's tensor, a view of batch 2 and a numpy view of batch 3 are kept while 16 more batches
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
    # 3 kept; the rest share a few: the loop's batch, the one returned and up to three queued
    assert loader._pool.allocated <= 8
    np.testing.assert_array_equal(kept["tensor"].numpy(), np.stack([direct(dataset[i]) for i in range(4, 8)]))
    np.testing.assert_array_equal(kept["view"].numpy(), np.stack([direct(dataset[i]) for i in (9, 10)]))
    np.testing.assert_array_equal(kept["numpy"], np.stack([direct(dataset[i]) for i in range(12, 16)]))


def test_buffers_are_reused_once_released():
    """Dropping each batch before the next, a few buffers serve all ten batches (the one returned and
    up to three queued ahead: the exact number depends on the render threads' timing); keeping every
    batch, each has its own. Released buffers wait in the pool, up to its keep."""
    loader = pvt.loader(SceneDataset(40), make_spec(), batch_size=4)
    for batch in loader:
        del batch
    assert loader._pool.allocated <= 5
    kept = list(loader)  # keeping every batch: each needs its own buffer
    assert len({b["plan_view"].data_ptr() for b in kept}) == 10
    for k, batch in enumerate(kept):
        np.testing.assert_array_equal(batch["plan_view"][0].numpy(), direct(SceneDataset(40)[4 * k]))
    del kept, batch
    gc.collect()
    assert loader._pool.idle == loader._pool.keep == 4


def test_the_pool_takes_a_buffer_back_only_when_nothing_refers_to_it():
    pool = pvt._BufferPool((2, 3), np.dtype(np.uint8))
    tensor, out = pool.take(4)
    assert tensor.shape == (4, 2, 3) and tensor.dtype == torch.uint8 and out.ctypes.data == tensor.data_ptr()
    pointer = tensor.data_ptr()
    del out
    view = tensor[1]
    array = tensor.numpy()
    del tensor
    assert pool.idle == 0  # the view and the array still refer to it
    del view
    assert pool.idle == 0
    del array
    assert pool.idle == 1 and pool.allocated == 1
    again, out = pool.take(3)  # fits in the returned buffer
    assert pool.allocated == 1 and pool.idle == 0 and again.shape == (3, 2, 3) and again.data_ptr() == pointer
    bigger, _ = pool.take(5)  # does not fit in any idle buffer: a new one
    assert pool.allocated == 2 and bigger.data_ptr() != again.data_ptr()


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
    assert render_threads()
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
    by_sampler = pvt.loader(dataset, make_spec(), batch_sampler=[[0, 3], [5, 1, 2]])
    assert len(by_sampler) == 2 and by_sampler.batch_size is None
    batches = list(by_sampler)
    assert [b["index"].tolist() for b in batches] == [[0, 3], [5, 1, 2]]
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
