"""DataLoader throughput for plan views: where the pixels are rendered, and what crosses processes.

    python benchmarks/loader.py                  # full run, writes benchmarks/loader_results.md
    python benchmarks/loader.py --quick          # smoke run: a few batches, one round, nothing written

Setup: the paper scene (512 x 512 px over 64 m x 64 m, 30 vehicles of 4.5 m x 1.9 m and 20
pedestrians of 0.6 m x 0.6 m, centres uniform over the grid, yaw uniform), 2 channels, binary mode,
uint8 and float32 output; a map-style dataset of 256 precomputed scenes (index % 256), whose
__getitem__ returns the sample dict {"boxes": (50, 5) float64, "classes": (50,) int64}; batches of
64; workers started by fork. Each row takes 5 batches (worker start-up, first allocations, the
pipelines filled), then times the next 40; the consumer only takes each batch ("reads every pixel"
adds plan.amax() per batch). Rows run round-robin, --rounds times, so that load from other jobs
hits all of them alike; the table gives the median frames per second and the range over the rounds.

Rows:
  baseline              a collate_fn rendering each batch into private memory in the worker, which
                        the DataLoader then copies into fresh shared memory to send it
  collate(spec)         planview.torch.collate: renders into shared memory in a worker
  per-sample render     __getitem__ renders its sample with pv.render; torch's default collate
  samples only          __getitem__'s samples, torch's default collate, no pixels
  loader                planview.torch.loader: the workers send the samples, this process renders
  loader, samples only  the loader's own DataLoader of samples, without rendering
  render_batch alone    spec.render_batch into one reused buffer in this process: the bound
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import platform
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import planview as pv
import planview.torch as pvt
import torch
from torch.utils.data import DataLoader, default_collate, get_worker_info

HERE = Path(__file__).resolve().parent
BATCH = 64
SCENES = 256
#: Batches taken before the clock starts: worker start-up, first allocations, and more than the
#: batches any row has in flight (the DataLoader's 2 x 2 prefetched, the loader's 3 queued renders),
#: so that the rate is the steady one.
WARMUP = 5


# --- data -------------------------------------------------------------------------------------------


def paper_sample(seed: int) -> dict:
    """One paper-scene sample: 30 vehicles then 20 pedestrians over the default grid."""
    rng = np.random.default_rng(seed)
    grid = pv.PlanGrid()
    (x0, x1), (y0, y1) = grid.x_range, grid.y_range
    sizes = np.array([[4.5, 1.9]] * 30 + [[0.6, 0.6]] * 20)
    boxes = np.column_stack(
        [rng.uniform(x0, x1, 50), rng.uniform(y0, y1, 50), rng.uniform(0, 2 * np.pi, 50), sizes]
    )
    classes = np.repeat(np.array([0, 1], np.int64), [30, 20])
    return {"boxes": boxes, "classes": classes}


class PaperScenes(torch.utils.data.Dataset):
    """length samples cycling through SCENES precomputed paper scenes."""

    def __init__(self, length: int) -> None:
        self.length = length
        self.scenes = [paper_sample(1000 + i) for i in range(SCENES)]

    def __len__(self) -> int:
        return self.length

    def __getitem__(self, i: int) -> dict:
        return self.scenes[i % SCENES]


class RenderedPaperScenes(PaperScenes):
    """The per-sample idiom: each sample rendered in __getitem__ with pv.render."""

    def __init__(self, length: int, dtype: np.dtype) -> None:
        super().__init__(length)
        self.dtype = dtype
        self.grid = pv.PlanGrid()

    def __getitem__(self, i: int) -> dict:
        s = self.scenes[i % SCENES]
        plan = pv.render(s["boxes"], s["classes"], self.grid, 2, self.dtype)
        return {"plan_view": plan, "boxes": s["boxes"], "classes": s["classes"]}


class PrivateMemoryCollate:
    """The baseline: renders the batch into a private numpy array (one thread in a worker, all cores
    in the main process) and collates the other keys; in a worker the DataLoader then copies the plan
    view into shared memory (share_memory_) to send it."""

    def __init__(self, spec: pv.PlanView) -> None:
        self.spec = spec

    def __call__(self, samples: list[dict]) -> dict:
        threads = 1 if get_worker_info() is not None else 0
        plan = np.empty((len(samples), *self.spec.shape), self.spec.dtype)
        self.spec.render_batch(samples, out=plan, threads=threads)
        batch = {"plan_view": torch.from_numpy(plan)}
        for key in samples[0]:
            batch[key] = default_collate([s[key] for s in samples])
        return batch


# --- rows -------------------------------------------------------------------------------------------


def timed(make_iterable: Callable[[], object], batches: int, consume: Callable[[object], None]) -> float:
    """Frames per second over `batches` batches after the first WARMUP."""
    iterable = make_iterable()
    iterator = iter(iterable)
    for _ in range(WARMUP):
        consume(next(iterator))
    start = time.perf_counter()
    for _ in range(batches):
        consume(next(iterator))
    elapsed = time.perf_counter() - start
    del iterator, iterable
    return batches * BATCH / elapsed


def take(batch: object) -> None:
    pass


def read_pixels(batch: object) -> None:
    batch["plan_view"].amax()  # type: ignore[index]


BASELINE = "baseline: render into private memory in the collate, num_workers=2"
PER_SAMPLE = "per-sample pv.render in __getitem__, default collate, num_workers=2"
NEW_COLLATE = "collate(spec), num_workers=2 (renders into shared memory)"
LOADER = "loader, num_workers=2"


def rows(dtype: np.dtype, batches: int, context: str) -> dict[str, Callable[[], object]]:
    """Row name -> a function making the iterable it times."""
    spec = pv.PlanView(dtype=dtype)
    length = (batches + WARMUP) * BATCH
    data = PaperScenes(length)
    rendered = RenderedPaperScenes(length, dtype)

    def dl(dataset, workers, collate_fn=None):
        kwargs = {"multiprocessing_context": context} if workers else {}
        return lambda: DataLoader(
            dataset, batch_size=BATCH, num_workers=workers, collate_fn=collate_fn, **kwargs
        )

    def plan_loader(workers):
        kwargs = {"multiprocessing_context": context} if workers else {}
        return lambda: pvt.loader(data, spec, batch_size=BATCH, num_workers=workers, **kwargs)

    def render_only():
        """The renderer's bound: spec.render_batch of each batch's samples into one reused buffer,
        in this process, with nothing loaded or sent."""

        def batches():
            out = np.empty((BATCH, *spec.shape), spec.dtype)
            for start in range(0, length, BATCH):
                samples = [data[i] for i in range(start, start + BATCH)]
                yield {"plan_view": torch.from_numpy(spec.render_batch(samples, out=out))}

        return batches()

    # The pairs the targets compare run next to each other in a round (the machine may be shared).
    return {
        "render_batch alone into a reused buffer (no loading: the renderer's bound)": render_only,
        "baseline: render into private memory in the collate, num_workers=0": dl(
            data, 0, PrivateMemoryCollate(spec)
        ),
        "collate(spec), num_workers=0": dl(data, 0, pvt.collate(spec)),
        "loader, num_workers=0": plan_loader(0),
        BASELINE: dl(data, 2, PrivateMemoryCollate(spec)),
        LOADER: plan_loader(2),
        PER_SAMPLE: dl(rendered, 2),
        NEW_COLLATE: dl(data, 2, pvt.collate(spec)),
        "samples only (no pixels), default collate, num_workers=2": dl(data, 2),
        "loader's samples only (no pixels), num_workers=2": lambda: plan_loader(2)().dataloader,
    }


def measure_rows(batches: int, rounds: int, context: str, consumers: dict) -> dict:
    """(row, dtype, consumer) -> list of fps, one per round; rows interleaved round by round."""
    results: dict = {}
    tables = {dt: rows(dt, batches, context) for dt in (np.uint8, np.float32)}
    for r in range(rounds):
        for dt, table in tables.items():
            for name, make in table.items():
                for cname, consume in consumers.items():
                    if ("samples only" in name or "alone" in name) and cname != "takes the batch":
                        continue
                    fps = timed(make, batches, consume)
                    results.setdefault((name, np.dtype(dt).name, cname), []).append(fps)
                    print(
                        f"round {r + 1}/{rounds} {np.dtype(dt).name:7s} {cname:18s} {name}: {fps:.0f} fps",
                        flush=True,
                    )
    return results


# --- dtype: uint8 on the wire, float32 where it is consumed ------------------------------------------


def median_ms(fn: Callable[[], object], reps: int) -> float:
    fn()
    times = []
    for _ in range(reps):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return 1e3 * statistics.median(times)


def dtype_costs(reps: int) -> dict[str, float]:
    """Per batch of 64 frames (2 x 512 x 512), in ms, in this process on all cores."""
    samples = [paper_sample(1000 + i) for i in range(BATCH)]
    out = {}
    for dt in (np.uint8, np.float32):
        spec = pv.PlanView(dtype=dt)
        buf = np.empty((BATCH, *spec.shape), dt)
        out[f"render_batch, {np.dtype(dt).name}, into a reused buffer"] = median_ms(
            lambda spec=spec, buf=buf: spec.render_batch(samples, out=buf), reps
        )
    u8 = torch.from_numpy(pv.PlanView(dtype=np.uint8).render_batch(samples))
    f32 = torch.empty(u8.shape, dtype=torch.float32)
    out["uint8 -> float32: batch.float() (a new tensor)"] = median_ms(lambda: u8.float(), reps)
    out["uint8 -> float32: out.copy_(batch) (a reused tensor)"] = median_ms(lambda: f32.copy_(u8), reps)
    out["coverage's scale: .div_(255) in place on the float32 batch"] = median_ms(lambda: f32.div_(255), reps)
    return out


# --- report -----------------------------------------------------------------------------------------


def cpu_model() -> str:
    try:
        for line in subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout.splitlines():
            if line.startswith("Model name:"):
                return line.split(":", 1)[1].strip()
    except (OSError, subprocess.CalledProcessError):
        pass
    return platform.processor() or platform.machine()


def load() -> str:
    return ", ".join(f"{x:.2f}" for x in os.getloadavg())


def cell(values: list[float]) -> str:
    med = statistics.median(values)
    if len(values) == 1:
        return f"{med:.0f}"
    return f"{med:.0f} ({min(values):.0f}-{max(values):.0f})"


def report(results: dict, costs: dict, args, load_before: str, load_after: str, seconds: float) -> str:
    names = list(rows(np.uint8, 1, "fork"))
    med = {k: statistics.median(v) for k, v in results.items()}
    take_name = "takes the batch"
    lines = [
        "# DataLoader throughput for plan views",
        "",
        f"Command: `{' '.join(['python benchmarks/loader.py', *args.argv])}`",
        "",
        f"Machine: {cpu_model()}, {os.cpu_count()} cores; Python {platform.python_version()}, torch "
        f"{torch.__version__}, numpy {np.__version__}, planview {pv.__version__} "
        f"(kernel {pv.simd_backend()}). Load average (1, 5, 15 min) before: {load_before}; after: "
        f"{load_after}. Run time {seconds:.0f} s.",
        "",
        f"Paper scene (512 x 512 px, 30 vehicles + 20 pedestrians, 2 channels, binary), batches of "
        f"{BATCH}, workers started by {args.start_method}; frames per second over {args.batches} "
        f"batches after the first {WARMUP}, median (range) of {args.rounds} rounds, rows interleaved. "
        'The consumer takes each batch and drops it; "reads" also computes plan.amax() over every pixel.',
        "",
        "| loader | uint8 fps | float32 fps | uint8, reads | float32, reads "
        "| × baseline uint8 | × baseline float32 |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for name in names:
        u8 = results.get((name, "uint8", take_name))
        f32 = results.get((name, "float32", take_name))
        u8r = results.get((name, "uint8", "reads every pixel"))
        f32r = results.get((name, "float32", "reads every pixel"))
        ratio_u8 = med[(name, "uint8", take_name)] / med[(BASELINE, "uint8", take_name)]
        ratio_f32 = med[(name, "float32", take_name)] / med[(BASELINE, "float32", take_name)]
        lines.append(
            f"| {name} | {cell(u8)} | {cell(f32)} | {cell(u8r) if u8r else ''} "
            f"| {cell(f32r) if f32r else ''} | {ratio_u8:.2f} | {ratio_f32:.2f} |"
        )
    lines.append("")

    def ratio(a: str, b: str, dt: str) -> float:
        """The median over the rounds of a's fps / b's fps in the same round."""
        pairs = zip(results[(a, dt, take_name)], results[(b, dt, take_name)])
        return statistics.median(x / y for x, y in pairs)

    checks = [
        ("loader / baseline, uint8 (target >= 4)", ratio(LOADER, BASELINE, "uint8"), 4.0),
        ("loader / baseline, float32 (target >= 6)", ratio(LOADER, BASELINE, "float32"), 6.0),
        (
            "collate(spec) with workers / per-sample render, uint8 (target >= 1)",
            ratio(NEW_COLLATE, PER_SAMPLE, "uint8"),
            1.0,
        ),
        (
            "collate(spec) with workers / per-sample render, float32 (target >= 1)",
            ratio(NEW_COLLATE, PER_SAMPLE, "float32"),
            1.0,
        ),
    ]
    lines += ["| target | ratio (median of the rounds' ratios) | met |", "|---|---:|:-:|"]
    for label, value, target in checks:
        lines.append(f"| {label} | {value:.2f} | {'yes' if value >= target else 'no'} |")
    lines.append("")
    lines += [
        f"### dtype: per batch of {BATCH} frames (2 x 512 x 512) in this process, all cores, "
        f"median of {args.reps}",
        "",
        "uint8 is 32 MiB per batch, float32 128 MiB: a quarter of the bytes to render, keep and copy "
        "to a device.",
        "",
        "| step | ms per batch |",
        "|---|---:|",
    ]
    for name, ms in costs.items():
        lines.append(f"| {name} | {ms:.1f} |")
    u8_render = costs["render_batch, uint8, into a reused buffer"]
    f32_render = costs["render_batch, float32, into a reused buffer"]
    convert = costs["uint8 -> float32: out.copy_(batch) (a reused tensor)"]
    lines += [
        "",
        f"On the CPU, rendering uint8 and converting ({u8_render:.1f} + {convert:.1f} ms) costs "
        f"{(u8_render + convert) / f32_render:.1f}x rendering float32 ({f32_render:.1f} ms): "
        "train on the CPU with float32 batches. With an accelerator, load uint8 (a quarter of "
        "the bytes through the loader and the host-to-device copy) and convert there: "
        "`batch.to(device, non_blocking=True).float()` (binary: 0 or 1), with `.div_(255)` for "
        "coverage, whose uint8 is round(255 x coverage).",
        "",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="4 batches, one round, nothing written")
    p.add_argument("--batches", type=int, default=40, help="timed batches per row")
    p.add_argument("--rounds", type=int, default=3, help="rounds over all rows (the median is reported)")
    p.add_argument("--reps", type=int, default=15, help="repetitions of each dtype measurement")
    p.add_argument("--start-method", default="fork", choices=multiprocessing.get_all_start_methods())
    p.add_argument("--out", type=Path, default=HERE / "loader_results.md")
    args = p.parse_args(argv)
    args.argv = sys.argv[1:] if argv is None else argv
    if args.quick:
        args.batches, args.rounds, args.reps = 4, 1, 3
    consumers = {"takes the batch": take, "reads every pixel": read_pixels}
    load_before = load()
    start = time.perf_counter()
    results = measure_rows(args.batches, args.rounds, args.start_method, consumers)
    costs = dtype_costs(args.reps)
    text = report(results, costs, args, load_before, load(), time.perf_counter() - start)
    print()
    print(text)
    if not args.quick:
        args.out.write_text(text)
        print(f"written to {args.out}")


if __name__ == "__main__":
    main()
