"""Train the MPV policy variants and print an ablation table like the paper's Table II.

    python -m examples.mpv_policy [--smoke] [--out table.md] [--num-workers 2]       # from the repo root
    torchrun --standalone --nproc_per_node=2 -m examples.mpv_policy --smoke         # DDP, gloo

Each variant (front view only; MPV only; front + MPV; travel or north-up MPV; ground-truth or noisy
estimates) is trained by behaviour cloning (cross-entropy, Adam) on the same synthetic frames and
scored by its held-out perplexity (planview.metrics.perplexity: mean negative log-likelihood of the
expert's actions, nats). Under torchrun (WORLD_SIZE > 1 in the environment) every rank builds the same
data from the seed, trains a DDP replica on its DistributedSampler shard (gloo backend), evaluates
its share of the held-out frames, and the sums are all-reduced; rank 0 prints and writes the table.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from dataclasses import dataclass

import numpy as np
import planview as pv
import torch
import torch.distributed as dist
from planview import metrics
from torch.nn.parallel import DistributedDataParallel
from torch.utils.data import Subset
from torch.utils.data.distributed import DistributedSampler

from .camera_view import front_camera, render_front
from .data import DrivingFrames, make_loader, mpv_spec
from .estimates import EXACT, NOISY, estimate, score
from .policy import NUM_ACTIONS, Policy
from .scenes import ACTIONS, generate_episodes


@dataclass(frozen=True)
class Variant:
    """One row of the table: which branches, which MPV view, which estimates."""

    name: str
    front: bool
    mpv: bool
    view: str = "travel"
    estimates: str = "gt"


VARIANTS = (
    Variant("front view only", True, False),
    Variant("MPV only, travel, ground truth", False, True, "travel", "gt"),
    Variant("MPV only, north, ground truth", False, True, "north", "gt"),
    Variant("MPV only, travel, noisy", False, True, "travel", "noisy"),
    Variant("MPV only, north, noisy", False, True, "north", "noisy"),
    Variant("front + MPV, travel, ground truth", True, True, "travel", "gt"),
    Variant("front + MPV, north, ground truth", True, True, "north", "gt"),
    Variant("front + MPV, travel, noisy", True, True, "travel", "noisy"),
    Variant("front + MPV, north, noisy", True, True, "north", "noisy"),
)


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    """The command line; --smoke replaces the defaults by a setting that runs in seconds."""
    p = argparse.ArgumentParser(prog="python -m examples.mpv_policy", description=__doc__.splitlines()[0])
    p.add_argument("--smoke", action="store_true", help="tiny data, one epoch: a check that all runs")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--train-episodes", type=int, default=600)
    p.add_argument("--val-episodes", type=int, default=150)
    p.add_argument("--frames-per-episode", type=int, default=8)
    p.add_argument("--epochs", type=int, default=8)
    p.add_argument("--batch-size", type=int, default=64)
    p.add_argument("--lr", type=float, default=2e-3)
    p.add_argument("--front-size", type=int, nargs=2, default=(96, 54), metavar=("W", "H"),
                   help="front image size, pixels (the paper's is 640 352)")  # fmt: skip
    p.add_argument("--mpv-size", type=int, default=64, help="MPV pixels per side")
    p.add_argument("--width", type=int, default=24, help="channels of each ConvNet branch")
    p.add_argument("--mpv-range", type=float, default=24.0, help="MPV half extent, m")
    p.add_argument("--noise-scale", type=float, default=1.0, help="multiplies the noisy estimates' errors")
    p.add_argument("--num-workers", type=int, default=2, help="DataLoader workers per process")
    p.add_argument("--variants", type=str, default="all", help="comma-separated row numbers (1-based) or all")
    p.add_argument("--out", type=str, default=None, help="also write the markdown table here")
    args = p.parse_args(argv)
    for name in (
        "train_episodes",
        "val_episodes",
        "frames_per_episode",
        "epochs",
        "batch_size",
        "mpv_size",
        "width",
    ):
        if getattr(args, name) < 1:
            p.error(f"--{name.replace('_', '-')}: expected an integer >= 1, got {getattr(args, name)}")
    if (
        min(args.front_size) < 8
        or args.mpv_range <= 0
        or args.lr <= 0
        or args.noise_scale < 0
        or args.num_workers < 0
    ):
        p.error("--front-size >= 8 px, --mpv-range > 0, --lr > 0, --noise-scale >= 0, --num-workers >= 0")
    if args.variants != "all":
        rows = args.variants.split(",")
        if not all(r.strip().isdigit() and 1 <= int(r) <= len(VARIANTS) for r in rows):
            p.error(f"--variants: expected 'all' or row numbers in 1..{len(VARIANTS)}, got {args.variants!r}")
    if args.smoke:
        args.train_episodes, args.val_episodes, args.frames_per_episode = 12, 6, 4
        args.epochs, args.batch_size = 1, 16
        args.front_size, args.mpv_size = (64, 36), 32
    return args


def _setup_distributed() -> tuple[int, int]:
    """(rank, world size); starts the gloo process group when torchrun set WORLD_SIZE > 1."""
    world = int(os.environ.get("WORLD_SIZE", "1"))
    if world > 1:
        if not dist.is_available():
            raise RuntimeError("WORLD_SIZE > 1 but torch.distributed is not available")
        dist.init_process_group("gloo")
        return dist.get_rank(), world
    return 0, 1


def build_data(args: argparse.Namespace, log) -> dict:
    """Frames, front images and both kinds of estimates, train and held-out, identical on every rank."""
    width, height = args.front_size
    cam = front_camera(width, height)
    out: dict = {"front_ms_per_frame": 0.0}
    rendered = 0
    start_all = time.perf_counter()
    for split, episodes, seed in (
        ("train", args.train_episodes, args.seed),
        ("val", args.val_episodes, args.seed + 1),
    ):
        frames = generate_episodes(seed, episodes, args.frames_per_episode)
        start = time.perf_counter()
        front = np.stack(
            [render_front(f.boxes, f.heights, f.classes, f.ego_canonical, width, height) for f in frames]
        )
        out["front_ms_per_frame"] += (time.perf_counter() - start) * 1e3
        rendered += len(frames)
        rng = np.random.default_rng(seed + 1000)
        gt = [estimate(f.boxes, f.heights, f.classes, cam, width, EXACT, rng) for f in frames]
        noise = NOISY.scale(args.noise_scale)
        noisy = [estimate(f.boxes, f.heights, f.classes, cam, width, noise, rng) for f in frames]
        out[split] = {"frames": frames, "front": front, "gt": gt, "noisy": noisy}
    out["front_ms_per_frame"] /= max(rendered, 1)
    log(
        f"data: {len(out['train']['frames'])} train and {len(out['val']['frames'])} held-out frames, "
        f"front {width}x{height}, built in {time.perf_counter() - start_all:.1f} s"
    )
    return out


def _loader(dataset, spec, args, sampler=None, shuffle=False, seed=0):
    return make_loader(
        dataset,
        spec,
        args.batch_size,
        args.num_workers,
        sampler=sampler,
        shuffle=shuffle,
        seed=seed,
        # Under torchrun the process group's gloo threads already run: a worker forked from
        # this process could inherit a lock one of them holds. forkserver forks the workers
        # from a clean server process instead.
        multiprocessing_context="forkserver" if _distributed() else None,
    )


def _distributed() -> bool:
    return int(os.environ.get("WORLD_SIZE", "1")) > 1


def _inputs(batch: dict, variant: Variant):
    front = batch["front"] if variant.front else None
    mpv = batch["plan_view"] if variant.mpv else None
    return front, mpv


def train_variant(variant: Variant, data: dict, args, rank: int, world: int, log) -> dict:
    """Train one variant; returns its held-out perplexity and timings."""
    spec = mpv_spec(variant.view, args.mpv_size, args.mpv_range)
    train = DrivingFrames(data["train"]["frames"], data["train"][variant.estimates], data["train"]["front"])
    val = DrivingFrames(data["val"]["frames"], data["val"][variant.estimates], data["val"]["front"])
    torch.manual_seed(args.seed)  # the same initial weights on every rank
    model: torch.nn.Module = Policy(variant.front, variant.mpv, spec.num_channels, args.width)
    if world > 1:
        model = DistributedDataParallel(model)
    opt = torch.optim.Adam(model.parameters(), lr=args.lr)
    sampler = DistributedSampler(train, world, rank, shuffle=True, seed=args.seed) if world > 1 else None
    loader = _loader(train, spec, args, sampler=sampler, shuffle=True, seed=args.seed)
    step_s, wait_s, batches = 0.0, 0.0, 0
    start = time.perf_counter()
    for epoch in range(args.epochs):
        if sampler is not None:
            sampler.set_epoch(epoch)
        model.train()
        total, count = 0.0, 0
        t_wait = time.perf_counter()
        for batch in loader:
            t0 = time.perf_counter()
            wait_s += t0 - t_wait
            logits = model(*_inputs(batch, variant))
            loss = torch.nn.functional.cross_entropy(logits, batch["action"])
            opt.zero_grad()
            loss.backward()
            opt.step()
            step_s += time.perf_counter() - t0
            batches += 1
            total += loss.item() * len(batch["action"])
            count += len(batch["action"])
            t_wait = time.perf_counter()
        log(f"  epoch {epoch + 1}/{args.epochs}: train loss {total / max(count, 1):.3f}")
    train_s = time.perf_counter() - start
    render_s = loader.render_seconds  # on the loader's render thread, overlapping the steps

    # Held-out: rank r scores frames r, r + world, ... (no padding), then the sums are all-reduced.
    shard = Subset(val, range(rank, len(val), world))
    model.eval()
    logits_all, targets_all = [], []
    with torch.no_grad():
        for batch in _loader(shard, spec, args):
            logits_all.append(model(*_inputs(batch, variant)).double().numpy())
            targets_all.append(batch["action"].numpy())
    n = sum(len(t) for t in targets_all)
    nll_sum = metrics.perplexity(np.concatenate(logits_all), np.concatenate(targets_all)) * n if n else 0.0
    sums = torch.tensor([nll_sum, float(n), render_s, step_s, wait_s, float(batches)], dtype=torch.float64)
    if world > 1:
        dist.all_reduce(sums)
    nll_sum, n, render_s, step_s, wait_s, batches = sums.tolist()
    return {
        "perplexity": nll_sum / n,
        "render_ms": 1e3 * render_s / max(batches, 1),
        "step_ms": 1e3 * step_s / max(batches, 1),
        "wait_ms": 1e3 * wait_s / max(batches, 1),
        "train_s": train_s,
    }


def markdown_table(rows: list[tuple[Variant, dict]], prior: float, held_out: int) -> str:
    """The ablation table, markdown."""
    lines = [
        "| policy | front view | MPV | estimates | held-out perplexity (nats) |",
        "| --- | :-: | :-: | :-: | --: |",
    ]
    for v, r in rows:
        lines.append(
            f"| {v.name} | {'✓' if v.front else ''} | {v.view if v.mpv else ''} | "
            f"{v.estimates if v.mpv else ''} | {r['perplexity']:.3f} |"
        )
    lines.append(f"| uniform over the 9 actions | | | | {math.log(NUM_ACTIONS):.3f} |")
    lines.append(f"| training-set action frequencies | | | | {prior:.3f} |")
    lines.append("")
    lines.append(f"Perplexity on {held_out} held-out frames; ln 9 = {math.log(9):.3f} is a uniform guess.")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> dict:
    """Run the ablation; returns {"table": markdown, "rows": [(name, result dict)], "estimates": metrics}."""
    args = parse_args(argv)
    rank, world = _setup_distributed()
    # One core per process is left to its DataLoader workers and the loader's render thread; two
    # threads fighting over one core
    # (or with other jobs) made steps several times slower here.
    torch.set_num_threads(max(1, (os.cpu_count() or 1) // world - (1 if args.num_workers else 0)))

    def log(msg: str) -> None:
        if rank == 0:
            print(msg, flush=True)

    try:
        log(
            f"planview {pv.__version__}, torch {torch.__version__}, {world} process(es), "
            f"{args.num_workers} workers each"
        )
        data = build_data(args, log)
        est_metrics = score(data["val"]["frames"], data["val"]["noisy"])
        log(
            "noisy estimates (held-out): depth abs_rel {abs_rel:.3f} rmse {rmse:.2f} m a1 {a1:.3f}, "
            "orientation score {os:.3f}, dimension score {dim:.3f}, "
            "detected {detected:.2f} of all objects".format(**est_metrics)
        )
        train_actions = np.array([f.action for f in data["train"]["frames"]])
        val_actions = np.array([f.action for f in data["val"]["frames"]])
        freq = (np.bincount(train_actions, minlength=NUM_ACTIONS) + 1.0) / (len(train_actions) + NUM_ACTIONS)
        prior = metrics.perplexity(np.tile(np.log(freq), (len(val_actions), 1)), val_actions)
        log(
            "actions (train): "
            + ", ".join(f"{a} {c}" for a, c in zip(ACTIONS, np.bincount(train_actions, minlength=9)))
        )

        chosen = (
            VARIANTS if args.variants == "all" else [VARIANTS[int(i) - 1] for i in args.variants.split(",")]
        )
        rows = []
        for v in chosen:
            log(f"{v.name}:")
            r = train_variant(v, data, args, rank, world, log)
            log(
                f"  held-out perplexity {r['perplexity']:.3f} nats; per batch: "
                f"MPV render + collate {r['render_ms']:.2f} ms (render thread), "
                f"model step {r['step_ms']:.1f} ms, waiting for data {r['wait_ms']:.1f} ms; "
                f"training {r['train_s']:.0f} s"
            )
            rows.append((v, r))
        table = markdown_table(rows, prior, len(val_actions))
        render_ms = float(np.mean([r["render_ms"] for _, r in rows]))
        step_ms = float(np.mean([r["step_ms"] for _, r in rows]))
        wait_ms = float(np.mean([r["wait_ms"] for _, r in rows]))
        timing = (
            f"per batch of {args.batch_size}: MPV render + collate {render_ms:.2f} ms "
            f"(on the loader's render thread, during the steps), model step {step_ms:.1f} ms, "
            f"the trainer waiting for data {wait_ms:.1f} ms; "
            f"front view {data['front_ms_per_frame']:.2f} ms per frame, rendered once"
        )
        log("")
        log(table)
        log("")
        log(timing)
        if rank == 0 and args.out:
            with open(args.out, "w") as fh:
                fh.write(table + "\n\n" + timing + "\n")
        print(f"rank {rank} of {world}: done", flush=True)
        return {
            "table": table,
            "rows": [(v.name, r) for v, r in rows],
            "estimates": est_metrics,
            "timing": timing,
        }
    finally:
        if world > 1 and dist.is_initialized():
            dist.barrier()
            dist.destroy_process_group()


if __name__ == "__main__":
    main(sys.argv[1:])
