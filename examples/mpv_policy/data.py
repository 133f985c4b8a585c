"""The torch side of the data: a Dataset of sample dicts for pv.PlanView, and the loader that renders
their MPV batches with planview.torch.loader."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import planview as pv
import planview.torch as pvt
import torch
from torch.utils.data import Dataset, Sampler

from .estimates import Estimates
from .scenes import CLASS_NAMES, Frame


def mpv_spec(view: str, size: int = 64, half_range: float = 24.0) -> pv.PlanView:
    """The MPV spec: size x size px over [-half_range, half_range)^2 m around the ego (the ego at the
    centre, so both views see the same area), a vehicle and a pedestrian channel, and the ego's box
    in a third channel, anti-aliased (each pixel the fraction covered); view "travel" or "north"
    (turned by each sample's "ego_heading")."""
    grid = pv.PlanGrid(
        size=(size, size), x_range=(-half_range, half_range), y_range=(-half_range, half_range)
    )
    # Coverage mode: at 0.75 m per pixel a 0.6 m pedestrian would often miss every pixel centre.
    return pv.PlanView(
        grid=grid,
        classes={name: i for i, name in enumerate(CLASS_NAMES)},
        view=view,
        ego_marker=True,
        mode="coverage",
    )


class DrivingFrames(Dataset):
    """Samples {"boxes", "classes", "ego_heading", "front", "action"}: the estimated ego-frame boxes
    (M, 5) with class channel indices (M,) and the ego's world heading, which pv.PlanView renders;
    the front image (3, H, W) uint8, rendered once up front (it does not depend on the estimates);
    the expert's action index."""

    def __init__(self, frames: Sequence[Frame], estimates: Sequence[Estimates], front: np.ndarray) -> None:
        if not (len(frames) == len(estimates) == len(front)):
            raise ValueError("frames, estimates, front: need one of each per frame")
        self.frames, self.estimates, self.front = frames, estimates, front

    def __len__(self) -> int:
        return len(self.frames)

    def __getitem__(self, i: int) -> dict:
        e = self.estimates[i]
        return {
            "boxes": e.boxes,
            "classes": e.classes,
            "ego_heading": self.frames[i].ego_heading,
            "front": torch.from_numpy(self.front[i]),
            "action": self.frames[i].action,
        }


def make_loader(
    dataset: Dataset,
    spec: pv.PlanView,
    batch_size: int,
    num_workers: int,
    sampler: Sampler | None = None,
    shuffle: bool = False,
    seed: int = 0,
    multiprocessing_context: str | None = None,
) -> pvt.PlanViewLoader:
    """planview.torch.loader of the dataset: the workers send the samples (boxes, classes, headings,
    actions, and the front images stacked in shared memory) and the MPV batch is rendered in this
    process, one batch ahead of the training step; its render_seconds and batches_rendered say how
    long that took. Shuffled by a generator seeded with `seed` unless a sampler is given."""
    return pvt.loader(
        dataset,
        spec,
        batch_size=batch_size,
        num_workers=num_workers,
        shuffle=shuffle and sampler is None,
        sampler=sampler,
        generator=torch.Generator().manual_seed(seed),
        persistent_workers=num_workers > 0,  # not started again every epoch
        multiprocessing_context=multiprocessing_context if num_workers > 0 else None,
    )
