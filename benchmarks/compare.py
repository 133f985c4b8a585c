"""Side-by-side rasterization benchmark: planview against the idioms people use today.

    python benchmarks/compare.py                 # full run, writes benchmarks/results.md and results.png
    python benchmarks/compare.py --quick         # smoke run (CI): a few repetitions, nothing asserted

Every method starts from the same (N, 5) box array (x, y, yaw, length, width) and class ids
and ends with filled (C, H, W) channels in a reused output buffer; every call renders the next of 16
scenes of different random boxes (as a data loader would), the same sequence for every method.
Methods run interleaved,
round by round, so machine noise hits all of them alike; the table reports medians and
ratios within this one run. Scenes:

  paper  512 x 512 px over 64 m x 64 m, 30 vehicles (4.5 x 1.9 m) + 20 pedestrians (0.6 x 0.6 m),
         centres uniform over the grid, yaw uniform in [0, 2 pi); uint8 and float32 output
  dense  1024 x 1024 px over 64 m x 64 m, 4 classes, 200 boxes of mixed sizes
  large  4096 x 4096 px, 1 class, 64 boxes each covering about 1% of the grid
  batch  the paper scene, 64 frames of different boxes, into one (64, 2, 512, 512) array
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import planview as pv

DEFAULT_BACKEND = pv.simd_backend()  # before any set_simd_backend below

HERE = Path(__file__).resolve().parent


# --- scenes -------------------------------------------------------------------------------------


def _boxes(rng, grid: pv.PlanGrid, count: int, length: float, width: float) -> np.ndarray:
    (x0, x1), (y0, y1) = grid.x_range, grid.y_range
    return np.column_stack(
        [
            rng.uniform(x0, x1, count),
            rng.uniform(y0, y1, count),
            rng.uniform(0, 2 * np.pi, count),
            np.full(count, length),
            np.full(count, width),
        ]
    )


def scene(name: str, seed: int = 0):
    """(boxes, classes, grid, num_classes) of a reference scene."""
    rng = np.random.default_rng(seed)
    if name == "paper":
        grid = pv.PlanGrid()
        parts = [(30, 4.5, 1.9, 0), (20, 0.6, 0.6, 1)]
        num_classes = 2
    elif name == "dense":
        grid = pv.PlanGrid(size=(1024, 1024))
        parts = [(80, 4.5, 1.9, 0), (60, 0.6, 0.6, 1), (40, 1.8, 0.7, 2), (20, 12.0, 2.6, 3)]
        num_classes = 4
    elif name == "large":
        grid = pv.PlanGrid(size=(4096, 4096))
        parts = [(64, 6.4, 6.4, 0)]  # 6.4 m x 6.4 m = 1% of 64 m x 64 m
        num_classes = 1
    else:
        raise ValueError(name)
    boxes = np.concatenate([_boxes(rng, grid, n, ln, wd) for n, ln, wd, _ in parts])
    classes = np.concatenate([np.full(n, c, np.int64) for n, _, _, c in parts])
    return boxes, classes, grid, num_classes


# --- methods ------------------------------------------------------------------------------------


def corners_px(boxes: np.ndarray, grid: pv.PlanGrid) -> np.ndarray:
    """Box corners in continuous (col, row) pixel coordinates, computed in numpy (the idiom)."""
    x, y, yaw, ln, wd = boxes.T
    c, s = np.cos(yaw), np.sin(yaw)
    a = np.array([1, -1, -1, 1]) * wd[:, None] / 2
    b = np.array([1, 1, -1, -1]) * ln[:, None] / 2
    px = x[:, None] + c[:, None] * a - s[:, None] * b
    py = y[:, None] + s[:, None] * a + c[:, None] * b
    m = grid.raster_from_plan
    return np.stack([m[0, 0] * px + m[0, 2], m[1, 1] * py + m[1, 2]], axis=-1)


FRAMES = 16  # scenes cycled through per method (different boxes every call, as in a data loader)


def make_methods(frames, grid, num_classes, dtype, peers=True, coverage=False):
    """(name -> zero-argument callable, name -> callable for frames[0] only, out).

    Each call of a method renders the next of frames ((boxes, classes) pairs), cycling, into
    one reused buffer out: a data loader never renders the same boxes twice, and a benchmark
    that does lets the CPU's branch predictor learn the frame."""
    h, w = grid.size
    out = np.zeros((num_classes, h, w), dtype)
    per_frame = [_frame_methods(b, c, grid, num_classes, out, peers, coverage) for b, c in frames]

    def cycling(name):
        calls = [m[name] for m in per_frame]
        state = {"k": 0}

        def call():
            k = state["k"]
            state["k"] = (k + 1) % len(calls)
            calls[k]()

        call.backend = getattr(calls[0], "backend", None)
        return call

    return {name: cycling(name) for name in per_frame[0]}, per_frame[0], out


