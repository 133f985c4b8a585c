"""The ``planview`` command line: ``planview demo --out plan.png``, ``planview render LABEL.txt`` or
``planview render LABEL_DIR --out OUT_DIR`` (KITTI label_2 files to plan-view PNGs), ``--cmakedir``,
``--includedir``."""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import _core, kitti, pictures
from ._paths import cmake_dir, include_dir
from ._png import write_png

#: The demo's class channels and their colours (the paper's figure style).
DEMO_CLASSES = ("vehicle", "pedestrian", "ego")
DEMO_COLOURS = np.array([[40, 200, 60], [60, 110, 255], [230, 40, 40]], np.uint8)


def demo_scene() -> tuple[np.ndarray, np.ndarray]:
    """A fixed street scene built the paper's way, from monocular detections.

    A 640 px wide camera with a 60 degree field of view sees vehicles and
    pedestrians at given image columns, depths and local yaws; compose_yaw and
    plan_position place them in the plan view. The ego's own box is class 2.
    Returns boxes (N, 5) and classes (N,).
    """
    cam = _core.Camera.from_fov(640, 60.0, height=352)
    rng = np.random.default_rng(7)
    # Two lanes of traffic ahead, one oncoming, parked cars on the right.
    depth = np.array([8.0, 15.0, 24.0, 36.0, 50.0, 12.0, 28.0, 44.0, 10.0, 20.0, 31.0, 58.0])
    lateral = np.array([-1.8, 1.7, -1.9, 1.6, -1.7, -5.3, -5.1, -5.4, 6.5, 6.6, 6.4, 1.8])
    heading = np.array([0.0, 0.05, -0.03, 0.0, 0.02, np.pi, np.pi + 0.04, np.pi, 0.0, 0.0, 0.1, 0.0])
    u = cam.image_column(lateral, depth)
    theta_l = _core.local_yaw(heading, u - cam.cx, cam.f)
    vehicles = _core.boxes_from_detections(cam, u, depth, theta_l, 4.5, 1.9)
    # Pedestrians on both sidewalks and one crossing.
    pd = rng.uniform(6.0, 60.0, 14)
    px = np.where(rng.random(14) < 0.5, -8.5, 9.0) + rng.normal(0.0, 0.4, 14)
    px[0], pd[0] = 0.5, 18.0
    pu = cam.image_column(px, pd)
    pedestrians = _core.boxes_from_detections(cam, pu, pd, rng.uniform(0, 2 * np.pi, 14), 0.6, 0.6)
    ego = np.array([[0.0, 2.25, 0.0, 4.5, 1.9]])
    boxes = np.concatenate([vehicles, pedestrians, ego])
    classes = np.concatenate([np.zeros(len(vehicles)), np.ones(len(pedestrians)), [2]]).astype(np.int32)
    return boxes, classes


def _demo(args: argparse.Namespace) -> int:
    boxes, classes = demo_scene()
    grid = _core.PlanGrid()
    t0 = time.perf_counter()
    img = _core.render(boxes, classes, grid, len(DEMO_CLASSES))
    elapsed = time.perf_counter() - t0
    write_png(args.out, pictures.colorize(img, DEMO_COLOURS))
    counts = {name: int((classes == i).sum()) for i, name in enumerate(DEMO_CLASSES)}
    h, w = grid.size
    print(
        f"planview {_core.__version__}: rendered {len(boxes)} boxes "
        f"({', '.join(f'{n} {k}' for k, n in counts.items())}) into {len(DEMO_CLASSES)} x {h} x {w} "
        f"over X {grid.x_range}, Y {grid.y_range} m in {elapsed * 1e3:.2f} ms"
    )
    for i, name in enumerate(DEMO_CLASSES):
        print(f"  channel {i} {name:<10} {int(img[i].sum()):6d} pixels set")
    print(f"wrote {args.out}")
    return 0


# --- planview render ----------------------------------------------------------------------------

#: The channels of ``planview render``: KITTI's classes through kitti.DEFAULT_CLASS_MAP, and the ego.
RENDER_CLASSES = ("vehicle", "pedestrian", "ego")
#: The ego's own box (x, y, yaw, length, width), drawn into the last channel as in the demo.
EGO_BOX = (0.0, 2.25, 0.0, 4.5, 1.9)


class _RenderError(Exception):
    """A problem with one input or output file; the message names it (and the line)."""


@dataclass
class _Frame:
    label: Path
    out: Path
    boxes: np.ndarray | None = None
    classes: np.ndarray | None = None


