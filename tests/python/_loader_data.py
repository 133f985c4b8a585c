"""Helpers for the planview.torch loader and collate tests that DataLoader workers started with spawn
must import by name (keep this module light: it is imported by every spawned worker)."""

from __future__ import annotations

from typing import Any

import torch
from _collate_data import SceneDataset


class SharedMemoryProbe:
    """A collate_fn wrapping another one: records, where the batch was collated (in the worker), whether
    its "plan_view" tensor was already in shared memory before the DataLoader sent it on."""

    def __init__(self, collate_fn: Any) -> None:
        self.collate_fn = collate_fn

    def __call__(self, samples: list) -> dict:
        batch = self.collate_fn(samples)
        batch["shared_in_worker"] = batch["plan_view"].is_shared()
        return batch


class FailingSceneDataset(SceneDataset):
    """SceneDataset whose sample `bad` raises in __getitem__ (error="raise") or has an unknown class
    name, which rendering rejects (error="class")."""

    def __init__(self, length: int, bad: int, error: str = "raise") -> None:
        super().__init__(length)
        self.bad = bad
        self.error = error

    def __getitem__(self, i: int) -> dict:
        if i == self.bad and self.error == "raise":
            raise KeyError(f"no frame file for sample {i}")
        sample = super().__getitem__(i)
        if i == self.bad:
            sample["classes"] = ["bus"] * len(sample["classes"])
            if not sample["classes"]:
                sample["boxes"] = [[0.0, 0.0, 0.0, 1.0, 1.0]]
                sample["classes"] = ["bus"]
        return sample


class TensorSceneDataset(SceneDataset):
    """SceneDataset with the boxes and an extra (2, 3) "image" as torch tensors rather than numpy arrays."""

    def __getitem__(self, i: int) -> dict:
        sample = super().__getitem__(i)
        sample["boxes"] = torch.from_numpy(sample["boxes"])
        sample["image"] = torch.full((2, 3), float(i))
        return sample


class SceneStream(torch.utils.data.IterableDataset):
    """The samples of SceneDataset(length) as an iterable dataset (one worker at most)."""

    def __init__(self, length: int) -> None:
        self.scenes = SceneDataset(length)

    def __iter__(self):
        return (self.scenes[i] for i in range(len(self.scenes)))


class BatchedSceneDataset(SceneDataset):
    """SceneDataset with a batched __getitems__ (which the DataLoader prefers), recording its calls;
    it raises for a call that includes index `bad`."""

    def __init__(self, length: int, bad: int | None = None) -> None:
        super().__init__(length)
        self.bad = bad
        self.calls: list[list[int]] = []

    def __getitems__(self, indices: list[int]) -> list[dict]:
        self.calls.append(list(indices))
        if self.bad in indices:
            raise OSError(f"cannot read the chunk holding {self.bad}")
        return [self[i] for i in indices]