def _frame_methods(boxes, classes, grid, num_classes, out, peers, coverage):
    """name -> zero-argument callable rendering this one scene into out."""
    h, w = grid.size
    methods = {}
    methods["floor: out.fill(0)"] = lambda: out.fill(0)
    for backend in pv.simd_backends():

        def run():
            pv.render(boxes, classes, grid, num_classes, out=out)

        run.backend = backend  # selected by measure() and agreement(), outside the timed calls
        methods[f"planview ({backend})"] = run
    if coverage:
        methods = {k: v for k, v in methods.items() if k.startswith("floor")}

        def binary():
            pv.render(boxes, classes, grid, num_classes, out=out)

        binary.backend = DEFAULT_BACKEND

        methods[f"planview binary (same dtype, {DEFAULT_BACKEND})"] = binary
        for backend in pv.simd_backends():

            def run_cov():
                pv.render(boxes, classes, grid, num_classes, out=out, mode="coverage")

            run_cov.backend = backend

            methods[f"planview coverage ({backend})"] = run_cov
        try:
            import cv2

            if out.dtype == np.uint8:

                def cv_aa_per_box():
                    pts = np.round(corners_px(boxes, grid) * 256).astype(np.int32)
                    out.fill(0)
                    for i in range(len(boxes)):
                        cv2.fillPoly(out[classes[i]], [pts[i]], 255, lineType=cv2.LINE_AA, shift=8)

                methods["cv2.fillPoly LINE_AA per box"] = cv_aa_per_box
        except ImportError:
            pass
        return methods
    if not peers:
        return methods
    try:
        import cv2

        def cv_per_box():
            pts = np.round(corners_px(boxes, grid) * 256).astype(np.int32)
            out.fill(0)
            for i in range(len(boxes)):
                cv2.fillPoly(out[classes[i]], [pts[i]], 1, lineType=cv2.LINE_8, shift=8)

        def cv_per_class():
            pts = np.round(corners_px(boxes, grid) * 256).astype(np.int32)
            out.fill(0)
            for c in range(num_classes):
                cv2.fillPoly(out[c], list(pts[classes == c]), 1, lineType=cv2.LINE_8, shift=8)

        methods["cv2.fillPoly per box"] = cv_per_box
        methods["cv2.fillPoly per class"] = cv_per_class
    except ImportError:
        print("opencv-python-headless not installed: skipping the OpenCV idioms", file=sys.stderr)
    try:
        from PIL import Image, ImageDraw

        def pillow():
            pts = corners_px(boxes, grid)
            images = [Image.new("L", (w, h), 0) for _ in range(num_classes)]
            draws = [ImageDraw.Draw(im) for im in images]
            for i in range(len(boxes)):
                draws[classes[i]].polygon([tuple(p) for p in pts[i]], fill=1)
            for c in range(num_classes):
                out[c] = np.asarray(images[c])

        methods["PIL ImageDraw.polygon"] = pillow
    except ImportError:
        print("pillow not installed: skipping", file=sys.stderr)
    try:
        from skimage.draw import polygon as sk_polygon

        def skimage():
            pts = corners_px(boxes, grid)
            out.fill(0)
            for i in range(len(boxes)):
                rr, cc = sk_polygon(pts[i, :, 1], pts[i, :, 0], shape=(h, w))
                out[classes[i], rr, cc] = 1

        methods["skimage.draw.polygon"] = skimage
    except ImportError:
        print("scikit-image not installed: skipping", file=sys.stderr)

    def half_planes(xp, window_mask):
        """Per-box bounding-window half-plane test, written with array module xp (numpy or torch)."""
        x, y, yaw, ln, wd = boxes.T
        c, s = np.cos(yaw), np.sin(yaw)
        ext_x = np.abs(c) * wd / 2 + np.abs(s) * ln / 2
        ext_y = np.abs(s) * wd / 2 + np.abs(c) * ln / 2
        (x0, x1), (y0, y1) = grid.x_range, grid.y_range
        sx, sy = (x1 - x0) / w, (y1 - y0) / h
        c0 = np.clip(np.floor((x - ext_x - x0) / sx), 0, w).astype(int)
        c1 = np.clip(np.ceil((x + ext_x - x0) / sx) + 1, 0, w).astype(int)
        r0 = np.clip(np.floor((y1 - y - ext_y) / sy), 0, h).astype(int)
        r1 = np.clip(np.ceil((y1 - y + ext_y) / sy) + 1, 0, h).astype(int)
        for i in range(len(boxes)):
            if c0[i] >= c1[i] or r0[i] >= r1[i]:
                continue
            window_mask(
                i,
                r0[i],
                r1[i],
                c0[i],
                c1[i],
                x0 + (np.arange(c0[i], c1[i]) + 0.5) * sx,
                y1 - (np.arange(r0[i], r1[i]) + 0.5) * sy,
                c[i],
                s[i],
            )

    def numpy_half_plane():
        out.fill(0)
        x, y, _, ln, wd = boxes.T

        def mask(i, r0, r1, c0, c1, px, py, ci, si):
            dx = px[None, :] - x[i]
            dy = py[:, None] - y[i]
            inside = (np.abs(ci * dx + si * dy) <= wd[i] / 2) & (np.abs(-si * dx + ci * dy) <= ln[i] / 2)
            out[classes[i], r0:r1, c0:c1][inside] = 1

        half_planes(np, mask)

    methods["numpy half-plane"] = numpy_half_plane
    try:
        import torch

        tout = torch.from_numpy(out)

        def torch_half_plane():
            tout.zero_()
            x, y, _, ln, wd = boxes.T

            def mask(i, r0, r1, c0, c1, px, py, ci, si):
                dx = torch.from_numpy(px)[None, :] - x[i]
                dy = torch.from_numpy(py)[:, None] - y[i]
                inside = ((ci * dx + si * dy).abs() <= wd[i] / 2) & ((-si * dx + ci * dy).abs() <= ln[i] / 2)
                view = tout[classes[i], r0:r1, c0:c1]
                view.masked_fill_(inside, 1)

            half_planes(torch, mask)

        methods["torch half-plane"] = torch_half_plane
    except ImportError:
        print("torch not installed: skipping", file=sys.stderr)
    return methods


