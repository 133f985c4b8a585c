"""The ``planview`` command line: ``planview demo --out plan.png``, ``--cmakedir``, ``--includedir``."""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from . import _core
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


def colorize(img: np.ndarray, colours: np.ndarray = DEMO_COLOURS) -> np.ndarray:
    """(C, H, W) channels to an (H, W, 3) uint8 picture: class c painted colours[c] on a dark ground,
    later channels on top."""
    rgb = np.full(img.shape[1:] + (3,), 24, np.uint8)
    for c in range(img.shape[0]):
        rgb[img[c] > 0] = colours[c % len(colours)]
    return rgb


def _demo(args: argparse.Namespace) -> int:
    boxes, classes = demo_scene()
    grid = _core.PlanGrid()
    t0 = time.perf_counter()
    img = _core.render(boxes, classes, grid, len(DEMO_CLASSES))
    elapsed = time.perf_counter() - t0
    write_png(args.out, colorize(img))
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


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``planview`` and ``python -m planview``."""
    parser = argparse.ArgumentParser(prog="planview", description="Monocular plan views.")
    parser.add_argument("--version", action="version", version=f"planview {_core.__version__}")
    parser.add_argument("--cmakedir", action="store_true", help="print the CMake package directory and exit")
    parser.add_argument("--includedir", action="store_true", help="print the C++ include directory and exit")
    sub = parser.add_subparsers(dest="command")
    demo = sub.add_parser("demo", help="render a built-in street scene to a PNG")
    demo.add_argument("--out", default="plan.png", help="output PNG path (default plan.png)")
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
    parser.print_help()
    return 2
