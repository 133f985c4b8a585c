"""A small map-style dataset for the planview.torch.collate tests, importable by DataLoader workers
started with spawn (which re-import the dataset's module by name: keep this module light)."""

from __future__ import annotations

import math

import numpy as np

#: The grid of the collate tests, as PlanGrid arguments: 0.25 m pixels, the ego at the centre.
GRID_ARGS = ((64, 48), (-6.0, 6.0), (-8.0, 8.0))
NAMES = ("vehicle", "pedestrian")


class SceneDataset:
    """Deterministic samples: sample i has i % 4 boxes (ragged) unless fixed_boxes is set, class
    names, an ego heading, and extra keys: an int "index", a str "name", a (3,) float "feature" and a
    ragged (i % 3 + 1,) int "tokens"."""

    def __init__(self, length: int, fixed_boxes: int | None = None) -> None:
        self.length = length
        self.fixed_boxes = fixed_boxes

    def __len__(self) -> int:
        return self.length

    def __getitem__(self, i: int) -> dict:
        rng = np.random.default_rng(1000 + i)
        n = self.fixed_boxes if self.fixed_boxes is not None else i % 4
        boxes = np.column_stack(
            [
                rng.uniform(-5, 5, n),
                rng.uniform(-7, 7, n),
                rng.uniform(0, 2 * math.pi, n),
                rng.uniform(0.5, 4.5, n),
                rng.uniform(0.5, 2.0, n),
            ]
        )
        return {
            "boxes": boxes,
            "classes": [NAMES[k] for k in rng.integers(0, 2, n)],
            "ego_heading": float(rng.uniform(0, 2 * math.pi)),
            "index": i,
            "name": f"frame{i:03d}",
            "feature": np.array([i, 2.0 * i, -1.0]),
            "tokens": np.arange(i % 3 + 1, dtype=np.int64),
        }