def _calib_for(label: Path, calib: Path | None) -> Path | None:
    """The calib file of a label file: --calib itself, --calib/<name> for a directory, or KITTI's layout
    (<label>/../../calib/<name>) when that exists."""
    if calib is not None:
        return calib / label.name if calib.is_dir() else calib
    sibling = label.parent.parent / "calib" / label.name
    return sibling if sibling.is_file() else None


def _load(frame: _Frame, calib: Path | None, method: str) -> _Frame:
    """Reads and converts one frame; _RenderError names the file (and line) of any problem."""
    calib_path = _calib_for(frame.label, calib)
    try:
        labels = kitti.read_labels(frame.label)
        camera = None
        if method == "monocular":
            if calib_path is None:
                raise _RenderError(f"{frame.label}: the monocular method needs a calib file (--calib)")
            camera = kitti.read_calib(calib_path).camera
        boxes, classes, _ = kitti.to_boxes(labels, camera, method)
    except OSError as e:
        raise _RenderError(f"{e.filename or frame.label}: cannot read: {e.strerror or e}") from None
    except ValueError as e:
        msg = str(e)  # read_labels and read_calib start with "<file>:<line>: "; to_boxes names the line
        if not msg.startswith((str(frame.label), str(calib_path))):
            msg = f"{frame.label}: {msg}"
        raise _RenderError(msg) from None
    ego = len(RENDER_CLASSES) - 1
    frame.boxes = np.concatenate([boxes, [EGO_BOX]])
    frame.classes = np.concatenate([classes, [ego]]).astype(np.int32)
    return frame


def _draw(frame: _Frame, grid: _core.PlanGrid) -> _Frame:
    img = _core.render(frame.boxes, frame.classes, grid, len(RENDER_CLASSES))
    try:
        pictures.save_png(frame.out, pictures.colorize(img))
    except OSError as e:
        raise _RenderError(f"{frame.out}: cannot write: {e.strerror or e}") from None
    return frame


