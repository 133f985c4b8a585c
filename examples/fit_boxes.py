"""Recover box poses by gradient descent through the differentiable plan view.

A target plan view is rendered from hidden boxes; the fit starts from perturbed boxes and minimizes
the squared image difference with planview.torch.render, from soft edges (softness 0.5 m, which
gives gradient from well outside a box) down to exact coverage (softness 0). Prints the pose
errors before and after.

    python examples/fit_boxes.py [--seed 0] [--steps 150]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
import planview as pv
import planview.torch as pvt
import torch


def scene(rng: np.random.Generator, n: int) -> np.ndarray:
    """n car-sized boxes on a 4 x 3 lattice of cells (no two overlap), random yaw."""
    cells = rng.permutation(12)[:n]
    x = -12.0 + 8.0 * (cells % 4) + rng.uniform(-1, 1, n)
    y = 6.0 + 10.0 * (cells // 4) + rng.uniform(-1, 1, n)
    yaw = rng.uniform(0, 2 * math.pi, n)
    length = rng.uniform(3.8, 4.8, n)
    width = rng.uniform(1.6, 2.0, n)
    return np.stack([x, y, yaw, length, width], axis=1)


def errors(boxes: np.ndarray, truth: np.ndarray) -> tuple[float, float, float]:
    """Max position error (m), max yaw error (degrees, modulo 180: a box is symmetric), max size error (m)."""
    pos = np.hypot(*(boxes[:, :2] - truth[:, :2]).T).max()
    dyaw = (boxes[:, 2] - truth[:, 2] + math.pi / 2) % math.pi - math.pi / 2
    size = np.abs(boxes[:, 3:] - truth[:, 3:]).max()
    return float(pos), float(np.degrees(np.abs(dyaw)).max()), float(size)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--boxes", type=int, default=8)
    parser.add_argument("--steps", type=int, default=150, help="Adam steps per softness stage")
    args = parser.parse_args()

    rng = np.random.default_rng(args.seed)
    grid = pv.PlanGrid(size=(160, 160), x_range=(-20.0, 20.0), y_range=(0.0, 40.0))  # 0.25 m pixels
    truth = scene(rng, args.boxes)
    classes = np.zeros(args.boxes, dtype=np.int64)
    start = truth.copy()
    start[:, :2] += rng.uniform(-0.6, 0.6, (args.boxes, 2))
    start[:, 2] += np.radians(rng.uniform(-12, 12, args.boxes))
    start[:, 3:] += rng.uniform(-0.3, 0.3, (args.boxes, 2))

    boxes = torch.tensor(start, requires_grad=True)
    # Per-parameter step sizes: metres for x, y, length, width; radians for yaw.
    scale = torch.tensor([1.0, 1.0, 0.1, 1.0, 1.0], dtype=torch.float64)
    t0 = time.perf_counter()
    for softness, lr in ((0.5, 0.05), (0.2, 0.02), (0.05, 0.01), (0.0, 0.005)):
        target = pvt.render(torch.from_numpy(truth), classes, grid, 1, softness=softness)
        opt = torch.optim.Adam([boxes], lr=lr)
        for _ in range(args.steps):
            opt.zero_grad()
            loss = ((pvt.render(boxes, classes, grid, 1, softness=softness) - target) ** 2).sum()
            loss.backward()
            boxes.grad *= scale
            opt.step()
            with torch.no_grad():
                boxes[:, 3:].clamp_(min=0.1)
    elapsed = time.perf_counter() - t0

    fitted = boxes.detach().numpy()
    before, after = errors(start, truth), errors(fitted, truth)
    steps = 4 * args.steps
    print(f"{args.boxes} boxes on a {grid.height} x {grid.width} grid, {steps} steps in {elapsed:.2f} s")
    print(f"  before: position {before[0]:.3e} m, yaw {before[1]:.3e} deg, size {before[2]:.3e} m")
    print(f"  after:  position {after[0]:.3e} m, yaw {after[1]:.3e} deg, size {after[2]:.3e} m")


if __name__ == "__main__":
    main()