# --- timing -------------------------------------------------------------------------------------


def _select_backend(f) -> None:
    """Switch to the SIMD kernel a planview method runs (its .backend), untimed."""
    backend = getattr(f, "backend", None)
    if backend is not None:
        pv.set_simd_backend(backend)


def measure(methods: dict, rounds: int, inner: int) -> dict:
    """Median seconds per call of each method, interleaved round by round."""
    samples = {name: [] for name in methods}
    for f in methods.values():  # warm-up
        _select_backend(f)
        f()
    for _ in range(rounds):
        for name, f in methods.items():
            _select_backend(f)
            t0 = time.perf_counter()
            for _ in range(inner):
                f()
            samples[name].append((time.perf_counter() - t0) / inner)
    return {name: statistics.median(v) for name, v in samples.items()}


def agreement(boxes, classes, grid, num_classes, methods, out, coverage=False) -> dict:
    """How far each method's picture is from planview's: the fraction of pixels that agree (binary
    tables), or 1 - the mean absolute difference from planview's exact coverage in [0, 1] (coverage
    tables; uint8 outputs of 255-scaled methods are divided by 255)."""
    pv.set_simd_backend("scalar")
    if coverage:
        ref = pv.render(boxes, classes, grid, num_classes, dtype=np.float64, mode="coverage")
    else:
        ref = pv.render(boxes, classes, grid, num_classes, dtype=out.dtype).astype(bool)
    result = {}
    for name, f in methods.items():
        if name.startswith("floor"):
            continue
        _select_backend(f)
        f()
        if coverage:
            scale = 255.0 if out.dtype == np.uint8 and "binary" not in name else 1.0
            result[name] = float(1.0 - np.abs(out.astype(np.float64) / scale - ref).mean())
        else:
            result[name] = float((out.astype(bool) == ref).mean())
    return result


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def table(title: str, times: dict, nbytes: int, agree: dict | None = None) -> str:
    floor = next(v for k, v in times.items() if k.startswith("floor"))
    best = min(v for k, v in times.items() if k.startswith("planview"))
    rows = [
        f"### {title}",
        "",
        "| method | µs/frame | × floor | × planview (best) | output GB/s | agrees with planview |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for name, t in sorted(times.items(), key=lambda kv: kv[1]):
        a = "" if agree is None or name not in agree else f"{100 * agree[name]:.3f}%"
        rows.append(
            f"| {name} | {t * 1e6:.1f} | {t / floor:.2f} | {t / best:.2f} | {nbytes / t / 1e9:.1f} | {a} |"
        )
    return "\n".join(rows) + "\n"


def batch_table(rounds: int, inner: int) -> tuple[str, dict]:
    rng = np.random.default_rng(11)
    frames = [scene("paper", seed=int(s)) for s in rng.integers(0, 2**31, 64)]
    boxes = np.concatenate([f[0] for f in frames])
    classes = np.concatenate([f[1] for f in frames])
    frame_index = np.repeat(np.arange(64), [len(f[0]) for f in frames])
    grid = pv.PlanGrid()
    out = np.zeros((64, 2, 512, 512), np.uint8)
    pv.set_simd_backend(pv.simd_backends()[-1])
    cores = os.cpu_count() or 1
    methods = {
        "floor: out.fill(0)": lambda: out.fill(0),
        "render_batch threads=1": lambda: pv.render_batch(
            boxes, classes, frame_index, 64, grid, 2, out=out, threads=1
        ),
        f"render_batch threads={cores} (all cores)": lambda: pv.render_batch(
            boxes, classes, frame_index, 64, grid, 2, out=out, threads=0
        ),
    }

    empty = np.zeros((0, 5))
    no_ids = np.zeros(0, np.int64)
    methods["zeroing only, threads=1 (render_batch, no boxes)"] = lambda: pv.render_batch(
        empty, no_ids, no_ids, 64, grid, 2, out=out, threads=1
    )
    methods[f"zeroing only, threads={cores} (render_batch, no boxes)"] = lambda: pv.render_batch(
        empty, no_ids, no_ids, 64, grid, 2, out=out, threads=0
    )

    def per_frame_loop():
        for f in range(64):
            pv.render(frames[f][0], frames[f][1], grid, 2, out=out[f])

    methods["pv.render per frame (Python loop)"] = per_frame_loop
    times = measure(methods, rounds, inner)
    one = times["render_batch threads=1"]
    allc = times[f"render_batch threads={cores} (all cores)"]
    text = [
        "### batch: 64 paper-scene frames into (64, 2, 512, 512) uint8",
        "",
        "| method | µs/batch | µs/frame | × threads=1 |",
        "|---|---:|---:|---:|",
    ]
    for name, t in sorted(times.items(), key=lambda kv: kv[1]):
        text.append(f"| {name} | {t * 1e6:.0f} | {t * 1e6 / 64:.1f} | {t / one:.2f} |")
    text.append("")
    z1 = times["zeroing only, threads=1 (render_batch, no boxes)"]
    zn = times[f"zeroing only, threads={cores} (render_batch, no boxes)"]
    text.append(
        f"Speed-up of all {cores} cores over one thread: **{one / allc:.2f}×** "
        f"(zeroing alone, the memory-bandwidth bound: {z1 / zn:.2f}×)."
    )
    return "\n".join(text) + "\n", {"speedup": one / allc}


def diff_table(rounds: int, inner: int) -> str:
    """The differentiable renderer (planview.torch.render) on the paper scene: forward and backward,
    exact coverage (softness 0) and soft edges (softness 0.1 m), float32 boxes."""
    import planview.torch as pvt
    import torch

    boxes_np, classes, grid, num_classes = scene("paper")
    methods = {}
    grad = torch.ones((num_classes, *grid.size), dtype=torch.float32)
    for softness in (0.0, 0.1):
        boxes = torch.tensor(boxes_np, dtype=torch.float32, requires_grad=True)

        def forward(softness=softness, boxes=boxes):
            with torch.no_grad():
                pvt.render(boxes, classes, grid, num_classes, softness=softness)

        def forward_backward(softness=softness, boxes=boxes):
            img = pvt.render(boxes, classes, grid, num_classes, softness=softness)
            img.backward(grad)
            boxes.grad = None

        label = "exact" if softness == 0 else f"soft, {softness} m"
        methods[f"forward ({label})"] = forward
        methods[f"forward + backward ({label})"] = forward_backward
    times = measure(methods, rounds, inner)
    rows = [
        "### differentiable rendering (planview.torch.render), paper scene, float32",
        "",
        "| method | µs/frame | backward / forward |",
        "|---|---:|---:|",
    ]
    for label in ("exact", "soft, 0.1 m"):
        f, fb = times[f"forward ({label})"], times[f"forward + backward ({label})"]
        rows.append(f"| forward ({label}) | {f * 1e6:.0f} | |")
        rows.append(f"| forward + backward ({label}) | {fb * 1e6:.0f} | {(fb - f) / f:.2f} |")
    return "\n".join(rows) + "\n"


def chart(results: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(results)
    fig, axes = plt.subplots(1, len(names), figsize=(5 * len(names), 4.5))
    axes = np.atleast_1d(axes)
    for ax, title in zip(axes, names):
        times = results[title]
        items = sorted(times.items(), key=lambda kv: kv[1])
        colours = [
            "#2a9d3c" if k.startswith("planview") else "#888888" if k.startswith("floor") else "#c0504d"
            for k, _ in items
        ]
        ax.barh([k for k, _ in items], [v * 1e6 for _, v in items], color=colours)
        ax.set_xscale("log")
        ax.set_xlabel("µs per frame (log)")
        ax.set_title(title, fontsize=10)
        ax.invert_yaxis()
        ax.tick_params(axis="y", labelsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=80)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="smoke run: few repetitions, no files unless --out")
    ap.add_argument("--rounds", type=int, default=None)
    ap.add_argument("--out", type=Path, default=None, help="Markdown output (default benchmarks/results.md)")
    ap.add_argument(
        "--scenes",
        default="paper,paper-f32,coverage-f32,coverage-u8,coverage-u8-b2b,dense,large,diff,batch",
        help="comma-separated subset of the scenes",
    )
    args = ap.parse_args(argv)
    rounds = args.rounds or (3 if args.quick else 41)
    out_md = args.out or (None if args.quick else HERE / "results.md")

    header = [
        f"CPU: {cpu_model()} ({os.cpu_count()} logical cores); Python {platform.python_version()}; "
        f"planview {pv.__version__}; numpy {np.__version__}",
        f"Command: `python benchmarks/compare.py` ({rounds} interleaved rounds, medians)",
        "",
    ]
    sections, chart_data = [], {}
    wanted = set(args.scenes.split(","))
    configs = [
        ("paper", "paper, uint8", "paper", np.uint8, 20, True),
        ("paper-f32", "paper, float32", "paper", np.float32, 20, True),
        ("dense", "dense: 1024², 4 classes, 200 boxes, uint8", "dense", np.uint8, 5, True),
        ("large", "large: 4096², 64 boxes of 1% each, uint8", "large", np.uint8, 1, False),
        ("coverage-f32", "paper, exact coverage (anti-aliased), float32", "paper", np.float32, 20, True),
        ("coverage-u8", "paper, exact coverage (anti-aliased), uint8", "paper", np.uint8, 20, True),
        # The same with 200 calls per sample instead of 20: calls that follow one another,
        # as in a loader that renders many frames in a row (the AVX-512 coverage kernels
        # run slower for their first ~10 calls after a few ms of other work; BENCHMARKS.md).
        (
            "coverage-u8-b2b",
            "paper, exact coverage, uint8, 200 calls back to back per sample",
            "paper",
            np.uint8,
            200,
            False,
        ),
    ]
    for key, title, name, dtype, inner, peers in configs:
        if key not in wanted:
            continue
        frames = [scene(name, seed=k)[:2] for k in range(FRAMES)]
        _, _, grid, num_classes = scene(name)
        coverage = key.startswith("coverage")
        methods, first_frame, out = make_methods(
            frames, grid, num_classes, dtype, peers=peers or not args.quick, coverage=coverage
        )
        keep = None
        if key == "coverage-u8-b2b":  # the default backend's binary and coverage modes only
            keep = [
                k
                for k in methods
                if k.startswith(("floor", "planview binary")) or k.endswith(f"({DEFAULT_BACKEND})")
            ]
        if name == "large":  # the per-box peers other than OpenCV take seconds there
            keep = [k for k in methods if not k.startswith(("PIL", "skimage", "numpy", "torch"))]
        if keep is not None:
            methods = {k: methods[k] for k in keep}
            first_frame = {k: first_frame[k] for k in keep}
        inner_n = 1 if args.quick else inner
        times = measure(methods, rounds, inner_n)
        agree = agreement(*frames[0], grid, num_classes, first_frame, out, coverage=coverage)
        sections.append(table(title, times, out.nbytes, agree))
        chart_data[title] = times
        print(sections[-1], flush=True)
    if "diff" in wanted:
        try:
            text = diff_table(rounds if not args.quick else 2, 1 if args.quick else 5)
            sections.append(text)
            print(text, flush=True)
        except ImportError:
            print("torch not installed: skipping the differentiable renderer", file=sys.stderr)
    if "batch" in wanted:
        text, _ = batch_table(rounds if not args.quick else 2, 1)
        sections.append(text)
        print(text, flush=True)
    pv.set_simd_backend(pv.simd_backends()[-1])
    if out_md is not None:
        out_md.write_text("\n".join(header) + "\n" + "\n".join(sections))
        print(f"wrote {out_md}")
        if chart_data:
            try:
                chart(chart_data, out_md.with_suffix(".png"))
                print(f"wrote {out_md.with_suffix('.png')}")
            except ImportError as e:  # matplotlib is optional: the tables are written without it
                print(
                    f"{out_md.with_suffix('.png')} not written: the chart needs matplotlib ({e}); "
                    f"the tables are in {out_md}",
                    file=sys.stderr,
                )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