class _Progress:
    """tqdm when it is installed, else a plain "k/n" line on stderr about every 5 %."""

    def __init__(self, total: int, desc: str):
        self.total, self.done, self.desc = total, 0, desc
        try:
            from tqdm import tqdm
        except ImportError:
            self.bar = None
        else:
            self.bar = tqdm(total=total, desc=desc, unit="frame", file=sys.stderr)

    def update(self) -> None:
        self.done += 1
        if self.bar is not None:
            self.bar.update(1)
        elif self.done == self.total or self.done % max(1, self.total // 20) == 0:
            print(f"{self.desc}: {self.done}/{self.total} frames", file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _run_parallel(fn, items, jobs: int, progress: _Progress | None):
    """fn over items on a thread pool (the renderer releases the GIL); returns (results, error messages),
    results in input order with None where fn failed."""
    results, errors = [None] * len(items), []
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(fn, it) for it in items]
        for k, fut in enumerate(futures):
            try:
                results[k] = fut.result()
            except _RenderError as e:
                errors.append(str(e))
            if progress is not None:
                progress.update()
    return results, errors


def _render_grid(args: argparse.Namespace) -> _core.PlanGrid | None:
    """The grid of --view: the paper's for travel; for north the same size centred on the ego and
    turned by --heading (degrees counter-clockwise from north). None after printing a usage error."""
    if args.view == "travel":
        if args.heading is not None:
            print("planview render: --heading is only used with --view north", file=sys.stderr)
            return None
        return _core.PlanGrid()
    if args.heading is None:
        print(
            "planview render: --view north needs --heading DEG (the ego's heading, degrees "
            "counter-clockwise from north; a compass bearing b is --heading -b)",
            file=sys.stderr,
        )
        return None
    if not math.isfinite(args.heading):
        print(
            f"planview render: --heading must be a finite number of degrees, got {args.heading}",
            file=sys.stderr,
        )
        return None
    return _core.PlanGrid(
        x_range=(-32.0, 32.0), y_range=(-32.0, 32.0), ego_heading=math.radians(args.heading)
    )


def _render(args: argparse.Namespace) -> int:
    src = Path(args.path)
    grid = _render_grid(args)
    if grid is None:
        return 2
    calib = Path(args.calib) if args.calib else None
    if calib is not None and not calib.exists():
        print(f"planview render: {calib}: no such calib file or directory", file=sys.stderr)
        return 1
    if src.is_dir():
        if args.out is None:
            print("planview render: a directory of labels needs --out OUT_DIR", file=sys.stderr)
            return 2
        out_dir = Path(args.out)
        labels = sorted(p for p in src.glob("*.txt") if p.is_file())
        if not labels:
            print(f"planview render: {src}: no *.txt label files", file=sys.stderr)
            return 1
        frames = [_Frame(p, out_dir / (p.stem + ".png")) for p in labels]
    else:
        out_dir = None
        frames = [_Frame(src, Path(args.out or "plan.png"))]
    jobs = args.jobs or min(32, os.cpu_count() or 1)
    t0 = time.perf_counter()
    # Read every frame first: a malformed file stops the run before any PNG is written.
    loaded, errors = _run_parallel(lambda f: _load(f, calib, args.method), frames, jobs, None)
    if errors:
        for msg in errors:
            print(f"planview render: {msg}", file=sys.stderr)
        print(
            f"planview render: {len(errors)} of {len(frames)} files failed; nothing written", file=sys.stderr
        )
        return 1
    if out_dir is not None:
        try:
            out_dir.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            print(f"planview render: {out_dir}: cannot create: {e.strerror or e}", file=sys.stderr)
            return 1
    progress = _Progress(len(frames), "planview render") if out_dir is not None else None
    try:
        _, errors = _run_parallel(lambda f: _draw(f, grid), loaded, jobs, progress)
    finally:
        if progress is not None:
            progress.close()
    elapsed = time.perf_counter() - t0
    for msg in errors:
        print(f"planview render: {msg}", file=sys.stderr)
    counts = {name: 0 for name in RENDER_CLASSES[:-1]}
    for f in loaded:
        for i, name in enumerate(RENDER_CLASSES[:-1]):
            counts[name] += int((f.classes == i).sum())
    written = len(frames) - len(errors)
    per_class = ", ".join(f"{n} {k}" for k, n in counts.items())
    print(
        f"planview {_core.__version__}: {written} frame{'' if written == 1 else 's'}, "
        f"{sum(counts.values())} objects ({per_class}) "
        f"by the {args.method} method"
        + (f", north up (heading {args.heading:g} deg)" if args.view == "north" else "")
        + f" in {elapsed:.2f} s"
    )
    if errors:
        return 1
    print(f"wrote {out_dir if out_dir is not None else frames[0].out}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``planview`` and ``python -m planview``."""
    parser = argparse.ArgumentParser(prog="planview", description="Monocular plan views.")
    parser.add_argument("--version", action="version", version=f"planview {_core.__version__}")
    parser.add_argument("--cmakedir", action="store_true", help="print the CMake package directory and exit")
    parser.add_argument("--includedir", action="store_true", help="print the C++ include directory and exit")
    sub = parser.add_subparsers(dest="command")
    demo = sub.add_parser("demo", help="render a built-in street scene to a PNG")
    demo.add_argument("--out", default="plan.png", help="output PNG path (default plan.png)")
    render = sub.add_parser(
        "render",
        help="render KITTI label_2 files to plan-view PNGs",
        description="Render a KITTI label_2 file (or every *.txt in a directory, in parallel) to "
        "plan-view PNGs: vehicles green, pedestrians blue, the ego red, on the paper's 512 x 512 grid "
        "over 64 m x 64 m.",
    )
    render.add_argument("path", help="a label file, or a directory of them")
    render.add_argument(
        "--calib",
        help="calib file, or a directory of calib files named like the labels (default: KITTI's layout, "
        "LABEL/../../calib/NAME, when it exists); needed by --method monocular",
    )
    render.add_argument(
        "--method",
        choices=("3d", "monocular"),
        default="3d",
        help="3d: from the 3D labels; monocular: the paper's path from the 2D box, depth and alpha",
    )
    render.add_argument(
        "--out", help="output PNG (default plan.png), or the output directory for a directory"
    )
    render.add_argument(
        "--jobs", type=int, default=0, help="worker threads (default: the CPU count, at most 32)"
    )
    render.add_argument(
        "--view",
        choices=("travel", "north"),
        default="travel",
        help="travel: the direction of travel up, the ego at the bottom centre (default); north: north "
        "up, the ego at the centre of a 64 m x 64 m grid, turned by --heading",
    )
    render.add_argument(
        "--heading",
        type=float,
        metavar="DEG",
        help="the ego's heading for --view north (required there): degrees counter-clockwise from "
        "north, like a box yaw (a compass bearing b, clockwise, is --heading -b); the same for every frame",
    )
    args = parser.parse_args(argv)
    if args.cmakedir:
        print(cmake_dir())
        return 0
    if args.includedir:
        print(include_dir())
        return 0
    if args.command == "demo":
        try:
            return _demo(args)
        except OSError as e:
            print(f"planview demo: cannot write {args.out}: {e}", file=sys.stderr)
            return 1
    if args.command == "render":
        return _render(args)
    parser.print_help()
    return 2
