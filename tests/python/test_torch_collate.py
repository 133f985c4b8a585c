"""planview.torch.collate: a DataLoader collate_fn rendering plan views, with real DataLoaders
(no workers, and 2 workers under fork and spawn), against direct rendering of hand-prepared boxes."""

from __future__ import annotations

import math
import multiprocessing
import pickle

import numpy as np
import planview as pv
import pytest

torch = pytest.importorskip("torch")
import planview.torch as pvt  # noqa: E402
from _collate_data import GRID_ARGS, NAMES, SceneDataset  # noqa: E402
from torch.utils.data import DataLoader  # noqa: E402


def make_spec(view="north"):
    return pv.PlanView(pv.PlanGrid(*GRID_ARGS), view=view, ego_marker=True)


def direct(sample, view="north"):
    """The sample's (3, H, W) float32 plan view by pv.render on boxes prepared by hand: names to
    channels, the ego's 4.5 m x 1.9 m box appended in channel 2, and in the north view every box
    turned by the heading psi: (x, y) -> (x cos psi - y sin psi, x sin psi + y cos psi), yaw + psi."""
    boxes = [list(map(float, b)) for b in sample["boxes"]] + [[0.0, 0.0, 0.0, 4.5, 1.9]]
    channels = [NAMES.index(c) for c in sample["classes"]] + [2]
    if view == "north":
        psi = sample["ego_heading"]
        c, s = math.cos(psi), math.sin(psi)
        boxes = [[c * x - s * y, s * x + c * y, yaw + psi, ln, wd] for x, y, yaw, ln, wd in boxes]
    return pv.render(boxes, channels, pv.PlanGrid(*GRID_ARGS), 3, np.float32)


def check_batch(batch, indices, view="north"):
    """Everything in a collated batch of the samples `indices` of SceneDataset (ragged boxes)."""
    samples = [SceneDataset(100)[i] for i in indices]
    b = len(indices)
    assert set(batch) == {"plan_view", *samples[0].keys()}
    pv_t = batch["plan_view"]
    assert isinstance(pv_t, torch.Tensor) and pv_t.dtype == torch.float32 and pv_t.shape == (b, 3, 64, 48)
    for k, sample in enumerate(samples):
        expected = direct(sample, view)
        assert expected[2].sum() > 0
        np.testing.assert_array_equal(pv_t[k].numpy(), expected)
    # stacked like default_collate: ints to an int64 tensor, floats to float64, arrays stacked
    assert batch["index"].dtype == torch.int64 and batch["index"].tolist() == list(indices)
    assert batch["ego_heading"].dtype == torch.float64
    assert batch["ego_heading"].tolist() == [s["ego_heading"] for s in samples]
    assert batch["feature"].dtype == torch.float64 and batch["feature"].shape == (b, 3)
    assert batch["feature"].tolist() == [[i, 2.0 * i, -1.0] for i in indices]
    assert batch["name"] == [f"frame{i:03d}" for i in indices]
    # ragged: lists, numpy arrays converted to tensors
    assert isinstance(batch["boxes"], list) and len(batch["boxes"]) == b
    for i, boxes in zip(indices, batch["boxes"]):
        assert isinstance(boxes, torch.Tensor) and boxes.shape == (i % 4, 5)
    for got, sample in zip(batch["boxes"], samples):
        np.testing.assert_array_equal(got.numpy(), sample["boxes"])
    assert batch["classes"] == [s["classes"] for s in samples]
    assert [t.tolist() for t in batch["tokens"]] == [list(range(i % 3 + 1)) for i in indices]


def test_collate_a_list_of_samples():
    fn = pvt.collate(make_spec())
    indices = [0, 1, 2, 3, 5, 6]  # 0 to 3 boxes each, ragged
    check_batch(fn([SceneDataset(100)[i] for i in indices]), indices)
    check_batch(pvt.collate(make_spec("travel"))([SceneDataset(100)[i] for i in (7, 8)]), [7, 8], "travel")


def test_equal_sized_keys_stack():
    samples = [SceneDataset(10, fixed_boxes=3)[i] for i in range(4)]
    batch = pvt.collate(make_spec())(samples)
    assert isinstance(batch["boxes"], torch.Tensor) and batch["boxes"].shape == (4, 3, 5)
    np.testing.assert_array_equal(batch["boxes"].numpy(), np.stack([s["boxes"] for s in samples]))
    # equal-length lists are transposed, as default_collate does: entry j holds every sample's j-th
    assert [list(c) for c in batch["classes"]] == [[s["classes"][j] for s in samples] for j in range(3)]
    for k, s in enumerate(samples):
        np.testing.assert_array_equal(batch["plan_view"][k].numpy(), direct(s))


