"""The README's feature pictures, rendered by planview itself:

    python docs/make_feature_figures.py     # writes docs/figures/{layers,views,coverage}.png

layers.png    an intersection: road polygon, lane lines, a crosswalk, the ego's fading history, cars,
              pedestrians and the ego, on the paper's 512 x 512 px grid over 64 m x 64 m
views.png     one scene in the direction-of-travel view and north up (PlanGrid(ego_heading=...)),
              the ego at the centre of a 64 m x 64 m grid
coverage.png  a rotated car and a pedestrian in binary mode and in exact coverage mode, 1 px = 0.25 m,
              enlarged 8x by nearest neighbour
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import planview as pv

OUT = Path(__file__).resolve().parent / "figures"

# Channel order of the pictures: map first (drawn underneath), boxes last (on top).
MAP, LANES, HISTORY, VEHICLE, PEDESTRIAN, EGO = range(6)
PALETTE = np.array(
    [[70, 70, 70], [200, 200, 200], [230, 200, 60], [40, 200, 60], [60, 120, 255], [230, 50, 50]]
)

CARS = np.array(
    [
        [1.75, 14.0, 0.0, 4.5, 1.9],
        [1.75, 24.0, 0.05, 4.5, 1.9],
        [-1.75, 36.0, math.pi, 4.5, 1.9],
        [-12.0, 30.25, math.pi / 2, 4.5, 1.9],
        [14.0, 33.75, -math.pi / 2, 4.5, 1.9],
        [-1.75, 52.0, math.pi, 4.8, 2.0],
    ]
)
PEDESTRIANS = np.array([[4.6, 27.5, 0.0, 0.6, 0.6], [5.2, 29.0, 0.0, 0.6, 0.6], [-4.8, 39.0, 0.0, 0.6, 0.6]])
EGO_BOX = np.array([[0.0, 2.5, 0.0, 4.5, 1.9]])  # the ego's own box, its camera at the origin


def street(grid: pv.PlanGrid, history: bool = True) -> np.ndarray:
    """The intersection scene in the channel order above, float32 in [0, 1]."""
    img = np.zeros((6, *grid.size), np.float32)
    # Roads: a north-south road 7 m wide and an east-west one crossing at Y = 32.
    ns = [[-3.5, -40.0], [3.5, -40.0], [3.5, 100.0], [-3.5, 100.0]]
    ew = [[-40.0, 28.5], [40.0, 28.5], [40.0, 35.5], [-40.0, 35.5]]
    pv.render_polygons([ns, ew], [MAP, MAP], grid, 6, out=img, mode="coverage")
    # Centre lines, broken at the intersection, and a crosswalk of stripes south of it.
    lanes = [[[0.0, -40.0], [0.0, 27.0]], [[0.0, 37.0], [0.0, 100.0]], [[-40.0, 32.0], [-5.0, 32.0]]]
    lanes += [[[5.0, 32.0], [40.0, 32.0]]]
    stripes = [[[x, 25.0], [x, 27.5]] for x in np.arange(-3.0, 3.5, 1.0)]
    lines = lanes + stripes
    pv.render_polylines(lines, [LANES] * len(lines), grid, 6, 0.3, out=img, mode="coverage")
    if history:  # the last 20 ego positions, 0.5 s apart, fading with age
        poses = np.column_stack([np.zeros(20), np.linspace(-19.0, 0.0, 20)])
        pv.render_history(poses, grid, HISTORY, 6, thickness=0.8, out=img)
    boxes = np.concatenate([CARS, PEDESTRIANS, EGO_BOX])
    classes = [VEHICLE] * len(CARS) + [PEDESTRIAN] * len(PEDESTRIANS) + [EGO]
    img = np.maximum(img, pv.render(boxes, classes, grid, 6, dtype=np.float32, mode="coverage"))
    return img


def framed(rgb: np.ndarray, width: int = 4) -> np.ndarray:
    """rgb with a white margin, so pictures placed side by side stay apart."""
    return np.pad(rgb, ((width, width), (width, width), (0, 0)), constant_values=255)


def main() -> None:
    OUT.mkdir(exist_ok=True)
    pv.save_png(OUT / "layers.png", pv.colorize(street(pv.PlanGrid()), palette=PALETTE))

    heading = math.radians(60.0)  # the ego heads 60 degrees west of north
    centred = dict(size=(384, 384), x_range=(-32.0, 32.0), y_range=(-32.0, 32.0))
    travel = pv.colorize(street(pv.PlanGrid(**centred)), palette=PALETTE)
    north = pv.colorize(street(pv.PlanGrid(**centred, ego_heading=heading)), palette=PALETTE)
    pv.save_png(OUT / "views.png", np.concatenate([framed(travel), framed(north)], axis=1))

    grid = pv.PlanGrid(size=(40, 40), x_range=(-5.0, 5.0), y_range=(0.0, 10.0))  # 0.25 m pixels
    boxes = [[-1.0, 5.0, 0.6, 4.5, 1.9], [3.0, 2.0, 0.3, 0.6, 0.6]]
    pictures = []
    for mode in ("binary", "coverage"):
        img = pv.render(boxes, [0, 1], grid, 2, dtype=np.float32, mode=mode)
        pictures.append(framed(np.kron(pv.colorize(img), np.ones((8, 8, 1), np.uint8))))
    pv.save_png(OUT / "coverage.png", np.concatenate(pictures, axis=1))
    print(f"wrote {OUT / 'layers.png'}, {OUT / 'views.png'} and {OUT / 'coverage.png'}")


if __name__ == "__main__":
    main()