class RecordingSpec(pv.PlanView):
    """A spec that records the address of the buffer render_batch writes into."""

    addresses: list = []

    def render_batch(self, samples, out=None, threads=0):
        RecordingSpec.addresses.append((out.ctypes.data, threads))
        return super().render_batch(samples, out=out, threads=threads)


def test_plan_view_wraps_the_rendered_buffer_without_a_copy():
    RecordingSpec.addresses.clear()
    spec = RecordingSpec(pv.PlanGrid(*GRID_ARGS), view="north", ego_marker=True)
    batch = pvt.PlanViewCollate(spec)([SceneDataset(10)[i] for i in range(3)])
    assert RecordingSpec.addresses == [(batch["plan_view"].data_ptr(), 0)]  # all cores outside workers
    assert batch["plan_view"].is_contiguous()


def test_collate_fn_pickles():
    fn = pvt.collate(make_spec(), threads=2)
    back = pickle.loads(pickle.dumps(fn))
    assert back.spec == fn.spec and back.threads == 2
    samples = [SceneDataset(10)[i] for i in range(3)]
    torch.testing.assert_close(back(samples)["plan_view"], fn(samples)["plan_view"], rtol=0, atol=0)


def test_collate_errors():
    fn = pvt.collate(make_spec())
    good = SceneDataset(10)[1]
    with pytest.raises(ValueError, match=r"samples\[1\]: keys"):
        fn([good, {"boxes": good["boxes"], "classes": good["classes"]}])
    with pytest.raises(ValueError, match="plan_view"):
        fn([{**good, "plan_view": 1}])
    with pytest.raises(ValueError, match=r"samples\[1\]\['classes'\]: unknown class 'bus'"):
        fn([good, {**good, "classes": ["bus"]}])
    with pytest.raises(ValueError, match="empty"):
        fn([])
    with pytest.raises(TypeError, match="spec"):
        pvt.collate(pv.PlanGrid())
    with pytest.raises(ValueError, match="threads"):
        pvt.collate(make_spec(), threads=-1)
    assert callable(pvt.render)  # the differentiable renderer, tested in test_diff_render.py


def run_loader(**kwargs):
    dataset = SceneDataset(10)
    loader = DataLoader(dataset, batch_size=4, shuffle=False, collate_fn=pvt.collate(make_spec()), **kwargs)
    batches = list(loader)
    assert len(batches) == 3  # 4 + 4 + 2
    for k, batch in enumerate(batches):
        check_batch(batch, list(range(4 * k, min(4 * k + 4, 10))))


def test_dataloader_without_workers():
    run_loader(num_workers=0)


@pytest.mark.parametrize("method", ["fork", "spawn"])
def test_dataloader_with_two_workers(method):
    if method not in multiprocessing.get_all_start_methods():
        pytest.skip(f"no {method} start method here")
    context = multiprocessing.get_context(method)
    run_loader(num_workers=2, multiprocessing_context=context, timeout=120)


def test_workers_render_on_one_thread(monkeypatch):
    if "fork" not in multiprocessing.get_all_start_methods():
        pytest.skip("no fork start method here")
    from planview import spec as spec_module
    from torch.utils.data import get_worker_info

    context = multiprocessing.get_context("fork")
    in_workers = context.Value("i", 0)  # shared with the forked workers
    real = spec_module.render_batch

    def checking(*args, **kwargs):
        threads = args[8]
        if get_worker_info() is None or threads != 1:
            raise AssertionError(f"rendered on {threads} threads, worker info {get_worker_info()}")
        with in_workers.get_lock():
            in_workers.value += 1
        return real(*args, **kwargs)

    monkeypatch.setattr(spec_module, "render_batch", checking)  # inherited by the forked workers
    run_loader(num_workers=2, multiprocessing_context=context, timeout=120)
    assert in_workers.value == 3


@pytest.mark.parametrize("method", ["fork", "spawn"])
def test_workers_render_into_shared_memory(method):
    """Inside a worker the plan view is allocated in shared memory, so the DataLoader sends it without
    share_memory_()'s copy; in the main process it is private memory."""
    if method not in multiprocessing.get_all_start_methods():
        pytest.skip(f"no {method} start method here")
    from _loader_data import SharedMemoryProbe

    probe = SharedMemoryProbe(pvt.collate(make_spec()))
    context = multiprocessing.get_context(method)
    loader = DataLoader(
        SceneDataset(10),
        batch_size=4,
        collate_fn=probe,
        num_workers=2,
        multiprocessing_context=context,
        timeout=120,
    )
    batches = list(loader)
    assert [b["shared_in_worker"] for b in batches] == [True, True, True]
    for k, batch in enumerate(batches):
        del batch["shared_in_worker"]
        check_batch(batch, list(range(4 * k, min(4 * k + 4, 10))))
    in_main = probe([SceneDataset(10)[i] for i in range(2)])
    assert in_main["shared_in_worker"] is False
